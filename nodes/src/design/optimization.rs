//! The table of an optimisation: every evaluated point (its variables, objectives, constraints,
//! whether it is feasible and on the Pareto set), the convergence history, and its reports: CSV
//! in Design Explorer's convention (`in:` and `out:` column prefixes), JSON, and the SVG scatter
//! of two objectives with the front.

use serde::{Deserialize, Serialize};
use serde_json::Value as Json;

use super::alternatives::{percent_change, significant_digits, xml};
use super::parallel_plot::{parallel_coordinates, ticks, wrap, LineStyle, PlotAxis};

/// Whether an objective is minimised or maximised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sense {
    Minimise,
    Maximise,
}

/// One evaluated point, in the body's own units (maximised objectives are not negated).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    pub index: usize,
    pub generation: usize,
    /// The variables' values as the body params received them.
    pub variables: Vec<Json>,
    pub objectives: Vec<f64>,
    /// Each constraint's body output (a Bool as 1 or 0).
    pub constraints: Vec<f64>,
    pub feasible: bool,
    pub pareto: bool,
}

/// After each generation: the best feasible value of each objective so far and the hypervolume.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    pub generation: usize,
    pub evaluations: usize,
    pub best: Vec<Option<f64>>,
    pub hypervolume: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimizationTable {
    /// Labels: the body params (`node.param`), outputs (`node.port`), each with its unit if given.
    pub variables: Vec<String>,
    pub objectives: Vec<String>,
    pub senses: Vec<Sense>,
    pub constraints: Vec<String>,
    /// The body as given (its own param values), evaluated before the search.
    pub baseline: Row,
    pub rows: Vec<Row>,
    /// The hypervolume's reference point (in the minimised sense: maximised objectives negated).
    pub reference: Vec<f64>,
    pub history: Vec<HistoryRow>,
}

impl OptimizationTable {
    pub fn to_json(&self) -> Json {
        serde_json::to_value(self).expect("a table is plain JSON")
    }

    /// The best feasible run under objective `k` (the first of equal ones), if any is feasible.
    pub fn best(&self, k: usize) -> Option<&Row> {
        let sense = self.senses.get(k)?;
        let value = |r: &Row| match sense {
            Sense::Minimise => r.objectives[k],
            Sense::Maximise => -r.objectives[k],
        };
        self.rows
            .iter()
            .filter(|r| r.feasible)
            .min_by(|a, b| value(a).total_cmp(&value(b)))
    }

    /// For the end of a run: how many runs were feasible and in the Pareto set, then per
    /// objective its best feasible value, the change from the baseline in percent, and the
    /// variables that gave it.
    pub fn summary(&self) -> String {
        let feasible = self.rows.iter().filter(|r| r.feasible).count();
        let pareto = self.rows.iter().filter(|r| r.pareto).count();
        let four = |x: f64| significant_digits(x, 4);
        let mut out = format!(
            "{} runs, {feasible} feasible, {pareto} in the Pareto set",
            self.rows.len()
        );
        if let Some(h) = self.history.last() {
            out.push_str(&format!("; hypervolume {}", four(h.hypervolume)));
        }
        for (k, objective) in self.objectives.iter().enumerate() {
            let sense = match self.senses[k] {
                Sense::Minimise => "min",
                Sense::Maximise => "max",
            };
            let Some(best) = self.best(k) else {
                out.push_str(&format!("\nbest {objective} ({sense}): no feasible run"));
                continue;
            };
            let (x, b) = (best.objectives[k], self.baseline.objectives[k]);
            let change = percent_change(x, b);
            let at: Vec<String> = self
                .variables
                .iter()
                .zip(&best.variables)
                .map(|(name, v)| {
                    let v = match (v.as_f64(), v.as_str()) {
                        (Some(x), _) => four(x),
                        (None, Some(text)) => text.to_string(),
                        (None, None) => v.to_string(),
                    };
                    format!("{name} = {v}")
                })
                .collect();
            out.push_str(&format!(
                "\nbest {objective} ({sense}): {} (baseline {}{change}), run {}: {}",
                four(x),
                four(b),
                best.index,
                at.join(", ")
            ));
        }
        out
    }

