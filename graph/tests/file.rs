//! The graph file format and validation: canonical round trip, versions and migration, and the
//! errors a user sees for each kind of mistake.

mod common;

use common::*;
use heliform_graph::*;
use serde_json::json;

const CANONICAL: &str = r#"{
  "heliform": 1,
  "nodes": {
    "a": { "type": "Const", "params": { "value": 2.0 } },
    "b": { "type": "Const", "params": { "value": 3 } },
    "sum": { "type": "Add" }
  },
  "links": [
    ["a.value", "sum.a"],
    ["b.value", "sum.b"]
  ],
  "view": { "a": { "x": 0, "y": 0 }, "sum": { "x": 200.5, "y": -40 } }
}
"#;

#[test]
fn load_then_save_gives_identical_bytes() {
    let f = fixture();
    let file = GraphFile::parse(CANONICAL).unwrap();
    assert_eq!(file.to_canonical_string(), CANONICAL);
    let g = Graph::from_file(&file, &f.registry).unwrap();
    assert_eq!(g.to_file().to_canonical_string(), CANONICAL);
}

#[test]
fn formatting_sorts_and_is_idempotent() {
    let messy = r#"{"view":{},"links":[["b.value","sum.b"],["a.value","sum.a"]],
        "nodes":{"sum":{"type":"Add","params":{}},"b":{"params":{"value":3},"type":"Const"},"a":{"type":"Const","params":{"value":2.0}}},
        "heliform":1}"#;
    let once = GraphFile::parse(messy).unwrap().to_canonical_string();
    assert_eq!(GraphFile::parse(&once).unwrap().to_canonical_string(), once);
    assert!(once.contains(
        "  \"links\": [\n    [\"a.value\", \"sum.a\"],\n    [\"b.value\", \"sum.b\"]\n  ]"
    ));
    assert!(
        once.contains("\"sum\": { \"type\": \"Add\" }"),
        "empty params are not written: {once}"
    );
}

#[test]
fn long_params_break_over_lines_and_round_trip() {
    let corners: Vec<[f64; 2]> = (0..20)
        .map(|i| [i as f64 * 1.5, (i * i) as f64 / 3.0])
        .collect();
    let doc = json!({ "heliform": 1, "nodes": { "p": { "type": "Const", "params": { "value": 1, "zz_note": corners } } } });
    let text = GraphFile::parse(&doc.to_string())
        .unwrap()
        .to_canonical_string();
    assert!(text.lines().all(|l| l.len() <= 100), "{text}");
    let again = GraphFile::parse(&text).unwrap();
    assert_eq!(again.nodes["p"].params["zz_note"], json!(corners));
    assert_eq!(again.to_canonical_string(), text);
}

#[test]
fn moving_a_node_in_the_editor_changes_only_the_view() {
    let f = fixture();
    let mut g = Graph::from_file(&GraphFile::parse(CANONICAL).unwrap(), &f.registry).unwrap();
    g.set_view("b", json!({ "x": 10, "y": 20 }));
    let text = g.to_file().to_canonical_string();
    let changed: Vec<(&str, &str)> = CANONICAL
        .lines()
        .zip(text.lines())
        .filter(|(a, b)| a != b)
        .collect();
    assert_eq!(changed.len(), 1);
    assert!(changed[0].1.starts_with("  \"view\""));
}

fn rename_old_type(mut doc: serde_json::Value) -> Result<serde_json::Value, String> {
    for node in doc["nodes"].as_object_mut().ok_or("no nodes")?.values_mut() {
        if node["type"] == "OldConst" {
            node["type"] = json!("Const");
        }
    }
    Ok(doc)
}

