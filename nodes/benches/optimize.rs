//! The Heimberg search of examples/heimberg_optimize.json (relax, FE, radiation, energy per run):
//! one NSGA-II generation (the baseline and 4 runs) on 1 and 2 threads, for body runs per second;
//! then, printed once, the hypervolume NSGA-II reaches in 24 runs against a random search of
//! the same budget (NSGA-II with a population of 24: its first generation is 24 uniform random
//! points, the baseline among them), both to the same reference point. Sized to run in minutes,
//! not in CI.

use std::path::Path;
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use heliform_graph::{Evaluator, FilePolicy, Graph, GraphFile, Request, Session};
use serde_json::{json, Value as Json};

fn search(file: &GraphFile, session: &Session, params: Json) -> Graph {
    let mut f = file.clone();
    let p = &mut f.nodes.get_mut("search").unwrap().params;
    for k in ["csv_path", "json_path", "svg_path", "pareto_svg_path"] {
        p.insert(k.into(), Json::Null);
    }
    for (k, v) in params.as_object().unwrap() {
        p.insert(k.clone(), v.clone());
    }
    Graph::from_file(&f, &session.registry).unwrap()
}

fn bench(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let text = std::fs::read_to_string(dir.join("heimberg_optimize.json")).unwrap();
    let file = GraphFile::parse(&text).unwrap();
    let session = Session::new(Arc::new(heliform_nodes::registry()), FilePolicy::new(&dir));

    let one_generation = search(
        &file,
        &session,
        json!({ "population": 4, "max_evaluations": 4 }),
    );
    let mut g = c.benchmark_group("heimberg_optimize_generation");
    g.sample_size(10);
    // The baseline and the generation's 4 runs: 5 body runs, the baseline alone.
    g.throughput(Throughput::Elements(5));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| {
                pool.install(|| Evaluator::new().evaluate(&one_generation, &Request::All, &session))
            })
        });
    }
    g.finish();

    // Energy at most 450 MWh, light below at least 30 kWh/m2: every feasible run of either
    // search lies inside, so the two hypervolumes compare.
    let reference = json!([450_000.0, 30.0]);
    let hypervolume = |params: Json| {
        let g = search(&file, &session, params);
        let e = Evaluator::new().evaluate(&g, &Request::All, &session);
        let h = e
            .output("search.history")
            .unwrap_or_else(|| panic!("{:?}", e.node("search").unwrap().error))
            .as_json()
            .unwrap()
            .clone();
        h.as_array().unwrap().last().unwrap()["hypervolume"]
            .as_f64()
            .unwrap()
    };
    let nsga2 =
        hypervolume(json!({ "population": 8, "max_evaluations": 24, "reference": reference }));
    let random =
        hypervolume(json!({ "population": 24, "max_evaluations": 24, "reference": reference }));
    println!(
        "hypervolume after 24 runs (kWh x kWh/m2, to {reference}): NSGA-II {nsga2:.0}, \
         random search {random:.0}"
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
