//! Small node types for testing the engine, with counters to see what ran.

#![allow(dead_code)]

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use heliform_graph::*;

/// Counts evaluations per node id.
#[derive(Clone, Default)]
pub struct Counter(pub Arc<Mutex<std::collections::BTreeMap<String, usize>>>);

impl Counter {
    pub fn hit(&self, id: &str) {
        *self.0.lock().unwrap().entry(id.to_string()).or_default() += 1;
    }
    pub fn get(&self, id: &str) -> usize {
        self.0.lock().unwrap().get(id).copied().unwrap_or(0)
    }
    pub fn total(&self) -> usize {
        self.0.lock().unwrap().values().sum()
    }
}

pub struct Const(pub Counter);
impl NodeType for Const {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Const", 1, "Test", "A constant.")
            .param(ParamDecl::number("value", 0.0).range(-1e9, 1e9).unit("m"))
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        self.0.hit(ctx.node_id());
        Ok(Outputs::new().with("value", Value::number(ctx.params().number("value")?)))
    }
}

pub struct Add(pub Counter);
impl NodeType for Add {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Add", 1, "Test", "a + b.")
            .input("a", PortType::Number, "")
            .input("b", PortType::Number, "")
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        self.0.hit(ctx.node_id());
        Ok(Outputs::new().with("value", Value::number(ctx.number("a")? + ctx.number("b")?)))
    }
}

/// Sums a many-link input, with a param that scales it: exercises many-inputs and order.
pub struct Sum(pub Counter);
impl NodeType for Sum {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Sum",
            1,
            "Test",
            "Weighted sum of the inputs, weights 1, 2, 3... in link order.",
        )
        .many_input("items", PortType::Number, "")
        .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        self.0.hit(ctx.node_id());
        let mut s = 0.0;
        for (i, v) in ctx.inputs("items")?.iter().enumerate() {
            s += (i + 1) as f64 * v.as_number().unwrap();
        }
        Ok(Outputs::new().with("value", Value::number(s)))
    }
}

/// Rounds its input: many inputs give the same output (early cutoff).
pub struct Round(pub Counter);
impl NodeType for Round {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Round", 1, "Test", "Rounds to an integer.")
            .input("x", PortType::Number, "")
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        self.0.hit(ctx.node_id());
        Ok(Outputs::new().with("value", Value::number(ctx.number("x")?.round())))
    }
}

/// Two outputs, one expensive: records whether the expensive one was wanted.
pub struct Split(pub Counter, pub Arc<AtomicUsize>);
impl NodeType for Split {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Split", 1, "Test", "cheap = x, expensive = 2x.")
            .input("x", PortType::Number, "")
            .output("cheap", PortType::Number, "")
            .output("expensive", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        self.0.hit(ctx.node_id());
        let x = ctx.number("x")?;
        let mut out = Outputs::new();
        if ctx.wants("cheap") {
            out.set("cheap", Value::number(x));
        }
        if ctx.wants("expensive") {
            self.1.fetch_add(1, Ordering::SeqCst);
            out.set("expensive", Value::number(2.0 * x));
        }
        Ok(out)
    }
}

pub struct Fail;
impl NodeType for Fail {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Fail", 1, "Test", "Always fails.")
            .optional_input("x", PortType::Number, "")
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, _: &EvalContext) -> Result<Outputs, NodeError> {
        Err(NodeError::param("value", "is wrong on purpose"))
    }
}

pub struct Panic;
impl NodeType for Panic {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Panic", 1, "Test", "Always panics.").output("value", PortType::Number, "")
    }
    fn evaluate(&self, _: &EvalContext) -> Result<Outputs, NodeError> {
        panic!("boom")
    }
}

/// Produces NaN: the evaluator must refuse it.
pub struct NotANumber;
impl NodeType for NotANumber {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("NotANumber", 1, "Test", "Returns NaN.").output("value", PortType::Number, "")
    }
    fn evaluate(&self, _: &EvalContext) -> Result<Outputs, NodeError> {
        Ok(Outputs::new().with("value", Value::number(f64::NAN)))
    }
}

/// A long node: loops until cancelled, reporting progress; cancels the session itself at step
/// `cancel_at` to simulate the user pressing stop.
pub struct Slow;
impl NodeType for Slow {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Slow", 1, "Test", "Works in steps.")
            .param(ParamDecl::integer("steps", 1000))
            .param(ParamDecl::integer("cancel_at", -1))
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let steps = ctx.params().integer("steps")?;
        let cancel_at = ctx.params().integer("cancel_at")?;
        for i in 0..steps {
            if i == cancel_at {
                ctx.session().cancel.cancel();
            }
            ctx.check_cancelled()?;
            ctx.progress(i as f32 / steps as f32, "working");
        }
        Ok(Outputs::new().with("value", Value::number(steps as f64)))
    }
}

/// A domain value, as the node library defines them.
#[derive(Debug)]
pub struct Grid {
    pub values: Vec<f64>,
}
impl Data for Grid {
    fn type_name(&self) -> &'static str {
        "Grid"
    }
    fn hash_content(&self, h: &mut Hasher) {
        for v in &self.values {
            h.update(&v.to_bits().to_le_bytes());
        }
    }
    fn summary(&self) -> serde_json::Value {
        serde_json::json!({ "type": "Grid", "len": self.values.len() })
    }
    fn to_json(&self) -> serde_json::Value {
        serde_json::json!(self.values)
    }
    fn check_finite(&self) -> Result<(), String> {
        match self.values.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(format!("grid value {i} is {}", self.values[i])),
            None => Ok(()),
        }
    }
}

