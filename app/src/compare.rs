//! `heliform run FILE --compare-engines`: every top-level node with an `engine` choice runs once
//! as the graph says and once per other engine, and the differences of its Number outputs go to
//! a table (CSV in the output folder, Markdown on stdout).

use std::path::{Path, PathBuf};
use std::time::Instant;

use heliform_graph::{
    Evaluation, Evaluator, Graph, NodeDecl, ParamKind, PortType, Request, Session, Status,
};
use serde_json::{json, Value as Json};

use crate::overrides::Setting;
use crate::{Outcome, UserError};

/// The param a node declares to choose who computes it.
const ENGINE: &str = "engine";

/// The CSV the comparison writes, in the output folder.
pub const TABLE_FILE: &str = "compare-engines.csv";

/// A node whose engine can be switched: its id, the engine it runs as the graph says, the others.
struct EngineNode {
    id: String,
    type_name: &'static str,
    current: String,
    others: Vec<&'static str>,
}

/// The nodes that declare an `engine` choice whose first choice is the default (the fast model,
/// then the reference engines), in id order; a param driven by a link cannot be switched and is
/// named in the second list.
fn engine_nodes(graph: &Graph) -> (Vec<EngineNode>, Vec<String>) {
    let mut nodes = Vec::new();
    let mut linked = Vec::new();
    for id in graph.ids() {
        let node = graph.node(id).expect("an id of the graph");
        let Some(choices) = engine_choices(&node.kind.decl) else {
            continue;
        };
        if let Some(from) = graph.param_linked(id, ENGINE) {
            linked.push(format!("`{id}.{ENGINE}` is driven by `{from}`"));
            continue;
        }
        let current = node
            .params()
            .get(ENGINE)
            .and_then(Json::as_str)
            .unwrap_or(choices[0])
            .to_string();
        nodes.push(EngineNode {
            id: id.to_string(),
            type_name: node.type_name(),
            others: choices.iter().copied().filter(|c| *c != current).collect(),
            current,
        });
    }
    (nodes, linked)
}

fn engine_choices(decl: &NodeDecl) -> Option<&'static [&'static str]> {
    let p = decl.params.iter().find(|p| p.name == ENGINE)?;
    match p.kind {
        ParamKind::Choice { choices }
            if !choices.is_empty() && p.default == Some(Json::from(choices[0])) =>
        {
            Some(choices)
        }
        _ => None,
    }
}

/// One Number output of one node under two engines.
struct Row {
    node: String,
    type_name: &'static str,
    output: &'static str,
    engine_a: String,
    engine_b: &'static str,
    a: Option<f64>,
    b: Option<f64>,
    seconds_a: Option<f64>,
    seconds_b: Option<f64>,
    /// Why a value is missing: the node's error under that engine.
    error: String,
}

impl Row {
    /// 100 (b - a) / |a|; 0 when both are 0, none when only `a` is.
    fn difference_percent(&self) -> Option<f64> {
        let (a, b) = (self.a?, self.b?);
        if a == 0.0 {
            return (b == 0.0).then_some(0.0);
        }
        Some(100.0 * (b - a) / a.abs())
    }
}

/// What became of `id` in an evaluation: its seconds when it ran, else why it has no outputs.
fn node_state(evaluation: &Evaluation, id: &str, engine: &str) -> (Option<f64>, Option<String>) {
    let Some(n) = evaluation.node(id) else {
        return (None, Some(format!("{engine}: not evaluated")));
    };
    match n.status {
        Status::Computed | Status::Cached => (Some(n.seconds), None),
        Status::Blocked => (
            None,
            Some(format!("{engine}: blocked by a failed node upstream")),
        ),
        s => (
            None,
            Some(format!(
                "{engine}: {}: {}",
                s.name(),
                n.error.as_deref().unwrap_or("")
            )),
        ),
    }
}

