//! The incremental, demand-driven, parallel evaluator.
//!
//! [`Evaluator::evaluate`] is the whole evaluation order in one function:
//! 1. **Demand**: from the requested outputs, walk links backwards to find the nodes needed and,
//!    for each, which of its outputs are wanted. Nodes nobody needs are `skipped`.
//! 2. **Schedule**: a node becomes ready once every node it reads from has finished. Ready
//!    nodes whose cache key is unchanged are settled at once (`cached`); nodes that must compute
//!    run on rayon, so independent branches run at the same time.
//! 3. **Settle** each node: `blocked` if an input is missing because an upstream node failed;
//!    `cached` if its key (type, version, params, input content hashes, and the size and
//!    modification time of the files its `Path` params read) matches the last run and
//!    the wanted outputs are there; else `computed`, or `failed` with the node's error or panic.
//!    Because keys use the *content* hashes of inputs, a node whose recomputed output hashes as
//!    before leaves its dependents cached (early cutoff).
//! 4. **Keep** the new results in the cache for the next run.
//!
//! Results never depend on the thread count: nodes are pure functions of their inputs and every
//! listing is in a fixed order.

use std::collections::{BTreeMap, HashMap};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Arc;
use std::time::Instant;

use petgraph::stable_graph::NodeIndex;
use xxhash_rust::xxh3::xxh3_128;

use crate::decl::NodeDecl;
use crate::error::{GraphError, NodeError};
use crate::graph::{Graph, NodeId};
use crate::node::{EvalContext, Progress, Session};
use crate::value::{ContentHash, Value};

/// What became of a node in one evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Status {
    Computed,
    Cached,
    Skipped,
    Failed,
    Blocked,
    Cancelled,
}

impl Status {
    pub fn name(self) -> &'static str {
        match self {
            Status::Computed => "computed",
            Status::Cached => "cached",
            Status::Skipped => "skipped",
            Status::Failed => "failed",
            Status::Blocked => "blocked",
            Status::Cancelled => "cancelled",
        }
    }

    /// Whether the node's outputs are available.
    pub fn is_ok(self) -> bool {
        matches!(self, Status::Computed | Status::Cached)
    }
}

/// Which outputs an evaluation must produce.
#[derive(Clone, Debug, Default)]
pub enum Request {
    /// Every node, every output.
    #[default]
    All,
    /// Only these `(node, output)` pairs and what they depend on.
    Outputs(Vec<(NodeIndex, usize)>),
}

impl Request {
    /// A request for `node.port` outputs, checked against the graph.
    pub fn outputs<'a>(
        graph: &Graph,
        ports: impl IntoIterator<Item = &'a str>,
    ) -> Result<Request, GraphError> {
        let targets = ports
            .into_iter()
            .map(|p| graph.output_ref(p))
            .collect::<Result<_, _>>()?;
        Ok(Request::Outputs(targets))
    }
}

/// One node's result in an evaluation.
#[derive(Clone, Debug)]
pub struct NodeOutcome {
    pub status: Status,
    /// Wall time spent computing (0 when cached or skipped), seconds.
    pub seconds: f64,
    pub error: Option<String>,
    /// The param the failure names, when the node refused one of its params.
    pub failed_param: Option<String>,
    /// By output index; `None` when not wanted or not available.
    pub outputs: Arc<[Option<Value>]>,
    key: ContentHash,
}

/// A node's outcome with its id and declaration.
#[derive(Clone, Copy, Debug)]
pub struct NodeView<'a> {
    pub id: &'a NodeId,
    pub decl: &'a NodeDecl,
    outcome: &'a NodeOutcome,
}

impl<'a> std::ops::Deref for NodeView<'a> {
    type Target = NodeOutcome;
    fn deref(&self) -> &NodeOutcome {
        self.outcome
    }
}

impl<'a> NodeView<'a> {
    pub fn output(&self, name: &str) -> Option<&'a Value> {
        self.decl
            .output_index(name)
            .and_then(|i| self.outcome.outputs[i].as_ref())
    }
}

/// The results of one evaluation.
#[derive(Clone)]
pub struct Evaluation {
    ids: Arc<BTreeMap<NodeId, NodeIndex>>,
    structure: Arc<crate::graph::Structure>,
    outcomes: Vec<Option<NodeOutcome>>,
}

