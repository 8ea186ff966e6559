//! Foundations: civil time, weather files, the sun's position and the sky's radiance.

pub mod epw;
pub mod sky;
pub mod sun;
pub mod time;
