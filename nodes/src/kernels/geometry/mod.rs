//! Foundations: triangle/quad meshes, their files and quality, and the ray-casting hierarchy.

pub mod buckets;
pub mod bvh;
pub mod mesh;
pub mod meshio;
pub mod quality;
