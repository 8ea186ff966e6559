//! Environmental analysis: energy (and, next, radiation and daylight).

mod energy;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(energy::Energy);
}
