//! The `heliform` binary as a user and a CI job run it: exit codes, outputs, reports.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn heliform(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_heliform"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A fresh folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("heliform-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, content: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p.to_string_lossy().into_owned()
}

const SUM: &str = r#"{
  "heliform": 1,
  "nodes": {
    "a": { "type": "Number", "params": { "value": 2.0 } },
    "b": { "type": "Number", "params": { "value": 3.0 } },
    "sum": { "type": "Add" }
  },
  "links": [
    ["a.value", "sum.a"],
    ["b.value", "sum.b"]
  ]
}
"#;

#[test]
fn run_prints_the_results_and_exits_0() {
    let dir = scratch("run");
    let f = write(&dir, "g.json", SUM);
    let o = heliform(&["run", &f]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(out.contains("sum.value = 5"), "{out}");
    assert!(out.contains("ok: 3 computed"), "{out}");
}

#[test]
fn get_prints_one_value_as_json_and_set_changes_params() {
    let dir = scratch("get");
    let f = write(&dir, "g.json", SUM);
    let o = heliform(&["get", &f, "sum.value", "--set", "a.value=10"]);
    assert_eq!(o.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v, serde_json::json!(13.0));
    let o = heliform(&["get", &f, "sum.nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("has no output `nope`"));
}

#[test]
fn a_sweep_reuses_what_did_not_change() {
    let dir = scratch("sweep");
    let f = write(&dir, "g.json", SUM);
    let report = dir.join("report.json");
    let o = heliform(&[
        "run",
        &f,
        "--sweep",
        "a.value=1,2,3",
        "--report",
        report.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let runs = r["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    assert_eq!(runs[0]["set"]["a.value"], 1);
    for (k, run) in runs.iter().enumerate() {
        let status = |id: &str| run["nodes"][id]["status"].as_str().unwrap().to_string();
        assert_eq!(status("a"), "computed");
        assert_eq!(status("b"), if k == 0 { "computed" } else { "cached" });
        assert_eq!(status("sum"), "computed");
        assert_eq!(
            run["nodes"]["sum"]["outputs"]["value"],
            (k + 1) as f64 + 3.0
        );
        assert_eq!(run["nodes"]["sum"]["type"], "Add");
    }
    assert_eq!(r["ok"], true);
}

#[test]
fn assertions_gate_the_exit_code() {
    let dir = scratch("assert");
    let f = write(&dir, "g.json", SUM);
    assert_eq!(
        heliform(&["run", &f, "--assert", "sum.value == 5", "-q"])
            .status
            .code(),
        Some(0)
    );
    let o = heliform(&["run", &f, "--assert", "sum.value < 5", "-q"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o)
            .1
            .contains("assertion `sum.value < 5` failed: `sum.value` is 5, not < 5"),
        "{}",
        text(&o).1
    );
    assert_eq!(
        heliform(&["run", &f, "--assert", "sum.value ~ 5"])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        heliform(&["run", &f, "--assert", "nope.value < 5"])
            .status
            .code(),
        Some(2)
    );
    // A sweep fails when any run misses.
    assert_eq!(
        heliform(&[
            "run",
            &f,
            "--sweep",
            "a.value=1,5",
            "--assert",
            "sum.value < 6",
            "-q"
        ])
        .status
        .code(),
        Some(1)
    );
}

#[test]
fn a_failing_node_exits_1_and_says_which() {
    let dir = scratch("fail");
    let f = write(
        &dir,
        "g.json",
        &SUM.replace("\"Add\"", "\"Divide\"").replace("3.0", "0.0"),
    );
    let o = heliform(&["run", &f]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o)
            .1
            .contains("node `sum` (Divide) failed: input `b`: division by zero"),
        "{}",
        text(&o).1
    );
}

#[test]
fn invalid_files_and_arguments_exit_2_with_the_reason() {
    let dir = scratch("invalid");
    let cases = [
        (
            SUM.replace("\"Add\"", "\"Ad\""),
            "unknown node type `Ad`; did you mean `Add`?",
        ),
        (
            SUM.replace("\"heliform\": 1", "\"heliform\": 9"),
            "written by a newer Heliform",
        ),
        (
            SUM.replace("[\"b.value\", \"sum.b\"]", "[\"sum.value\", \"sum.b\"]"),
            "cycle: sum -> sum",
        ),
        ("{ not json".to_string(), "not valid JSON"),
    ];
    for (i, (content, message)) in cases.iter().enumerate() {
        let f = write(&dir, &format!("g{i}.json"), content);
        for cmd in ["run", "check"] {
            let o = heliform(&[cmd, &f]);
            assert_eq!(o.status.code(), Some(2), "{cmd} {content}");
            let err = text(&o).1;
            assert!(err.contains(message) && err.contains(&f), "{cmd}: {err}");
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    let f = write(&dir, "ok.json", SUM);
    let bad_sets = [
        ("nodex.value=1", "there is no node `nodex`"),
        ("a.value=abc", "expected a number, found a string"),
        ("a", "write --set ID.PARAM=VALUE"),
    ];
    for (set, message) in bad_sets {
        let o = heliform(&["run", &f, "--set", set]);
        assert_eq!(o.status.code(), Some(2));
        assert!(text(&o).1.contains(message), "{}", text(&o).1);
    }
    let o = heliform(&["run", &f, "--sweep", "a.value=1,x"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("--sweep a.value"), "{}", text(&o).1);
    assert_eq!(
        heliform(&["run", &dir.join("missing.json").to_string_lossy()])
            .status
            .code(),
        Some(2)
    );
    assert_eq!(heliform(&["frobnicate"]).status.code(), Some(2));
}

#[test]
fn check_validates_without_running() {
    let dir = scratch("check");
    let f = write(
        &dir,
        "g.json",
        &SUM.replace("\"Add\"", "\"Divide\"").replace("3.0", "0.0"),
    );
    let o = heliform(&["check", &f]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "a division by zero is only found by running"
    );
    assert!(text(&o).0.contains("ok (3 nodes, 2 links)"));
}

#[test]
fn fmt_makes_files_canonical_and_never_damages_them() {
    let dir = scratch("fmt");
    let messy = r#"{"nodes":{"sum":{"type":"Add"},"b":{"params":{"value":3.0},"type":"Number"},"a":{"type":"Number","params":{"value":2.0}}},"links":[["b.value","sum.b"],["a.value","sum.a"]],"heliform":1}"#;
    let f = write(&dir, "g.json", messy);
    assert_eq!(heliform(&["fmt", "--check", &f]).status.code(), Some(1));
    assert_eq!(heliform(&["fmt", &f]).status.code(), Some(0));
    assert_eq!(std::fs::read_to_string(&f).unwrap(), SUM);
    assert_eq!(heliform(&["fmt", "--check", &f]).status.code(), Some(0));
    let broken = write(&dir, "broken.json", "{ \"heliform\": 1, ");
    assert_eq!(heliform(&["fmt", &broken]).status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(&broken).unwrap(),
        "{ \"heliform\": 1, "
    );
}

#[test]
fn results_are_identical_for_any_thread_count() {
    let dir = scratch("threads");
    let f = write(&dir, "g.json", SUM);
    let one = heliform(&["get", &f, "sum.value", "--threads", "1"]).stdout;
    let two = heliform(&["get", &f, "sum.value", "--threads", "2"]).stdout;
    assert_eq!(one, two);
    assert_eq!(
        heliform(&["run", &f, "--threads", "0"]).status.code(),
        Some(2)
    );
}

#[test]
fn the_node_reference_comes_from_the_declarations() {
    let o = heliform(&["nodes", "--json"]);
    assert_eq!(o.status.code(), Some(0));
    let decls: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let add = decls
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["type"] == "Add")
        .unwrap();
    assert_eq!(add["inputs"][0]["name"], "a");
    assert_eq!(add["outputs"][0]["type"], "Number");
    let o = heliform(&["nodes", "Range"]);
    assert!(
        text(&o).0.contains("| `count` | integer |"),
        "{}",
        text(&o).0
    );
    assert_eq!(heliform(&["nodes", "Rnage"]).status.code(), Some(2));
    // docs/nodes.md is this output; regenerate it with `heliform nodes --markdown > docs/nodes.md`.
    let md = heliform(&["nodes", "--markdown"]).stdout;
    let docs =
        std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/nodes.md")).unwrap();
    assert!(
        md == docs,
        "docs/nodes.md is stale: run `cargo run -q -- nodes --markdown > docs/nodes.md`"
    );
}

#[test]
fn the_readme_try_command_works() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/heimberg_fe.json");
    let out = scratch("readme");
    let o = heliform(&[
        "run",
        example.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "photophilic.weight=0.5",
        "--assert",
        "fe_base.max_displacement_m < 0.05",
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
}

/// A report's runs without the timings, which differ between runs.
fn runs_without_times(path: &Path) -> serde_json::Value {
    let mut r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for run in r["runs"].as_array_mut().unwrap() {
        run.as_object_mut().unwrap().remove("seconds");
        for node in run["nodes"].as_object_mut().unwrap().values_mut() {
            node.as_object_mut().unwrap().remove("seconds");
            node.as_object_mut().unwrap().remove("status"); // cached in one process, computed in another
        }
    }
    r["runs"].clone()
}

#[test]
fn shards_merge_to_the_unsharded_table() {
    let dir = scratch("shards");
    let f = write(&dir, "g.json", SUM);
    let sweep = [
        "--sweep",
        "a.value=1,2,3,4,5",
        "--sweep",
        "b.value=10,20",
        "-q",
    ];
    let whole = dir.join("whole.json");
    assert_eq!(
        heliform(
            &[
                &["run", &f, "--report", whole.to_str().unwrap()][..],
                &sweep
            ]
            .concat()
        )
        .status
        .code(),
        Some(0)
    );
    let mut parts = vec![];
    for i in 0..3 {
        let p = dir.join(format!("shard{i}.json"));
        let shard = format!("{i}/3");
        assert_eq!(
            heliform(
                &[
                    &[
                        "run",
                        &f,
                        "--shard",
                        &shard,
                        "--report",
                        p.to_str().unwrap()
                    ][..],
                    &sweep
                ]
                .concat()
            )
            .status
            .code(),
            Some(0)
        );
        parts.push(p);
    }
    let merged = dir.join("merged.json");
    let mut args = vec!["merge".to_string()];
    args.extend(parts.iter().map(|p| p.to_string_lossy().into_owned()));
    args.extend(["--out".to_string(), merged.to_string_lossy().into_owned()]);
    let o = heliform(&args.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    assert_eq!(runs_without_times(&merged), runs_without_times(&whole));
    // A missing shard is an error naming the missing run.
    let o = heliform(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("run 2 is missing"), "{}", text(&o).1);
    assert_eq!(
        heliform(&["run", &f, "--shard", "3/3"]).status.code(),
        Some(2)
    );
}

#[test]
fn a_loop_sweep_shards_and_merges_to_the_whole_table() {
    let dir = scratch("loopshards");
    let body = serde_json::json!({ "heliform": 1, "nodes": { "v": { "type": "Number" }, "k": { "type": "Number", "params": { "value": 3 } }, "m": { "type": "Multiply" } },
        "links": [["k.value", "m.b"], ["v.value", "m.a"]] });
    let doc = serde_json::json!({ "heliform": 1, "nodes": { "loop": { "type": "Loop", "params": {
        "body": body, "mode": "sweep", "variable": "v.value", "base": 0, "values": [1, 2, 3, -1, 5],
        "metrics": ["m.value"], "rank_by": "m.value", "rank_order": "max" } } } });
    let f = write(&dir, "g.json", &doc.to_string());
    let table = |path: &Path| -> serde_json::Value {
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let mut t = r["runs"][0]["nodes"]["loop"]["outputs"]["alternatives"].clone();
        t.as_object_mut().unwrap().remove("shard");
        t
    };
    let whole = dir.join("whole.json");
    assert_eq!(
        heliform(&["run", &f, "-q", "--report", whole.to_str().unwrap()])
            .status
            .code(),
        Some(0)
    );
    let parts: Vec<PathBuf> = (0..2).map(|i| dir.join(format!("s{i}.json"))).collect();
    for (i, p) in parts.iter().enumerate() {
        let shard = format!("{i}/2");
        assert_eq!(
            heliform(&[
                "run",
                &f,
                "-q",
                "--shard",
                &shard,
                "--report",
                p.to_str().unwrap()
            ])
            .status
            .code(),
            Some(0)
        );
    }
    // Shard 1 holds the base case and the values at positions 1 and 3 only.
    assert_eq!(table(&parts[1])["runs"].as_array().unwrap().len(), 3);
    let merged = dir.join("merged.json");
    let o = heliform(&[
        "merge",
        parts[0].to_str().unwrap(),
        parts[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    assert_eq!(table(&merged), table(&whole));
}

// ----- Untrusted files: each test below reproduces a defect found by fuzzing or review. -------

/// Runs the binary, killing it after `seconds` (a hang guard, not a speed target): `None` if it
/// had to be killed.
fn heliform_within(args: &[&str], seconds: u64) -> Option<Output> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_heliform"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(seconds);
    while std::time::Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            return Some(child.wait_with_output().unwrap());
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

fn loop_graph(body: serde_json::Value, extra: serde_json::Value) -> String {
    let mut params = serde_json::json!({ "body": body, "mode": "sweep", "variable": "v.value",
        "values": [1, 2] });
    for (k, v) in extra.as_object().unwrap() {
        params[k] = v.clone();
    }
    serde_json::json!({ "heliform": 1, "nodes": { "loop": { "type": "Loop", "params": params } } })
        .to_string()
}

fn small_body() -> serde_json::Value {
    serde_json::json!({ "heliform": 1, "nodes": { "v": { "type": "Number" } } })
}

#[test]
fn the_end_of_a_run_names_the_best_alternative_and_where_the_files_went() {
    let dir = scratch("endofrun");
    // The body doubles the loop value; the loop ranks by the doubled value, so the largest
    // value (3) is the best, against the base case 1: 6 vs 2, +200 %.
    let body = serde_json::json!({ "heliform": 1,
        "nodes": { "v": { "type": "Number" }, "twice": { "type": "Add" } },
        "links": [["v.value", "twice.a"], ["v.value", "twice.b"]] });
    let f = write(
        &dir,
        "g.json",
        &loop_graph(
            body,
            serde_json::json!({ "base": 1, "values": [2, 3], "metrics": ["twice.value"],
                "rank_by": "twice.value", "csv_path": "alternatives.csv", "svg_path": "plot.svg" }),
        ),
    );
    let out_dir = dir.join("out");
    let o = heliform(&["run", &f, "--out", out_dir.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        out.contains("loop.summary: best: run 2 of 3 (v.value = 3)"),
        "{out}"
    );
    assert!(
        out.contains("loop.summary: twice.value = 6 (base case 2, +200.0 %)"),
        "{out}"
    );
    let written = format!(
        "wrote 2 files in {}: alternatives.csv, plot.svg",
        out_dir.display()
    );
    assert!(out.contains(&written), "{out}");
    assert!(out_dir.join("alternatives.csv").is_file() && out_dir.join("plot.svg").is_file());
    // The summary line comes last.
    assert!(
        out.trim_end().lines().last().unwrap().starts_with("ok: "),
        "{out}"
    );
}

#[test]
fn a_loop_writes_only_files_of_its_kind_and_never_the_graph_or_an_input() {
    let dir = scratch("loopwrites");
    // A CSV path that is not a CSV file is refused when the file is loaded.
    let f = write(
        &dir,
        "g.json",
        &loop_graph(small_body(), serde_json::json!({ "csv_path": "config" })),
    );
    let o = heliform(&["check", &f]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o)
            .1
            .contains("param `csv_path`: `config` does not end in `csv`"),
        "{}",
        text(&o).1
    );
    // The graph file itself, under the right extension, is refused when the node writes.
    let before = loop_graph(small_body(), serde_json::json!({ "json_path": "g.json" }));
    let f = write(&dir, "g.json", &before);
    let o = heliform(&["run", &f]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("is the graph file"), "{}", text(&o).1);
    assert_eq!(std::fs::read_to_string(&f).unwrap(), before);
    // A hidden folder such as .git is refused.
    let f = write(
        &dir,
        "g.json",
        &loop_graph(
            small_body(),
            serde_json::json!({ "csv_path": ".git/x.csv" }),
        ),
    );
    let o = heliform(&["run", &f]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("hidden"), "{}", text(&o).1);
    assert!(!dir.join(".git").exists());
}

#[test]
fn mesh_export_cannot_overwrite_the_mesh_a_node_reads() {
    let dir = scratch("ownput");
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    write(&dir, "shell.obj", obj);
    let f = write(
        &dir,
        "g.json",
        r#"{ "heliform": 1, "nodes": {
            "imp": { "type": "MeshImport", "params": { "path": "shell.obj" } },
            "exp": { "type": "MeshExport", "params": { "path": "shell.obj" } } },
            "links": [["imp.mesh", "exp.mesh"]] }"#,
    );
    let o = heliform(&["run", &f]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("a file a node reads"), "{}", text(&o).1);
    assert_eq!(std::fs::read_to_string(dir.join("shell.obj")).unwrap(), obj);
}

#[test]
fn a_long_multibyte_override_is_an_error_not_a_panic() {
    let dir = scratch("utf8");
    let f = write(&dir, "g.json", SUM);
    let set = format!("a.value=a{}", "é".repeat(40));
    let o = heliform(&["run", &f, "--set", &set]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains("internal error"), "{err}");
    assert!(err.contains("param `value`: expected a number"), "{err}");
}

#[test]
fn sweeps_beyond_the_run_limits_are_refused_before_they_start() {
    let dir = scratch("sweeplimits");
    let f = write(&dir, "g.json", SUM);
    let values: Vec<String> = (0..3000).map(|i| i.to_string()).collect();
    let a = format!("a.value={}", values.join(","));
    let b = format!("b.value={}", values.join(","));
    let o = heliform(&["run", &f, "-q", "--sweep", &a, "--sweep", &b]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("3000 x 3000 runs"), "{}", text(&o).1);
    // The same param swept twice would ignore the first sweep.
    let o = heliform(&["run", &f, "--sweep", "a.value=1,2", "--sweep", "a.value=3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("given twice"), "{}", text(&o).1);
    // A Loop sweep of a million values.
    let million: Vec<u32> = (0..1_000_000).collect();
    let f = write(
        &dir,
        "loop.json",
        &loop_graph(small_body(), serde_json::json!({ "values": million })),
    );
    let o = heliform(&["run", &f, "-q"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o)
            .1
            .contains("param `values`: 1000001 runs of the body"),
        "{}",
        text(&o).1
    );
}

#[test]
fn nested_loops_stop_at_the_nesting_limit() {
    let dir = scratch("nested");
    // 20 Loops, each sweeping two values of the next: 3^20 body runs without a limit.
    let mut body = small_body();
    for _ in 0..20 {
        let inner = serde_json::json!({ "heliform": 1, "nodes": {
            "v": { "type": "Number" },
            "inner": { "type": "Loop", "params": { "body": body, "mode": "sweep",
                "variable": "v.value", "values": [1, 2] } } } });
        body = inner;
    }
    let f = write(&dir, "g.json", &loop_graph(body, serde_json::json!({})));
    let o = heliform_within(&["run", &f, "-q"], 120).expect("refused, not run for hours");
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o)
            .1
            .contains("would nest embedded graphs 5 deep; the limit is 4"),
        "{}",
        text(&o).1
    );
}

#[test]
fn a_huge_loop_body_is_refused_before_it_is_built() {
    let dir = scratch("bigbody");
    let nodes: serde_json::Map<String, serde_json::Value> = (0..200_006)
        .map(|i| (format!("n{i}"), serde_json::json!({ "type": "Number" })))
        .collect();
    let body = serde_json::json!({ "heliform": 1, "nodes": nodes });
    let f = write(&dir, "g.json", &loop_graph(body, serde_json::json!({})));
    let o = heliform(&["check", &f]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o)
            .1
            .contains("graph too large: more than 200000 nodes (those of embedded graphs"),
        "{}",
        text(&o).1
    );
}

#[cfg(unix)]
fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success());
}

#[cfg(unix)]
#[test]
fn a_fifo_given_as_a_file_is_refused_not_waited_on() {
    let dir = scratch("fifo");
    mkfifo(&dir.join("w.epw"));
    let f = write(
        &dir,
        "g.json",
        r#"{ "heliform": 1, "nodes": { "w": { "type": "Weather", "params": { "path": "w.epw" } } } }"#,
    );
    let o = heliform_within(&["run", &f, "-q"], 60).expect("no hang on a FIFO input");
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).1.contains("not a regular file"), "{}", text(&o).1);
    let graph_fifo = dir.join("fifo.json");
    mkfifo(&graph_fifo);
    for cmd in ["check", "run", "fmt"] {
        let o = heliform_within(&[cmd, graph_fifo.to_str().unwrap()], 60)
            .expect("no hang on a FIFO graph file");
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        assert!(text(&o).1.contains("not a regular file"), "{}", text(&o).1);
    }
}

#[cfg(unix)]
#[test]
fn fmt_keeps_the_mode_refuses_links_and_leaves_invalid_graphs_alone() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("fmtsafe");
    let messy = SUM.replace("  ", "    ");
    let f = write(&dir, "g.json", &messy);
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o600)).unwrap();
    assert_eq!(heliform(&["fmt", &f]).status.code(), Some(0));
    let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600, "a private file stays private");
    assert_eq!(std::fs::read_to_string(&f).unwrap(), SUM);
    // A link is not replaced by a regular file.
    let target = write(&dir, "target.json", &messy);
    let link = dir.join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = heliform(&["fmt", link.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("symbolic link"), "{}", text(&o).1);
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), messy);
    // A graph that `check` rejects is not rewritten.
    let invalid = messy.replace("\"Add\"", "\"Ad\"");
    let g = write(&dir, "bad.json", &invalid);
    let o = heliform(&["fmt", &g]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).1.contains("unknown node type `Ad`"),
        "{}",
        text(&o).1
    );
    assert_eq!(std::fs::read_to_string(&g).unwrap(), invalid);
}

