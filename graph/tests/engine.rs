//! The evaluator: incremental recomputation, early cutoff, demand, failure isolation,
//! cancellation, determinism, embedded graphs.

mod common;

use std::sync::atomic::Ordering;

use common::*;
use heliform_graph::*;
use serde_json::json;

const CHAIN: &str = r#"{
  "heliform": 1,
  "nodes": {
    "a": { "type": "Const", "params": { "value": 1.2 } },
    "b": { "type": "Const", "params": { "value": 10 } },
    "ab": { "type": "Add" },
    "r": { "type": "Round" },
    "out": { "type": "Add" },
    "d": { "type": "Const", "params": { "value": 5 } },
    "dd": { "type": "Add" }
  },
  "links": [
    ["a.value", "ab.a"], ["b.value", "ab.b"],
    ["ab.value", "r.x"], ["r.value", "out.a"], ["b.value", "out.b"],
    ["d.value", "dd.a"], ["d.value", "dd.b"]
  ]
}"#;

#[test]
fn first_run_computes_everything_then_nothing() {
    let f = fixture();
    let g = graph(&f, CHAIN);
    let mut ev = Evaluator::new();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.count(Status::Computed), 7);
    // (1.2 + 10) rounded = 11, plus 10.
    assert_eq!(e.output("out.value").unwrap().as_number(), Some(21.0));
    assert_eq!(e.output("dd.value").unwrap().as_number(), Some(10.0));
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.count(Status::Cached), 7);
    assert_eq!(f.counter.total(), 7, "an unchanged re-run calls no node");
}

#[test]
fn a_param_change_recomputes_only_downstream_nodes() {
    let f = fixture();
    let mut g = graph(&f, CHAIN);
    let mut ev = Evaluator::new();
    ev.evaluate(&g, &Request::All, &f.session);
    g.set_param("d", "value", Some(json!(6))).unwrap();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    let computed: Vec<&str> = e
        .nodes()
        .filter(|n| n.status == Status::Computed)
        .map(|n| &**n.id)
        .collect();
    assert_eq!(computed, ["d", "dd"]);
    assert_eq!(e.output("dd.value").unwrap().as_number(), Some(12.0));
}

#[test]
fn an_unchanged_output_hash_stops_recomputation_early() {
    let f = fixture();
    let mut g = graph(&f, CHAIN);
    let mut ev = Evaluator::new();
    ev.evaluate(&g, &Request::All, &f.session);
    // 1.3 + 10 still rounds to 11: `r` recomputes, its output hashes the same, `out` stays cached.
    g.set_param("a", "value", Some(json!(1.3))).unwrap();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    let status = |id| e.node(id).unwrap().status;
    assert_eq!(
        [status("a"), status("ab"), status("r")],
        [Status::Computed; 3]
    );
    assert_eq!(status("out"), Status::Cached);
    assert_eq!(f.counter.get("out"), 1);
}

#[test]
fn reverting_a_param_is_a_cache_hit_again_only_for_unchanged_nodes() {
    let f = fixture();
    let mut g = graph(&f, CHAIN);
    let mut ev = Evaluator::new();
    ev.evaluate(&g, &Request::All, &f.session);
    g.set_param("b", "value", Some(json!(20))).unwrap();
    ev.evaluate(&g, &Request::All, &f.session);
    g.set_param("b", "value", None).unwrap(); // back to the default 0
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.output("out.value").unwrap().as_number(), Some(1.0));
}

#[test]
fn only_what_the_request_needs_is_evaluated() {
    let f = fixture();
    let g = graph(&f, CHAIN);
    let request = Request::outputs(&g, ["dd.value"]).unwrap();
    let e = Evaluator::new().evaluate(&g, &request, &f.session);
    assert_eq!(e.count(Status::Computed), 2);
    assert_eq!(e.count(Status::Skipped), 5);
    assert_eq!(e.node("out").unwrap().status, Status::Skipped);
    assert!(Request::outputs(&g, ["dd.nope"]).is_err());
}

