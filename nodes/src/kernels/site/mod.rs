//! What a design starts from: the footprint, its mesh, and the supports.

pub mod footprint;
pub mod supports;
pub mod topology;
