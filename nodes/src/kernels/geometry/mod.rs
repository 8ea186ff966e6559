//! Foundations: triangle/quad meshes, their files, and the ray-casting hierarchy.

pub mod bvh;
pub mod mesh;
pub mod meshio;