impl Evaluation {
    fn view(&self, ix: NodeIndex) -> Option<NodeView<'_>> {
        let outcome = self.outcomes.get(ix.index())?.as_ref()?;
        let (id, decl) = self.structure.nodes[ix.index()].as_ref()?;
        Some(NodeView { id, decl, outcome })
    }

    pub fn node(&self, id: &str) -> Option<NodeView<'_>> {
        self.ids.get(id).and_then(|&ix| self.view(ix))
    }

    /// The value of `node.port`, if it was produced.
    pub fn output(&self, port: &str) -> Option<&Value> {
        let (node, out) = crate::port::PortRef::split(port).ok()?;
        self.node(node)?.output(out)
    }

    /// Outcomes in node-id order.
    pub fn nodes(&self) -> impl Iterator<Item = NodeView<'_>> {
        self.ids.values().filter_map(|&ix| self.view(ix))
    }

    /// How many nodes ended with `status`.
    pub fn count(&self, status: Status) -> usize {
        self.nodes().filter(|n| n.status == status).count()
    }

    /// True when no needed node failed, was blocked or cancelled.
    pub fn succeeded(&self) -> bool {
        self.nodes()
            .all(|n| n.status.is_ok() || n.status == Status::Skipped)
    }
}

#[derive(Clone)]
struct CacheEntry {
    id: NodeId,
    /// The node type that computed the entry, so a node replaced under the same id never sees
    /// another type's outputs as its own previous ones.
    type_name: &'static str,
    key: ContentHash,
    outputs: Arc<[Option<Value>]>,
}

/// Evaluates graphs, keeping each node's last results to evaluate the next run incrementally.
/// One evaluator per graph being edited; a node that runs an embedded graph many times (a
/// design loop) owns an evaluator of its own for it. Cloning is cheap (the cached values are
/// shared): a warm evaluator cloned per parallel run computes the shared part once.
#[derive(Default, Clone)]
pub struct Evaluator {
    cache: Cache,
}

/// Last results by node index (the fast path), each entry naming its node so that a graph whose
/// indices differ (a reloaded file) can never hit the wrong entry.
#[derive(Default, Clone)]
struct Cache {
    entries: Vec<Option<CacheEntry>>,
    /// The id table of the graph the entries are laid out for.
    layout: Option<Arc<BTreeMap<NodeId, NodeIndex>>>,
}

impl Cache {
    fn get(&self, ix: NodeIndex, id: &NodeId) -> Option<&CacheEntry> {
        self.entries
            .get(ix.index())?
            .as_ref()
            .filter(|e| Arc::ptr_eq(&e.id, id) || e.id == *id)
    }

    /// Lays the entries out for `graph`'s indices, moving them by node id when the graph is not
    /// the one they were laid out for; entries of nodes no longer in the graph are dropped.
    fn align(&mut self, graph: &Graph) {
        let same = self
            .layout
            .as_ref()
            .is_some_and(|l| Arc::ptr_eq(l, graph.id_index()));
        if !same {
            let mut by_id: HashMap<NodeId, CacheEntry> = self
                .entries
                .drain(..)
                .flatten()
                .map(|e| (e.id.clone(), e))
                .collect();
            self.entries = (0..graph.index_bound()).map(|_| None).collect();
            for (id, &ix) in graph.id_index().iter() {
                self.entries[ix.index()] = by_id.remove(id);
            }
            self.layout = Some(graph.id_index().clone());
        }
        self.entries.resize_with(graph.index_bound(), || None);
        for (i, e) in self.entries.iter_mut().enumerate() {
            if e.is_some() && graph.node_at_checked(i).is_none() {
                *e = None; // a removed node: free its results
            }
        }
    }
}

impl Evaluator {
    pub fn new() -> Evaluator {
        Evaluator::default()
    }

    /// Forgets every cached result.
    pub fn clear(&mut self) {
        self.cache = Cache::default();
    }

