//! `heliform run` and `heliform get`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use clap::Args;
use heliform_graph::{
    Evaluation, Evaluator, FilePolicy, Graph, GraphFile, PortRef, Progress, Registry, Request,
    Session, Status,
};
use heliform_nodes::design::alternatives::AlternativesTable;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::{json, Value as Json};

use crate::overrides::{parse_assert, parse_set, parse_sweep, sweep_runs, Assertion, Setting};
use crate::{Outcome, UserError};

#[derive(Args)]
pub struct RunArgs {
    /// The graph file.
    file: PathBuf,
    /// Set a param before running: ID.PARAM=VALUE (a JSON literal; a bare word is a string).
    #[arg(long = "set", value_name = "ID.PARAM=VALUE")]
    set: Vec<String>,
    /// Evaluate once per value, incrementally: ID.PARAM=V1,V2,... (several sweeps: every combination).
    #[arg(long = "sweep", value_name = "ID.PARAM=V1,V2,...")]
    sweep: Vec<String>,
    /// Folder for the files nodes write (default: the graph's folder).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write a JSON report of every run and node.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Fail (exit 1) unless a scalar output meets a bound: "ID.PORT OP NUMBER", OP one of < <= > >= ==.
    #[arg(long = "assert", value_name = "\"ID.PORT OP NUMBER\"")]
    assert: Vec<String>,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,
    /// Allow nodes to read or write this path outside the graph's and the output folder.
    #[arg(long = "allow-path", value_name = "PATH")]
    allow_path: Vec<PathBuf>,
    /// Evaluate only every N-th run of the sweep, starting at run I (0-based): I/N. Join the
    /// shards' reports with `heliform merge`.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Run each node that has an `engine` choice param once per engine (the graph as it is, then
    /// each other engine of that node; only it and what it feeds recompute) and write the
    /// differences of its Number outputs: a table on stdout and compare-engines.csv in the output
    /// folder.
    #[arg(long = "compare-engines", conflicts_with_all = ["sweep", "shard", "assert"])]
    compare_engines: bool,
    /// Print only errors.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Args)]
pub struct GetArgs {
    /// The graph file.
    file: PathBuf,
    /// The output to print, ID.PORT.
    port: String,
    /// Set a param before running: ID.PARAM=VALUE.
    #[arg(long = "set", value_name = "ID.PARAM=VALUE")]
    set: Vec<String>,
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=1024))]
    threads: Option<u16>,
    #[arg(long = "allow-path", value_name = "PATH")]
    allow_path: Vec<PathBuf>,
    /// Write a JSON report of the run, as `run --report` does.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
}

/// The most runs the command-line sweeps may ask for (the product of their value counts).
const MAX_SWEEP_RUNS: usize = 100_000;

/// A graph file as loaded: the validated graph and the hash of the file's bytes.
struct Loaded {
    graph: Graph,
    /// xxh3-128 of the file's bytes, hex: identifies the file in reports.
    hash: String,
}

/// Loads the file, applies `--set`, validates: every problem is an `Invalid` error naming it.
fn load(file: &Path, sets: &[String], registry: &Registry) -> Result<Loaded, UserError> {
    let bytes = heliform_graph::read_regular(file, heliform_graph::file::MAX_FILE_BYTES as u64)
        .map_err(|e| UserError::invalid(format!("{}: cannot read: {e}", file.display())))?;
    let hash = format!("{:032x}", xxhash_rust::xxh3::xxh3_128(&bytes));
    let text = String::from_utf8(bytes)
        .map_err(|e| UserError::invalid(format!("{}: not UTF-8 text: {e}", file.display())))?;
    let at_file =
        |e: &dyn std::fmt::Display| UserError::invalid(format!("{}: {e}", file.display()));
    let mut parsed = GraphFile::parse(&text).map_err(|e| at_file(&e))?;
    for arg in sets {
        let s = parse_set(arg)?;
        let ids: Vec<&str> = parsed.nodes.keys().map(|k| k.as_str()).collect();
        let hint = heliform_graph::error::closest(&s.node, ids)
            .map(|c| format!("; did you mean `{c}`?"))
            .unwrap_or_default();
        let node = parsed.nodes.get_mut(&s.node).ok_or_else(|| {
            UserError::invalid(format!("--set {arg}: there is no node `{}`{hint}", s.node))
        })?;
        node.params.insert(s.param, s.value);
    }
    let graph = Graph::from_file(&parsed, registry).map_err(|e| at_file(&e))?;
    Ok(Loaded { graph, hash })
}

