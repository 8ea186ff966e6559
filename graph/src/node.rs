//! The node-type trait and what a node sees while it runs.
//!
//! Declaration ([`NodeType::declare`]) and execution ([`NodeType::evaluate`]) are separate, as in
//! Grasshopper's `RegisterInputParams` / `SolveInstance`.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde_json::Value as Json;

use crate::decl::NodeDecl;
use crate::error::NodeError;
use crate::registry::Registry;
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
}

pub type ProgressFn = dyn Fn(&Progress) + Send + Sync;

/// Where nodes may read and write files. Graph files are shared between people, so a path in a
/// graph is confined to the graph's folder (reads) and the output folder (writes) unless the user
/// allowed it explicitly (on the command line).
#[derive(Clone, Debug)]
pub struct FilePolicy {
    /// The graph file's folder: relative input paths resolve here.
    pub graph_dir: PathBuf,
    /// Where outputs go (`--out`, else the graph's folder).
    pub out_dir: PathBuf,
    /// Extra paths (files or folders) the user allowed outside those two.
    pub allowed: Vec<PathBuf>,
    /// The largest file a node may read, bytes.
    pub max_read_bytes: u64,
}

impl FilePolicy {
    pub fn new(graph_dir: impl Into<PathBuf>) -> FilePolicy {
        let graph_dir = graph_dir.into();
        FilePolicy {
            out_dir: graph_dir.clone(),
            graph_dir,
            allowed: vec![],
            max_read_bytes: 512 << 20,
        }
    }

    fn allowed_by_user(&self, path: &Path) -> bool {
        self.allowed.iter().any(|a| path.starts_with(normalize(a)))
    }

    /// Size and modification time of a file a node reads (zeros when it cannot be resolved or
    /// read: the node then fails with the reason when it runs), for the cache key.
    pub fn stamp(&self, path: &str) -> [u8; 24] {
        let mut out = [0u8; 24];
        let meta = self
            .resolve_read(path)
            .ok()
            .and_then(|p| std::fs::metadata(p).ok());
        if let Some(m) = meta {
            out[..8].copy_from_slice(&m.len().to_le_bytes());
            let modified = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            out[8..].copy_from_slice(&modified.to_le_bytes()[..16]);
        }
        out
    }

    /// Resolves a path read by a node; refuses one that leaves the graph's folder.
    pub fn resolve_read(&self, path: &str) -> Result<PathBuf, String> {
        let full = normalize(&self.graph_dir.join(path));
        let inside = full.starts_with(normalize(&self.graph_dir));
        if !(inside || self.allowed_by_user(&full)) {
            return Err(format!(
                "`{path}` is outside the graph's folder `{}`; move the file next to the graph, \
                 or allow it on the command line (--allow-path)",
                self.graph_dir.display()
            ));
        }
        // Symlinks could still lead out; compare the real paths when the file exists.
        if let (Ok(real), Ok(base)) = (full.canonicalize(), self.graph_dir.canonicalize()) {
            if !real.starts_with(&base)
                && !self.allowed_by_user(&real)
                && !self.allowed_by_user(&full)
            {
                return Err(format!(
                    "`{path}` is a link to `{}`, outside the graph's folder",
                    real.display()
                ));
            }
        }
        Ok(full)
    }

    /// Resolves a path written by a node; refuses one that leaves the output folder.
    pub fn resolve_write(&self, path: &str) -> Result<PathBuf, String> {
        let full = normalize(&self.out_dir.join(path));
        if self.allowed_by_user(&full) {
            return Ok(full);
        }
        let outside = || {
            format!(
                "`{path}` is outside the output folder `{}`; use a relative path, or allow it on \
                 the command line (--allow-path)",
                self.out_dir.display()
            )
        };
        if !full.starts_with(normalize(&self.out_dir)) {
            return Err(outside());
        }
        // A symbolic link inside the output folder could still lead out: compare the real path of
        // the deepest part that exists.
        let existing = full.ancestors().find(|a| a.exists());
        if let (Some(existing), Ok(base)) = (existing, self.out_dir.canonicalize()) {
            let real = existing
                .canonicalize()
                .map_err(|e| format!("`{path}`: {e}"))?;
            if !real.starts_with(&base) && !self.allowed_by_user(&real) {
                return Err(format!(
                    "`{path}` goes through a link to `{}`, outside the output folder",
                    real.display()
                ));
            }
        }
        Ok(full)
    }
}

/// Lexical normalisation: resolves `.` and `..` without touching the file system.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Writes a file atomically: a temporary file in the same folder, flushed, then renamed over the
/// target. A failure at any point leaves the old file as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The shared settings of one evaluation.
#[derive(Clone)]
pub struct Session {
    pub registry: Arc<Registry>,
    pub files: FilePolicy,
    pub cancel: CancelToken,
    pub progress: Option<Arc<ProgressFn>>,
    /// `(i, n)`: a node that evaluates many independent alternatives (a design sweep) evaluates
    /// only those whose index is `i` modulo `n`, so a batch of machines can share the work.
    pub shard: (usize, usize),
}

impl Session {
    pub fn new(registry: Arc<Registry>, files: FilePolicy) -> Session {
        Session {
            registry,
            files,
            cancel: CancelToken::new(),
            shard: (0, 1),
            progress: None,
        }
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

    /// `Err(Cancelled)` once the evaluation has been cancelled; call it in long loops.
    pub fn check_cancelled(&self) -> Result<(), NodeError> {
        if self.session.cancel.is_cancelled() {
            Err(NodeError::Cancelled)
        } else {
            Ok(())
        }
    }

    /// Reads the file named by a path param, confined by the session's file policy.
    pub fn read_file(&self, param: &str) -> Result<(PathBuf, Vec<u8>), NodeError> {
        let rel = self.params.text(param)?;
        let path = self
            .session
            .files
            .resolve_read(rel)
            .map_err(|e| NodeError::param(param, e))?;
        let meta = std::fs::metadata(&path).map_err(|e| {
            NodeError::param(param, format!("cannot read `{}`: {e}", path.display()))
        })?;
        let limit = self.session.files.max_read_bytes;
        if meta.len() > limit {
            return Err(NodeError::param(
                param,
                format!(
                    "`{}` is {} bytes; the limit is {limit}",
                    path.display(),
                    meta.len()
                ),
            ));
        }
        let bytes = std::fs::read(&path).map_err(|e| {
            NodeError::param(param, format!("cannot read `{}`: {e}", path.display()))
        })?;
        Ok((path, bytes))
    }

    /// Writes a file (atomically) at the path named by a path param, inside the output folder.
    pub fn write_file(&self, param: &str, bytes: &[u8]) -> Result<PathBuf, NodeError> {
        self.write_file_at(param, self.params.text(param)?, bytes)
    }

    /// Writes a file (atomically) at `rel`, inside the output folder; errors name `param`. For
    /// nodes whose path param is optional (JSON null when unset).
    pub fn write_file_at(
        &self,
        param: &str,
        rel: &str,
        bytes: &[u8],
    ) -> Result<PathBuf, NodeError> {
        let path = self
            .session
            .files
            .resolve_write(rel)
            .map_err(|e| NodeError::param(param, e))?;
        write_atomic(&path, bytes).map_err(|e| {
            NodeError::param(param, format!("cannot write `{}`: {e}", path.display()))
        })?;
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
