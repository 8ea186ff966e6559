//! The node-type trait and what a node sees while it runs.
//!
//! Declaration ([`NodeType::declare`]) and execution ([`NodeType::evaluate`]) are separate, as in
//! Grasshopper's `RegisterInputParams` / `SolveInstance`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use serde_json::Value as Json;

use crate::decl::{NodeDecl, ParamKind};
use crate::error::NodeError;
use crate::files::{has_extension, read_regular, write_atomic, FilePolicy};
use crate::value::Value;

/// A node type: one declaration and one pure evaluation function.
pub trait NodeType: Send + Sync {
    /// The declaration; the registry calls this once.
    fn declare(&self) -> NodeDecl;

    /// Checks params beyond what the declaration can say (the shape of a JSON param,
    /// combinations). Runs when a graph is loaded or a param is set: `Err((param, message))`.
    fn validate(&self, _params: &Params) -> Result<(), (String, String)> {
        Ok(())
    }

    /// Computes the wanted outputs from the inputs and params. Must be deterministic.
    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError>;
}

/// A node's params with the declared defaults filled in.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params(pub BTreeMap<String, Json>);

impl Params {
    pub fn get(&self, name: &str) -> Option<&Json> {
        self.0.get(name)
    }

    fn need(&self, name: &str) -> Result<&Json, NodeError> {
        self.0
            .get(name)
            .ok_or_else(|| NodeError::param(name, "is not set"))
    }

    pub fn number(&self, name: &str) -> Result<f64, NodeError> {
        self.need(name)?
            .as_f64()
            .ok_or_else(|| NodeError::param(name, "is not a number"))
    }

    pub fn integer(&self, name: &str) -> Result<i64, NodeError> {
        self.need(name)?
            .as_i64()
            .ok_or_else(|| NodeError::param(name, "is not an integer"))
    }

    pub fn bool(&self, name: &str) -> Result<bool, NodeError> {
        self.need(name)?
            .as_bool()
            .ok_or_else(|| NodeError::param(name, "is not true or false"))
    }

    pub fn text(&self, name: &str) -> Result<&str, NodeError> {
        self.need(name)?
            .as_str()
            .ok_or_else(|| NodeError::param(name, "is not a string"))
    }

    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, NodeError> {
        serde_json::from_value(self.need(name)?.clone()).map_err(|e| NodeError::param(name, e))
    }

    /// A choice param as its enum (declared with [`crate::ParamDecl::choice`]).
    pub fn choice<T: crate::Choice>(&self, name: &str) -> Result<T, NodeError> {
        let v = self.need(name)?;
        serde_json::from_value(v.clone()).map_err(|_| {
            NodeError::param(
                name,
                format!("`{v}` is not one of {}", T::names().join(", ")),
            )
        })
    }

    /// Deserialize a structured param (absent or null gives `None`).
    pub fn parse<T: serde::de::DeserializeOwned>(
        &self,
        name: &str,
    ) -> Result<Option<T>, NodeError> {
        match self.0.get(name) {
            None | Some(Json::Null) => Ok(None),
            Some(v) => serde_json::from_value(v.clone())
                .map(Some)
                .map_err(|e| NodeError::param(name, e)),
        }
    }
}

/// Set to stop an evaluation early; nodes poll it in their loops.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed)
    }
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// What the evaluator tells a progress listener (a progress bar, the editor).
#[derive(Clone, Debug)]
pub enum Progress<'a> {
    /// A node starts computing (cached nodes are not announced).
    Started { node: &'a str },
    /// A long node reports how far it is, as a fraction in [0, 1].
    Working {
        node: &'a str,
        fraction: f32,
        message: &'a str,
    },
    /// A node finished computing, with its status name.
    Finished { node: &'a str, status: &'static str },
    /// A node shows an intermediate value of one of its outputs while it computes (Relax's shape
    /// while it relaxes); only to sessions that ask for previews.
    Preview {
        node: &'a str,
        output: &'a str,
        value: &'a Value,
    },
}

pub type ProgressFn = dyn Fn(&Progress) + Send + Sync;

/// A node type with its declaration, read once.
#[derive(Clone)]
pub struct NodeKind {
    pub decl: Arc<NodeDecl>,
    pub imp: Arc<dyn NodeType>,
}

#[derive(Clone, Default)]
pub struct Registry {
    kinds: BTreeMap<&'static str, NodeKind>,
}

impl Registry {
    pub fn new() -> Registry {
        Registry::default()
    }