#[test]
fn fmt_removes_temporary_files_left_by_an_interrupted_write() {
    let dir = scratch("stale");
    let f = write(&dir, "g.json", &SUM.replace("  ", "   "));
    // A pid above the kernel's maximum (4194304) belongs to no live process.
    let stale = dir.join(".g.json.tmp-4194999");
    std::fs::write(&stale, vec![b'x'; 4096]).unwrap();
    assert_eq!(heliform(&["fmt", &f]).status.code(), Some(0));
    assert!(!stale.exists());
}

#[test]
fn duplicate_keys_are_refused_with_their_line() {
    let dir = scratch("dupkeys");
    let f = write(
        &dir,
        "g.json",
        "{\n  \"heliform\": 1,\n  \"nodes\": {\n    \"a\": { \"type\": \"Number\" },\n    \"a\": { \"type\": \"Add\" }\n  }\n}\n",
    );
    for cmd in ["check", "fmt"] {
        let o = heliform(&[cmd, &f]);
        assert_eq!(o.status.code(), Some(2), "{cmd}");
        let err = text(&o).1;
        assert!(
            err.contains("`a` appears twice") && err.contains("line 5"),
            "{err}"
        );
    }
}

#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_io_error() {
    use std::os::unix::process::ExitStatusExt;
    let dir = scratch("pipes");
    let f = write(&dir, "g.json", SUM);
    let mut child = Command::new(env!("CARGO_BIN_EXE_heliform"))
        .args(["get", &f, "sum.value"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader is gone before anything is printed
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.is_empty(), "{err}");
    assert!(o.status.code() == Some(0) || o.status.signal() == Some(13));
    if Path::new("/dev/full").exists() {
        let o = Command::new(env!("CARGO_BIN_EXE_heliform"))
            .args(["get", &f, "sum.value"])
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(
            err.contains("cannot write to standard output") && !err.contains("internal error"),
            "{err}"
        );
    }
}

