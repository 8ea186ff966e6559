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