#[test]
fn older_versions_go_through_migrations_newer_ones_are_refused() {
    let v1 =
        r#"{ "heliform": 1, "nodes": { "a": { "type": "OldConst", "params": { "value": 4 } } } }"#;
    // Pretend the current version is 2 and 1 -> 2 renamed a node type.
    let file = GraphFile::parse_with(v1, 2, &[rename_old_type]).unwrap();
    assert_eq!(file.nodes["a"].type_name, "Const");
    let err = GraphFile::parse_with(v1, 2, &[]).unwrap_err().to_string();
    assert!(
        err.contains("no migration from format version 1 to 2"),
        "{err}"
    );
    let newer = GraphFile::parse(r#"{ "heliform": 2, "nodes": {} }"#)
        .unwrap_err()
        .to_string();
    assert!(newer.contains("written by a newer Heliform"), "{newer}");
    assert!(GraphFile::parse(r#"{ "heliform": 0, "nodes": {} }"#).is_err());
    let missing = GraphFile::parse(r#"{ "nodes": {} }"#)
        .unwrap_err()
        .to_string();
    assert!(missing.contains("missing `\"heliform\": 1`"), "{missing}");
    assert_eq!(file::MIGRATIONS.len() as u64, FORMAT_VERSION - 1);
}

fn err_of(text: &str) -> String {
    build_err(&fixture(), text)
}

#[test]
fn every_mistake_has_a_clear_message() {
    let cases: &[(&str, &str)] = &[
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Cnst" } } }"#,
            "node `a`: unknown node type `Cnst`; did you mean `Const`?",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const", "params": { "valeu": 1 } } } }"#,
            "node `a` (Const): unknown param `valeu`; did you mean `value`?",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const", "params": { "value": 2e9 } } } }"#,
            "node `a`, param `value`: 2000000000 m is above the maximum 1000000000 m",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const", "params": { "value": "x" } } } }"#,
            "node `a`, param `value`: expected a number, found a string (\"x\")",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const", "colour": 1 } } }"#,
            "node `a`: unknown field `colour`",
        ),
        (
            r#"{ "heliform": 1, "nodes": {}, "extra": 1 }"#,
            "unknown top-level field `extra`",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "A b": { "type": "Const" } } }"#,
            "node id `A b` is invalid",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "s": { "type": "Add" } } }"#,
            "node `s` (Add): input `a` needs a link",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const" } }, "links": [["a", "b.x"]] }"#,
            "`a` is not a port: write `node.port`",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const" } }, "links": [["a.value", "aa.x"]] }"#,
            "link `aa.x`: there is no node `aa`; did you mean `a`?",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const" }, "r": { "type": "Round" } }, "links": [["a.valu", "r.x"]] }"#,
            "node `a` (Const) has no output `valu`; its outputs are `value`",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "x": { "type": "Const" }, "g": { "type": "MakeGrid" }, "s": { "type": "Add" } },
             "links": [["x.value", "g.x"], ["g.grid", "s.a"], ["x.value", "s.b"]] }"#,
            "cannot link `g.grid` (Grid) to `s.a` (Number)",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "x": { "type": "Const" }, "y": { "type": "Const" }, "r": { "type": "Round" } },
             "links": [["x.value", "r.x"], ["y.value", "r.x"]] }"#,
            "input `r.x` already has a link (from `x.value`)",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Round" }, "b": { "type": "Round" } },
             "links": [["a.value", "b.x"], ["b.value", "a.x"]] }"#,
            "cycle: a -> b -> a",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Round" } }, "links": [["a.value", "a.x"]] }"#,
            "cycle: a -> a",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const" }, "s": { "type": "Sum" } },
             "links": [["a.value", "s.items"], ["a.value", "s.items"]] }"#,
            "link `a.value` -> `s.items` appears twice",
        ),
        (
            r#"{ "heliform": 1, "nodes": { "a": { "type": "Const" } "b": 1 } }"#,
            "not valid JSON: expected `,` or `}` at line 1 column",
        ),
        (
            r#"{ "heliform": 1, "nodes": [] }"#,
            "`nodes` must be an object",
        ),
        (
            r#"{ "heliform": 1, "nodes": {}, "links": [["a.value"]] }"#,
            "link 1 is a list ([\"a.value\"])",
        ),
    ];
    for (text, expected) in cases {
        let err = err_of(text);
        assert!(
            err.contains(expected),
            "for {text}\n  got: {err}\n want: {expected}"
        );
    }
}

#[test]
fn a_longer_cycle_is_named_in_full() {
    let text = r#"{ "heliform": 1, "nodes": { "a": { "type": "Round" }, "b": { "type": "Round" }, "c": { "type": "Round" }, "d": { "type": "Round" } },
        "links": [["a.value", "b.x"], ["b.value", "c.x"], ["c.value", "a.x"], ["c.value", "d.x"]] }"#;
    assert!(
        err_of(text).ends_with("cycle: a -> b -> c -> a"),
        "{}",
        err_of(text)
    );
}

#[test]
fn links_are_checked_when_made() {
    let f = fixture();
    let mut g = graph(
        &f,
        r#"{ "heliform": 1, "nodes": { "a": { "type": "Round" }, "b": { "type": "Round" }, "x": { "type": "Const" }, "m": { "type": "MakeGrid" } },
        "links": [["a.value", "b.x"], ["x.value", "a.x"], ["x.value", "m.x"]] }"#,
    );
    assert_eq!(
        g.connect("b.value", "a.x").unwrap_err().to_string(),
        "input `a.x` already has a link (from `x.value`); it takes one link: remove the other"
    );
    g.disconnect("x.value", "a.x").unwrap();
    assert_eq!(
        g.connect("b.value", "a.x").unwrap_err().to_string(),
        "cycle: b -> a -> b"
    );
    assert_eq!(
        g.connect("m.grid", "a.x").unwrap_err().to_string(),
        "cannot link `m.grid` (Grid) to `a.x` (Number)"
    );
    g.connect("x.value", "a.x").unwrap();
    assert_eq!(
        g.set_param("x", "value", Some(json!(true)))
            .unwrap_err()
            .to_string(),
        "node `x`, param `value`: expected a number, found a boolean (true)"
    );
    assert!(
        g.add_node("a", "Const", Default::default(), &f.registry)
            .is_err(),
        "duplicate id"
    );
}