#[test]
fn merge_refuses_shards_of_different_sweeps_or_shard_counts() {
    let dir = scratch("mergeid");
    let f = write(&dir, "g.json", SUM);
    let report = |name: &str, args: &[&str]| -> String {
        let p = dir.join(name).to_string_lossy().into_owned();
        let o = heliform(&[&["run", &f, "-q", "--report", &p][..], args].concat());
        assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
        p
    };
    let out = dir.join("merged.json").to_string_lossy().into_owned();
    let merge = |parts: &[&str]| heliform(&[&["merge"][..], parts, &["--out", &out]].concat());
    let a0 = report("a0.json", &["--sweep", "a.value=1,2,3,4", "--shard", "0/2"]);
    let b1 = report("b1.json", &["--sweep", "a.value=5,6,7,8", "--shard", "1/2"]);
    let o = merge(&[&a0, &b1]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).1.contains("they differ in sweep"),
        "{}",
        text(&o).1
    );
    // Shard 0 of 2 and shard 1 of 3 cover runs 0, 1 and 2 of four but are not one sweep.
    let c1 = report("c1.json", &["--sweep", "a.value=1,2,3,4", "--shard", "1/3"]);
    let o = merge(&[&a0, &c1]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).1.contains("they differ in shards"),
        "{}",
        text(&o).1
    );
    // The graph file changed between the shards.
    let a1 = report("a1.json", &["--sweep", "a.value=1,2,3,4", "--shard", "1/2"]);
    write(&dir, "g.json", &SUM.replace("3.0", "4.0"));
    let a1_changed = report(
        "a1c.json",
        &["--sweep", "a.value=1,2,3,4", "--shard", "1/2"],
    );
    let o = merge(&[&a0, &a1_changed]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("graph_hash"), "{}", text(&o).1);
    assert_eq!(merge(&[&a0, &a1]).status.code(), Some(0));
    // A Loop sweep sharded in two: one shard alone is not the whole table.
    let lf = write(
        &dir,
        "loop.json",
        &loop_graph(small_body(), serde_json::json!({})),
    );
    let p = dir.join("l0.json").to_string_lossy().into_owned();
    let o = heliform(&["run", &lf, "-q", "--shard", "0/2", "--report", &p]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    let o = merge(&[&p]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("missing: 1/2"), "{}", text(&o).1);
}