    /// Adds a node type. Panics on a duplicate name or an inconsistent declaration: both are
    /// programming errors in the node library, caught by its tests.
    pub fn register(&mut self, imp: impl NodeType + 'static) -> &mut Self {
        let decl = imp.declare();
        let name = decl.type_name;
        assert!(
            !self.kinds.contains_key(name),
            "node type `{name}` registered twice"
        );
        let mut seen = std::collections::HashSet::new();
        for n in decl
            .inputs
            .iter()
            .map(|p| p.name)
            .chain(decl.params.iter().map(|p| p.name))
        {
            assert!(seen.insert(n), "node type `{name}` declares `{n}` twice");
        }
        for p in &decl.params {
            if let Some(d) = &p.default {
                if let Err(e) = p.check(d) {
                    panic!(
                        "node type `{name}`: default of `{}` is invalid: {e}",
                        p.name
                    );
                }
            }
        }
        self.kinds.insert(
            name,
            NodeKind {
                decl: Arc::new(decl),
                imp: Arc::new(imp),
            },
        );
        self
    }

    pub fn get(&self, type_name: &str) -> Option<&NodeKind> {
        self.kinds.get(type_name)
    }

    /// All node types, sorted by name.
    pub fn kinds(&self) -> impl Iterator<Item = &NodeKind> {
        self.kinds.values()
    }

    /// The registered name closest to a mistyped one.
    pub fn suggest(&self, type_name: &str) -> Option<String> {
        crate::error::closest(type_name, self.kinds.keys().copied())
    }

    /// The node type `type_name`, or a message that names the closest registered one.
    pub fn lookup(&self, type_name: &str) -> Result<&NodeKind, String> {
        self.get(type_name).ok_or_else(|| {
            let hint = crate::error::hint(&self.suggest(type_name));
            format!("unknown node type `{type_name}`{hint}")
        })
    }
}

/// Bounds on the work a graph may ask for, so a small file cannot run for hours: embedded graphs
/// (a Loop's body) nest at most `max_nesting` deep, and one evaluation of the top-level graph
/// evaluates embedded graphs at most `max_evaluations` times, nested ones included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    pub max_nesting: usize,
    pub max_evaluations: u64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            max_nesting: 4,
            max_evaluations: 100_000,
        }
    }
}

/// The shared settings of one evaluation.
#[derive(Clone)]
pub struct Session {
    pub registry: Arc<Registry>,
    pub files: FilePolicy,
    pub cancel: CancelToken,
    pub progress: Option<Arc<ProgressFn>>,
    /// Whether the progress listener wants [`Progress::Preview`]s (the editor does); nodes build
    /// none otherwise.
    pub previews: bool,
    /// Whether a node may start from its own last results ([`EvalContext::previous_output`]):
    /// an interactive session, where a slider moves a little between runs. Results then agree
    /// with a cold start to the solvers' tolerances rather than to the bit, so batch runs leave
    /// it off. Only the top-level graph's nodes are offered them (an embedded body's evaluator
    /// is shared between parallel alternatives, whose order is not fixed).
    pub warm_starts: bool,
    /// `(i, n)`: a node that evaluates many independent alternatives (a design sweep) evaluates
    /// only those whose index is `i` modulo `n`, so a batch of machines can share the work.
    pub shard: (usize, usize),
    pub limits: Limits,
    /// How many embedded graphs enclose the graph this session evaluates (0: the top level).
    pub(crate) depth: usize,
    /// Embedded-graph evaluations so far in this top-level evaluation.
    pub(crate) evaluations: Arc<AtomicU64>,
    /// The files nodes wrote through this session and the sessions nested in it, so a front end
    /// can say where the results went. Sorted, so the list does not depend on thread timing.
    written: Arc<Mutex<BTreeSet<PathBuf>>>,
}

impl Session {
    pub fn new(registry: Arc<Registry>, files: FilePolicy) -> Session {
        Session {
            registry,
            files,
            cancel: CancelToken::new(),
            shard: (0, 1),
            progress: None,
            previews: false,
            warm_starts: false,
            limits: Limits::default(),
            depth: 0,
            evaluations: Default::default(),
            written: Default::default(),
        }
    }

    /// The files written so far through this session (nested sessions included), each once.
    pub fn written_files(&self) -> Vec<PathBuf> {
        let written = self.written.lock().unwrap_or_else(|e| e.into_inner());
        written.iter().cloned().collect()
    }

    /// Forgets the files written so far, before an evaluation whose files are to be listed.
    pub fn clear_written_files(&self) {
        self.written
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clear();
    }