fn rows(
    node: &EngineNode,
    engine_b: &'static str,
    base: &Evaluation,
    other: &Evaluation,
) -> Vec<Row> {
    let (seconds_a, error_a) = node_state(base, &node.id, &node.current);
    let (seconds_b, error_b) = node_state(other, &node.id, engine_b);
    let error = [error_a, error_b]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>()
        .join("; ");
    let value = |e: &Evaluation, name: &str| {
        e.node(&node.id)
            .filter(|n| n.status.is_ok())
            .and_then(|n| n.output(name))
            .and_then(|v| v.as_number())
    };
    let decl = base
        .node(&node.id)
        .map(|n| n.decl.clone())
        .or_else(|| other.node(&node.id).map(|n| n.decl.clone()));
    let Some(decl) = decl else { return vec![] };
    decl.outputs
        .iter()
        .filter(|o| o.ty == PortType::Number)
        .map(|o| Row {
            node: node.id.clone(),
            type_name: node.type_name,
            output: o.name,
            engine_a: node.current.clone(),
            engine_b,
            a: value(base, o.name),
            b: value(other, o.name),
            seconds_a,
            seconds_b,
            error: error.clone(),
        })
        .collect()
}

/// One field of a CSV line (RFC 4180): quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv(rows: &[Row]) -> String {
    let num = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
    let mut text = String::from(
        "node,type,output,engine_a,engine_b,value_a,value_b,difference_percent,seconds_a,\
         seconds_b,error\n",
    );
    for r in rows {
        let fields = [
            r.node.clone(),
            r.type_name.to_string(),
            r.output.to_string(),
            r.engine_a.clone(),
            r.engine_b.to_string(),
            num(r.a),
            num(r.b),
            num(r.difference_percent()),
            num(r.seconds_a),
            num(r.seconds_b),
            r.error.clone(),
        ];
        let line: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
        text += &line.join(",");
        text.push('\n');
    }
    text
}

/// Six significant digits, for reading (the CSV keeps every digit).
fn short(x: Option<f64>) -> String {
    let Some(x) = x else { return "-".into() };
    if x == 0.0 {
        return "0".into();
    }
    if x.fract() == 0.0 && x.abs() < 1e6 {
        return format!("{x:.0}");
    }
    let magnitude = x.abs().log10().floor();
    if (-3.0..6.0).contains(&magnitude) {
        format!("{x:.*}", (5.0 - magnitude).max(0.0) as usize)
    } else {
        format!("{x:.5e}")
    }
}

/// The Markdown summary: one table per node and pair of engines.
fn print_tables(rows: &[Row]) {
    let mut start = 0;
    while start < rows.len() {
        let first = &rows[start];
        let end = start
            + rows[start..]
                .iter()
                .take_while(|r| r.node == first.node && r.engine_b == first.engine_b)
                .count();
        let (a, b) = (&first.engine_a, first.engine_b);
        outln!(
            "\n`{}` ({}), engine {a} vs {b}: {a} {} s, {b} {} s",
            first.node,
            first.type_name,
            short(first.seconds_a),
            short(first.seconds_b)
        );
        outln!("| output | {a} | {b} | difference % |");
        outln!("|---|---|---|---|");
        for r in &rows[start..end] {
            let d = r
                .difference_percent()
                .map_or("-".into(), |d| format!("{d:+.2}"));
            outln!("| {} | {} | {} | {d} |", r.output, short(r.a), short(r.b));
        }
        if !first.error.is_empty() {
            outln!("error: {}", first.error);
        }
        start = end;
    }
}

/// What the comparison needs from `run`'s arguments.
pub struct Options<'a> {
    pub file: &'a Path,
    pub hash: &'a str,
    pub set: &'a [String],
    pub out_dir: PathBuf,
    pub report: Option<&'a Path>,
    pub threads: Option<u16>,
    pub quiet: bool,
}