    /// One row per evaluation, the baseline first (marked `in:baseline` 1): variables as `in:`,
    /// objectives, constraints, feasibility and Pareto membership as `out:` columns.
    pub fn to_csv(&self) -> String {
        let mut head: Vec<String> = vec!["in:baseline".into()];
        head.extend(self.variables.iter().map(|v| format!("in:{v}")));
        head.extend(self.objectives.iter().map(|v| format!("out:{v}")));
        head.extend(self.constraints.iter().map(|v| format!("out:{v}")));
        head.push("out:feasible".into());
        head.push("out:pareto".into());
        let mut out = head.iter().map(|h| cell(h)).collect::<Vec<_>>().join(",") + "\n";
        let rows =
            std::iter::once((true, &self.baseline)).chain(self.rows.iter().map(|r| (false, r)));
        for (baseline, r) in rows {
            let mut cells = vec![(baseline as u8).to_string()];
            cells.extend(r.variables.iter().map(|v| match v {
                Json::String(s) => cell(s),
                v => v.to_string(),
            }));
            cells.extend(
                r.objectives
                    .iter()
                    .chain(&r.constraints)
                    .map(|v| format!("{v}")),
            );
            cells.push((r.feasible as u8).to_string());
            cells.push((r.pareto as u8).to_string());
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }

    /// The first two objectives against each other: every evaluation (infeasible ones hollow),
    /// the Pareto set joined as the front, and the baseline. Ticks at three significant digits,
    /// the axis labels (with units) wrapped to fit.
    pub fn scatter_svg(&self) -> String {
        let (w, h) = (720.0, 520.0);
        let (left, right, top, bottom) = (96.0, 24.0, 24.0, 84.0);
        let mut svg = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12"><rect width="{w}" height="{h}" fill="white"/>"#
        );
        if self.objectives.len() < 2 {
            svg.push_str(&format!(
                r#"<text x="{left}" y="{}">one objective: no scatter to draw</text></svg>"#,
                h / 2.0
            ));
            return svg + "\n";
        }
        let all: Vec<&Row> = std::iter::once(&self.baseline).chain(&self.rows).collect();
        let range = |k: usize| {
            let (lo, hi) = all
                .iter()
                .map(|r| r.objectives[k])
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
                    (a.0.min(v), a.1.max(v))
                });
            if hi > lo {
                let pad = 0.05 * (hi - lo);
                (lo - pad, hi + pad)
            } else {
                (lo - 1.0, hi + 1.0)
            }
        };
        let (xr, yr) = (range(0), range(1));
        let (pw, ph) = (w - left - right, h - top - bottom);
        let px = |v: f64| left + (v - xr.0) / (xr.1 - xr.0) * pw;
        let py = |v: f64| top + ph - (v - yr.0) / (yr.1 - yr.0) * ph;
        svg.push_str(&format!(
            r##"<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="#888"/>"##
        ));
        for (t, label) in ticks(xr) {
            let x = px(t);
            svg.push_str(&format!(
                r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#888"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
                top + ph,
                top + ph + 5.0,
                top + ph + 18.0,
                label
            ));
        }
        for (t, label) in ticks(yr) {
            let y = py(t);
            svg.push_str(&format!(
                r##"<line x1="{:.1}" y1="{y:.1}" x2="{left}" y2="{y:.1}" stroke="#888"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
                left - 5.0,
                left - 8.0,
                y + 4.0,
                label
            ));
        }
        // Labels wrapped at about 7 px a character: the x label under the ticks, the y label
        // turned along the axis left of them.
        for (k, line) in wrap(&self.objectives[0], (pw / 7.0) as usize)
            .iter()
            .enumerate()
        {
            svg.push_str(&format!(
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                left + pw / 2.0,
                top + ph + 38.0 + 15.0 * k as f64,
                xml(line)
            ));
        }
        let ylines = wrap(&self.objectives[1], (ph / 7.0) as usize);
        for (k, line) in ylines.iter().enumerate() {
            let x = 18.0 + 15.0 * k as f64;
            let y = top + ph / 2.0;
            svg.push_str(&format!(
                r#"<text x="{x:.1}" y="{y:.1}" text-anchor="middle" transform="rotate(-90 {x:.1} {y:.1})">{}</text>"#,
                xml(line)
            ));
        }
        for r in &self.rows {
            let (x, y) = (px(r.objectives[0]), py(r.objectives[1]));
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            let fill = if r.feasible { "#9aa5b1" } else { "none" };
            svg.push_str(&format!(
                r##"<circle cx="{x:.1}" cy="{y:.1}" r="3" fill="{fill}" stroke="#9aa5b1"/>"##
            ));
        }
        let mut front: Vec<&Row> = self.rows.iter().filter(|r| r.pareto).collect();
        front.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
        let points: Vec<String> = front
            .iter()
            .map(|r| format!("{:.1},{:.1}", px(r.objectives[0]), py(r.objectives[1])))
            .collect();
        svg.push_str(&format!(
            r##"<polyline points="{}" fill="none" stroke="#d62728" stroke-width="1.5"/>"##,
            points.join(" ")
        ));
        for p in &points {
            let (x, y) = p.split_once(',').unwrap_or(("0", "0"));
            svg.push_str(&format!(
                r##"<circle cx="{x}" cy="{y}" r="4" fill="#d62728"/>"##
            ));
        }
        let b = &self.baseline;
        svg.push_str(&format!(
            r##"<rect x="{:.1}" y="{:.1}" width="9" height="9" fill="#1f5fbf"/>"##,
            px(b.objectives[0]) - 4.5,
            py(b.objectives[1]) - 4.5
        ));
        svg.push_str(&format!(
            r##"<text x="{left}" y="{}" fill="#1f5fbf">■ baseline</text><text x="{}" y="{}" fill="#d62728">● Pareto set</text><text x="{}" y="{}" fill="#6b7682">● feasible ○ infeasible evaluations</text></svg>"##,
            h - 8.0,
            left + 100.0,
            h - 8.0,
            left + 210.0,
            h - 8.0
        ));
        svg + "\n"
    }
}