    /// How many embedded graphs enclose the graph being evaluated (0: the top level).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The session the nodes of a graph evaluated with `self` see: one level deeper, and a fresh
    /// evaluation count when `self` is the top level.
    pub(crate) fn nested(&self) -> Session {
        let mut inner = self.clone();
        inner.depth += 1;
        if self.depth == 0 {
            inner.evaluations = Default::default();
        }
        inner
    }

    /// Counts one evaluation of an embedded graph; `Err` says which limit it would pass.
    pub(crate) fn admit(&self) -> Result<(), String> {
        if self.depth == 0 {
            return Ok(());
        }
        if self.depth > self.limits.max_nesting {
            return Err(format!(
                "embedded graphs (Loop bodies) are nested {} deep; the limit is {}: flatten the loops",
                self.depth, self.limits.max_nesting
            ));
        }
        let used = self.evaluations.fetch_add(1, Ordering::Relaxed) + 1;
        if used > self.limits.max_evaluations {
            return Err(format!(
                "more than {} evaluations of embedded graphs (Loop bodies, nested ones included) \
                 in one run: sweep fewer values, or split the sweep with --shard I/N",
                self.limits.max_evaluations
            ));
        }
        Ok(())
    }
}

/// What a node sees while it runs: its params, its inputs, which outputs are wanted, and the
/// session (files, cancellation, progress, the registry for embedded graphs).
pub struct EvalContext<'a> {
    pub(crate) node_id: &'a str,
    pub(crate) decl: &'a NodeDecl,
    pub(crate) params: &'a Params,
    pub(crate) inputs: &'a [Vec<Value>],
    pub(crate) wanted: &'a [bool],
    pub(crate) session: &'a Session,
    /// This node's outputs from the evaluator's last run of it, when the session allows warm
    /// starts (by output index).
    pub(crate) previous: Option<&'a [Option<Value>]>,
}

impl<'a> EvalContext<'a> {
    pub fn node_id(&self) -> &str {
        self.node_id
    }

    pub fn params(&self) -> &Params {
        self.params
    }

    pub fn session(&self) -> &Session {
        self.session
    }

    fn input_slot(&self, name: &str) -> Result<&[Value], NodeError> {
        match self.decl.input_index(name) {
            Some(i) => Ok(&self.inputs[i]),
            None => Err(NodeError::input(name, "is not declared by this node type")),
        }
    }

    /// The value on a single-link input, `None` when unlinked.
    pub fn input(&self, name: &str) -> Result<Option<&Value>, NodeError> {
        Ok(self.input_slot(name)?.first())
    }

    /// The value on a required input.
    pub fn required(&self, name: &str) -> Result<&Value, NodeError> {
        self.input(name)?
            .ok_or_else(|| NodeError::input(name, "has no link"))
    }

    /// All values on a many-link input, in link order.
    pub fn inputs(&self, name: &str) -> Result<&[Value], NodeError> {
        self.input_slot(name)
    }

    /// A domain value of type `T` on a required input.
    pub fn data<T: crate::Data>(&self, name: &str) -> Result<&T, NodeError> {
        let v = self.required(name)?;
        v.downcast::<T>().ok_or_else(|| {
            NodeError::input(
                name,
                format!("expected another type, got {}", v.port_type()),
            )
        })
    }

    /// A number on a required input.
    pub fn number(&self, name: &str) -> Result<f64, NodeError> {
        let v = self.required(name)?;
        v.as_number().ok_or_else(|| {
            NodeError::input(name, format!("expected a Number, got {}", v.port_type()))
        })
    }

