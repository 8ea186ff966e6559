//! `Loop`: evaluates an embedded graph (its body) many times with the engine's incremental
//! evaluator, iterating a feedback (the heuristic's weight feeds the behaviour) or sweeping values.

use std::collections::BTreeMap;

use heliform_graph::{
    EvalContext, Evaluator, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params, PortRef,
    PortType, Request, Status, Value,
};
use rayon::prelude::*;
use serde::Deserialize;
use serde_json::{json, Value as Json};

use super::alternatives::{Alternative, AlternativesTable, Mode, RankOrder};
use super::loop_body::{validate_body, write_reports, LoopBody};
use crate::values::MESH;

pub struct Loop;

/// A body param the loop sets: `node.param`.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
struct Feedback {
    /// Body output read after each run, `node.port`.
    from: String,
    /// Body param it sets for the next run, `node.param`.
    to: String,
}

struct Settings {
    mode: Mode,
    base: Json,
    values: Vec<Json>,
    feedback: Option<Feedback>,
    stop_when: Option<String>,
    max_iterations: usize,
    tolerance: f64,
    relaxation: f64,
    metrics: Vec<String>,
    rank_by: Option<String>,
    rank_order: RankOrder,
    mesh_port: Option<String>,
}

fn settings(
    p: &Params,
    registry: &heliform_graph::Registry,
) -> Result<(Settings, LoopBody), NodeError> {
    let body_json = p.get("body").cloned().unwrap_or(Json::Null);
    let body = LoopBody::new(&body_json, p.text("variable")?, registry)?;
    let mode: Mode = p.choice("mode")?;
    let values: Vec<Json> = p.parse("values")?.unwrap_or_default();
    let feedback: Option<Feedback> = p.parse("feedback")?;
    let metrics: Vec<String> = p.parse("metrics")?.unwrap_or_default();
    let check_output = |text: &str, param: &str| {
        body.graph()
            .output_ref(text)
            .map(|_| ())
            .map_err(|e| NodeError::param(param, e))
    };
    for m in &metrics {
        check_output(m, "metrics")?;
    }
    if let Some(f) = &feedback {
        check_output(&f.from, "feedback")?;
        let to = PortRef::parse(&f.to).map_err(|e| NodeError::param("feedback", e))?;
        if &to != body.variable() {
            return Err(NodeError::param(
                "feedback",
                format!("`to` must be the loop variable `{}`", body.variable()),
            ));
        }
    }
    let stop_when: Option<String> = p.parse("stop_when")?;
    let rank_by: Option<String> = p.parse("rank_by")?;
    let mesh_port: Option<String> = p.parse("mesh_port")?;
    for (port, param) in [
        (&stop_when, "stop_when"),
        (&rank_by, "rank_by"),
        (&mesh_port, "mesh_port"),
    ] {
        if let Some(port) = port {
            check_output(port, param)?;
        }
    }
    match mode {
        Mode::Sweep if values.is_empty() => {
            return Err(NodeError::param(
                "values",
                "a sweep needs at least one value",
            ))
        }
        Mode::Iterate if feedback.is_none() => {
            return Err(NodeError::param(
                "feedback",
                "iterate mode needs `{\"from\": \"node.port\", \"to\": \"node.param\"}`",
            ))
        }
        _ => {}
    }
    let s = Settings {
        mode,
        base: p.get("base").cloned().unwrap_or(Json::Null),
        values,
        feedback,
        stop_when,
        max_iterations: p.integer("max_iterations")? as usize,
        tolerance: p.number("tolerance")?,
        relaxation: p.number("relaxation")?,
        metrics,
        rank_by,
        rank_order: p.choice("rank_order")?,
        mesh_port,
    };
    Ok((s, body))
}

/// One evaluated alternative.
struct Run {
    /// Row in the whole design space: 0 the base case, then the runs in order.
    index: usize,
    value: Json,
    /// Full values of the `metrics` ports (for the `results` output).
    full: BTreeMap<String, Value>,
    /// Body nodes computed (not cached) in this run.
    computed: Vec<String>,
    metrics: BTreeMap<String, Json>,
    mesh: Option<Value>,
    feedback: Option<f64>,
    stop: bool,
    rank: Option<f64>,
}

