//! Engine overhead on a 10,000-node random DAG of cheap nodes: a cold evaluation, an unchanged
//! re-run, and a re-run after one param edit in the middle of the graph.
//! Targets (2-core machine): unchanged re-run under 1 ms; cold per-node overhead under 2 µs.

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use heliform_graph::*;
use serde_json::json;

struct Const;
impl NodeType for Const {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Const", 1, "Bench", "")
            .param(ParamDecl::number("value", 0.0))
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        Ok(Outputs::new().with("value", Value::number(ctx.params().number("value")?)))
    }
}

/// Sum of its inputs times a gain param: cheap, but reads params and inputs like a real node.
struct Mix;
impl NodeType for Mix {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Mix", 1, "Bench", "")
            .many_input("items", PortType::Number, "")
            .param(ParamDecl::number("gain", 0.5))
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let gain = ctx.params().number("gain")?;
        let s: f64 = ctx
            .inputs("items")?
            .iter()
            .filter_map(|v| v.as_number())
            .sum();
        Ok(Outputs::new().with("value", Value::number((s * gain).sin())))
    }
}

pub const NODES: usize = 10_000;

/// Each node reads 1 to 3 of the 40 nodes before it (xorshift, fixed seed).
fn random_dag() -> GraphFile {
    let mut state = 0x9E3779B97F4A7C15u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut file = GraphFile::default();
    for i in 0..NODES {
        let (ty, params) = if i < 16 {
            (
                "Const",
                [("value".to_string(), json!(i as f64))]
                    .into_iter()
                    .collect(),
            )
        } else {
            ("Mix", Default::default())
        };
        file.nodes.insert(
            format!("n{i}"),
            NodeEntry {
                type_name: ty.into(),
                params,
            },
        );
        if i >= 16 {
            let mut from = std::collections::BTreeSet::new();
            for _ in 0..(1 + next() % 3) {
                from.insert(i - 1 - (next() as usize % 40.min(i)));
            }
            for j in from {
                file.links
                    .push([format!("n{j}.value"), format!("n{i}.items")]);
            }
        }
    }
    file
}

fn bench(c: &mut Criterion) {
    let mut registry = Registry::new();
    registry.register(Const).register(Mix);
    let registry = Arc::new(registry);
    let graph = Graph::from_file(&random_dag(), &registry).unwrap();
    let session = Session::new(registry.clone(), FilePolicy::new("."));

    let mut group = c.benchmark_group("dag_10k");
    group.sample_size(30);
    group.bench_function("cold", |b| {
        b.iter_batched(
            Evaluator::new,
            |mut ev| ev.evaluate(&graph, &Request::All, &session),
            BatchSize::LargeInput,
        )
    });
    let mut warm = Evaluator::new();
    warm.evaluate(&graph, &Request::All, &session);
    group.bench_function("unchanged", |b| {
        b.iter(|| warm.evaluate(&graph, &Request::All, &session))
    });
    let mut edited = graph.clone();
    let mut gain = 0.5;
    group.bench_function("one_edit_in_the_middle", |b| {
        b.iter(|| {
            gain = if gain == 0.5 { 0.25 } else { 0.5 };
            edited
                .set_param("n5000", "gain", Some(json!(gain)))
                .unwrap();
            let e = warm.evaluate(&edited, &Request::All, &session);
            assert!(e.count(Status::Computed) >= 1);
            e
        })
    });
    group.bench_function("load_and_validate", |b| {
        b.iter(|| Graph::from_file(&random_dag(), &registry).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