    /// The value this node gave `output` the last time it computed in this evaluator, if the
    /// session allows warm starts ([`Session::warm_starts`]) and the output was computed then. A
    /// node may start an iterative solve from it; its result must then be the same to the
    /// solver's tolerance as from a cold start.
    pub fn previous_output(&self, output: &str) -> Option<&'a Value> {
        let i = self.decl.output_index(output)?;
        self.previous?.get(i)?.as_ref()
    }

    /// Whether anyone reads this output; skip computing it if not.
    pub fn wants(&self, output: &str) -> bool {
        self.decl
            .output_index(output)
            .is_some_and(|i| self.wanted[i])
    }

    /// Report progress (fraction in [0, 1]).
    pub fn progress(&self, fraction: f32, message: &str) {
        if let Some(p) = &self.session.progress {
            p(&Progress::Working {
                node: self.node_id,
                fraction: fraction.clamp(0.0, 1.0),
                message,
            });
        }
    }

    /// Whether anyone watches intermediate values ([`EvalContext::preview`]): build none if not.
    /// Only the top-level graph's nodes preview (an embedded body's node ids mean nothing to
    /// the viewer).
    pub fn previewing(&self) -> bool {
        // The top-level graph's nodes see depth 1 (`Session::nested`).
        self.session.previews && self.session.depth == 1 && self.session.progress.is_some()
    }

    /// Shows `value` as the current state of output `output` while the node still computes.
    pub fn preview(&self, output: &str, value: &Value) {
        if let (true, Some(p)) = (self.previewing(), &self.session.progress) {
            p(&Progress::Preview {
                node: self.node_id,
                output,
                value,
            });
        }
    }

    /// `Err(Cancelled)` once the evaluation has been cancelled; call it in long loops.
    pub fn check_cancelled(&self) -> Result<(), NodeError> {
        if self.session.cancel.is_cancelled() {
            Err(NodeError::Cancelled)
        } else {
            Ok(())
        }
    }

    /// For a node that evaluates an embedded graph `runs` times (a Loop): refuses, naming
    /// `param`, when that would nest embedded graphs too deep or pass the session's evaluation
    /// limit, before any of the work is done.
    pub fn plan_evaluations(&self, param: &str, runs: u64) -> Result<(), NodeError> {
        let s = self.session;
        if s.depth > s.limits.max_nesting {
            return Err(NodeError::param(
                "body",
                format!(
                    "this node's body would nest embedded graphs {} deep; the limit is {}: \
                     flatten the loops",
                    s.depth, s.limits.max_nesting
                ),
            ));
        }
        let used = s.evaluations.load(Ordering::Relaxed);
        if used.saturating_add(runs) > s.limits.max_evaluations {
            return Err(NodeError::param(
                param,
                format!(
                    "{runs} runs of the body (after {used} already in this run) pass the limit of \
                     {} evaluations of embedded graphs per run: use fewer values, or split the \
                     sweep with --shard I/N",
                    s.limits.max_evaluations
                ),
            ));
        }
        Ok(())
    }

    /// Reads the file named by a path param, confined by the session's file policy. Only a
    /// regular file is read.
    pub fn read_file(&self, param: &str) -> Result<(PathBuf, Vec<u8>), NodeError> {
        let rel = self.params.text(param)?;
        let path = self
            .session
            .files
            .resolve_read(rel)
            .map_err(|e| NodeError::param(param, e))?;
        let bytes = read_regular(&path, self.session.files.max_read_bytes).map_err(|e| {
            NodeError::param(param, format!("cannot read `{}`: {e}", path.display()))
        })?;
        Ok((path, bytes))
    }

    /// Writes a file (atomically) at the path named by a path param, inside the output folder.
    pub fn write_file(&self, param: &str, bytes: &[u8]) -> Result<PathBuf, NodeError> {
        self.write_file_at(param, self.params.text(param)?, bytes)
    }

    /// Writes a file (atomically) at `rel`, inside the output folder; errors name `param`. For
    /// nodes whose path param is optional (JSON null when unset). `rel` must end in one of the
    /// param's declared extensions, and may not be the graph file or a file a node reads.
    pub fn write_file_at(
        &self,
        param: &str,
        rel: &str,
        bytes: &[u8],
    ) -> Result<PathBuf, NodeError> {
        if let Some(ParamKind::Path { extensions, .. }) =
            self.decl.param_decl(param).map(|d| &d.kind)
        {
            if !has_extension(rel, extensions) {
                return Err(NodeError::param(
                    param,
                    format!("`{rel}` does not end in {}", crate::decl::list(extensions)),
                ));
            }
        }
        let path = self
            .session
            .files
            .resolve_write(rel)
            .map_err(|e| NodeError::param(param, e))?;
        write_atomic(&path, bytes).map_err(|e| {
            NodeError::param(param, format!("cannot write `{}`: {e}", path.display()))
        })?;
        let mut written = self
            .session
            .written
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        written.insert(path.clone());
        Ok(path)
    }
}

/// The values a node produced, by output name.
#[derive(Default, Debug)]
pub struct Outputs(pub(crate) Vec<(&'static str, Value)>);

impl Outputs {
    pub fn new() -> Outputs {
        Outputs::default()
    }

    pub fn with(mut self, name: &'static str, value: Value) -> Outputs {
        self.0.push((name, value));
        self
    }

    pub fn set(&mut self, name: &'static str, value: Value) {
        self.0.push((name, value));
    }
}
