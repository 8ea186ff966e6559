//! One full design alternative of the Heimberg loop body (relax, FE, radiation, energy; the base
//! case cached), and a 16-alternative Loop sweep on 1 and 2 threads. Target: one alternative < 1 s.

use std::path::Path;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion};
use heliform_graph::{Evaluator, FilePolicy, Graph, GraphFile, Request, Session};
use serde_json::json;

fn bench(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let text = std::fs::read_to_string(dir.join("heimberg_photophilic.json")).unwrap();
    let file = GraphFile::parse(&text).unwrap();
    let session = Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(&dir));
    let body_json = file.nodes["loop"].params["body"].clone();
    let body = Graph::from_file(
        &GraphFile::parse(&body_json.to_string()).unwrap(),
        &session.registry,
    )
    .unwrap();

    let mut g = c.benchmark_group("heimberg_alternative");
    g.sample_size(10);
    let mut graph = body.clone();
    let mut evaluator = Evaluator::new();
    evaluator.evaluate(&graph, &Request::All, &session);
    let mut w = 0.3;
    g.bench_function("one_alternative", |b| {
        b.iter(|| {
            w = if w == 0.3 { 0.6 } else { 0.3 };
            graph
                .set_param("photophilic", "weight", Some(json!(w)))
                .unwrap();
            evaluator.evaluate(&graph, &Request::All, &session)
        })
    });
    g.finish();

    let mut sweep = file.clone();
    let params = &mut sweep.nodes.get_mut("loop").unwrap().params;
    params.insert("mode".into(), json!("sweep"));
    params.insert(
        "values".into(),
        json!((1..=16).map(|i| i as f64 / 16.0).collect::<Vec<_>>()),
    );
    for p in ["csv_path", "json_path", "svg_path"] {
        params.insert(p.into(), serde_json::Value::Null);
    }
    sweep.nodes.remove("best");
    sweep.links.clear();
    let sweep = Graph::from_file(&sweep, &session.registry).unwrap();
    let mut g = c.benchmark_group("heimberg_sweep_16");
    g.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| pool.install(|| Evaluator::new().evaluate(&sweep, &Request::All, &session)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