/// Runs the body for `value` (the code path the editor's re-run of an alternative shares) and
/// reads what the loop keeps of it.
fn evaluate_one(
    s: &Settings,
    body: &mut LoopBody,
    evaluator: &mut Evaluator,
    index: usize,
    value: &Json,
    ctx: &EvalContext,
) -> Result<Run, NodeError> {
    let e = body.run(evaluator, value, &Request::All, ctx.session())?;
    let number = |port: &str| {
        e.output(port).and_then(|v| {
            v.as_number()
                .or_else(|| v.as_bool().map(|b| b as u8 as f64))
        })
    };
    let metrics = s
        .metrics
        .iter()
        .map(|m| {
            (
                m.clone(),
                e.output(m).map(|v| v.summary()).unwrap_or(Json::Null),
            )
        })
        .collect();
    let computed = e
        .nodes()
        .filter(|n| n.status == Status::Computed)
        .map(|n| n.id.to_string())
        .collect();
    let full = s
        .metrics
        .iter()
        .filter_map(|m| e.output(m).map(|v| (m.clone(), v.clone())))
        .collect();
    Ok(Run {
        index,
        value: value.clone(),
        full,
        computed,
        metrics,
        mesh: s.mesh_port.as_ref().and_then(|m| e.output(m).cloned()),
        feedback: s.feedback.as_ref().and_then(|f| number(&f.from)),
        stop: s
            .stop_when
            .as_ref()
            .and_then(|p| number(p))
            .is_some_and(|x| x != 0.0),
        rank: s.rank_by.as_ref().and_then(|p| number(p)),
    })
}

/// The sweep after the base case: this shard's values in parallel, each from a clone of the
/// body and evaluator the base case warmed.
fn sweep(
    s: &Settings,
    body: &LoopBody,
    evaluator: &Evaluator,
    ctx: &EvalContext,
) -> Result<Vec<Run>, NodeError> {
    let (shard, shards) = ctx.session().shard;
    let mine: Vec<(usize, &Json)> = s
        .values
        .iter()
        .enumerate()
        .filter(|(j, _)| j % shards.max(1) == shard)
        .collect();
    let runs: Vec<Result<Run, NodeError>> = mine
        .par_iter()
        .map(|(j, v)| {
            let (mut body, mut ev) = (body.clone(), evaluator.clone());
            evaluate_one(s, &mut body, &mut ev, j + 1, v, ctx)
        })
        .collect();
    // In order, so a failing sweep reports its first failing value whatever the thread count.
    runs.into_iter().collect()
}

/// The iteration after the base case: the fed-back value, under-relaxed after the first step,
/// until `max_iterations`, `stop_when` or a change below `tolerance`.
fn iterate(
    s: &Settings,
    body: &mut LoopBody,
    evaluator: &mut Evaluator,
    runs: &mut Vec<Run>,
    ctx: &EvalContext,
) -> Result<(), NodeError> {
    let mut value = s.base.clone();
    for k in 0..s.max_iterations {
        ctx.check_cancelled()?;
        ctx.progress(k as f32 / s.max_iterations as f32, "iterating");
        let last = runs.last().expect("the base case ran");
        let Some(next) = last.feedback else {
            return Err(NodeError::param(
                "feedback",
                format!(
                    "`{}` is not a number",
                    s.feedback.as_ref().expect("iterate has feedback").from
                ),
            ));
        };
        let current = value.as_f64().unwrap_or(0.0);
        let next = if k == 0 {
            next
        } else {
            (1.0 - s.relaxation) * current + s.relaxation * next
        };
        if k > 0 && (last.stop || (current - next).abs() <= s.tolerance) {
            break;
        }
        value = json!(next);
        let run = evaluate_one(s, body, evaluator, runs.len(), &value, ctx)?;
        runs.push(run);
    }
    Ok(())
}