/// Runs the graph as it is, then once per other engine of each engine node (a clone of the warm
/// evaluator: only that node and what it feeds recompute), and writes the table.
pub fn compare(
    graph: &Graph,
    session: &mut Session,
    options: Options,
) -> Result<Outcome, UserError> {
    let (nodes, linked) = engine_nodes(graph);
    for l in &linked {
        eprintln!("note: {l}: its engine is not switched");
    }
    if nodes.is_empty() {
        return Err(UserError::invalid(format!(
            "--compare-engines: {} has no node with an `{ENGINE}` choice param to switch \
             (Energy, Radiation, Daylight and FEAnalysis have one)",
            options.file.display()
        )));
    }
    let mut evaluator = Evaluator::new();
    let mut outcome = Outcome::Success;
    let mut reports = Vec::new();
    let mut evaluate = |evaluator: &mut Evaluator, graph: &Graph, settings: &[Setting]| {
        session.clear_written_files();
        let start = Instant::now();
        let evaluation = crate::run::with_threads(options.threads, || {
            evaluator.evaluate(graph, &Request::All, session)
        })?;
        let seconds = start.elapsed().as_secs_f64();
        let ok = evaluation.succeeded();
        if !ok {
            outcome = Outcome::Failed;
        }
        crate::run::print_run(
            graph,
            &evaluation,
            &[],
            settings,
            &session.written_files(),
            seconds,
            true,
            reports.len(),
            options.quiet,
        );
        let mut report = crate::run::run_report(&evaluation, &[], settings, seconds, ok);
        report["run"] = json!(reports.len());
        reports.push(report);
        Ok::<_, UserError>(evaluation)
    };
    let base = evaluate(&mut evaluator, graph, &[])?;
    let mut table = Vec::new();
    for node in &nodes {
        for &engine in &node.others {
            let setting = Setting {
                node: node.id.clone(),
                param: ENGINE.into(),
                value: json!(engine),
            };
            let mut alternative = graph.clone();
            alternative
                .set_param(&node.id, ENGINE, Some(setting.value.clone()))
                .map_err(UserError::invalid)?;
            let evaluation = evaluate(&mut evaluator.clone(), &alternative, &[setting])?;
            table.extend(rows(node, engine, &base, &evaluation));
        }
    }
    if !options.quiet {
        print_tables(&table);
    }
    let path = options.out_dir.join(TABLE_FILE);
    heliform_graph::write_atomic(&path, csv(&table).as_bytes()).map_err(|e| {
        UserError::failed(format!(
            "--compare-engines {}: cannot write: {e}",
            path.display()
        ))
    })?;
    if !options.quiet {
        outln!("\nwrote {}", path.display());
    }
    if let Some(report_path) = options.report {
        let report = json!({
            "heliform_report": 1,
            "file": options.file.display().to_string(),
            "sweep": crate::run::sweep_identity(options.hash, options.set, &[], 1),
            "shard": [0, 1],
            "ok": outcome == Outcome::Success,
            "runs": reports,
        });
        crate::run::write_report(report_path, &report, "--report")?;
    }
    Ok(outcome)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(a: Option<f64>, b: Option<f64>) -> Row {
        Row {
            node: "n".into(),
            type_name: "T",
            output: "o",
            engine_a: "x".into(),
            engine_b: "y",
            a,
            b,
            seconds_a: None,
            seconds_b: None,
            error: String::new(),
        }
    }

    #[test]
    fn the_difference_is_relative_to_the_first_engine() {
        assert_eq!(row(Some(2.0), Some(3.0)).difference_percent(), Some(50.0));
        assert_eq!(row(Some(-2.0), Some(-1.0)).difference_percent(), Some(50.0));
        assert_eq!(row(Some(0.0), Some(0.0)).difference_percent(), Some(0.0));
        assert_eq!(row(Some(0.0), Some(1.0)).difference_percent(), None);
        assert_eq!(row(Some(1.0), None).difference_percent(), None);
    }

    #[test]
    fn csv_fields_with_commas_quotes_or_lines_are_quoted() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"x\"\nnext"), "\"say \"\"x\"\"\nnext\"");
    }
}
