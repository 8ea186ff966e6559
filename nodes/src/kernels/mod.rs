//! Numerical kernels: plain functions on plain data, testable without the graph.

pub mod bvh;
pub mod daylight;
pub mod enclosure;
pub mod energy;
pub mod epw;
pub mod fe;
pub mod footprint;
pub mod mesh;
pub mod meshio;
pub mod monitor;
pub mod radiation;
pub mod relax;
pub mod scene;
pub mod sky;
pub mod sun;
pub mod supports;
#[cfg(test)]
pub(crate) mod test_support;
pub mod time;
pub mod topology;
