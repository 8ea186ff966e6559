//! The Heimberg search of examples/heimberg_optimize.json (relax, FE, radiation, energy per run).
//!
//! Speed (criterion): one NSGA-II generation (the baseline and 4 runs) on 1 and 2 threads, in
//! body runs per second.
//!
//! Quality (printed once): NSGA-II (population 20) against a random search (`algorithm:
//! random`, batches of 2), both of 1000 body runs from seed 1 with the body's own values first,
//! and the hypervolume each reached after 100, 300 and 1000 runs, to the reference point
//! (450 MWh, 30 kWh/m2): the hypervolume of the feasible runs among the first N of the one
//! search of each method. The searches keep their results files in `HELIFORM_OPTIMIZE_RESULTS`
//! (default: target/optimize-bench) and resume from them, so a search run once (here or through
//! the CLI with the same params) is read back instead of run again; from nothing, the two take
//! about an hour on two cores. `HELIFORM_OPTIMIZE_SEEDS=1,2,3` runs more seeds,
//! `HELIFORM_OPTIMIZE_EVALUATIONS=300` shorter searches (read at the counts up to it), and
//! `HELIFORM_OPTIMIZE_QUALITY=0` skips this part.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use heliform_graph::{Evaluator, FilePolicy, Graph, GraphFile, Request, Session};
use heliform_nodes::kernels::optimise::pareto::hypervolume;
use serde_json::{json, Value as Json};

const READ_AT: [usize; 3] = [100, 300, 1000];
/// Energy (kWh) at most 450 MWh, light below the shell (kWh/m2) at least 30.
const REFERENCE: [f64; 2] = [450_000.0, 30.0];

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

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

fn example() -> GraphFile {
    let text = std::fs::read_to_string(examples().join("heimberg_optimize.json")).unwrap();
    GraphFile::parse(&text).unwrap()
}

fn speed(c: &mut Criterion) {
    let file = example();
    let session = Session::new(
        Arc::new(heliform_nodes::registry()),
        FilePolicy::new(examples()),
    );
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
}

/// The objectives (energy kWh, light kWh/m2) of the feasible runs among the first `n`, in the
/// order they ran.
fn feasible_objectives(rows: &[Json], n: usize) -> Vec<Vec<f64>> {
    rows.iter()
        .take(n)
        .filter(|r| r["feasible"] == true)
        .map(|r| {
            // Both minimised: the light is maximised.
            let o = r["objectives"].as_array().unwrap();
            vec![o[0].as_f64().unwrap(), -o[1].as_f64().unwrap()]
        })
        .collect()
}

fn quality(_: &mut Criterion) {
    if std::env::var("HELIFORM_OPTIMIZE_QUALITY").is_ok_and(|v| v == "0") {
        return;
    }
    let dir = std::env::var_os("HELIFORM_OPTIMIZE_RESULTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/optimize-bench"));
    std::fs::create_dir_all(&dir).unwrap();
    let seeds: Vec<u64> = std::env::var("HELIFORM_OPTIMIZE_SEEDS")
        .unwrap_or_else(|_| "1".into())
        .split(',')
        .map(|s| {
            s.trim()
                .parse()
                .expect("HELIFORM_OPTIMIZE_SEEDS: seeds like 1,2,3")
        })
        .collect();
    let evaluations: usize = std::env::var("HELIFORM_OPTIMIZE_EVALUATIONS")
        .map(|v| {
            v.parse()
                .expect("HELIFORM_OPTIMIZE_EVALUATIONS: a number of runs")
        })
        .unwrap_or(1000);
    let read_at: Vec<usize> = READ_AT
        .into_iter()
        .filter(|&n| n < evaluations)
        .chain([evaluations])
        .collect();
    let file = example();
    let mut policy = FilePolicy::new(examples());
    policy.out_dir = dir.clone();
    let session = Session::new(Arc::new(heliform_nodes::registry()), policy);
    let reference = [REFERENCE[0], -REFERENCE[1]];
    println!(
        "hypervolume (kWh x kWh/m2) to ({} MWh, {} kWh/m2) after {read_at:?} runs, from {}:",
        REFERENCE[0] / 1000.0,
        REFERENCE[1],
        dir.display()
    );
    let methods = [
        ("nsga2", json!({ "algorithm": "nsga2", "population": 20 })),
        ("random", json!({ "algorithm": "random", "batch": 2 })),
    ];
    for seed in seeds {
        for (name, params) in &methods {
            let mut p = params.clone();
            p["seed"] = json!(seed);
            p["max_evaluations"] = json!(evaluations);
            p["results_path"] = json!(format!("{name}_seed{seed}.jsonl"));
            p["resume"] = json!(true);
            let g = search(&file, &session, p);
            let e = Evaluator::new().evaluate(&g, &Request::All, &session);
            let rows = e
                .output("search.evaluations")
                .unwrap_or_else(|| panic!("{name}: {:?}", e.node("search").unwrap().error))
                .as_json()
                .unwrap()
                .as_array()
                .unwrap()
                .clone();
            assert_eq!(rows.len(), evaluations, "{name}");
            let volumes: Vec<String> = read_at
                .iter()
                .map(|&n| {
                    let points = feasible_objectives(&rows, n);
                    format!("{n}: {:.4e}", hypervolume(&points, &reference))
                })
                .collect();
            let feasible = feasible_objectives(&rows, evaluations).len();
            println!(
                "  {name:6} seed {seed}: {} ({feasible} of {evaluations} feasible)",
                volumes.join(", ")
            );
        }
    }
}

criterion_group!(benches, speed, quality);
criterion_main!(benches);
