//! The sun behaviours on the Heimberg mesh (2 m quads, 925 vertices, target rise 8 m with
//! `rise_scaling: base_form`): Relax alone, for each behaviour of the study graph
//! (`examples/heimberg_sun_study.json`), the upstream nodes cached. And the paper's photophilic
//! Relax of `examples/heimberg_form.json` (45 morning attractors, target rise 8 m, all loads
//! scaled), the case of the design loop, by dynamic relaxation and by Newton's method, started
//! from the pure form as the example links it, and by Newton's method cold.

use std::path::Path;
use std::sync::Arc;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use heliform_graph::{Evaluator, FilePolicy, Graph, GraphFile, Request, Session};
use serde_json::json;

/// Relax `form` of `graph` again and again, `node.param` alternating between `values` so it
/// recomputes every time, its other inputs cached.
fn bench_relax_after(
    g: &mut BenchmarkGroup<WallTime>,
    label: &str,
    session: &Session,
    graph: &mut Graph,
    step: (&str, &str, [f64; 2]),
) {
    bench_port_after(g, label, session, graph, "form.mesh", step);
}

/// [`bench_relax_after`] for the node of `port`.
fn bench_port_after(
    g: &mut BenchmarkGroup<WallTime>,
    label: &str,
    session: &Session,
    graph: &mut Graph,
    port: &str,
    (node, param, values): (&str, &str, [f64; 2]),
) {
    let request = Request::outputs(graph, [port]).unwrap();
    let mut evaluator = Evaluator::new();
    assert!(evaluator.evaluate(graph, &request, session).succeeded());
    let mut turn = 0;
    g.bench_function(label, |b| {
        b.iter(|| {
            turn = 1 - turn;
            graph
                .set_param(node, param, Some(json!(values[turn])))
                .unwrap();
            evaluator.evaluate(graph, &request, session)
        })
    });
}

/// The target rise alternating between 8 m and 8.01 m.
fn bench_relax(
    g: &mut BenchmarkGroup<WallTime>,
    label: &str,
    session: &Session,
    graph: &mut Graph,
) {
    bench_relax_after(
        g,
        label,
        session,
        graph,
        ("form", "target_rise_m", [8.0, 8.01]),
    );
}

fn load(dir: &Path, name: &str, session: &Session) -> Graph {
    let text = std::fs::read_to_string(dir.join(name)).unwrap();
    let file = GraphFile::parse(&text).unwrap();
    Graph::from_file(&file, &session.registry).unwrap()
}

fn bench(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let session = Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(&dir));
    let mut g = c.benchmark_group("heimberg_photophilic_relax");
    g.sample_size(10);
    // As the example links it: started from the pure form `form_base` (cached, as in a search
    // of alternatives), then cold, from the flat mesh.
    let mut graph = load(&dir, "heimberg_form.json", &session);
    let start = ("form_base.mesh", "form.start");
    for method in ["dynamic_relaxation", "newton"] {
        graph
            .set_param("form", "method", Some(json!(method)))
            .unwrap();
        bench_relax(
            &mut g,
            &format!("attractors_45_rise_8m_{method}"),
            &session,
            &mut graph,
        );
    }
    assert!(graph.disconnect(start.0, start.1).unwrap());
    bench_relax(
        &mut g,
        "attractors_45_rise_8m_newton_cold",
        &session,
        &mut graph,
    );
    // the pure form's own Relax (computed once per search)
    let rise = ("form_base", "target_rise_m", [8.0, 8.01]);
    bench_port_after(
        &mut g,
        "pure_form_rise_8m_newton",
        &session,
        &mut graph,
        "form_base.mesh",
        rise,
    );
    g.finish();

    // from the flat mesh or the last equilibrium (not the pure form), as before `start`
    let mut g = c.benchmark_group("heimberg_photophilic_weight_step");
    g.sample_size(10);
    let mut warm = session.clone();
    warm.warm_starts = true;
    for method in ["dynamic_relaxation", "newton"] {
        graph
            .set_param("form", "method", Some(json!(method)))
            .unwrap();
        for (start, s) in [("cold", &session), ("warm", &warm)] {
            // A slider step of the photophilic weight, from a cold start or from the last
            // equilibrium (the editor's session).
            let step = ("photophilic", "weight", [1.0, 1.05]);
            bench_relax_after(&mut g, &format!("{method}_{start}"), s, &mut graph, step);
        }
    }
    g.finish();

    let base = load(&dir, "heimberg_sun_study.json", &session);
    type Sets<'a> = &'a [(&'a str, &'a str, serde_json::Value)];
    let cases: [(&str, Sets); 4] = [
        ("pure_form", &[]),
        ("rays_uniform", &[("photophilic", "weight", json!(1.0))]),
        (
            "rays_lit",
            &[
                ("photophilic", "weight", json!(1.0)),
                ("photophilic", "exposure", json!("lit")),
            ],
        ),
        ("edge_lift", &[("lift", "weight", json!(1.0))]),
    ];
    let mut g = c.benchmark_group("heimberg_behaviours_relax");
    g.sample_size(10);
    for (label, sets) in cases {
        let mut graph = base.clone();
        for (node, param, value) in sets {
            graph.set_param(node, param, Some(value.clone())).unwrap();
        }
        bench_relax(&mut g, label, &session, &mut graph);
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