#[test]
fn a_node_is_told_which_outputs_are_wanted() {
    let f = fixture();
    let text = r#"{ "heliform": 1,
      "nodes": { "x": { "type": "Const", "params": { "value": 2 } }, "s": { "type": "Split" }, "r": { "type": "Round" } },
      "links": [["x.value", "s.x"], ["s.cheap", "r.x"]] }"#;
    let g = graph(&f, text);
    let mut ev = Evaluator::new();
    let e = ev.evaluate(&g, &Request::outputs(&g, ["r.value"]).unwrap(), &f.session);
    assert_eq!(e.output("r.value").unwrap().as_number(), Some(2.0));
    assert_eq!(
        f.expensive.load(Ordering::SeqCst),
        0,
        "nobody reads `s.expensive`"
    );
    assert!(e.output("s.expensive").is_none());
    // Asking for it later recomputes the node, since the cached result lacks that output.
    let e = ev.evaluate(
        &g,
        &Request::outputs(&g, ["s.expensive"]).unwrap(),
        &f.session,
    );
    assert_eq!(e.node("s").unwrap().status, Status::Computed);
    assert_eq!(e.output("s.expensive").unwrap().as_number(), Some(4.0));
    assert_eq!(f.expensive.load(Ordering::SeqCst), 1);
}

#[test]
fn a_failure_blocks_dependents_but_not_independent_branches() {
    let f = fixture();
    let text = r#"{ "heliform": 1,
      "nodes": {
        "bad": { "type": "Fail" }, "after": { "type": "Round" }, "later": { "type": "Round" },
        "boom": { "type": "Panic" }, "nan": { "type": "NotANumber" },
        "ok": { "type": "Const", "params": { "value": 3 } }, "ok2": { "type": "Round" } },
      "links": [["bad.value", "after.x"], ["after.value", "later.x"], ["ok.value", "ok2.x"]] }"#;
    let g = graph(&f, text);
    let e = Evaluator::new().evaluate(&g, &Request::All, &f.session);
    let n = |id| e.node(id).unwrap();
    assert_eq!(n("bad").status, Status::Failed);
    assert_eq!(
        n("bad").error.as_deref(),
        Some("param `value`: is wrong on purpose")
    );
    assert_eq!(n("after").status, Status::Blocked);
    assert_eq!(n("later").status, Status::Blocked);
    assert!(n("after").error.as_deref().unwrap().contains("`bad`"));
    assert_eq!(n("boom").status, Status::Failed);
    assert!(n("boom")
        .error
        .as_deref()
        .unwrap()
        .contains("panicked: boom"));
    assert_eq!(n("nan").status, Status::Failed);
    assert!(n("nan").error.as_deref().unwrap().contains("not finite"));
    assert_eq!(n("ok2").status, Status::Computed);
    assert_eq!(e.output("ok2.value").unwrap().as_number(), Some(3.0));
    assert!(!e.succeeded());
}

#[test]
fn domain_values_travel_shared_and_nan_inside_them_is_caught() {
    let f = fixture();
    let text = r#"{ "heliform": 1,
      "nodes": { "x": { "type": "Const", "params": { "value": 2 } }, "g": { "type": "MakeGrid", "params": { "n": 4 } }, "s": { "type": "GridSum" } },
      "links": [["x.value", "g.x"], ["g.grid", "s.grid"]] }"#;
    let mut g = graph(&f, text);
    let mut ev = Evaluator::new();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.output("s.value").unwrap().as_number(), Some(8.0));
    assert_eq!(
        e.output("g.grid").unwrap().summary(),
        json!({ "type": "Grid", "len": 4 })
    );
    g.set_param("x", "value", Some(json!(-1))).unwrap();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert!(e
        .node("g")
        .unwrap()
        .error
        .as_deref()
        .unwrap()
        .contains("grid value 0 is NaN"));
    assert_eq!(e.node("s").unwrap().status, Status::Blocked);
}

