//! Small helpers the node adapters share.

use heliform_graph::{EvalContext, NodeError};

use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::monitor::Monitor;
use crate::kernels::site::supports::Supports;

/// The supported vertices of `mesh` as a mask; a support outside the mesh is an error on the
/// `supports` input.
pub fn support_mask(supports: &Supports, mesh: &Mesh) -> Result<Vec<bool>, NodeError> {
    supports.fixed_mask(mesh.vertex_count()).map_err(|v| {
        NodeError::input(
            "supports",
            format!(
                "names vertex {v}, but the mesh has {} vertices: make the supports from this mesh",
                mesh.vertex_count()
            ),
        )
    })
}

/// A list param or input of whole numbers in `lo..=hi` (`hi` below 2^32) as integers; `Err`
/// gives the first value that is not one.
pub fn whole_numbers(values: &[f64], lo: f64, hi: f64) -> Result<Vec<u32>, f64> {
    values
        .iter()
        .map(|&x| {
            if x.fract() == 0.0 && (lo..=hi).contains(&x) {
                Ok(x as u32)
            } else {
                Err(x)
            }
        })
        .collect()
}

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