impl OptimizationTable {
    /// The Pareto set in parallel coordinates: one vertical axis per variable, then per
    /// objective, each from its smallest to its largest value over the Pareto set and the
    /// baseline; the Pareto set in red, the baseline in blue. A choice variable's axis spaces its
    /// values (sorted) evenly; numeric axes carry round ticks at three significant digits. Labels
    /// (with units) wrap to the spacing of the axes, so neighbours never overlap.
    pub fn parallel_coordinates_svg(&self) -> String {
        let pareto: Vec<&Row> = self.rows.iter().filter(|r| r.pareto).collect();
        let drawn: Vec<&Row> = std::iter::once(&self.baseline)
            .chain(pareto.iter().copied())
            .collect();
        let mut axes: Vec<PlotAxis> = Vec::new();
        for (k, label) in self.variables.iter().enumerate() {
            let values: Vec<&Json> = drawn.iter().map(|r| &r.variables[k]).collect();
            match values
                .iter()
                .map(|v| v.as_f64())
                .collect::<Option<Vec<_>>>()
            {
                Some(numbers) => axes.push(PlotAxis::numeric(label, &numbers)),
                None => {
                    let names: Vec<String> = values
                        .iter()
                        .map(|v| match v {
                            Json::String(s) => s.clone(),
                            v => v.to_string(),
                        })
                        .collect();
                    axes.push(PlotAxis::choice(label, &names));
                }
            }
        }
        for (k, label) in self.objectives.iter().enumerate() {
            let values: Vec<f64> = drawn.iter().map(|r| r.objectives[k]).collect();
            axes.push(PlotAxis::numeric(label, &values));
        }
        let (baseline, front) = (
            LineStyle {
                colour: "#1f5fbf",
                width: 3.0,
            },
            LineStyle {
                colour: "#d62728",
                width: 1.5,
            },
        );
        // The Pareto set first, the baseline on top.
        let lines: Vec<(usize, LineStyle)> = (1..drawn.len())
            .map(|i| (i, front))
            .chain([(0, baseline)])
            .collect();
        parallel_coordinates(
            &axes,
            &lines,
            &[
                (baseline, "baseline".to_string()),
                (front, format!("Pareto set ({} points)", pareto.len())),
            ],
        )
    }
}

