//! Small helpers the node adapters share.

use heliform_graph::{EvalContext, NodeError};

use crate::kernels::monitor::Monitor;

/// A node error as the `(param, message)` pair that `NodeType::validate` returns.
pub fn param_error(e: NodeError, default_param: &str) -> (String, String) {
    match e {
        NodeError::Param { param, message } => (param, message),
        other => (default_param.to_string(), other.to_string()),
    }
}

/// A node's evaluation context is the monitor of the kernel it calls: progress goes to the
/// session's listener, and an edit or a stop cancels the kernel.
impl Monitor for EvalContext<'_> {
    fn progress(&self, fraction: f32, stage: &str) {
        EvalContext::progress(self, fraction, stage);
    }

    fn cancelled(&self) -> bool {
        self.check_cancelled().is_err()
    }
}