fn session(
    file: &Path,
    out: Option<&Path>,
    allow: &[PathBuf],
    registry: Registry,
) -> Result<Session, UserError> {
    let graph_dir = file
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let absolute = |p: &Path| {
        std::path::absolute(p).map_err(|e| UserError::invalid(format!("{}: {e}", p.display())))
    };
    let mut files = FilePolicy::new(absolute(graph_dir)?);
    // No node may overwrite the graph file.
    files.protect(&absolute(file)?);
    if let Some(out) = out {
        std::fs::create_dir_all(out).map_err(|e| {
            UserError::invalid(format!("--out {}: cannot create it: {e}", out.display()))
        })?;
        files.out_dir = absolute(out)?;
    }
    files.allowed = allow
        .iter()
        .map(|p| absolute(p))
        .collect::<Result<_, _>>()?;
    Ok(Session::new(Arc::new(registry), files))
}

/// `I/N` with 0 <= I < N; none is the single shard 0/1.
fn parse_shard(text: Option<&str>) -> Result<(usize, usize), UserError> {
    let Some(text) = text else { return Ok((0, 1)) };
    let bad = || {
        UserError::invalid(format!(
            "--shard {text}: write I/N with 0 <= I < N, e.g. --shard 0/4"
        ))
    };
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// `heliform merge`: joins the reports of the shards of one sweep into one report, runs in order.
pub fn merge(reports: &[std::path::PathBuf], out: &Path) -> Result<Outcome, UserError> {
    let mut file: Option<Json> = None;
    let mut identity: Option<Json> = None;
    let mut runs: Vec<Json> = Vec::new();
    let mut shards = std::collections::BTreeSet::new();
    for path in reports {
        let bytes = heliform_graph::read_regular(path, MAX_REPORT_BYTES)
            .map_err(|e| UserError::invalid(format!("{}: cannot read: {e}", path.display())))?;
        let text = String::from_utf8_lossy(&bytes);
        let r: Json = serde_json::from_str(&text)
            .map_err(|e| UserError::invalid(format!("{}: not a report: {e}", path.display())))?;
        if r.get("heliform_report").is_none() {
            return Err(UserError::invalid(format!(
                "{}: not a heliform report (no `heliform_report`)",
                path.display()
            )));
        }
        match &file {
            Some(f) if *f != r["file"] => {
                return Err(UserError::invalid(format!(
                    "{}: a report of {} , not of {f}",
                    path.display(),
                    r["file"]
                )))
            }
            _ => file = Some(r["file"].clone()),
        }
        // Shards join only when they are parts of one sweep: the same graph file (by content),
        // the same --set and --sweep options, and the same number of shards.
        let id = &r["sweep"];
        if !id.is_object() {
            return Err(UserError::invalid(format!(
                "{}: the report does not say which sweep it belongs to (no `sweep`); write it \
                 again with this version of heliform",
                path.display()
            )));
        }
        match &identity {
            Some(first) if first != id => {
                let differs = ["graph_hash", "set", "sweep", "shards"]
                    .into_iter()
                    .filter(|k| first[k] != id[k])
                    .collect::<Vec<_>>()
                    .join(", ");
                return Err(UserError::invalid(format!(
                    "{}: a shard of another sweep than {} (they differ in {differs}); merge \
                     the shards of one `heliform run --shard I/N` sweep",
                    path.display(),
                    reports[0].display()
                )));
            }
            _ => identity = Some(id.clone()),
        }
        let shard = (r["shard"][0].as_u64(), r["shard"][1].as_u64());
        if !shards.insert(shard) {
            return Err(UserError::invalid(format!(
                "{}: shard {:?} given twice",
                path.display(),
                shard
            )));
        }
        runs.extend(r["runs"].as_array().cloned().unwrap_or_default());
    }
    if reports.len() > 1 && runs.iter().all(|r| r["run"] == 0) {
        // No command-line sweep: each shard ran the graph once, and its Loop nodes' sweeps were
        // sharded. Join their alternatives tables.
        let first = runs[0].clone();
        let mut merged_run = first.clone();
        for (id, node) in first["nodes"].as_object().cloned().unwrap_or_default() {
            if node["type"] == "Loop" && !node["outputs"]["alternatives"].is_null() {
                let tables = runs
                    .iter()
                    .map(|r| {
                        AlternativesTable::from_json(&r["nodes"][&id]["outputs"]["alternatives"])
                    })
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|e| {
                        UserError::invalid(format!(
                            "node `{id}`: its alternatives table is not one: {e}"
                        ))
                    })?;
                let Some(joined) = AlternativesTable::join(&tables) else {
                    continue;
                };
                let outputs = &mut merged_run["nodes"][&id]["outputs"];
                outputs["count"] = json!(joined.runs.len());
                outputs["best_index"] = json!(joined.best_run().unwrap_or(0));
                outputs["alternatives"] = joined.to_json();
            }
        }
        merged_run["ok"] = json!(runs.iter().all(|r| r["ok"] == true));
        runs = vec![merged_run];
    }
    runs.sort_by_key(|r| r["run"].as_u64());
    let indices: Vec<u64> = runs.iter().filter_map(|r| r["run"].as_u64()).collect();
    if let Some(k) = (0..indices.len() as u64).find(|k| !indices.contains(k)) {
        return Err(UserError::invalid(format!(
            "run {k} is missing: merge the reports of every shard"
        )));
    }
    let n = identity
        .as_ref()
        .and_then(|i| i["shards"].as_u64())
        .unwrap_or(1);
    let missing: Vec<String> = (0..n)
        .filter(|i| !shards.contains(&(Some(*i), Some(n))))
        .map(|i| format!("{i}/{n}"))
        .collect();
    if !missing.is_empty() || shards.len() as u64 != n {
        return Err(UserError::invalid(format!(
            "the sweep has {n} shards and these are missing: {}; merge the reports of every shard",
            missing.join(", ")
        )));
    }
    let ok = runs.iter().all(|r| r["ok"] == true);
    let mut identity = identity.unwrap_or(Json::Null);
    identity["shards"] = json!(1);
    let merged = json!({ "heliform_report": 1, "file": file, "sweep": identity, "ok": ok,
                         "shard": [0, 1], "runs": runs });
    write_report(out, &merged, "merge --out")?;
    outln!(
        "{}: {} runs from {} shards",
        out.display(),
        indices.len(),
        shards.len()
    );
    Ok(if ok {
        Outcome::Success
    } else {
        Outcome::Failed
    })
}

