//! The design loop: sweeps and feedback iteration over an embedded graph.

use std::path::Path;
use std::sync::Arc;

use heliform_graph::{
    Evaluation, Evaluator, FilePolicy, Graph, GraphFile, Request, Session, Status,
};
use serde_json::{json, Value as Json};

fn run_with(doc: &Json, threads: usize) -> Evaluation {
    run_in(doc, threads, &std::env::temp_dir())
}

/// Runs `doc` with its files (read and written) in `dir`.
fn run_in(doc: &Json, threads: usize, dir: &Path) -> Evaluation {
    let session = Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(dir));
    let graph = Graph::from_file(
        &GraphFile::parse(&doc.to_string()).unwrap(),
        &session.registry,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| Evaluator::new().evaluate(&graph, &Request::All, &session))
}

fn metric(e: &Evaluation, row: usize, port: &str) -> f64 {
    let t = e.output("loop.alternatives").unwrap().as_json().unwrap();
    t["runs"][row]["metrics"][port].as_f64().unwrap()
}

#[test]
fn a_sweep_tabulates_every_value_after_the_base_case_whatever_the_thread_count() {
    // body: m = v * 3
    let body = json!({ "heliform": 1, "nodes": { "v": { "type": "Number" }, "k": { "type": "Number", "params": { "value": 3 } }, "m": { "type": "Multiply" } },
        "links": [["k.value", "m.b"], ["v.value", "m.a"]] });
    let doc = json!({ "heliform": 1, "nodes": { "loop": { "type": "Loop", "params": {
        "body": body, "mode": "sweep", "variable": "v.value", "base": 0, "values": [1, 2, 3, -1],
        "metrics": ["m.value"], "rank_by": "m.value", "rank_order": "max" } } } });
    let e = run_with(&doc, 2);
    assert_eq!(
        e.node("loop").unwrap().status,
        Status::Computed,
        "{:?}",
        e.node("loop").unwrap().error
    );
    assert_eq!(e.output("loop.count").unwrap().as_number(), Some(5.0));
    let column: Vec<f64> = (0..5).map(|i| metric(&e, i, "m.value")).collect();
    assert_eq!(column, [0.0, 3.0, 6.0, 9.0, -3.0]);
    assert_eq!(e.output("loop.best_index").unwrap().as_number(), Some(3.0));
    // The loop-invariant `k` is computed once, for the base case; `v` and `m` once per run.
    let counts = e
        .output("loop.body_computations")
        .unwrap()
        .as_json()
        .unwrap()
        .clone();
    assert_eq!(counts, json!({ "k": 1, "m": 5, "v": 5 }));
    let one = run_with(&doc, 1);
    assert_eq!(
        one.output("loop.alternatives").unwrap().content_hash(),
        e.output("loop.alternatives").unwrap().content_hash()
    );
}

fn iterate(max_iterations: u32, tolerance: f64) -> Json {
    // body: next = v / 2 + 1, whose fixed point is v = 2; from v = 0: 1, 1.5, 1.75, 1.875, ...
    let body = json!({ "heliform": 1, "nodes": {
        "v": { "type": "Number" }, "half": { "type": "Number", "params": { "value": 0.5 } }, "one": { "type": "Number", "params": { "value": 1 } },
        "m": { "type": "Multiply" }, "next": { "type": "Add" } },
        "links": [["half.value", "m.b"], ["m.value", "next.a"], ["one.value", "next.b"], ["v.value", "m.a"]] });
    json!({ "heliform": 1, "nodes": { "loop": { "type": "Loop", "params": {
        "body": body, "mode": "iterate", "variable": "v.value", "base": 0,
        "feedback": { "from": "next.value", "to": "v.value" }, "max_iterations": max_iterations, "tolerance": tolerance,
        "metrics": ["next.value"] } } } })
}