#[test]
fn many_inputs_arrive_in_canonical_link_order() {
    let f = fixture();
    // Weighted sum 1*a + 2*b + 3*c, whatever order the links are written in.
    let text = r#"{ "heliform": 1,
      "nodes": { "c": { "type": "Const", "params": { "value": 100 } }, "a": { "type": "Const", "params": { "value": 1 } },
                 "b": { "type": "Const", "params": { "value": 10 } }, "s": { "type": "Sum" }, "empty": { "type": "Sum" } },
      "links": [["c.value", "s.items"], ["a.value", "s.items"], ["b.value", "s.items"]] }"#;
    let e = Evaluator::new().evaluate(&graph(&f, text), &Request::All, &f.session);
    assert_eq!(
        e.output("s.value").unwrap().as_number(),
        Some(1.0 + 20.0 + 300.0)
    );
    assert_eq!(e.output("empty.value").unwrap().as_number(), Some(0.0));
}

#[test]
fn cancellation_stops_a_long_node_and_what_follows() {
    let f = fixture();
    let text = r#"{ "heliform": 1,
      "nodes": { "slow": { "type": "Slow", "params": { "steps": 100000, "cancel_at": 10 } }, "after": { "type": "Round" } },
      "links": [["slow.value", "after.x"]] }"#;
    let g = graph(&f, text);
    let progress = std::sync::Arc::new(std::sync::Mutex::new(0usize));
    let mut session = f.session.clone();
    let p = progress.clone();
    session.progress = Some(std::sync::Arc::new(move |e: &Progress| {
        if matches!(e, Progress::Working { .. }) {
            *p.lock().unwrap() += 1;
        }
    }));
    let e = Evaluator::new().evaluate(&g, &Request::All, &session);
    assert_eq!(e.node("slow").unwrap().status, Status::Cancelled);
    assert_eq!(e.node("after").unwrap().status, Status::Blocked);
    assert_eq!(
        *progress.lock().unwrap(),
        10,
        "progress was reported until the cancel"
    );
    // Once cancelled, nothing new starts.
    let e = Evaluator::new().evaluate(&graph(&f, CHAIN), &Request::All, &session);
    assert_eq!(
        e.count(Status::Cancelled),
        3,
        "the three roots are cancelled"
    );
}