/// Runs `f` on a pool of `threads` workers (or rayon's default pool).
pub(crate) fn with_threads<T: Send>(
    threads: Option<u16>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, UserError> {
    match threads {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n as usize)
                .build()
                .map_err(|e| UserError::invalid(format!("--threads {n}: {e}")))?;
            Ok(pool.install(f))
        }
    }
}

/// A spinner on stderr naming the node being computed, when stderr is a terminal.
fn progress_bar(session: &mut Session, quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new_spinner();
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed} {pos} computed  {wide_msg}")
            .expect("a valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    let b = bar.clone();
    session.progress = Some(Arc::new(move |p: &Progress| match p {
        Progress::Started { node } => b.set_message(format!("`{node}`")),
        Progress::Working {
            node,
            fraction,
            message,
        } => b.set_message(format!("`{node}` {:.0}% {message}", fraction * 100.0)),
        Progress::Finished { .. } => b.inc(1),
        Progress::Preview { .. } => {}
    }));
    Some(bar)
}

/// The largest report `merge` reads, bytes.
const MAX_REPORT_BYTES: u64 = 1 << 30;

/// Writes a report atomically; errors name `option` and the file.
pub(crate) fn write_report(path: &Path, report: &Json, option: &str) -> Result<(), UserError> {
    let text = serde_json::to_string_pretty(report).expect("a report is plain JSON") + "\n";
    heliform_graph::write_atomic(path, text.as_bytes())
        .map_err(|e| UserError::failed(format!("{option} {}: cannot write: {e}", path.display())))
}

/// What identifies a sweep, recorded in each shard's report so `merge` joins only parts of one:
/// the graph file's content hash, the `--set` and `--sweep` options, and the number of shards.
pub(crate) fn sweep_identity(hash: &str, set: &[String], sweep: &[String], shards: usize) -> Json {
    json!({ "graph_hash": hash, "set": set, "sweep": sweep, "shards": shards })
}

