//! Parallel coordinates as SVG, for the Loop's alternatives and Optimize's Pareto set: one
//! vertical axis per column, round ticks at three significant digits, labels wrapped to the
//! axes' spacing so that neighbours never overlap, one polyline per drawn row.

use super::alternatives::{significant, significant_digits, xml};

/// One vertical axis: its label (with its unit) and where each drawn row falls on it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotAxis {
    pub label: String,
    /// Per drawn row, 0 at the bottom and 1 at the top.
    pub at: Vec<f64>,
    /// Tick marks: position (0 to 1) and text.
    pub ticks: Vec<(f64, String)>,
}

impl PlotAxis {
    /// A numeric axis from the smallest to the largest finite value (a small band around a
    /// single value), with round ticks.
    pub fn numeric(label: &str, values: &[f64]) -> PlotAxis {
        let (lo, hi) = values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
                (a.0.min(v), a.1.max(v))
            });
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
            (lo - d, lo + d)
        } else {
            (0.0, 1.0)
        };
        PlotAxis {
            label: label.to_string(),
            at: values.iter().map(|v| (v - lo) / (hi - lo)).collect(),
            ticks: ticks((lo, hi))
                .into_iter()
                .map(|(t, text)| ((t - lo) / (hi - lo), text))
                .collect(),
        }
    }

    /// An axis of named values, spaced evenly in sorted order.
    pub fn choice(label: &str, values: &[String]) -> PlotAxis {
        let mut names: Vec<&String> = values.iter().collect();
        names.sort();
        names.dedup();
        let place = |i: usize| {
            if names.len() > 1 {
                i as f64 / (names.len() - 1) as f64
            } else {
                0.5
            }
        };
        PlotAxis {
            label: label.to_string(),
            at: values
                .iter()
                .map(|v| place(names.iter().position(|n| *n == v).unwrap_or(0)))
                .collect(),
            ticks: names
                .iter()
                .enumerate()
                .map(|(i, n)| (place(i), n.to_string()))
                .collect(),
        }
    }
}

/// An axis label: the name, then its unit in brackets (none when `unit` is empty).
pub fn axis_label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// How a row is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineStyle {
    pub colour: &'static str,
    pub width: f64,
}

/// The plot: `lines` gives the rows to draw, in drawing order (the last on top), each an index
/// into the axes' `at`; `legend` names the colours.
pub fn parallel_coordinates(
    axes: &[PlotAxis],
    lines: &[(usize, LineStyle)],
    legend: &[(LineStyle, String)],
) -> String {
    let n = axes.len();
    let spacing = 150.0;
    let (side, top, bottom) = (70.0, 96.0, 56.0);
    let (w, h) = (2.0 * side + spacing * (n.max(2) - 1) as f64, 480.0);
    let ph = h - top - bottom;
    let x = |i: usize| side + spacing * i as f64;
    let y = |t: f64| top + ph - t.clamp(0.0, 1.0) * ph;
    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="11"><rect width="{w}" height="{h}" fill="white"/>"#
    );
    // About 6 px a character at 11 px: a label line never reaches the next axis's.
    let width = ((spacing - 10.0) / 6.0) as usize;
    for (k, a) in axes.iter().enumerate() {
        let xk = x(k);
        svg.push_str(&format!(
            r##"<line x1="{xk:.1}" y1="{top}" x2="{xk:.1}" y2="{:.1}" stroke="#444"/>"##,
            top + ph
        ));
        let label = wrap(&a.label, width);
        let first = top - 14.0 - 13.0 * (label.len() as f64 - 1.0);
        for (i, line) in label.iter().enumerate() {
            svg.push_str(&format!(
                r#"<text x="{xk:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                first + 13.0 * i as f64,
                xml(line)
            ));
        }
        for (t, text) in &a.ticks {
            let yt = y(*t);
            svg.push_str(&format!(
                r##"<line x1="{:.1}" y1="{yt:.1}" x2="{xk:.1}" y2="{yt:.1}" stroke="#444"/><text x="{:.1}" y="{:.1}" text-anchor="end" fill="#444">{}</text>"##,
                xk - 4.0,
                xk - 6.0,
                yt + 4.0,
                xml(text)
            ));
        }
    }
    for &(i, style) in lines {
        let points: Vec<String> = axes
            .iter()
            .enumerate()
            .map(|(k, a)| format!("{:.1},{:.1}", x(k), y(a.at[i])))
            .collect();
        svg.push_str(&format!(
            r#"<polyline fill="none" stroke="{}" stroke-width="{}" points="{}"/>"#,
            style.colour,
            style.width,
            points.join(" ")
        ));
    }
    let mut at = side;
    for (style, text) in legend {
        svg.push_str(&format!(
            r#"<text x="{at}" y="{}" fill="{}">{}</text>"#,
            h - 14.0,
            style.colour,
            xml(text)
        ));
        at += 7.0 * text.chars().count() as f64 + 20.0;
    }
    svg + "</svg>\n"
}