#[test]
fn iteration_stops_at_max_iterations_or_when_the_feedback_settles() {
    let e = run_with(&iterate(3, 0.0), 2);
    assert_eq!(
        e.node("loop").unwrap().status,
        Status::Computed,
        "{:?}",
        e.node("loop").unwrap().error
    );
    // Base (v = 0) then three runs: v = 1, 1.5, 1.75.
    assert_eq!(e.output("loop.count").unwrap().as_number(), Some(4.0));
    let t = e
        .output("loop.alternatives")
        .unwrap()
        .as_json()
        .unwrap()
        .clone();
    let vs: Vec<f64> = (0..4)
        .map(|i| t["runs"][i]["variable"].as_f64().unwrap())
        .collect();
    assert_eq!(vs, [0.0, 1.0, 1.5, 1.75]);
    // With a tolerance of 0.1 the change 1.875 -> 1.9375 (0.0625) stops it after v = 1.875.
    let e = run_with(&iterate(100, 0.1), 2);
    let t = e
        .output("loop.alternatives")
        .unwrap()
        .as_json()
        .unwrap()
        .clone();
    let last = t["runs"].as_array().unwrap().last().unwrap()["variable"]
        .as_f64()
        .unwrap();
    assert_eq!(last, 1.875);
}

#[test]
fn loop_errors_name_the_param() {
    let mut doc = iterate(3, 0.0);
    doc["nodes"]["loop"]["params"]["variable"] = json!("v.nope");
    let e = run_with(&doc, 1);
    assert!(e
        .node("loop")
        .unwrap()
        .error
        .as_deref()
        .unwrap()
        .contains("param `variable`"));
    let mut doc = iterate(3, 0.0);
    doc["nodes"]["loop"]["params"]["metrics"] = json!(["next.nope"]);
    let e = run_with(&doc, 1);
    assert!(e
        .node("loop")
        .unwrap()
        .error
        .as_deref()
        .unwrap()
        .contains("param `metrics`"));
}

