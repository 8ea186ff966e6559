//! Analyses that judge a shell: structure, solar radiation, daylight and energy, and the
//! scenes and enclosures they share.

pub mod daylight;
pub mod enclosure;
pub mod energy;
pub mod external;
pub mod fe;
pub mod radiance;
pub mod radiation;
pub mod scene;