pub fn run(args: RunArgs, registry: Registry) -> Result<Outcome, UserError> {
    let Loaded { mut graph, hash } = load(&args.file, &args.set, &registry)?;
    let assertions: Vec<Assertion> = args
        .assert
        .iter()
        .map(|a| parse_assert(a))
        .collect::<Result<_, _>>()?;
    for a in &assertions {
        graph
            .output_ref(&a.port)
            .map_err(|e| UserError::invalid(format!("--assert `{}`: {e}", a.text)))?;
    }
    let sweeps: Vec<_> = args
        .sweep
        .iter()
        .map(|s| parse_sweep(s))
        .collect::<Result<_, _>>()?;
    check_sweeps(&sweeps)?;
    // Check every sweep value before the first run, so a typo does not surface after an hour.
    for s in &sweeps {
        for v in &s.values {
            let mut probe = graph.clone();
            probe
                .set_param(&s.node, &s.param, Some(v.clone()))
                .map_err(|e| UserError::invalid(format!("--sweep {}.{}: {e}", s.node, s.param)))?;
        }
    }
    let mut session = session(&args.file, args.out.as_deref(), &args.allow_path, registry)?;
    if args.compare_engines {
        let out_dir = session.files.out_dir.clone();
        let options = crate::compare::Options {
            file: &args.file,
            hash: &hash,
            set: &args.set,
            out_dir,
            report: args.report.as_deref(),
            threads: args.threads,
            quiet: args.quiet,
        };
        return crate::compare::compare(&graph, &mut session, options);
    }
    let mut bar = progress_bar(&mut session, args.quiet);
    let all_runs = sweep_runs(&sweeps);
    let (shard, shards) = parse_shard(args.shard.as_deref())?;
    // With a command-line sweep its runs are sharded; without one, the design sweeps inside
    // the graph (Loop nodes) are.
    let (cli_shard, cli_shards) = if sweeps.is_empty() {
        (0, 1)
    } else {
        (shard, shards)
    };
    if sweeps.is_empty() {
        session.shard = (shard, shards);
    }
    let runs: Vec<(usize, Vec<Setting>)> = all_runs
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % cli_shards == cli_shard)
        .collect();

    let mut evaluator = Evaluator::new();
    let mut reports = Vec::new();
    let mut outcome = Outcome::Success;
    for (i, (k, settings)) in runs.iter().enumerate() {
        let k = *k;
        for s in settings {
            graph
                .set_param(&s.node, &s.param, Some(s.value.clone()))
                .map_err(UserError::invalid)?;
        }
        let start = Instant::now();
        session.clear_written_files();
        let evaluation = with_threads(args.threads, || {
            evaluator.evaluate(&graph, &Request::All, &session)
        })?;
        let seconds = start.elapsed().as_secs_f64();
        let checks: Vec<Check> = assertions.iter().map(|a| check(a, &evaluation)).collect();
        let ok = evaluation.succeeded() && checks.iter().all(|c| c.passed);
        if !ok {
            outcome = Outcome::Failed;
        }
        // After the last run the spinner goes before the summary, so nothing redraws below it.
        if i + 1 == runs.len() {
            if let Some(bar) = bar.take() {
                bar.finish_and_clear();
            }
        }
        let written = session.written_files();
        let print = || {
            print_run(
                &graph,
                &evaluation,
                &checks,
                settings,
                &written,
                seconds,
                runs.len() > 1,
                k,
                args.quiet,
            )
        };
        match &bar {
            Some(bar) => bar.suspend(print),
            None => print(),
        }
        let mut report = run_report(&evaluation, &checks, settings, seconds, ok);
        report["run"] = json!(k);
        reports.push(report);
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    if let Some(path) = &args.report {
        let report = json!({
            "heliform_report": 1,
            "file": args.file.display().to_string(),
            "sweep": sweep_identity(&hash, &args.set, &args.sweep, shards),
            "shard": [shard, shards],
            "ok": outcome == Outcome::Success,
            "runs": reports,
        });
        write_report(path, &report, "--report")?;
    }
    Ok(outcome)
}