#[test]
fn get_writes_a_report_and_help_help_exits_0() {
    let dir = scratch("getreport");
    let f = write(&dir, "g.json", SUM);
    let r = dir.join("r.json");
    let o = heliform(&["get", &f, "sum.value", "--report", r.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&r).unwrap()).unwrap();
    assert_eq!(report["ok"], true);
    assert_eq!(report["runs"][0]["nodes"]["sum"]["outputs"]["value"], 5.0);
    // `get` evaluates only what the output needs; the report says what ran.
    assert_eq!(report["runs"][0]["nodes"]["a"]["status"], "computed");
    let o = heliform(&["help", "--help"]);
    assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
    let o = heliform(&["help", "run"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(text(&o).0.contains("--sweep"));
}

/// A 4 m x 2 m flat slab on 6 pins, for FEAnalysis's engines.
const SLAB: &str = r#"{
  "heliform": 1,
  "nodes": {
    "footprint": { "type": "Footprint", "params": { "rectangle": { "length": 4.0, "span": 2.0 } } },
    "mesh": { "type": "Topology", "params": { "edge_length_m": 0.5, "pattern": "quad" } },
    "supports": { "type": "Supports", "params": { "rules": [{ "fix": "pinned", "select": { "along_long_edges": 3 } }] } },
    "fe": { "type": "FEAnalysis", "params": { "thickness_m": 0.1, "engine": "calculix" } }
  },
  "links": [
    ["footprint.footprint", "mesh.footprint"],
    ["mesh.mesh", "supports.mesh"],
    ["mesh.mesh", "fe.mesh"],
    ["supports.supports", "fe.supports"]
  ]
}"#;

#[test]
fn a_missing_calculix_is_an_error_naming_the_node_the_param_and_the_fix() {
    let dir = scratch("ccx-missing");
    let f = write(&dir, "slab.json", SLAB);
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_heliform"))
        .args(["run", &f, "--out", &out.to_string_lossy()])
        .env("HELIFORM_CALCULIX", dir.join("no-such-ccx"))
        .output()
        .expect("the binary runs");
    let err = text(&o).1;
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("node `fe` (FEAnalysis) failed"), "{err}");
    assert!(err.contains("engine"), "{err}");
    assert!(
        err.contains("CalculiX not found: install it with `apt-get install calculix-ccx` or set HELIFORM_CALCULIX"),
        "{err}"
    );
}

