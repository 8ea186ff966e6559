//! Form finding: the agents' behaviours and the Relax solver.

mod agents;
mod edge_lift;
mod relax;
mod sun_behaviour;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(sun_behaviour::SunBehaviour::PHOTOPHILIC)
        .register(sun_behaviour::SunBehaviour::PHOTOPHOBIC)
        .register(agents::Agents)
        .register(edge_lift::EdgeLift)
        .register(relax::Relax);
}