fn cell(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    fn row(index: usize, x: f64, objectives: [f64; 2], feasible: bool, pareto: bool) -> Row {
        Row {
            index,
            generation: index / 2,
            variables: vec![json!(x), json!("reinhart")],
            objectives: objectives.to_vec(),
            constraints: vec![0.01],
            feasible,
            pareto,
        }
    }

    /// Rise and sky as variables; energy (minimised) and light (maximised) as objectives; the
    /// baseline at rise 3 m with 10 kWh and 5 kWh/m2.
    fn table(rows: Vec<Row>, constraints: &[&str]) -> OptimizationTable {
        OptimizationTable {
            variables: vec!["rise.value (m)".into(), "sky.sky".into()],
            objectives: vec![
                "energy.annual_kwh (kWh)".into(),
                "radiation.under (kWh/m2)".into(),
            ],
            senses: vec![Sense::Minimise, Sense::Maximise],
            constraints: constraints.iter().map(|c| c.to_string()).collect(),
            baseline: row(0, 3.0, [10.0, 5.0], true, false),
            rows,
            reference: vec![22.0, -0.4],
            history: vec![],
        }
    }

    #[test]
    fn csv_in_design_explorers_convention_and_the_scatter() {
        let t = table(
            vec![
                row(1, 2.0, [8.0, 4.0], true, true),
                row(2, 4.0, [12.0, 7.0], true, true),
                row(3, 5.0, [20.0, 1.0], false, false),
            ],
            &["fe.max_displacement_m (m)"],
        );
        let csv = t.to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "in:baseline,in:rise.value (m),in:sky.sky,out:energy.annual_kwh (kWh),\
             out:radiation.under (kWh/m2),out:fe.max_displacement_m (m),out:feasible,out:pareto"
        );
        assert_eq!(lines[1], "1,3.0,reinhart,10,5,0.01,1,0");
        assert_eq!(lines[4], "0,5.0,reinhart,20,1,0.01,0,0");
        let svg = t.scatter_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        // Two front points, the front line, the axis labels with their units.
        assert_eq!(svg.matches(r##"r="4" fill="#d62728""##).count(), 2);
        assert!(svg.contains("energy.annual_kwh (kWh)") && svg.contains("kWh/m2"));
    }

    #[test]
    fn summary_gives_each_objectives_best_feasible_run_against_the_baseline() {
        let t = table(
            vec![
                row(1, 2.0, [8.0, 4.0], true, true),
                row(2, 4.0, [12.0, 7.0], true, true),
                // Infeasible: its 7 kWh and 9 kWh/m2 are not the best of anything.
                row(3, 5.0, [7.0, 9.0], false, false),
            ],
            &[],
        );
        // Energy: run 1's 8 against 10 is -20 %; light: run 2's 7 against 5 is +40 %.
        assert_eq!(
            t.summary(),
            "3 runs, 2 feasible, 2 in the Pareto set\n\
             best energy.annual_kwh (kWh) (min): 8 (baseline 10, -20.0 %), run 1: rise.value (m) = 2, sky.sky = reinhart\n\
             best radiation.under (kWh/m2) (max): 7 (baseline 5, +40.0 %), run 2: rise.value (m) = 4, sky.sky = reinhart"
        );
    }

    #[test]
    fn parallel_coordinates_of_the_pareto_set() {
        let mut t = table(
            vec![
                row(1, 2.0, [8.0, 4.0], true, true),
                row(2, 4.0, [12.0, 7.0], true, true),
                row(3, 5.0, [20.0, 1.0], false, false),
            ],
            &[],
        );
        t.reference = vec![];
        t.rows[1].variables[1] = json!("tregenza");
        let svg = t.parallel_coordinates_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        // The baseline and the two Pareto points, each a line across the four axes; the
        // infeasible point is not drawn.
        assert_eq!(svg.matches("<polyline").count(), 3);
        assert_eq!(svg.matches(r##"stroke="#d62728""##).count(), 2);
        // The rise axis spans 2 to 4 m (the drawn rows): ticks 2, 2.5, .., 4; the choice axis
        // names its values; labels keep their units.
        for tick in [">2<", ">2.5<", ">4<", ">reinhart<", ">tregenza<", "kWh/"] {
            assert!(svg.contains(tick), "{tick} in {svg}");
        }
        // The rise of the Pareto point at 4 m is at the top of its axis (y = 96), the one at
        // 2 m at the bottom (y = 480 - 56 = 424).
        assert!(svg.contains(r#"points="70.0,424.0"#), "{svg}");
    }
}