#[test]
fn the_heimberg_loop_example_writes_its_table_and_plot() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let registry = heliform_nodes::registry();
    let graph = Graph::load(&dir.join("heimberg_photophilic.json"), &registry).unwrap();
    let mut session = Session::new(Arc::new(registry), FilePolicy::new(&dir));
    let out = std::env::temp_dir().join(format!("heliform-loop-{}", std::process::id()));
    session.files.out_dir = out.clone();
    let e = Evaluator::new().evaluate(&graph, &Request::All, &session);
    assert!(e.succeeded(), "{:?}", e.node("loop").unwrap().error);
    let csv = std::fs::read_to_string(out.join("heimberg_alternatives.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().starts_with("base,0.0,"),
        "{csv}"
    );
    let svg = std::fs::read_to_string(out.join("heimberg_alternatives.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("polyline"));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn iteration_stops_when_the_targets_are_met() {
    // body: energy = v, and the heuristic's target is a 10 % cut from the base's 100 kWh; the
    // feedback lowers v by 4 each run (next = v + (-4)): 100, 96, 92, 88 -> 12 % below: stop.
    let body = json!({ "heliform": 1, "nodes": {
        "v": { "type": "Number" }, "step": { "type": "Number", "params": { "value": -4 } }, "next": { "type": "Add" },
        "base_e": { "type": "Number", "params": { "value": 100 } }, "one": { "type": "Number", "params": { "value": 1 } },
        "h": { "type": "Heuristic", "params": { "target_energy_reduction_pct": 10.0, "allowable_displacement_m": 2.0 } } },
        "links": [["base_e.value", "h.base_energy_kwh"], ["one.value", "h.base_displacement_m"], ["one.value", "h.base_radiation_kwh_m2"],
                  ["one.value", "h.displacement_m"], ["one.value", "h.radiation_kwh_m2"], ["step.value", "next.b"], ["v.value", "h.energy_kwh"], ["v.value", "next.a"]] });
    let doc = json!({ "heliform": 1, "nodes": { "loop": { "type": "Loop", "params": {
        "body": body, "mode": "iterate", "variable": "v.value", "base": 100,
        "feedback": { "from": "next.value", "to": "v.value" }, "stop_when": "h.targets_met", "max_iterations": 50, "tolerance": 0.0,
        "metrics": ["h.energy_change_pct"] } } } });
    let e = run_with(&doc, 1);
    assert_eq!(
        e.node("loop").unwrap().status,
        Status::Computed,
        "{:?}",
        e.node("loop").unwrap().error
    );
    let t = e
        .output("loop.alternatives")
        .unwrap()
        .as_json()
        .unwrap()
        .clone();
    let vs: Vec<f64> = t["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["variable"].as_f64().unwrap())
        .collect();
    assert_eq!(vs, [100.0, 96.0, 92.0, 88.0]);
    assert_eq!(t["runs"][3]["stop"], true);
    // Every run's full values on demand.
    let results = e.output("loop.results").unwrap().as_json().unwrap().clone();
    assert_eq!(results[3]["h.energy_change_pct"], json!(-12.0));
}

/// Schaffer's first problem (Schaffer 1985; Deb et al. 2002, Table I, SCH) as a body:
/// f1 = x^2, f2 = (x - 2)^2, whose Pareto set is x in [0, 2].
fn schaffer(params: Json) -> Json {
    let body = json!({ "heliform": 1, "nodes": {
        "x": { "type": "Number", "params": { "value": 5.0 } }, "two": { "type": "Number", "params": { "value": 2 } },
        "d": { "type": "Subtract" }, "f1": { "type": "Multiply" }, "f2": { "type": "Multiply" } },
        "links": [["d.value", "f2.a"], ["d.value", "f2.b"], ["two.value", "d.b"], ["x.value", "d.a"], ["x.value", "f1.a"], ["x.value", "f1.b"]] });
    let mut p = json!({ "body": body,
        "variables": [{ "param": "x.value", "lower": -10, "upper": 10 }],
        "objectives": [{ "output": "f1.value", "sense": "minimise" }, { "output": "f2.value", "sense": "minimise" }],
        "population": 20, "max_evaluations": 400, "seed": 5 });
    for (k, v) in params.as_object().unwrap() {
        p[k] = v.clone();
    }
    json!({ "heliform": 1, "nodes": { "opt": { "type": "Optimize", "params": p } } })
}

fn pareto_x(e: &Evaluation) -> Vec<f64> {
    let p = e
        .output("opt.pareto")
        .unwrap_or_else(|| panic!("{:?}", e.node("opt").unwrap().error));
    p.as_json()
        .unwrap()
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["variables"][0].as_f64().unwrap())
        .collect()
}

#[test]
fn optimize_finds_schaffers_pareto_set_the_same_on_one_and_two_threads() {
    // Budget and tolerance fixed beforehand: 400 evaluations; every Pareto point within 0.05
    // of [0, 2], and at least 10 of them.
    let doc = schaffer(json!({}));
    let e = run_with(&doc, 2);
    let xs = pareto_x(&e);
    assert!(xs.len() >= 10, "{xs:?}");
    assert!(xs.iter().all(|x| (-0.05..=2.05).contains(x)), "{xs:?}");
    assert_eq!(e.output("opt.count").unwrap().as_number(), Some(400.0));
    let one = run_with(&doc, 1);
    assert_eq!(
        one.output("opt.table").unwrap().content_hash(),
        e.output("opt.table").unwrap().content_hash()
    );
    // The history's hypervolume never falls.
    let h = e.output("opt.history").unwrap().as_json().unwrap().clone();
    let hv: Vec<f64> = h
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["hypervolume"].as_f64().unwrap())
        .collect();
    assert!(
        hv.windows(2).all(|w| w[1] >= w[0]) && hv.len() == 20,
        "{hv:?}"
    );
}

#[test]
fn optimize_constraints_and_integers_and_nelder_mead() {
    // f1 <= 1 leaves x in [-1, 1]; its Pareto set is then x in [0, 1].
    let e = run_with(
        &schaffer(json!({ "constraints": [{ "output": "f1.value", "at_most": 1.0 }] })),
        2,
    );
    let xs = pareto_x(&e);
    assert!(
        !xs.is_empty() && xs.iter().all(|x| (-0.05..=1.0).contains(x)),
        "{xs:?}"
    );
    // Integers only: the Pareto set is exactly {0, 1, 2}.
    let e = run_with(
        &schaffer(
            json!({ "variables": [{ "param": "x.value", "lower": -10, "upper": 10, "kind": "integer" }] }),
        ),
        2,
    );
    let mut xs = pareto_x(&e);
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    assert_eq!(xs, [0.0, 1.0, 2.0]);
    // Nelder-Mead on f2 alone from the body's own x = 5: the minimum 0 at x = 2, within 1e-4
    // in 200 evaluations.
    let e = run_with(
        &schaffer(json!({ "algorithm": "nelder_mead", "max_evaluations": 200,
        "objectives": [{ "output": "f2.value", "sense": "minimise" }] })),
        2,
    );
    let best = e.output("opt.best").unwrap().as_json().unwrap().clone();
    assert!(
        (best[0]["variables"][0].as_f64().unwrap() - 2.0).abs() < 1e-4,
        "{best}"
    );
}

#[test]
fn optimize_errors_name_the_param() {
    let error = |params: Json| {
        let e = run_with(&schaffer(params), 1);
        e.node("opt").unwrap().error.clone().unwrap_or_default()
    };
    assert!(
        error(json!({ "variables": [{ "param": "x.nope", "lower": 0, "upper": 1 }] }))
            .contains("variables")
    );
    assert!(
        error(json!({ "variables": [{ "param": "x.value", "lower": 1, "upper": 0 }] }))
            .contains("lower")
    );
    assert!(
        error(json!({ "objectives": [{ "output": "f9.value", "sense": "minimise" }] }))
            .contains("objectives")
    );
    assert!(error(json!({ "algorithm": "nelder_mead" })).contains("one objective"));
    assert!(error(json!({ "algorithm": "ego" })).contains("ego minimises one objective"));
    assert!(error(json!({ "resume": true })).contains("results_path"));
    assert!(error(json!({ "population": 7 })).contains("population"));
}

fn table_of(e: &Evaluation) -> Json {
    e.output("opt.table")
        .unwrap_or_else(|| panic!("{:?}", e.node("opt").unwrap().error))
        .as_json()
        .unwrap()
        .clone()
}

#[test]
fn optimize_ego_finds_a_constrained_minimum_the_same_on_one_and_two_threads() {
    // Minimise f2 = (x - 2)^2 subject to f1 = x^2 <= 1 over [-10, 10]: the minimum is 1 at
    // x = 1. Budget and tolerance fixed beforehand: 40 evaluations (a Latin hypercube of 10,
    // then batches of 2), the best feasible value within 1e-2 of 1.
    let doc = schaffer(
        json!({ "algorithm": "ego", "max_evaluations": 40, "initial_points": 10, "batch": 2,
        "objectives": [{ "output": "f2.value", "sense": "minimise" }],
        "constraints": [{ "output": "f1.value", "at_most": 1.0 }] }),
    );
    let e = run_with(&doc, 2);
    let best = e.output("opt.best").unwrap().as_json().unwrap().clone();
    let f = best[0]["objectives"][0].as_f64().unwrap();
    assert!((f - 1.0).abs() <= 1e-2, "{best}");
    assert_eq!(best[0]["feasible"], true);
    assert_eq!(e.output("opt.count").unwrap().as_number(), Some(40.0));
    let one = run_with(&doc, 1);
    assert_eq!(table_of(&one), table_of(&e));
}

/// A fresh folder under the temporary one for a test's files.
fn folder(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("heliform-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `params` on Schaffer's body for `n` evaluations, then resumes it to `2 n` from its
/// results file, and again from a copy cut as an interrupted run leaves it (part of the runs,
/// the last line half written); both must end as a straight run of `2 n` does.
fn resumes_as_if_never_stopped(name: &str, params: Json, n: usize) {
    let dir = folder(name);
    let with = |extra: Json| {
        let mut p = params.clone();
        for (k, v) in extra.as_object().unwrap() {
            p[k] = v.clone();
        }
        schaffer(p)
    };
    let straight = table_of(&run_in(&with(json!({ "max_evaluations": 2 * n })), 2, &dir));
    run_in(
        &with(json!({ "max_evaluations": n, "results_path": "a.jsonl" })),
        2,
        &dir,
    );
    let first = std::fs::read_to_string(dir.join("a.jsonl")).unwrap();
    assert_eq!(first.lines().count(), 1 + n, "a header and a line per run");
    let resumed = run_in(
        &with(json!({ "max_evaluations": 2 * n, "results_path": "a.jsonl", "resume": true })),
        1,
        &dir,
    );
    assert_eq!(table_of(&resumed), straight);
    let file = std::fs::read_to_string(dir.join("a.jsonl")).unwrap();
    assert_eq!(file.lines().count(), 1 + 2 * n);
    // Interrupted: the header, the first runs, and half of the next line.
    let lines: Vec<&str> = file.lines().collect();
    let keep = n / 2 + 1;
    let cut = lines[..1 + keep].join("\n") + "\n" + &lines[1 + keep][..10];
    std::fs::write(dir.join("b.jsonl"), cut).unwrap();
    let resumed = run_in(
        &with(json!({ "max_evaluations": 2 * n, "results_path": "b.jsonl", "resume": true })),
        2,
        &dir,
    );
    assert_eq!(table_of(&resumed), straight);
    // Another seed is another search: refused, naming the param and what differs.
    let e = run_in(
        &with(
            json!({ "max_evaluations": 2 * n, "results_path": "a.jsonl", "resume": true, "seed": 99 }),
        ),
        1,
        &dir,
    );
    let error = e.node("opt").unwrap().error.clone().unwrap_or_default();
    assert!(
        error.contains("resume") && error.contains("seed"),
        "{error}"
    );
    // The results file is never written through a link.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.join("b.jsonl"), dir.join("c.jsonl")).unwrap();
        let e = run_in(
            &with(json!({ "max_evaluations": n, "results_path": "c.jsonl" })),
            1,
            &dir,
        );
        let error = e.node("opt").unwrap().error.clone().unwrap_or_default();
        assert!(
            error.contains("results_path") && error.contains("link"),
            "{error}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn optimize_nsga2_resumes_from_its_results_file() {
    resumes_as_if_never_stopped("resume-nsga2", json!({}), 100);
}

#[test]
fn optimize_ego_resumes_from_its_results_file() {
    resumes_as_if_never_stopped(
        "resume-ego",
        json!({ "algorithm": "ego", "initial_points": 6, "batch": 2,
            "objectives": [{ "output": "f2.value", "sense": "minimise" }] }),
        13,
    );
}

#[test]
fn optimize_random_search_runs_the_baseline_first_the_same_on_one_and_two_threads() {
    // Two objectives, batches of 3: the body's own x = 5 first, then uniform points in
    // [-10, 10]; the same table on 1 and 2 threads.
    let doc = schaffer(json!({ "algorithm": "random", "batch": 3, "max_evaluations": 40 }));
    let two = run_with(&doc, 2);
    let table = table_of(&two);
    let rows = table["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 40);
    assert_eq!(rows[0]["variables"][0].as_f64(), Some(5.0));
    assert!(rows
        .iter()
        .all(|r| (-10.0..=10.0).contains(&r["variables"][0].as_f64().unwrap())));
    assert_eq!(rows[39]["generation"].as_u64(), Some(13));
    assert_eq!(table_of(&run_with(&doc, 1)), table);
}

#[test]
fn optimize_random_resumes_from_its_results_file() {
    resumes_as_if_never_stopped(
        "resume-random",
        json!({ "algorithm": "random", "batch": 3 }),
        20,
    );
}

#[test]
fn variable_axes_carry_the_unit_their_param_declares() {
    // Footprint declares `orientation_deg` in deg. The Loop's table and plot and Optimize's
    // variable (given no unit of its own) both take it.
    let body = json!({ "heliform": 1, "nodes": {
        "footprint": { "type": "Footprint", "params": { "rectangle": { "span": 10.0, "length": 20.0 } } } },
        "links": [] });
    let dir = folder("variable-units");
    let doc = json!({ "heliform": 1, "nodes": { "loop": { "type": "Loop", "params": {
        "body": body, "mode": "sweep", "variable": "footprint.orientation_deg", "base": 0, "values": [10, 20],
        "metrics": ["footprint.area_m2"], "svg_path": "loop.svg" } } } });
    let e = run_in(&doc, 1, &dir);
    let t = e
        .output("loop.alternatives")
        .unwrap_or_else(|| panic!("{:?}", e.node("loop").unwrap().error))
        .as_json()
        .unwrap()
        .clone();
    assert_eq!(t["variable_unit"], "deg");
    let svg = std::fs::read_to_string(dir.join("loop.svg")).unwrap();
    // The label wraps after the `_`: its unit ends the last line.
    assert!(svg.contains(">deg (deg)</text>"), "{svg}");
    let doc = json!({ "heliform": 1, "nodes": { "opt": { "type": "Optimize", "params": {
        "body": body, "algorithm": "random", "max_evaluations": 2,
        "variables": [{ "param": "footprint.orientation_deg", "lower": 0, "upper": 90 }],
        "objectives": [{ "output": "footprint.area_m2", "sense": "maximise", "unit": "m2" }] } } } });
    let t = table_of(&run_in(&doc, 1, &dir));
    assert_eq!(t["variables"][0], "footprint.orientation_deg (deg)");
    std::fs::remove_dir_all(&dir).unwrap();
}
