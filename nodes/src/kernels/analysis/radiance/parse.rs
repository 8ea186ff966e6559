//! Reading what Radiance wrote: `rtrace -h` and `rcontrib -h -fa` text (RGB triples per line)
//! and `gendaymtx -h -of` floats. The scenes and skies are grey, so the three channels agree
//! and their mean is the value.

use super::RadianceError;

/// Per line of `text`, the means of its RGB triples; `lines` lines of `values` triples each.
pub fn triples(
    text: &str,
    lines: usize,
    values: usize,
    what: &str,
) -> Result<Vec<Vec<f64>>, RadianceError> {
    let rows: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    if rows.len() != lines {
        return Err(RadianceError::Parse(format!(
            "{what}: {} lines for {lines} points",
            rows.len()
        )));
    }
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            let x: Vec<f64> = row
                .split_whitespace()
                .map(|v| v.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| RadianceError::Parse(format!("{what}, line {}: {e}", i + 1)))?;
            if x.len() != 3 * values || !x.iter().all(|v| v.is_finite()) {
                return Err(RadianceError::Parse(format!(
                    "{what}, line {}: {} numbers, expected {} finite",
                    i + 1,
                    x.len(),
                    3 * values
                )));
            }
            Ok(x.chunks(3).map(|c| (c[0] + c[1] + c[2]) / 3.0).collect())
        })
        .collect()
}

/// The sky matrix `gendaymtx -h -of` wrote: `patches` rows (the ground first, then the sky
/// patches as `rcontrib`'s `rbin` numbers them) of `hours` RGB float32 radiances each,
/// row-major; returned as the channel means, row-major.
pub fn sky_matrix(bytes: &[u8], patches: usize, hours: usize) -> Result<Vec<f64>, RadianceError> {
    let n = patches * hours;
    if bytes.len() != 12 * n {
        return Err(RadianceError::Parse(format!(
            "gendaymtx wrote {} bytes, expected {} for {patches} patches x {hours} hours",
            bytes.len(),
            12 * n
        )));
    }
    let f = |k: usize| f32::from_ne_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    let out: Vec<f64> = (0..n)
        .map(|i| (f(12 * i) as f64 + f(12 * i + 4) as f64 + f(12 * i + 8) as f64) / 3.0)
        .collect();
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        return Err(RadianceError::Parse(format!(
            "gendaymtx wrote a non-finite radiance at patch {}, hour {}",
            i / hours,
            i % hours + 1
        )));
    }
    Ok(out)
}
