//! The sun behaviours on the Heimberg mesh (2 m quads, 925 vertices, target rise 8 m with
//! `rise_scaling: base_form`): Relax alone, for each behaviour of the study graph
//! (`examples/heimberg_sun_study.json`), the upstream nodes cached.

use std::path::Path;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use heliform_graph::{Evaluator, FilePolicy, Graph, GraphFile, Request, Session};
use serde_json::json;

fn bench(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let text = std::fs::read_to_string(dir.join("heimberg_sun_study.json")).unwrap();
    let file = GraphFile::parse(&text).unwrap();
    let session = Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(&dir));
    let base = Graph::from_file(&file, &session.registry).unwrap();
    let request = Request::outputs(&base, ["form.mesh"]).unwrap();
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
        let mut evaluator = Evaluator::new();
        evaluator.evaluate(&graph, &request, &session);
        // alternate the target so Relax recomputes every time, its inputs cached
        let mut rise = 8.0;
        g.bench_function(label, |b| {
            b.iter(|| {
                rise = if rise == 8.0 { 8.01 } else { 8.0 };
                graph
                    .set_param("form", "target_rise_m", Some(json!(rise)))
                    .unwrap();
                evaluator.evaluate(&graph, &request, &session)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
