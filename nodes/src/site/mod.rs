//! Site and sun: everything a shell design starts from.

mod footprint;
mod mesh_export;
mod mesh_import;
mod sun_filter;
mod sun_path;
mod supports;
mod topology;
mod weather;

use heliform_graph::Registry;

pub fn register(r: &mut Registry) {
    r.register(footprint::Footprint)
        .register(topology::Topology)
        .register(supports::Supports)
        .register(mesh_import::MeshImport)
        .register(mesh_export::MeshExport)
        .register(weather::Weather)
        .register(sun_path::SunPath)
        .register(sun_filter::SunFilter);
}

/// The default bound on generated and imported meshes.
pub const DEFAULT_MAX_VERTICES: i64 = 4_000_000;