    /// Evaluates what `request` needs. See the module docs for the order.
    pub fn evaluate(&mut self, graph: &Graph, request: &Request, session: &Session) -> Evaluation {
        // 1. Demand.
        let demand = demand(graph, request);
        self.cache.align(graph);
        // No node may overwrite a file a node of this graph reads.
        for &ix in graph.topological_order() {
            for path in graph.node_at(ix).read_paths() {
                session.files.protect_read(path);
            }
        }
        // 2-3. Schedule and settle, starting from the needed nodes that read from no needed node.
        let inner = session.nested();
        let run = Run {
            graph,
            demand: &demand,
            previous: &self.cache,
            session: &inner,
            refusal: session.admit().err(),
        };
        let roots: Vec<NodeIndex> = graph
            .topological_order()
            .iter()
            .copied()
            .filter(|&ix| {
                demand.needed[ix.index()] && graph.structure().predecessors[ix.index()] == 0
            })
            .collect();
        let outcomes = with_skipped(graph, run.schedule(roots));
        // 4. Keep what was computed (cached entries are already there).
        for (i, o) in outcomes.iter().enumerate() {
            if let Some(o) = o.as_ref().filter(|o| o.status == Status::Computed) {
                let node = graph.node_at(NodeIndex::new(i));
                self.cache.entries[i] = Some(CacheEntry {
                    id: node.id.clone(),
                    type_name: node.kind.decl.type_name,
                    key: o.key,
                    outputs: o.outputs.clone(),
                });
            }
        }
        Evaluation {
            ids: graph.id_index().clone(),
            structure: graph.structure().clone(),
            outcomes,
        }
    }
}

/// Which nodes are needed and which of their outputs are wanted, in flat tables by node index.
struct Demand {
    needed: Vec<bool>,
    /// `wanted[offset[i]..offset[i + 1]]` are node `i`'s outputs.
    offset: Vec<usize>,
    wanted: Vec<bool>,
}

impl Demand {
    fn of(&self, ix: NodeIndex) -> Option<&[bool]> {
        let i = ix.index();
        self.needed[i].then(|| &self.wanted[self.offset[i]..self.offset[i + 1]])
    }
}

/// Walks the links backwards from the requested outputs.
fn demand(graph: &Graph, request: &Request) -> Demand {
    let bound = graph.index_bound();
    let mut offset = Vec::with_capacity(bound + 1);
    offset.push(0);
    for i in 0..bound {
        let outputs = graph
            .node_at_checked(i)
            .map_or(0, |n| n.kind.decl.outputs.len());
        offset.push(offset[i] + outputs);
    }
    let all = matches!(request, Request::All);
    let mut d = Demand {
        needed: vec![false; bound],
        wanted: vec![all; offset[bound]],
        offset,
    };
    match request {
        Request::All => {
            for &ix in graph.topological_order() {
                d.needed[ix.index()] = true;
            }
        }
        Request::Outputs(targets) => {
            for &(ix, out) in targets {
                d.needed[ix.index()] = true;
                d.wanted[d.offset[ix.index()] + out] = true;
            }
            // Reverse topological order: every reader of a node is visited before the node.
            for &ix in graph.topological_order().iter().rev() {
                if d.needed[ix.index()] {
                    let structure = graph.structure();
                    let params = structure.param_sources[ix.index()].iter().map(|(_, s)| s);
                    for s in structure.sources[ix.index()].iter().flatten().chain(params) {
                        d.needed[s.node.index()] = true;
                        d.wanted[d.offset[s.node.index()] + s.output] = true;
                    }
                }
            }
        }
    }
    d
}

/// What every step of one evaluation reads; immutable, so compute tasks can share it.
struct Run<'a> {
    graph: &'a Graph,
    demand: &'a Demand,
    previous: &'a Cache,
    /// The session the nodes see (one level deeper than the evaluation's).
    session: &'a Session,
    /// Why this evaluation may compute nothing (a nesting or evaluation limit), if so.
    refusal: Option<String>,
}

/// What a node reads from its links: per declared input its values in link order, and the
/// values of its linked params by declaration index.
struct Inputs {
    ports: Vec<Vec<Value>>,
    params: Vec<(usize, Value)>,
}

/// How a ready node can be settled without running it, or that it must run.
enum Settle {
    Now(NodeOutcome),
    Compute { key: ContentHash },
}

/// The scheduler's state, owned by the coordinating thread alone.
struct Schedule {
    /// Needed predecessors not yet settled; a node is ready at zero.
    pending: Vec<usize>,
    settled: Vec<Option<NodeOutcome>>,
    ready: Vec<NodeIndex>,
}