/// A random DAG of additions and rounding, as text.
fn random_dag(n: usize, seed: u64) -> String {
    let mut state = seed;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut nodes = vec![];
    let mut links = vec![];
    for i in 0..n {
        if i < 8 {
            nodes.push(format!(
                r#""n{i}": {{ "type": "Const", "params": {{ "value": {} }} }}"#,
                (next() % 1000) as f64 / 7.0
            ));
        } else {
            nodes.push(format!(r#""n{i}": {{ "type": "Sum" }}"#));
            for _ in 0..(1 + next() % 3) {
                let j = (i - 1 - (next() as usize % i.min(40))) as u64;
                let l = format!(r#"["n{j}.value", "n{i}.items"]"#);
                if !links.contains(&l) {
                    links.push(l);
                }
            }
        }
    }
    format!(
        r#"{{ "heliform": 1, "nodes": {{ {} }}, "links": [{}] }}"#,
        nodes.join(", "),
        links.join(", ")
    )
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let f = fixture();
    let g = graph(&f, &random_dag(400, 7));
    let bits = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let e = pool.install(|| Evaluator::new().evaluate(&g, &Request::All, &f.session));
        assert_eq!(e.count(Status::Computed), 400);
        e.nodes()
            .map(|n| {
                n.outputs[0]
                    .as_ref()
                    .unwrap()
                    .as_number()
                    .unwrap()
                    .to_bits()
            })
            .collect::<Vec<_>>()
    };
    let one = bits(1);
    assert_eq!(one, bits(2));
    assert_eq!(one, bits(4));
}

#[test]
fn a_node_can_evaluate_an_embedded_graph_incrementally() {
    let f = fixture();
    // body: out = round(x) + k, with k independent of the loop variable x.
    let body = json!({ "heliform": 1,
        "nodes": { "x": { "type": "Const" }, "k": { "type": "Const", "params": { "value": 100 } },
                   "r": { "type": "Round" }, "out": { "type": "Add" } },
        "links": [["x.value", "r.x"], ["r.value", "out.a"], ["k.value", "out.b"]] });
    let text = json!({ "heliform": 1, "nodes": { "loop": { "type": "Repeat", "params": { "body": body, "times": 4 } } } }).to_string();
    let g = graph(&f, &text);
    // On one thread too: the nested evaluation must not deadlock the pool.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let e = pool.install(|| Evaluator::new().evaluate(&g, &Request::All, &f.session));
    assert_eq!(e.node("loop").unwrap().error, None);
    // sum over x = 0..3 of (x + 100)
    assert_eq!(e.output("loop.value").unwrap().as_number(), Some(406.0));
    // First pass computes 4 nodes; each later pass only x, r, out: 4 + 3 * 3.
    assert_eq!(e.output("loop.computed").unwrap().as_number(), Some(13.0));
    assert_eq!(f.counter.get("k"), 1, "the loop-invariant node runs once");
}

#[test]
fn an_embedded_graphs_layout_is_not_part_of_its_nodes_cache_key() {
    let f = fixture();
    let body = |view: serde_json::Value, k: f64| {
        json!({ "heliform": 1,
            "nodes": { "x": { "type": "Const" }, "k": { "type": "Const", "params": { "value": k } },
                       "out": { "type": "Add" } },
            "links": [["x.value", "out.a"], ["k.value", "out.b"]], "view": view })
    };
    let text = json!({ "heliform": 1, "nodes": { "loop": { "type": "Repeat",
        "params": { "body": body(json!({}), 1.0), "times": 2 } } } })
    .to_string();
    let mut g = graph(&f, &text);
    let mut ev = Evaluator::new();
    assert_eq!(
        ev.evaluate(&g, &Request::All, &f.session)
            .node("loop")
            .unwrap()
            .status,
        Status::Computed
    );
    // A node moved inside the body: the file changes, the loop does not recompute.
    g.set_param(
        "loop",
        "body",
        Some(body(json!({"k": {"x": 40, "y": 10}}), 1.0)),
    )
    .unwrap();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.node("loop").unwrap().status, Status::Cached);
    assert!(g.to_file().to_canonical_string().contains("\"x\": 40"));
    // A param edited inside the body does.
    g.set_param(
        "loop",
        "body",
        Some(body(json!({"k": {"x": 40, "y": 10}}), 2.0)),
    )
    .unwrap();
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(e.node("loop").unwrap().status, Status::Computed);
    // (0 + 2) + (1 + 2)
    assert_eq!(e.output("loop.value").unwrap().as_number(), Some(5.0));
}

#[test]
fn a_graph_edited_in_place_keeps_its_cache_for_unchanged_nodes() {
    let f = fixture();
    let mut g = graph(&f, CHAIN);
    let mut ev = Evaluator::new();
    ev.evaluate(&g, &Request::All, &f.session);
    g.add_node("e", "Round", Default::default(), &f.registry)
        .unwrap();
    g.connect("dd.value", "e.x").unwrap();
    assert!(g.remove_node("out"));
    let e = ev.evaluate(&g, &Request::All, &f.session);
    let computed: Vec<&str> = e
        .nodes()
        .filter(|n| n.status == Status::Computed)
        .map(|n| &**n.id)
        .collect();
    assert_eq!(computed, ["e"]);
    assert_eq!(e.output("e.value").unwrap().as_number(), Some(10.0));
    assert!(g.disconnect("dd.value", "e.x").unwrap());
    let e = ev.evaluate(&g, &Request::All, &f.session);
    assert_eq!(
        e.node("e").unwrap().status,
        Status::Failed,
        "an unlinked required input fails the node"
    );
}

#[test]
fn independent_branches_run_at_the_same_time() {
    let meet = std::sync::Arc::new((std::sync::Mutex::new(0), std::sync::Condvar::new()));
    let mut registry = Registry::new();
    let counter = Counter::default();
    registry
        .register(Rendezvous(meet, 2))
        .register(Const(counter.clone()))
        .register(Round(counter));
    let registry = std::sync::Arc::new(registry);
    // One branch is a chain (x -> r -> p), the other a single node: a level-by-level scheduler
    // would still meet here, so the chain is put in front of one of them.
    let text = r#"{ "heliform": 1, "nodes": { "x": { "type": "Const" }, "r": { "type": "Round" },
        "p": { "type": "Rendezvous" }, "q": { "type": "Rendezvous" } },
        "links": [["x.value", "r.x"], ["r.value", "p.x"]] }"#;
    let g = Graph::from_file(&GraphFile::parse(text).unwrap(), &registry).unwrap();
    let session = Session::new(registry.clone(), FilePolicy::new("."));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let e = pool.install(|| Evaluator::new().evaluate(&g, &Request::All, &session));
    assert_eq!(e.node("p").unwrap().error, None);
    assert_eq!(e.node("q").unwrap().error, None);
}

