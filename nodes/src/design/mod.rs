//! The design loop: the heuristic that turns analysis results into a behaviour weight, the Loop
//! that runs a body graph over alternatives, and the table of those alternatives.

pub mod alternatives;
mod heuristic;
mod loop_node;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(heuristic::Heuristic).register(loop_node::Loop);
}

pub use heuristic::{score, Scores, Targets, Terms};
