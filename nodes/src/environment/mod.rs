//! Environmental analysis: radiation on and under the shell, daylight factor, annual energy.

mod daylight;
mod energy;
mod radiation;
mod scene_params;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(energy::Energy)
        .register(radiation::Radiation)
        .register(daylight::Daylight);
}
