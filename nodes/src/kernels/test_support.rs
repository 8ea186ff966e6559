//! Shapes and data the kernels' tests share.

use crate::kernels::climate::epw::{parse_epw, Weather};
use crate::kernels::geometry::mesh::Mesh;

/// The shipped weather year (examples/weather, its clock UTC).
pub fn shipped_weather() -> Weather {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/weather/tmy_45.000_8.000_2005_2023.epw"
    );
    parse_epw(&std::fs::read_to_string(path).expect("the shipped weather file")).unwrap()
}

/// A 20 x 20 m roof at 4 m standing on its four corners (5 x 5 vertices, quads counter-clockwise
/// seen from above).
pub fn tent() -> Mesh {
    let vertices = (0..25)
        .map(|k| {
            let (i, j) = (k % 5, k / 5);
            let corner = (i == 0 || i == 4) && (j == 0 || j == 4);
            [
                5.0 * i as f64,
                5.0 * j as f64,
                if corner { 0.0 } else { 4.0 },
            ]
        })
        .collect();
    let faces: Vec<Vec<u32>> = (0..16)
        .map(|k| {
            let a = 5 * (k / 4) + k % 4;
            vec![a, a + 1, a + 6, a + 5]
        })
        .collect();
    Mesh::new(vertices, &faces).unwrap()
}

/// Uniform numbers in [0, 1) from Knuth's 64-bit linear congruential generator seeded with `seed`:
/// the same sequence on every machine.
pub fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64) / ((1u64 << 53) as f64)
    }
}
