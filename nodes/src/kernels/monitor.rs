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

/// Units of work (ray casts, say) between two polls in [`par_map_polled`]: tens of milliseconds
/// on one core, so a cancelled computation stops well within 100 ms.
pub const WORK_PER_POLL: usize = 1 << 15;

/// `f(state, i)` for `i` in `0..n`, in parallel, with one `init()` state per rayon job, in
/// blocks of about [`WORK_PER_POLL`] units (`work_per_item` each) with a poll of `monitor`
/// before each block. The values are those of one parallel map, in index order, whatever the
/// blocks and threads (each item's value depends on the item alone).
pub fn par_map_polled<S, R, I, F>(
    n: usize,
    work_per_item: usize,
    monitor: &dyn Monitor,
    init: I,
    f: F,
) -> Result<Vec<R>, Cancelled>
where
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, usize) -> R + Sync + Send,
    R: Send,
{
    use rayon::prelude::*;
    let block = (WORK_PER_POLL / work_per_item.max(1)).max(1);
    let mut out = Vec::with_capacity(n);
    let mut start = 0;
    while start < n {
        monitor.checkpoint()?;
        let end = (start + block).min(n);
        let part: Vec<R> = (start..end)
            .into_par_iter()
            .map_init(&init, |s, i| f(s, i))
            .collect();
        out.extend(part);
        start = end;
    }
    Ok(out)
}