/// About five round ticks inside `(lo, hi)` with their labels: three significant digits, or as
/// many more as the step needs for neighbouring labels to differ (146000 to 148000 by 500).
pub fn ticks(range: (f64, f64)) -> Vec<(f64, String)> {
    let values = tick_values(range);
    let step = match values.as_slice() {
        [a, b, ..] => b - a,
        _ => return values.iter().map(|&t| (t, significant(t))).collect(),
    };
    let largest = values.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    let digits = (largest.log10().floor() - step.log10().floor() + 1.0).max(3.0) as usize;
    values
        .into_iter()
        .map(|t| (t, significant_digits(t, digits)))
        .collect()
}

/// About five round tick values inside `(lo, hi)`.
fn tick_values((lo, hi): (f64, f64)) -> Vec<f64> {
    let raw = (hi - lo) / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step && out.len() < 20 {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

/// `text` in lines of at most `width` characters, broken after `.`, `_`, `/` or a space.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let width = width.max(8);
    let mut lines = vec![String::new()];
    let mut word = String::new();
    let flush = |lines: &mut Vec<String>, word: &mut String| {
        let last = lines.last_mut().expect("one line");
        if !last.is_empty() && last.chars().count() + word.chars().count() > width {
            lines.push(std::mem::take(word));
        } else {
            last.push_str(word);
            word.clear();
        }
    };
    for c in text.chars() {
        word.push(c);
        if matches!(c, '.' | '_' | '/' | ' ') {
            flush(&mut lines, &mut word);
        }
    }
    flush(&mut lines, &mut word);
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_differ_on_a_narrow_range() {
        let labels: Vec<String> = ticks((146_000.0, 148_000.0))
            .into_iter()
            .map(|t| t.1)
            .collect();
        assert_eq!(labels, ["146000", "146500", "147000", "147500", "148000"]);
        let labels: Vec<String> = ticks((0.0, 1.0)).into_iter().map(|t| t.1).collect();
        assert_eq!(labels, ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
    }

    #[test]
    fn ticks_are_round_and_inside() {
        let t = tick_values((0.0, 1.0));
        assert_eq!(t.len(), 6);
        for (v, want) in t.iter().zip([0.0, 0.2, 0.4, 0.6, 0.8, 1.0]) {
            assert!((v - want).abs() < 1e-12, "{t:?}");
        }
        let t = tick_values((-0.03, 0.47));
        assert_eq!(t.first().copied(), Some(0.0));
        assert!(t.iter().all(|v| (-0.03..=0.47).contains(v)));
    }

    #[test]
    fn long_labels_wrap_at_separators() {
        let lines = wrap("energy.annual_heating_and_cooling_kwh", 16);
        assert!(lines.iter().all(|l| l.chars().count() <= 16), "{lines:?}");
        assert_eq!(lines.concat(), "energy.annual_heating_and_cooling_kwh");
    }
}