/// Refuses two sweeps of one param (the first would be ignored) and more runs than
/// [`MAX_SWEEP_RUNS`], before anything is allocated for them.
fn check_sweeps(sweeps: &[crate::overrides::Sweep]) -> Result<(), UserError> {
    let mut seen = std::collections::BTreeSet::new();
    for s in sweeps {
        if !seen.insert((&s.node, &s.param)) {
            return Err(UserError::invalid(format!(
                "--sweep {}.{} is given twice; give all its values in one --sweep",
                s.node, s.param
            )));
        }
    }
    let runs = heliform_graph::sweep::run_count(sweeps);
    if runs.is_none_or(|n| n > MAX_SWEEP_RUNS) {
        let counts: Vec<String> = sweeps.iter().map(|s| s.values.len().to_string()).collect();
        return Err(UserError::invalid(format!(
            "--sweep: {} runs are more than the {MAX_SWEEP_RUNS} one command may make; sweep \
             fewer values (a sweep's runs are the product of its options' value counts)",
            counts.join(" x ")
        )));
    }
    Ok(())
}

pub fn get(args: GetArgs, registry: Registry) -> Result<Outcome, UserError> {
    let Loaded { graph, hash } = load(&args.file, &args.set, &registry)?;
    let request = Request::outputs(&graph, [args.port.as_str()])
        .map_err(|e| UserError::invalid(format!("{}: {e}", args.file.display())))?;
    let session = session(&args.file, None, &args.allow_path, registry)?;
    let start = Instant::now();
    let evaluation = with_threads(args.threads, || {
        Evaluator::new().evaluate(&graph, &request, &session)
    })?;
    if let Some(path) = &args.report {
        let seconds = start.elapsed().as_secs_f64();
        let ok = evaluation.output(&args.port).is_some();
        let mut run = run_report(&evaluation, &[], &[], seconds, ok);
        run["run"] = json!(0);
        let report = json!({
            "heliform_report": 1,
            "file": args.file.display().to_string(),
            "sweep": sweep_identity(&hash, &args.set, &[], 1),
            "shard": [0, 1],
            "ok": ok,
            "runs": [run],
        });
        write_report(path, &report, "--report")?;
    }
    match evaluation.output(&args.port) {
        Some(v) => {
            outln!(
                "{}",
                serde_json::to_string_pretty(&v.to_json()).expect("values are plain JSON")
            );
            Ok(Outcome::Success)
        }
        None => {
            print_failures(&evaluation);
            Err(UserError::failed(format!(
                "`{}` was not computed",
                args.port
            )))
        }
    }
}

/// The result of one `--assert`.
pub(crate) struct Check {
    text: String,
    value: Option<f64>,
    passed: bool,
    why: Option<String>,
}

fn check(a: &Assertion, evaluation: &Evaluation) -> Check {
    let fail = |why: String| Check {
        text: a.text.clone(),
        value: None,
        passed: false,
        why: Some(why),
    };
    let Some(value) = evaluation.output(&a.port) else {
        return fail(format!("`{}` was not computed", a.port));
    };
    let Some(x) = value
        .as_number()
        .or_else(|| value.as_bool().map(|b| b as u8 as f64))
    else {
        return fail(format!(
            "`{}` is {}, not a number",
            a.port,
            value.port_type()
        ));
    };
    let passed = a.op.holds(x, a.bound);
    let why = (!passed).then(|| format!("`{}` is {x}, not {} {}", a.port, a.op.symbol(), a.bound));
    Check {
        text: a.text.clone(),
        value: Some(x),
        passed,
        why,
    }
}

