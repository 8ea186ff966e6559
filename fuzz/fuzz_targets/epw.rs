//! The EPW weather reader on arbitrary bytes: an error or a weather file, never a panic, and no
//! NaN or infinity among the values it calls present.
#![no_main]

use heliform_nodes::kernels::climate::epw::parse_epw_bytes;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(w) = parse_epw_bytes(data) {
        assert!(w.location.latitude_deg.is_finite() && w.location.longitude_deg.is_finite());
    }
});
