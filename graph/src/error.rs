//! Typed errors. Each names the node, the param or port, and says what would fix it.

use std::path::PathBuf;

use thiserror::Error;

use crate::value::PortType;

/// An error in a graph: its file, its structure, a node's params or links.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GraphError {
    #[error("cannot read `{path}`: {message}")]
    Io { path: PathBuf, message: String },
    #[error("not valid JSON: {0}")]
    Syntax(String),
    #[error("{0}")]
    Format(String),
    #[error("written by a newer Heliform (format version {found}; this build reads up to {supported}): update Heliform to open it")]
    NewerVersion { found: u64, supported: u64 },
    #[error("format version {found} is not known (versions start at 1)")]
    UnknownVersion { found: u64 },
    #[error("node id `{id}` is invalid: ids start with a lowercase letter and use only a-z, 0-9 and _ (e.g. `{suggestion}`)")]
    InvalidNodeId { id: String, suggestion: String },
    #[error("node `{node}` already exists")]
    DuplicateNode { node: String },
    #[error("node `{node}`: {message}")]
    NodeField { node: String, message: String },
    #[error("node `{node}`: unknown node type `{type_name}`{}", hint(.suggestion))]
    UnknownNodeType {
        node: String,
        type_name: String,
        suggestion: Option<String>,
    },
    #[error("node `{node}` ({type_name}): unknown param `{param}`{}", hint(.suggestion))]
    UnknownParam {
        node: String,
        type_name: String,
        param: String,
        suggestion: Option<String>,
    },
    #[error("node `{node}`, param `{param}`: {message}")]
    InvalidParam {
        node: String,
        param: String,
        message: String,
    },
    #[error(
        "node `{node}`, param `{param}` is required and has no default: add it under `params`"
    )]
    MissingParam { node: String, param: String },
    #[error("`{text}` is not a port: write `node.port`, e.g. `a.value`")]
    BadPortRef { text: String },
    #[error("link `{link}`: there is no node `{node}`{}", hint(.suggestion))]
    UnknownNode {
        link: String,
        node: String,
        suggestion: Option<String>,
    },
    #[error("link `{link}`: node `{node}` ({type_name}) has no {direction} `{port}`; its {direction}s are {available}")]
    UnknownPort {
        link: String,
        node: String,
        type_name: String,
        port: String,
        direction: &'static str,
        available: String,
    },
    #[error("link `{link}`: param `{param}` of node `{node}` cannot be driven by a link: only number, integer, bool and choice params can; set it under `params`")]
    ParamNotLinkable {
        link: String,
        node: String,
        param: String,
    },
    #[error("node `{node}`, param `{param}` is driven by the link from `{from}`: set that instead, or remove the link")]
    ParamLinked {
        node: String,
        param: String,
        from: String,
    },
    #[error("cannot link `{from}` ({from_type}) to `{to}` ({to_type})")]
    TypeMismatch {
        from: String,
        from_type: PortType,
        to: String,
        to_type: PortType,
    },
    #[error(
        "input `{to}` already has a link (from `{existing}`); it takes one link: remove the other"
    )]
    InputTaken { to: String, existing: String },
    #[error("link `{from}` -> `{to}` appears twice")]
    DuplicateLink { from: String, to: String },
    #[error("cycle: {}", .path.join(" -> "))]
    Cycle { path: Vec<String> },
    #[error("node `{node}` ({type_name}): input `{input}` needs a link")]
    MissingInput {
        node: String,
        type_name: String,
        input: String,
    },
    #[error("graph too large: more than {limit} {what}")]
    TooMany { what: &'static str, limit: usize },
    #[error("graph too large: {what} is {found}, the limit is {limit}")]
    TooLarge {
        what: &'static str,
        found: usize,
        limit: usize,
    },
}

pub(crate) fn hint(suggestion: &Option<String>) -> String {
    match suggestion {
        Some(s) => format!("; did you mean `{s}`?"),
        None => String::new(),
    }
}

/// A [`GraphError`] with the file it came from.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{}: {error}", .path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub error: GraphError,
}

/// Why a node's evaluation failed. The evaluator adds the node id.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum NodeError {
    #[error("param `{param}`: {message}")]
    Param { param: String, message: String },
    #[error("input `{input}`: {message}")]
    Input { input: String, message: String },
    #[error("{0}")]
    Failed(String),
    #[error("cancelled")]
    Cancelled,
}

impl NodeError {
    pub fn param(param: impl Into<String>, message: impl ToString) -> NodeError {
        NodeError::Param {
            param: param.into(),
            message: message.to_string(),
        }
    }

    pub fn input(input: impl Into<String>, message: impl ToString) -> NodeError {
        NodeError::Input {
            input: input.into(),
            message: message.to_string(),
        }
    }

    pub fn failed(message: impl ToString) -> NodeError {
        NodeError::Failed(message.to_string())
    }
}

/// The candidate closest to `name` by edit distance, if it is close enough to be a typo.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    let lower = name.to_ascii_lowercase();
    candidates
        .into_iter()
        .map(|c| {
            (
                strsim::damerau_levenshtein(&lower, &c.to_ascii_lowercase()),
                c,
            )
        })
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c.to_string())
}
