//! Structural analysis: the shell finite-element node.

mod fe_analysis;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(fe_analysis::FeAnalysis);
}
