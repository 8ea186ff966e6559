//! The design loop: the heuristic that turns analysis results into a behaviour weight, the Loop
//! that runs a body graph over alternatives, the body it runs (shared with the editor's re-run of
//! a chosen alternative), the table of those alternatives, and the Optimize node that searches
//! several body params for a Pareto set of body outputs.

pub mod alternatives;
mod heuristic;
mod loop_body;
mod loop_node;
pub mod optimization;
mod optimize;
mod optimize_results;
pub mod parallel_plot;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(heuristic::Heuristic)
        .register(loop_node::Loop)
        .register(optimize::Optimize);
}

pub use heuristic::{score, Scores, Targets, Terms};
pub use loop_body::LoopBody;