impl<'a> Run<'a> {
    /// Settles every needed node. The coordinating thread settles cheap nodes (cached, blocked)
    /// itself and hands nodes that must compute to rayon, then collects their results; when a
    /// node is the only work left it computes it in place.
    fn schedule(&self, roots: Vec<NodeIndex>) -> Vec<Option<NodeOutcome>> {
        let bound = self.graph.index_bound();
        let mut st = Schedule {
            pending: self.graph.structure().predecessors.clone(),
            settled: (0..bound).map(|_| None).collect(),
            ready: roots,
        };
        st.ready.reverse(); // pop in topological order
        let mut running = 0usize;
        let mut key_bytes = Vec::with_capacity(256);
        // The coordinator runs on a rayon worker, so while it waits it can run spawned nodes.
        rayon::scope(|scope| {
            let (done_tx, done_rx) = std::sync::mpsc::channel::<(NodeIndex, NodeOutcome)>();
            loop {
                while let Some(ix) = st.ready.pop() {
                    match self.prepare(ix, &st.settled, &mut key_bytes) {
                        Settle::Now(outcome) => self.settle(&mut st, ix, outcome),
                        Settle::Compute { key } => {
                            let inputs = self.gather_inputs(ix, &st.settled);
                            if running == 0 && st.ready.is_empty() {
                                let outcome = self.compute(ix, key, inputs);
                                self.settle(&mut st, ix, outcome);
                            } else {
                                running += 1;
                                let tx = done_tx.clone();
                                scope.spawn(move |_| {
                                    let _ = tx.send((ix, self.compute(ix, key, inputs)));
                                });
                            }
                        }
                    }
                }
                if running == 0 {
                    break;
                }
                let (ix, outcome) = wait_for(&done_rx);
                running -= 1;
                self.settle(&mut st, ix, outcome);
            }
        });
        st.settled
    }

    /// Records a node's outcome and readies the dependents it was the last to wait for.
    fn settle(&self, st: &mut Schedule, ix: NodeIndex, outcome: NodeOutcome) {
        st.settled[ix.index()] = Some(outcome);
        for &d in &self.graph.structure().dependents[ix.index()] {
            if self.demand.needed[d.index()] {
                st.pending[d.index()] -= 1;
                if st.pending[d.index()] == 0 {
                    st.ready.push(d);
                }
            }
        }
    }

    fn outcome(
        &self,
        status: Status,
        error: Option<String>,
        key: ContentHash,
        outputs: Arc<[Option<Value>]>,
        seconds: f64,
    ) -> NodeOutcome {
        NodeOutcome {
            status,
            seconds,
            error,
            failed_param: None,
            outputs,
            key,
        }
    }

    fn nothing(&self, ix: NodeIndex) -> Arc<[Option<Value>]> {
        vec![None; self.graph.node_at(ix).kind.decl.outputs.len()].into()
    }

    /// Builds the cache key from the inputs' content hashes; settles the node if it need not run.
    fn prepare(
        &self,
        ix: NodeIndex,
        settled: &[Option<NodeOutcome>],
        key_bytes: &mut Vec<u8>,
    ) -> Settle {
        let node = self.graph.node_at(ix);
        let decl = &node.kind.decl;
        key_bytes.clear();
        key_bytes.extend_from_slice(&node.own_key().to_le_bytes());
        for path in node.read_paths() {
            key_bytes.extend_from_slice(&self.session.files.stamp(path));
        }
        let sources = &self.graph.structure().sources[ix.index()];
        for (i, links) in sources.iter().enumerate() {
            key_bytes.extend_from_slice(&(i as u32).to_le_bytes());
            for s in links {
                let what = || format!("input `{}`", decl.inputs[i].name);
                if let Err(blocked) = self.key_source(ix, settled, s, what, key_bytes) {
                    return blocked;
                }
            }
            if links.is_empty() && decl.inputs[i].required {
                let why = format!("input `{}` needs a link", decl.inputs[i].name);
                return Settle::Now(self.outcome(
                    Status::Failed,
                    Some(why),
                    0,
                    self.nothing(ix),
                    0.0,
                ));
            }
        }
        for &(p, s) in &self.graph.structure().param_sources[ix.index()] {
            key_bytes.extend_from_slice(&(u32::MAX - p as u32).to_le_bytes());
            let what = || format!("param `{}`", decl.params[p].name);
            if let Err(blocked) = self.key_source(ix, settled, &s, what, key_bytes) {
                return blocked;
            }
        }
        let key = xxh3_128(key_bytes);
        let wanted = self.demand.of(ix).expect("only needed nodes are prepared");
        if let Some(entry) = self.previous.get(ix, &node.id) {
            let has_wanted = wanted
                .iter()
                .zip(entry.outputs.iter())
                .all(|(w, v)| !w || v.is_some());
            if entry.key == key && has_wanted {
                return Settle::Now(self.outcome(
                    Status::Cached,
                    None,
                    key,
                    entry.outputs.clone(),
                    0.0,
                ));
            }
        }
        if self.session.cancel.is_cancelled() {
            return Settle::Now(self.outcome(
                Status::Cancelled,
                Some("cancelled".into()),
                0,
                self.nothing(ix),
                0.0,
            ));
        }
        Settle::Compute { key }
    }

