//! # heliform-graph: the engine
//!
//! A typed dataflow graph with an incremental, demand-driven, parallel evaluator, and the graph
//! file format. It knows nothing about shells: node types come from the node library through a
//! [`Registry`].
//!
//! The types, in the order data flows through them:
//! - [`NodeDecl`]: what a node type declares (ports, params, docs), in one place.
//! - [`NodeType`]: a declaration plus a pure `evaluate` function.
//! - [`Registry`]: the node types a graph may use.
//! - [`PortRef`]: a `node.port` reference.
//! - [`GraphFile`]: a graph file as JSON; canonical when written.
//! - [`Graph`]: a validated, acyclic graph; links are type-checked when made.
//! - [`Evaluator`]: evaluates a graph, caching by content so only what changed recomputes.
//! - [`Value`]: immutable, shared values with their content hash.

// Errors carry the node, port and suggestion the user needs; they occur at load and edit time,
// never in the evaluator's hot loop, so their size does not matter.
#![allow(clippy::result_large_err)]

pub mod choice;
pub mod decl;
pub mod error;
pub mod eval;
pub mod file;
pub mod files;
pub mod graph;
pub mod json;
pub mod node;
pub mod port;
pub mod sweep;
pub mod value;

pub use choice::Choice;
pub use decl::{InputDecl, NodeDecl, OutputDecl, ParamDecl, ParamKind};
pub use error::{FileError, GraphError, NodeError};
pub use eval::{Evaluation, Evaluator, NodeOutcome, NodeView, Request, Status};
pub use file::{GraphFile, NodeEntry, FORMAT_VERSION};
pub use files::{append_regular, has_extension, read_regular, write_atomic, FilePolicy};
pub use graph::{Graph, NodeId, NodeInstance};
pub use json::canonical_json;
pub use node::{
    CancelToken, EvalContext, Limits, NodeKind, NodeType, Outputs, Params, Progress, ProgressFn,
    Registry, Session,
};
pub use port::PortRef;
pub use value::{ContentHash, Data, PortType, Value};
/// The hasher domain values feed in [`Data::hash_content`].
pub use xxhash_rust::xxh3::Xxh3 as Hasher;
