//! Numerical kernels: plain functions on plain data, testable without the graph.
//!
//! Foundations first (geometry, climate, sparse), then what a design is made of (site, form), then the
//! analyses that judge it. A kernel uses only folders before its own in that order (tests may
//! build their inputs from any), and never the graph engine.

pub mod analysis;
pub mod climate;
pub mod form;
pub mod geometry;
pub mod monitor;
pub mod optimise;
pub mod site;
pub mod sparse;
#[cfg(test)]
pub(crate) mod test_support;