/// The fields of `output`'s row of `node` in a compare-engines.csv (the error, the last field,
/// may hold commas).
fn compare_row(csv: &str, node: &str, output: &str) -> Vec<String> {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 11, "{csv}");
    csv.lines()
        .skip(1)
        .map(|l| l.splitn(11, ',').map(str::to_string).collect::<Vec<_>>())
        .find(|f| f[0] == node && f[2] == output)
        .unwrap_or_else(|| panic!("no row {node}.{output} in {csv}"))
}

/// `run --compare-engines` on the slab as the heliform solver runs it (the comparison switches
/// `fe` to CalculiX), `ccx` as `HELIFORM_CALCULIX` names it when given: the graph file, the
/// process's output and compare-engines.csv.
fn compare_slab(name: &str, calculix: Option<&Path>) -> (String, Output, String) {
    let dir = scratch(name);
    let f = write(
        &dir,
        "slab.json",
        &SLAB.replace(r#", "engine": "calculix""#, ""),
    );
    let out = dir.join("out");
    let mut command = Command::new(env!("CARGO_BIN_EXE_heliform"));
    command.args([
        "run",
        &f,
        "--compare-engines",
        "--out",
        &out.to_string_lossy(),
    ]);
    if let Some(ccx) = calculix {
        command.env("HELIFORM_CALCULIX", ccx);
    }
    let o = command.output().expect("the binary runs");
    let csv = std::fs::read_to_string(out.join("compare-engines.csv")).unwrap_or_default();
    (f, o, csv)
}

#[test]
fn compare_engines_tables_each_engine_nodes_outputs_as_the_plain_runs_give_them() {
    if let Err(e) = heliform_nodes::kernels::analysis::fe::calculix::find_calculix() {
        eprintln!("SKIPPED: {e}");
        return;
    }
    let (f, o, csv) = compare_slab("compare-engines", None);
    let (stdout, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{stdout}\n{err}");
    assert!(
        stdout.contains("`fe` (FEAnalysis), engine heliform vs calculix"),
        "{stdout}"
    );
    for output in ["max_displacement_m", "strain_energy_j"] {
        compare_row_is_the_plain_runs(
            &f,
            &csv,
            ("fe", "FEAnalysis"),
            output,
            ["heliform", "calculix"],
        );
    }
}

/// `output`'s row of `node` (id, type) in compare-engines.csv against the plain path: `get` with
/// each of the two `engines` set, each a fresh process; the difference and both times filled in,
/// no error. Returns the two values.
fn compare_row_is_the_plain_runs(
    f: &str,
    csv: &str,
    (node, type_name): (&str, &str),
    output: &str,
    engines: [&str; 2],
) -> (f64, f64) {
    let get = |engine: &str| -> f64 {
        let port = format!("{node}.{output}");
        let set = format!("{node}.engine={engine}");
        let o = heliform(&["get", f, &port, "--set", &set]);
        assert_eq!(o.status.code(), Some(0), "{:?}", text(&o));
        text(&o).0.trim().parse().unwrap()
    };
    let row = compare_row(csv, node, output);
    assert_eq!(&row[1..5], [type_name, output, engines[0], engines[1]]);
    let (a, b): (f64, f64) = (row[5].parse().unwrap(), row[6].parse().unwrap());
    assert_eq!(a, get(engines[0]), "{output}");
    assert_eq!(b, get(engines[1]), "{output}");
    let d: f64 = row[7].parse().unwrap();
    assert!((d - 100.0 * (b - a) / a.abs()).abs() < 1e-9, "{row:?}");
    let (sa, sb): (f64, f64) = (row[8].parse().unwrap(), row[9].parse().unwrap());
    assert!(sa > 0.0 && sb > 0.0, "{row:?}");
    assert_eq!(row[10], "", "{row:?}");
    (a, b)
}

#[test]
fn compare_engines_with_a_missing_tool_puts_its_error_in_the_table() {
    let no_ccx = std::env::temp_dir().join("heliform-cli-no-such-ccx");
    let (_, o, csv) = compare_slab("compare-missing", Some(&no_ccx));
    let (stdout, err) = text(&o);
    assert_eq!(o.status.code(), Some(1), "{stdout}\n{err}");
    let row = compare_row(&csv, "fe", "max_displacement_m");
    assert!(row[5].parse::<f64>().unwrap() > 0.0, "{row:?}");
    assert_eq!(row[6], "", "{row:?}");
    assert!(row[10].contains("CalculiX not found"), "{row:?}");
    assert!(stdout.contains("CalculiX not found"), "{stdout}");
    // A graph without an engine node is refused before anything runs.
    let dir = scratch("compare-sum");
    let g = write(&dir, "sum.json", SUM);
    let out = dir.join("out");
    let o = heliform(&[
        "run",
        &g,
        "--compare-engines",
        "--out",
        &out.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{:?}", text(&o));
    assert!(text(&o).1.contains("no node with an `engine` choice param"));
}

#[test]
fn compare_engines_tables_energy_under_both_engines_as_the_plain_runs_give_them() {
    // A 20 x 20 m tent (four corners on the ground, 4 m high inside) under the shipped weather:
    // the 5R1C and EnergyPlus through `--compare-engines`, each value the one a plain `get`
    // gives with that engine. Skipped without EnergyPlus.
    if let Err(e) = heliform_nodes::kernels::analysis::energy::energyplus::find_energyplus() {
        eprintln!("SKIPPED: {e}");
        return;
    }
    let dir = scratch("compare-energy");
    // 3 x 3 vertices 10 m apart: the corners on the ground, the rest 4 m up.
    let obj = "v 0 0 0\nv 10 0 4\nv 20 0 0\nv 0 10 4\nv 10 10 4\nv 20 10 4\nv 0 20 0\nv 10 20 4\nv 20 20 0\n\
               f 1 2 5 4\nf 2 3 6 5\nf 4 5 8 7\nf 5 6 9 8\n";
    write(&dir, "tent.obj", obj);
    let epw = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/weather/tmy_45.000_8.000_2005_2023.epw");
    std::fs::copy(epw, dir.join("weather.epw")).unwrap();
    let f = write(
        &dir,
        "tent.json",
        r#"{
  "heliform": 1,
  "nodes": {
    "m": { "type": "MeshImport", "params": { "path": "tent.obj" } },
    "w": { "type": "Weather", "params": { "path": "weather.epw", "timestamps": "utc" } },
    "e": { "type": "Energy", "params": {} }
  },
  "links": [["m.mesh", "e.mesh"], ["w.weather", "e.weather"]]
}"#,
    );
    let out = dir.join("out");
    let o = heliform(&[
        "run",
        &f,
        "--compare-engines",
        "--out",
        &out.to_string_lossy(),
    ]);
    let (stdout, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{stdout}\n{err}");
    assert!(
        stdout.contains("`e` (Energy), engine iso13790 vs energyplus"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("compare-engines.csv")).unwrap();
    for output in ["heating_kwh", "cooling_kwh"] {
        let (a, b) = compare_row_is_the_plain_runs(
            &f,
            &csv,
            ("e", "Energy"),
            output,
            ["iso13790", "energyplus"],
        );
        assert!(a > 0.0 && b > 0.0, "{output}: {a} {b}");
    }
}