fn print_failures(evaluation: &Evaluation) {
    for n in evaluation.nodes() {
        if matches!(n.status, Status::Failed | Status::Cancelled) {
            eprintln!(
                "error: node `{}` ({}) {}: {}",
                n.id,
                n.decl.type_name,
                n.status.name(),
                n.error.as_deref().unwrap_or("")
            );
        }
    }
    let blocked: Vec<&str> = evaluation
        .nodes()
        .filter(|n| n.status == Status::Blocked)
        .map(|n| &**n.id)
        .collect();
    if !blocked.is_empty() {
        eprintln!("       blocked by those failures: {}", blocked.join(", "));
    }
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn print_run(
    graph: &Graph,
    evaluation: &Evaluation,
    checks: &[Check],
    settings: &[Setting],
    written: &[PathBuf],
    seconds: f64,
    sweep: bool,
    k: usize,
    quiet: bool,
) {
    print_failures(evaluation);
    for c in checks.iter().filter(|c| !c.passed) {
        eprintln!(
            "error: assertion `{}` failed: {}",
            c.text,
            c.why.as_deref().unwrap_or("")
        );
    }
    if quiet {
        return;
    }
    if sweep {
        let set: Vec<String> = settings
            .iter()
            .map(|s| format!("{}.{}={}", s.node, s.param, s.value))
            .collect();
        let set = if set.is_empty() {
            "the graph as it is".to_string()
        } else {
            set.join(" ")
        };
        outln!("run {}: {set}", k + 1);
    }
    // The results worth showing are the scalar and text outputs nobody reads further: the
    // graph's ends.
    let file = graph.to_file();
    let read: std::collections::BTreeSet<&str> =
        file.links.iter().map(|[from, _]| from.as_str()).collect();
    for n in evaluation.nodes().filter(|n| n.status.is_ok()) {
        for (i, out) in n.decl.outputs.iter().enumerate() {
            let port = PortRef::new(&**n.id, out.name).to_string();
            if read.contains(port.as_str()) {
                continue;
            }
            if let Some(v) = &n.outputs[i] {
                if let Some(x) = v.as_number() {
                    outln!("  {port} = {x}");
                } else if let Some(b) = v.as_bool() {
                    outln!("  {port} = {b}");
                } else if let Some(t) = v.as_text().filter(|t| !t.is_empty()) {
                    // Notes (what a result leaves out) and written paths: one line each.
                    for line in t.lines() {
                        outln!("  {port}: {line}");
                    }
                }
            }
        }
    }
    for c in checks.iter().filter(|c| c.passed) {
        outln!("  assert {}: ok", c.text);
    }
    print_written(written);
    let count = |s| evaluation.count(s);
    outln!(
        "{}: {} computed, {} cached, {} skipped, {} failed, {} blocked in {seconds:.3} s",
        if evaluation.succeeded() && checks.iter().all(|c| c.passed) {
            "ok"
        } else {
            "FAILED"
        },
        count(Status::Computed),
        count(Status::Cached),
        count(Status::Skipped),
        count(Status::Failed) + count(Status::Cancelled),
        count(Status::Blocked),
    );
}

/// Where the files went: per folder, the names written, at most [`MAX_LISTED_FILES`] of them.
fn print_written(written: &[PathBuf]) {
    let mut folders: std::collections::BTreeMap<&Path, Vec<String>> = Default::default();
    for path in written {
        let folder = path.parent().unwrap_or(Path::new(""));
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        folders.entry(folder).or_default().push(name);
    }
    for (folder, names) in folders {
        let shown = names.len().min(MAX_LISTED_FILES);
        let more = match names.len() - shown {
            0 => String::new(),
            n => format!(" and {n} more"),
        };
        outln!(
            "  wrote {} file{} in {}: {}{more}",
            names.len(),
            if names.len() == 1 { "" } else { "s" },
            folder.display(),
            names[..shown].join(", ")
        );
    }
}

/// The most file names the end of a run lists per folder.
const MAX_LISTED_FILES: usize = 8;

pub(crate) fn run_report(
    evaluation: &Evaluation,
    checks: &[Check],
    settings: &[Setting],
    seconds: f64,
    ok: bool,
) -> Json {
    let set: serde_json::Map<String, Json> = settings
        .iter()
        .map(|s| (PortRef::new(&s.node, &s.param).to_string(), s.value.clone()))
        .collect();
    let nodes: serde_json::Map<String, Json> = evaluation
        .nodes()
        .map(|n| {
            let outputs: serde_json::Map<String, Json> = n
                .decl
                .outputs
                .iter()
                .zip(n.outputs.iter())
                .filter_map(|(d, v)| v.as_ref().map(|v| (d.name.to_string(), v.summary())))
                .collect();
            let entry = json!({
                "type": n.decl.type_name,
                "status": n.status.name(),
                "seconds": n.seconds,
                "error": n.error,
                "outputs": outputs,
            });
            (n.id.to_string(), entry)
        })
        .collect();
    let assertions: Vec<Json> = checks
        .iter()
        .map(|c| json!({ "assert": c.text, "value": c.value, "passed": c.passed, "error": c.why }))
        .collect();
    json!({ "set": set, "ok": ok, "seconds": seconds, "nodes": nodes, "assertions": assertions })
}