pub struct MakeGrid;
impl NodeType for MakeGrid {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("MakeGrid", 1, "Test", "n copies of x.")
            .input("x", PortType::Number, "")
            .param(ParamDecl::integer("n", 3).range(0.0, 1000.0))
            .output("grid", PortType::Data("Grid"), "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let x = ctx.number("x")?;
        let n = ctx.params().integer("n")? as usize;
        let values = vec![if x < 0.0 { f64::NAN } else { x }; n];
        Ok(Outputs::new().with("grid", Value::data(Grid { values })))
    }
}

pub struct GridSum;
impl NodeType for GridSum {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("GridSum", 1, "Test", "Sum of a grid.")
            .input("grid", PortType::Data("Grid"), "")
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let g: &Grid = ctx.data("grid")?;
        Ok(Outputs::new().with("value", Value::number(g.values.iter().sum())))
    }
}

/// Evaluates an embedded graph (its `body` param, a graph file) `times` times, changing the
/// `x` node's value each time, as the design loop does.
pub struct Repeat;
impl NodeType for Repeat {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Repeat",
            1,
            "Test",
            "Runs the body graph for x = 0..times and sums body `out.value`.",
        )
        .param(ParamDecl::graph("body"))
        .param(ParamDecl::integer("times", 3))
        .output("value", PortType::Number, "")
        .output("computed", PortType::Number, "")
    }
    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        let body = params.get("body").unwrap();
        GraphFile::parse(&body.to_string())
            .map(|_| ())
            .map_err(|e| ("body".to_string(), e.to_string()))
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let body = ctx.params().get("body").unwrap().to_string();
        let file = GraphFile::parse(&body).map_err(|e| NodeError::param("body", e))?;
        let mut graph = Graph::from_file(&file, &ctx.session().registry)
            .map_err(|e| NodeError::param("body", e))?;
        let mut evaluator = Evaluator::new();
        let (mut total, mut computed) = (0.0, 0);
        for i in 0..ctx.params().integer("times")? {
            graph
                .set_param("x", "value", Some(serde_json::json!(i)))
                .map_err(|e| NodeError::param("body", e))?;
            let e = evaluator.evaluate(&graph, &Request::All, ctx.session());
            computed += e.count(Status::Computed);
            total += e
                .output("out.value")
                .and_then(|v| v.as_number())
                .ok_or_else(|| NodeError::failed("body failed"))?;
        }
        Ok(Outputs::new()
            .with("value", Value::number(total))
            .with("computed", Value::number(computed as f64)))
    }
}

/// Passes `x` on as `out`, and gives as `previous` the `out` it gave last time in this
/// evaluator (`EvalContext::previous_output`), -1 when it is offered none. `Previous2` is the same
/// under another type name.
pub struct Previous(pub &'static str);
impl NodeType for Previous {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(self.0, 1, "Test", "Its last output.")
            .input("x", PortType::Number, "")
            .output("out", PortType::Number, "")
            .output("previous", PortType::Number, "")
    }
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let previous = ctx.previous_output("out").and_then(Value::as_number);
        Ok(Outputs::new()
            .with("out", Value::number(ctx.number("x")?))
            .with("previous", Value::number(previous.unwrap_or(-1.0))))
    }
}

pub fn registry(counter: &Counter, expensive: &Arc<AtomicUsize>) -> Registry {
    let mut r = Registry::new();
    r.register(Const(counter.clone()))
        .register(Add(counter.clone()))
        .register(Sum(counter.clone()))
        .register(Round(counter.clone()))
        .register(Split(counter.clone(), expensive.clone()))
        .register(Fail)
        .register(Panic)
        .register(NotANumber)
        .register(Slow)
        .register(MakeGrid)
        .register(GridSum)
        .register(Repeat)
        .register(Previous("Previous"))
        .register(Previous("Previous2"));
    r
}

pub struct Fixture {
    pub counter: Counter,
    pub expensive: Arc<AtomicUsize>,
    pub registry: Arc<Registry>,
    pub session: Session,
}

pub fn fixture() -> Fixture {
    let counter = Counter::default();
    let expensive = Arc::new(AtomicUsize::new(0));
    let registry = Arc::new(registry(&counter, &expensive));
    let session = Session::new(registry.clone(), FilePolicy::new(std::env::temp_dir()));
    Fixture {
        counter,
        expensive,
        registry,
        session,
    }
}

pub fn graph(f: &Fixture, text: &str) -> Graph {
    let file = GraphFile::parse(text).unwrap_or_else(|e| panic!("parse: {e}"));
    Graph::from_file(&file, &f.registry).unwrap_or_else(|e| panic!("build: {e}"))
}

#[allow(clippy::result_large_err)] // the engine's errors carry their context
pub fn build_err(f: &Fixture, text: &str) -> String {
    match GraphFile::parse(text).and_then(|file| Graph::from_file(&file, &f.registry)) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// Waits (up to 10 s) until `parties` nodes of this type are running at once: passes only when
/// independent nodes really run in parallel.
pub struct Rendezvous(pub Arc<(Mutex<usize>, std::sync::Condvar)>, pub usize);
impl NodeType for Rendezvous {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Rendezvous", 1, "Test", "Meets the others.")
            .optional_input("x", PortType::Number, "")
            .output("value", PortType::Number, "")
    }
    fn evaluate(&self, _: &EvalContext) -> Result<Outputs, NodeError> {
        let (count, cv) = &*self.0;
        let mut n = count.lock().unwrap();
        *n += 1;
        cv.notify_all();
        let (n, timeout) = cv
            .wait_timeout_while(n, std::time::Duration::from_secs(10), |n| *n < self.1)
            .unwrap();
        if timeout.timed_out() {
            return Err(NodeError::failed(format!(
                "only {} of {} ran at the same time",
                *n, self.1
            )));
        }
        Ok(Outputs::new().with("value", Value::number(1.0)))
    }
}