#[test]
fn hostile_sizes_are_refused() {
    let big = format!(
        r#"{{ "heliform": 1, "nodes": {{}}, "pad": "{}" }}"#,
        "x".repeat(file::MAX_FILE_BYTES)
    );
    assert!(GraphFile::parse(&big)
        .unwrap_err()
        .to_string()
        .contains("graph too large"));
}

#[test]
fn file_paths_stay_inside_the_graph_folder_unless_allowed() {
    let dir = std::env::temp_dir().join(format!("heliform-policy-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("data")).unwrap();
    let mut policy = FilePolicy::new(&dir);
    assert!(policy.resolve_read("data/w.epw").is_ok());
    assert!(policy
        .resolve_read("../etc/passwd")
        .unwrap_err()
        .contains("outside the graph's folder"));
    assert!(policy.resolve_read("/etc/passwd").is_err());
    assert!(policy.resolve_write("out/mesh.obj").is_ok());
    assert!(policy.resolve_write("../../x.obj").is_err());
    // A link inside the folder that leads out is refused for writing too.
    let outside =
        std::env::temp_dir().join(format!("heliform-policy-outside-{}", std::process::id()));
    std::fs::create_dir_all(&outside).unwrap();
    std::os::unix::fs::symlink(&outside, dir.join("lnk")).unwrap();
    assert!(policy
        .resolve_write("lnk/x.obj")
        .unwrap_err()
        .contains("outside the output folder"));
    assert!(policy.resolve_read("lnk").is_err());
    std::fs::remove_dir_all(&outside).unwrap();
    policy.allowed.push("/etc/passwd".into());
    assert!(policy.resolve_read("/etc/passwd").is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_atomic_write_leaves_the_old_file_intact() {
    let dir = std::env::temp_dir().join(format!("heliform-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("graph.json");
    write_atomic(&target, b"old").unwrap();
    write_atomic(&target, b"new").unwrap();
    assert_eq!(std::fs::read(&target).unwrap(), b"new");
    // A folder cannot be renamed over: the write fails, the folder and its content survive.
    let blocked = dir.join("taken");
    std::fs::create_dir_all(blocked.join("inner")).unwrap();
    assert!(write_atomic(&blocked, b"x").is_err());
    assert!(blocked.join("inner").is_dir());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".tmp")
        })
        .collect();
    assert!(leftovers.is_empty(), "no temporary file is left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn duplicate_node_ids_params_and_fields_are_refused_with_their_line() {
    let cases = [
        // Node ids.
        "{\n \"heliform\": 1,\n \"nodes\": {\n  \"a\": { \"type\": \"Const\" },\n  \"a\": { \"type\": \"Const\" }\n }\n}",
        // Params.
        "{\n \"heliform\": 1,\n \"nodes\": {\n  \"a\": { \"type\": \"Const\",\n   \"params\": { \"value\": 1, \"value\": 2 } }\n }\n}",
        // Top-level fields.
        "{\n \"heliform\": 1,\n \"nodes\": {},\n \"links\": [],\n \"links\": [] }",
    ];
    for (text, line) in cases.iter().zip([5, 5, 5]) {
        let e = GraphFile::parse(text).unwrap_err().to_string();
        assert!(e.contains("appears twice"), "{e}");
        assert!(e.contains(&format!("line {line}")), "{e}");
    }
}

#[test]
fn a_long_multibyte_value_in_an_error_does_not_panic() {
    // 'é' is two bytes, so a message cut at a fixed byte count would split one.
    let text = format!(
        r#"{{ "heliform": 1, "nodes": {{ "a": {{ "type": "Const", "params": {{ "value": "a{}" }} }} }} }}"#,
        "é".repeat(40)
    );
    let e = err_of(&text);
    assert!(e.contains("expected a number, found a string (\"aé"), "{e}");
    assert!(e.ends_with("...)"), "{e}");
}

#[test]
fn nodes_of_embedded_graphs_count_toward_the_size_limit_before_anything_is_built() {
    // Two bodies of just over half the limit each: neither alone is too large, together they are.
    let half = file::MAX_NODES / 2 + 1;
    let body: String = (0..half)
        .map(|i| format!(r#""n{i}": {{"type": "Const"}}"#))
        .collect::<Vec<_>>()
        .join(",");
    let text = format!(
        r#"{{"heliform": 1, "nodes": {{"a": {{"type": "Const", "params": {{"x": {{"heliform": 1, "nodes": {{{body}}}}}}}}},
             "b": {{"type": "Const", "params": {{"x": {{"heliform": 1, "nodes": {{{body}}}}}}}}}}}}}"#
    );
    let e = GraphFile::parse(&text).unwrap_err();
    assert_eq!(
        e,
        GraphError::TooMany {
            what: "nodes (those of embedded graphs such as Loop bodies included)",
            limit: file::MAX_NODES
        }
    );
}