/// The runs as the typed alternatives table, the best one marked.
fn table(s: &Settings, body: &LoopBody, runs: &[Run], shard: (usize, usize)) -> AlternativesTable {
    let mut table = AlternativesTable {
        variable: body.variable().to_string(),
        variable_unit: body.variable_units()[0].to_string(),
        mode: s.mode,
        rank_order: s.rank_order,
        shard: [shard.0, shard.1],
        metrics: s.metrics.clone(),
        runs: runs
            .iter()
            .map(|r| Alternative {
                run: r.index,
                base_case: r.index == 0,
                variable: r.value.clone(),
                metrics: r.metrics.clone(),
                stop: r.stop,
                rank: r.rank,
                best: false,
            })
            .collect(),
    };
    table.mark_best();
    table
}

/// The optional reports: the table as CSV and JSON and the parallel-coordinates plot.
fn write_table_reports(ctx: &EvalContext, table: &AlternativesTable) -> Result<(), NodeError> {
    write_reports(
        ctx,
        table,
        &[
            ("csv_path", AlternativesTable::to_csv),
            ("json_path", |t| {
                serde_json::to_string_pretty(&t.to_json()).expect("plain JSON") + "\n"
            }),
            ("svg_path", AlternativesTable::parallel_coordinates_svg),
        ],
    )
}

/// Every run's full value of each `metrics` port.
fn results(runs: &[Run]) -> Value {
    let rows = runs
        .iter()
        .map(|r| {
            Json::Object(
                r.full
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_json()))
                    .collect(),
            )
        })
        .collect();
    Value::json(Json::Array(rows))
}

/// How many times each body node was computed over all runs.
fn body_computations(runs: &[Run]) -> Value {
    let mut computations: BTreeMap<&str, u64> = BTreeMap::new();
    for id in runs.iter().flat_map(|r| &r.computed) {
        *computations.entry(id).or_default() += 1;
    }
    Value::json(json!(computations))
}