    /// Adds the content hash of source `s` to node `ix`'s key, or settles the node `blocked` when
    /// that value is missing (`what` names the input or param waiting on it).
    fn key_source(
        &self,
        ix: NodeIndex,
        settled: &[Option<NodeOutcome>],
        s: &crate::graph::Source,
        what: impl Fn() -> String,
        key_bytes: &mut Vec<u8>,
    ) -> Result<(), Settle> {
        let up = settled[s.node.index()]
            .as_ref()
            .expect("a ready node's sources are settled");
        match &up.outputs[s.output] {
            Some(v) => {
                key_bytes.extend_from_slice(&v.content_hash().to_le_bytes());
                Ok(())
            }
            None => {
                let why = format!(
                    "{} waits on `{}`, which {}",
                    what(),
                    self.graph.node_at(s.node).id,
                    up.status.name()
                );
                Err(Settle::Now(self.outcome(
                    Status::Blocked,
                    Some(why),
                    0,
                    self.nothing(ix),
                    0.0,
                )))
            }
        }
    }

    /// The input values of a node whose sources are settled and available, in link order, and
    /// the values of its linked params by declaration index.
    fn gather_inputs(&self, ix: NodeIndex, settled: &[Option<NodeOutcome>]) -> Inputs {
        let value = |s: &crate::graph::Source| {
            let up = settled[s.node.index()]
                .as_ref()
                .expect("a ready node's sources are settled");
            up.outputs[s.output]
                .clone()
                .expect("prepare checked that every input is available")
        };
        let structure = self.graph.structure();
        Inputs {
            ports: structure.sources[ix.index()]
                .iter()
                .map(|links| links.iter().map(value).collect())
                .collect(),
            params: structure.param_sources[ix.index()]
                .iter()
                .map(|(p, s)| (*p, value(s)))
                .collect(),
        }
    }

    /// The node's params with the linked ones replaced by their values, checked as a param set
    /// in the file would be; `None` when no param is linked.
    fn linked_params(
        &self,
        ix: NodeIndex,
        linked: &[(usize, Value)],
    ) -> Result<Option<crate::node::Params>, NodeError> {
        if linked.is_empty() {
            return Ok(None);
        }
        let node = self.graph.node_at(ix);
        let decl = &node.kind.decl;
        let mut params = node.params().clone();
        for (p, v) in linked {
            let d = &decl.params[*p];
            let json = d.from_linked(v).map_err(|message| {
                NodeError::param(d.name, format!("the linked value is refused: {message}"))
            })?;
            params.0.insert(d.name.to_string(), json);
        }
        node.kind
            .imp
            .validate(&params)
            .map_err(|(param, message)| NodeError::param(param, message))?;
        Ok(Some(params))
    }

