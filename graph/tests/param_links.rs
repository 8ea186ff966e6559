//! Params driven by links (Grasshopper's promoted inputs): the link's value replaces the param's
//! while the link is there, is checked against the param's declaration, and joins the cache key.

mod common;

use common::*;
use heliform_graph::*;
use serde_json::json;

const DRIVEN: &str = r#"{
  "heliform": 1,
  "nodes": {
    "a": { "type": "Const", "params": { "value": 4 } },
    "x": { "type": "Const", "params": { "value": 1.5 } },
    "c": { "type": "Const", "params": { "value": 7 } },
    "grid": { "type": "MakeGrid" },
    "sum": { "type": "GridSum" }
  },
  "links": [
    ["a.value", "c.value"],
    ["a.value", "grid.n"],
    ["grid.grid", "sum.grid"],
    ["x.value", "grid.x"]
  ]
}"#;

#[test]
fn a_linked_param_takes_the_links_value_and_follows_it() {
    let f = fixture();
    let mut g = graph(&f, DRIVEN);
    let mut ev = Evaluator::new();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert!(e.succeeded());
    // c's own value 7 is unused while the link drives it.
    assert_eq!(e.output("c.value").unwrap().as_number(), Some(4.0));
    // 4 copies of 1.5.
    assert_eq!(e.output("sum.value").unwrap().as_number(), Some(6.0));
    g.set_param("a", "value", Some(json!(2))).unwrap();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.output("c.value").unwrap().as_number(), Some(2.0));
    assert_eq!(e.output("sum.value").unwrap().as_number(), Some(3.0));
    let computed: Vec<&str> = e
        .nodes()
        .filter(|n| n.status == Status::Computed)
        .map(|n| &**n.id)
        .collect();
    assert_eq!(
        computed,
        ["a", "c", "grid", "sum"],
        "x is not downstream of a"
    );
    // Changing x leaves c cached: the param link is part of c's key, x is not.
    g.set_param("x", "value", Some(json!(2.0))).unwrap();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.node("c").unwrap().status, Status::Cached);
    assert_eq!(e.output("sum.value").unwrap().as_number(), Some(4.0));
}

#[test]
fn the_file_records_param_links_and_round_trips() {
    let f = fixture();
    let g = graph(&f, DRIVEN);
    let text = g.to_file().to_canonical_string();
    assert!(text.contains(r#"["a.value", "c.value"]"#), "{text}");
    assert!(text.contains(r#"["a.value", "grid.n"]"#), "{text}");
    let again = graph(&f, &text);
    assert_eq!(again.to_file().to_canonical_string(), text);
    assert_eq!(again.param_linked("c", "value").as_deref(), Some("a.value"));
    assert_eq!(again.param_linked("a", "value"), None);
}

#[test]
fn a_linked_value_the_param_refuses_fails_the_node_naming_the_param() {
    let f = fixture();
    for (value, expect) in [(2.5, "whole number"), (5000.0, "1000")] {
        let mut g = graph(&f, DRIVEN);
        g.set_param("a", "value", Some(json!(value))).unwrap();
        let e = Evaluator::new().evaluate(&g, &Request::All, &f.session);
        let grid = e.node("grid").unwrap();
        assert_eq!(grid.status, Status::Failed);
        assert_eq!(grid.failed_param.as_deref(), Some("n"));
        let msg = grid.error.clone().unwrap();
        assert!(
            msg.contains("linked value") && msg.contains(expect),
            "{msg}"
        );
        assert_eq!(e.node("sum").unwrap().status, Status::Blocked);
        // c takes any number in its range: unaffected.
        assert_eq!(e.output("c.value").unwrap().as_number(), Some(value));
    }
}

#[test]
fn a_param_waiting_on_a_failed_node_is_blocked() {
    let f = fixture();
    let g = graph(
        &f,
        r#"{"heliform": 1, "nodes": {"bad": {"type": "Fail"}, "c": {"type": "Const"}},
            "links": [["bad.value", "c.value"]]}"#,
    );
    let e = Evaluator::new().evaluate(&g, &Request::All, &f.session);
    let c = e.node("c").unwrap();
    assert_eq!(c.status, Status::Blocked);
    assert!(
        c.error
            .as_deref()
            .unwrap()
            .contains("param `value` waits on `bad`"),
        "{:?}",
        c.error
    );
}

#[test]
fn setting_a_linked_param_is_refused_until_the_link_is_removed() {
    let f = fixture();
    let mut g = graph(&f, DRIVEN);
    let err = g
        .set_param("c", "value", Some(json!(9)))
        .unwrap_err()
        .to_string();
    assert!(err.contains("driven by the link from `a.value`"), "{err}");
    assert!(g.disconnect("a.value", "c.value").unwrap());
    g.set_param("c", "value", Some(json!(9))).unwrap();
    let e = Evaluator::new().evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.output("c.value").unwrap().as_number(), Some(9.0));
}

#[test]
fn only_number_integer_bool_and_choice_params_take_links_of_their_type() {
    let f = fixture();
    let mut g = graph(
        &f,
        r#"{"heliform": 1, "nodes": {"a": {"type": "Const"}, "grid": {"type": "MakeGrid"},
            "c": {"type": "Const"},
            "r": {"type": "Repeat", "params": {"body": {"heliform": 1, "nodes": {}}}}},
            "links": [["a.value", "grid.x"]]}"#,
    );
    let err = g.connect("a.value", "r.body").unwrap_err();
    assert!(matches!(err, GraphError::ParamNotLinkable { .. }), "{err}");
    assert!(err.to_string().contains("set it under `params`"), "{err}");
    // A grid is not a number.
    let err = g.connect("grid.grid", "c.value").unwrap_err();
    assert!(matches!(err, GraphError::TypeMismatch { .. }), "{err}");
    // The unknown-port message lists the params a link may drive.
    let err = g.connect("a.value", "grid.m").unwrap_err().to_string();
    assert!(
        err.contains("`x`") && err.contains("may drive: `n`"),
        "{err}"
    );
    // One link per param.
    g.connect("c.value", "grid.n").unwrap();
    let err = g.connect("a.value", "grid.n").unwrap_err();
    assert!(matches!(err, GraphError::InputTaken { .. }), "{err}");
}

#[test]
fn a_cycle_through_a_param_link_is_refused() {
    let f = fixture();
    let mut g = graph(
        &f,
        r#"{"heliform": 1, "nodes": {"a": {"type": "Const"}, "b": {"type": "Add"}},
            "links": [["a.value", "b.a"], ["a.value", "b.b"]]}"#,
    );
    let err = g.connect("b.value", "a.value").unwrap_err();
    assert!(matches!(err, GraphError::Cycle { .. }), "{err}");
    let text = r#"{"heliform": 1, "nodes": {"a": {"type": "Const"}, "b": {"type": "Add"}},
        "links": [["a.value", "b.a"], ["a.value", "b.b"], ["b.value", "a.value"]]}"#;
    let err = build_err(&f, text);
    assert!(err.contains("cycle: a -> b -> a"), "{err}");
}
