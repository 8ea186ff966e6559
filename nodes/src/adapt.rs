//! Small helpers the node adapters share.

use heliform_graph::NodeError;

/// A node error as the `(param, message)` pair that `NodeType::validate` returns.
pub fn param_error(e: NodeError, default_param: &str) -> (String, String) {
    match e {
        NodeError::Param { param, message } => (param, message),
        other => (default_param.to_string(), other.to_string()),
    }
}
