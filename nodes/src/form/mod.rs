//! Form finding: the agents' behaviours and the Relax solver.

mod relax;
mod sun_behaviour;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(sun_behaviour::SunBehaviour::PHOTOPHILIC)
        .register(sun_behaviour::SunBehaviour::PHOTOPHOBIC)
        .register(relax::Relax);
}
