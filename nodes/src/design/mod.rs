//! The design loop: the heuristic that turns analysis results into a behaviour weight.

mod heuristic;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(heuristic::Heuristic);
}

pub use heuristic::{score, Scores, Targets, Terms};
