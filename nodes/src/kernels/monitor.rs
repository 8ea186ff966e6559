//! How a long kernel reports its progress and learns that it should stop, without knowing the
//! engine: the node adapters pass their evaluation context, tests pass [`Unmonitored`].

use thiserror::Error;

/// The caller asked the kernel to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("cancelled")]
pub struct Cancelled;

/// A listener for a long computation.
pub trait Monitor {
    /// `fraction` (0 to 1) of the work is done; `stage` names what runs now.
    fn progress(&self, _fraction: f32, _stage: &str) {}

    /// Whether the caller wants the computation to stop.
    fn cancelled(&self) -> bool {
        false
    }

    /// `Err(Cancelled)` once the caller wants the computation to stop.
    fn checkpoint(&self) -> Result<(), Cancelled> {
        if self.cancelled() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }
}

/// No listener: the computation runs to its end.
pub struct Unmonitored;

impl Monitor for Unmonitored {}
