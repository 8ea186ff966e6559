//! Numerical kernels: plain functions on plain data, testable without the graph.

pub mod epw;
pub mod footprint;
pub mod mesh;
pub mod meshio;
pub mod sun;
pub mod supports;
pub mod time;
pub mod topology;
