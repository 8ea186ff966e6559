//! Form finding: the agents' relaxation under gravity, springs and the sun.

pub mod regions;
pub mod relax;