    /// Runs the node, isolating errors and panics, and checks what it returned.
    fn compute(&self, ix: NodeIndex, key: ContentHash, inputs: Inputs) -> NodeOutcome {
        let node = self.graph.node_at(ix);
        let decl = &node.kind.decl;
        let wanted = self.demand.of(ix).expect("only needed nodes are computed");
        let linked = self.linked_params(ix, &inputs.params);
        // The last outputs this node computed, for a start from them (see `Session::warm_starts`).
        let previous = self
            .previous
            .get(ix, &node.id)
            .filter(|e| {
                let top_level = self.session.depth == 1;
                self.session.warm_starts && top_level && e.type_name == decl.type_name
            })
            .map(|e| &*e.outputs);
        let ctx = EvalContext {
            node_id: &node.id,
            decl,
            previous,
            params: match &linked {
                Ok(Some(params)) => params,
                _ => node.params(),
            },
            inputs: &inputs.ports,
            wanted,
            session: self.session,
        };
        if let Some(p) = &self.session.progress {
            p(&Progress::Started { node: &node.id });
        }
        let start = Instant::now();
        let result = match (&self.refusal, &linked) {
            (Some(why), _) => Ok(Err(NodeError::failed(why))),
            (None, Err(e)) => Ok(Err(e.clone())),
            (None, Ok(_)) => catch_unwind(AssertUnwindSafe(|| node.kind.imp.evaluate(&ctx))),
        };
        let seconds = start.elapsed().as_secs_f64();
        let checked = match result {
            Ok(Ok(outputs)) => check_outputs(decl, wanted, outputs.0),
            Ok(Err(e)) => Err(e),
            Err(panic) => Err(NodeError::Failed(format!(
                "the node panicked: {}",
                panic_message(&panic)
            ))),
        };
        let outcome = match checked {
            Ok(outputs) => self.outcome(Status::Computed, None, key, outputs.into(), seconds),
            Err(NodeError::Cancelled) => self.outcome(
                Status::Cancelled,
                Some("cancelled".into()),
                0,
                self.nothing(ix),
                seconds,
            ),
            Err(e) => NodeOutcome {
                failed_param: match &e {
                    NodeError::Param { param, .. } => Some(param.clone()),
                    _ => None,
                },
                ..self.outcome(
                    Status::Failed,
                    Some(e.to_string()),
                    0,
                    self.nothing(ix),
                    seconds,
                )
            },
        };
        if let Some(p) = &self.session.progress {
            p(&Progress::Finished {
                node: &node.id,
                status: outcome.status.name(),
            });
        }
        outcome
    }
}

/// Waits for a computed node. On a rayon worker (an evaluation nested in a node) it runs other
/// rayon work meanwhile, so the pool never waits on itself, even with one thread.
fn wait_for(
    done: &std::sync::mpsc::Receiver<(NodeIndex, NodeOutcome)>,
) -> (NodeIndex, NodeOutcome) {
    loop {
        if let Ok(msg) = done.try_recv() {
            return msg;
        }
        match rayon::yield_now() {
            Some(rayon::Yield::Executed) => {}
            Some(rayon::Yield::Idle) => {
                if let Ok(msg) = done.recv_timeout(std::time::Duration::from_micros(500)) {
                    return msg;
                }
            }
            None => return done.recv().expect("every spawned node sends its outcome"),
        }
    }
}

/// Every node's outcome by index; nodes not needed are `skipped`.
fn with_skipped(graph: &Graph, mut out: Vec<Option<NodeOutcome>>) -> Vec<Option<NodeOutcome>> {
    for &ix in graph.topological_order() {
        if out[ix.index()].is_none() {
            let outputs: Arc<[Option<Value>]> =
                vec![None; graph.node_at(ix).kind.decl.outputs.len()].into();
            out[ix.index()] = Some(NodeOutcome {
                status: Status::Skipped,
                seconds: 0.0,
                error: None,
                failed_param: None,
                outputs,
                key: 0,
            });
        }
    }
    out
}

/// Places outputs by declaration index, checking names, types, finiteness and that every wanted
/// output is there.
fn check_outputs(
    decl: &NodeDecl,
    wanted: &[bool],
    produced: Vec<(&'static str, Value)>,
) -> Result<Vec<Option<Value>>, NodeError> {
    let mut outputs: Vec<Option<Value>> = vec![None; decl.outputs.len()];
    for (name, value) in produced {
        let i = decl.output_index(name).ok_or_else(|| {
            NodeError::failed(format!(
                "internal error: produced undeclared output `{name}`"
            ))
        })?;
        let want = decl.outputs[i].ty;
        if !(want == value.port_type() || (want == crate::PortType::Any)) {
            return Err(NodeError::failed(format!(
                "internal error: output `{name}` is declared {want} but the node produced {}",
                value.port_type()
            )));
        }
        if let Err(what) = value.check_finite() {
            return Err(NodeError::failed(format!("output `{name}` is not finite ({what}); check the inputs and params for extreme values")));
        }
        outputs[i] = Some(value);
    }
    if let Some(i) =
        (0..outputs.len()).find(|&i| wanted[i] && outputs[i].is_none() && !decl.outputs[i].optional)
    {
        return Err(NodeError::failed(format!(
            "internal error: wanted output `{}` was not produced",
            decl.outputs[i].name
        )));
    }
    Ok(outputs)
}

fn panic_message(panic: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".into()
    }
}