const PREVIOUS: &str = r#"{ "heliform": 1,
  "nodes": { "x": { "type": "Const", "params": { "value": 1 } }, "p": { "type": "Previous" } },
  "links": [["x.value", "p.x"]] }"#;

/// What node `p` was offered as its previous `out`, after x = 1 and then x = 2.
fn previous_after_a_change(session: &Session, f: &Fixture) -> f64 {
    let mut g = graph(f, PREVIOUS);
    let mut ev = Evaluator::new();
    assert_eq!(
        ev.evaluate(&g, &Request::All, session)
            .output("p.previous")
            .unwrap()
            .as_number(),
        Some(-1.0)
    );
    g.set_param("x", "value", Some(json!(2))).unwrap();
    let e = ev.evaluate(&g, &Request::All, session);
    assert_eq!(e.output("p.out").unwrap().as_number(), Some(2.0));
    e.output("p.previous").unwrap().as_number().unwrap()
}

#[test]
fn a_node_sees_its_previous_output_only_in_a_session_that_allows_warm_starts() {
    let f = fixture();
    assert_eq!(
        previous_after_a_change(&f.session, &f),
        -1.0,
        "off by default"
    );
    let mut warm = f.session.clone();
    warm.warm_starts = true;
    assert_eq!(previous_after_a_change(&warm, &f), 1.0);
}

#[test]
fn a_node_of_another_type_under_the_same_id_is_offered_no_previous_output() {
    let f = fixture();
    let mut warm = f.session.clone();
    warm.warm_starts = true;
    let mut ev = Evaluator::new();
    assert!(ev
        .evaluate(&graph(&f, PREVIOUS), &Request::All, &warm)
        .succeeded());
    let other = graph(
        &f,
        &PREVIOUS
            .replace("1 } }", "2 } }")
            .replace(r#""Previous""#, r#""Previous2""#),
    );
    let e = ev.evaluate(&other, &Request::All, &warm);
    assert_eq!(e.output("p.out").unwrap().as_number(), Some(2.0));
    assert_eq!(e.output("p.previous").unwrap().as_number(), Some(-1.0));
}

#[test]
fn the_nodes_of_an_embedded_graph_are_offered_no_previous_output() {
    let f = fixture();
    let mut warm = f.session.clone();
    warm.warm_starts = true;
    // body: out = x + the previous `out` of p (-1 when none): 4 runs give sum(x) - 4 = 2 if no
    // run of p sees the run before it.
    let body = json!({ "heliform": 1,
        "nodes": { "x": { "type": "Const" }, "p": { "type": "Previous" }, "out": { "type": "Add" } },
        "links": [["x.value", "p.x"], ["p.out", "out.a"], ["p.previous", "out.b"]] });
    let text = json!({ "heliform": 1, "nodes": { "loop": { "type": "Repeat", "params": { "body": body, "times": 4 } } } }).to_string();
    let e = Evaluator::new().evaluate(&graph(&f, &text), &Request::All, &warm);
    assert_eq!(e.node("loop").unwrap().error, None);
    assert_eq!(e.output("loop.value").unwrap().as_number(), Some(2.0));
}