impl NodeType for Loop {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Loop",
            1,
            "Design loop",
            "Runs an embedded graph, its `body` (a graph file in the same format), many times with the engine's \
             incremental evaluator: what does not depend on the loop `variable` (a body param, `node.param`) is \
             computed once. The first run uses `base` (the base case, e.g. weight 0). `mode: sweep` then runs each of \
             `values`, in parallel, deterministically (each run starts from the evaluator warmed by the base case; with \
             `heliform run --shard I/N` only every N-th value, starting at I, and `heliform merge` joins the shards). \
             `mode: iterate` feeds the body output `feedback.from` back into the variable for the next run \
             (under-relaxed by `relaxation` after the first), until \
             `max_iterations`, until the body output `stop_when` is true (e.g. the heuristic's `targets_met`), or \
             until the fed-back value changes by less than `tolerance`. Outputs the `alternatives` table (base case \
             first; the variable and every `metrics` port per run), the best run by `rank_by`, and its mesh \
             (`mesh_port`); with `csv_path`, `json_path` or `svg_path` set, also the table as CSV and JSON and the \
             parallel-coordinates plot of the paper's Figure 8 (base case in blue, alternatives in red, the best \
             highlighted), written inside the output folder.",
        )
        .param(ParamDecl::graph("body").doc("The embedded graph: a graph file's JSON."))
        .param(ParamDecl::choice("mode", Mode::Iterate).doc("Feedback iteration or a parameter sweep."))
        .param(ParamDecl::text("variable", "").doc("The body param the loop sets, `node.param`."))
        .param(ParamDecl::json("base", Some(json!(0.0))).doc("The variable's value for the base case (the first run)."))
        .param(ParamDecl::json("values", Some(json!([]))).doc("Sweep values."))
        .param(ParamDecl::json("feedback", Some(Json::Null)).doc("`{\"from\": \"heuristic.weight\", \"to\": \"photophilic.weight\"}` for iterate mode."))
        .param(ParamDecl::json("stop_when", Some(Json::Null)).doc("A body Bool output that ends the iteration when true."))
        .param(ParamDecl::integer("max_iterations", 10).range(1.0, 10_000.0).doc("Most runs after the base case."))
        .param(ParamDecl::number("tolerance", 1e-3).range(0.0, 1e9).doc("Stop when the fed-back value changes less than this."))
        .param(ParamDecl::number("relaxation", 1.0).range(1e-3, 1.0).doc("Under-relaxation of the feedback: next = (1 - r) current + r fed-back (1: take the fed-back value; smaller damps oscillation)."))
        .param(ParamDecl::json("metrics", Some(json!([]))).doc("Body outputs to tabulate, `node.port`."))
        .param(ParamDecl::json("rank_by", Some(Json::Null)).doc("The body output that ranks the alternatives."))
        .param(ParamDecl::choice("rank_order", RankOrder::Max).doc("Whether the best alternative maximises or minimises `rank_by`."))
        .param(ParamDecl::json("mesh_port", Some(Json::Null)).doc("The body output whose value is each alternative's mesh."))
        .param(ParamDecl::optional_output_path("csv_path", &["csv"]).doc("Write the alternatives as CSV here (in the output folder)."))
        .param(ParamDecl::optional_output_path("json_path", &["json"]).doc("Write the alternatives as JSON here."))
        .param(ParamDecl::optional_output_path("svg_path", &["svg"]).doc("Write the parallel-coordinates plot here."))
        .output("alternatives", PortType::Json, "One row per run, the base case first.")
        .output("count", PortType::Number, "Runs, the base case included.")
        .output("results", PortType::Json, "Every run's full value of each `metrics` port (meshes, series), made only when read, e.g. by `heliform get FILE loop.results`.")
        .output("body_computations", PortType::Json, "How many times each body node was computed over all runs (loop-invariant nodes: once).")
        .output("best_index", PortType::Number, "Run number of the best alternative (the base case is 0).")
        .optional_output("best_mesh", PortType::Data(MESH), "The best alternative's mesh (only when `mesh_port` is set).")
        .output("summary", PortType::Text, "The best alternative's run, loop value and scalar metrics, each with its change from the base case.")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        validate_body(params)
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        // The session's nesting and evaluation limits, checked before the body is built.
        let p = ctx.params();
        let (param, runs) = match p.choice::<Mode>("mode")? {
            Mode::Sweep => {
                let values = p.get("values").and_then(Json::as_array).map_or(0, Vec::len);
                ("values", values.div_ceil(ctx.session().shard.1.max(1)))
            }
            Mode::Iterate => ("max_iterations", p.integer("max_iterations")? as usize),
        };
        ctx.plan_evaluations(param, 1 + runs as u64)?;
        let (s, mut body) = settings(p, &ctx.session().registry)?;
        let mut evaluator = Evaluator::new();
        let mut runs = vec![evaluate_one(
            &s,
            &mut body,
            &mut evaluator,
            0,
            &s.base,
            ctx,
        )?];
        match s.mode {
            Mode::Sweep => runs.extend(sweep(&s, &body, &evaluator, ctx)?),
            Mode::Iterate => iterate(&s, &mut body, &mut evaluator, &mut runs, ctx)?,
        }
        let table = table(&s, &body, &runs, ctx.session().shard);
        write_table_reports(ctx, &table)?;
        let best = &runs[table.runs.iter().position(|r| r.best).unwrap_or(0)];
        let mut out = Outputs::new()
            .with("body_computations", body_computations(&runs))
            .with("count", Value::number(runs.len() as f64))
            .with("best_index", Value::number(best.index as f64))
            .with("summary", Value::text(table.summary()))
            .with("alternatives", Value::json(table.to_json()));
        if ctx.wants("results") {
            out.set("results", results(&runs));
        }
        if let Some(mesh) = best.mesh.clone().filter(|_| ctx.wants("best_mesh")) {
            out.set("best_mesh", mesh);
        }
        Ok(out)
    }
}
