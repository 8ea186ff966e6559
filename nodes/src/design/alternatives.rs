//! The alternatives table of a design loop: one row per evaluated alternative, the base case
//! first. The Loop builds it, `heliform merge` joins the tables of sharded runs, and the CLI and
//! the editor read it; all of them through this type, its ranking and its reports (CSV and the
//! parallel-coordinates plot of the paper's Figure 8).

use std::collections::BTreeMap;

use super::parallel_plot::{axis_label, parallel_coordinates, LineStyle, PlotAxis};
use serde::{Deserialize, Serialize};
use serde_json::Value as Json;

/// How the Loop produces its alternatives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Feeds a body output back into the variable.
    Iterate,
    /// Runs a list of values.
    Sweep,
}

/// Whether the best alternative has the largest or the smallest rank.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RankOrder {
    Max,
    Min,
}

/// One evaluated alternative.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Alternative {
    /// Row in the whole design space: 0 the base case, then the runs in order.
    pub run: usize,
    pub base_case: bool,
    /// The loop variable's value.
    pub variable: Json,
    /// Each metric's summary (numbers as numbers; series and meshes as summaries).
    pub metrics: BTreeMap<String, Json>,
    /// The body's `stop_when` output was true.
    pub stop: bool,
    /// The body's `rank_by` output.
    pub rank: Option<f64>,
    pub best: bool,
}

/// The alternatives of one loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AlternativesTable {
    /// The loop variable, `node.param`.
    pub variable: String,
    /// The unit its param declares (empty: dimensionless, or a table written before units).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub variable_unit: String,
    pub mode: Mode,
    pub rank_order: RankOrder,
    /// `[I, N]`: the runs of shard I of N (`[0, 1]`: all of them).
    pub shard: [usize; 2],
    /// The metrics' ports, `node.port`, in the order the loop lists them.
    pub metrics: Vec<String>,
    pub runs: Vec<Alternative>,
}

fn number(v: &Json) -> Option<f64> {
    v.as_f64()
        .or_else(|| v.as_bool().map(|b| b as u8 as f64))
        .filter(|x| x.is_finite())
}

impl AlternativesTable {
    /// Reads a table from the Loop's `alternatives` output or a report.
    pub fn from_json(j: &Json) -> Result<AlternativesTable, serde_json::Error> {
        AlternativesTable::deserialize(j)
    }

    pub fn to_json(&self) -> Json {
        serde_json::to_value(self).expect("a table is plain JSON")
    }

    /// The run number of the best alternative: the ranked run other than the base case with the
    /// largest (or smallest) rank; none when no run is ranked. On a tie the last of the equal
    /// runs wins for `max`, the first for `min` (Rust's `max_by` and `min_by`).
    pub fn best_run(&self) -> Option<usize> {
        let ranked = self
            .runs
            .iter()
            .filter(|r| !r.base_case)
            .filter_map(|r| r.rank.filter(|v| !v.is_nan()).map(|v| (r.run, v)));
        let pick = match self.rank_order {
            RankOrder::Max => ranked.max_by(|a, b| a.1.total_cmp(&b.1)),
            RankOrder::Min => ranked.min_by(|a, b| a.1.total_cmp(&b.1)),
        };
        pick.map(|(run, _)| run)
    }

    /// Marks the best alternative (see [`AlternativesTable::best_run`]).
    pub fn mark_best(&mut self) {
        let best = self.best_run();
        for r in &mut self.runs {
            r.best = Some(r.run) == best;
        }
    }

    /// The union of the tables of one loop's shards: rows by run number (the base case once),
    /// the best marked again over all of them.
    pub fn join(tables: &[AlternativesTable]) -> Option<AlternativesTable> {
        let mut rows: BTreeMap<usize, Alternative> = BTreeMap::new();
        for t in tables {
            for r in &t.runs {
                rows.entry(r.run).or_insert_with(|| r.clone());
            }
        }
        let mut joined = tables.first()?.clone();
        joined.shard = [0, 1];
        joined.runs = rows.into_values().collect();
        joined.mark_best();
        Some(joined)
    }

    /// The best alternative's figures beside the base case's, for the end of a run: a line
    /// naming the run and its loop value, then a line per scalar metric with the change from the
    /// base case in percent. Says so when no run is ranked.
    pub fn summary(&self) -> String {
        let Some(best) = self.runs.iter().find(|r| r.best) else {
            return format!(
                "no alternative ranked ({} runs): set `rank_by` to pick the best",
                self.runs.len()
            );
        };
        let base = self.runs.iter().find(|r| r.base_case);
        // Four digits: enough to tell alternatives a few tenths of a percent apart.
        let four = |x: f64| significant_digits(x, 4);
        let value = |v: &Json| number(v).map_or_else(|| v.to_string(), four);
        let mut out = format!(
            "best: run {} of {} ({} = {})",
            best.run,
            self.runs.len(),
            self.variable,
            value(&best.variable)
        );
        for m in &self.metrics {
            let Some(x) = best.metrics.get(m).and_then(number) else {
                continue;
            };
            out.push_str(&format!("\n{m} = {}", four(x)));
            if let Some(b) = base.and_then(|b| b.metrics.get(m)).and_then(number) {
                out.push_str(&format!(" (base case {}{})", four(b), percent_change(x, b)));
            }
        }
        out
    }

    /// The table as CSV: a row per run, the loop value, then each metric (scalars only; other
    /// values leave the cell empty), then whether the run met the stop condition.
    pub fn to_csv(&self) -> String {
        let mut out = format!("run,{}", csv_cell(&self.variable));
        for m in &self.metrics {
            out.push(',');
            out.push_str(&csv_cell(m));
        }
        out.push_str(",targets_met\n");
        for r in &self.runs {
            let label = if r.base_case {
                "base".to_string()
            } else {
                r.run.to_string()
            };
            out.push_str(&format!("{label},{}", csv_cell(&r.variable.to_string())));
            for m in &self.metrics {
                let cell = r
                    .metrics
                    .get(m)
                    .filter(|v| v.is_number() || v.is_boolean())
                    .map(|v| v.to_string())
                    .unwrap_or_default();
                out.push(',');
                out.push_str(&cell);
            }
            out.push_str(&format!(",{}\n", r.stop));
        }
        out
    }

    /// The numeric columns: the loop variable when it is a number in every run, then every
    /// metric that is a number in every run (a series or a mesh has no place on an axis).
    pub fn axes(&self) -> Axes {
        let mut names = vec![];
        let mut columns: Vec<Vec<f64>> = vec![];
        let variable: Option<Vec<f64>> = self.runs.iter().map(|r| number(&r.variable)).collect();
        let variable = variable.filter(|v| !v.is_empty());
        let has_variable = variable.is_some();
        if let Some(v) = variable {
            names.push(self.variable.clone());
            columns.push(v);
        }
        for m in &self.metrics {
            let column: Option<Vec<f64>> = self
                .runs
                .iter()
                .map(|r| r.metrics.get(m).and_then(number))
                .collect();
            if let Some(c) = column.filter(|c| !c.is_empty()) {
                names.push(m.clone());
                columns.push(c);
            }
        }
        let ranges = columns
            .iter()
            .map(|c| {
                c.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(*v), hi.max(*v))
                    })
            })
            .collect();
        Axes {
            names,
            variable: has_variable,
            columns,
            ranges,
        }
    }

    /// The paper's Figure 8 as SVG: one vertical axis per numeric column (the loop variable
    /// first, with its unit), the alternatives in light red, the best one in red, the base case
    /// in blue on top.
    pub fn parallel_coordinates_svg(&self) -> String {
        let axes = self.axes();
        let plot_axes: Vec<PlotAxis> = axes
            .names
            .iter()
            .zip(&axes.columns)
            .enumerate()
            .map(|(k, (name, column))| {
                let unit = if k == 0 && axes.variable {
                    self.variable_unit.as_str()
                } else {
                    ""
                };
                PlotAxis::numeric(&axis_label(name, unit), column)
            })
            .collect();
        let (others, best_style, base_style) = (
            LineStyle {
                colour: "#f4a3a3",
                width: 1.2,
            },
            LineStyle {
                colour: "#d62728",
                width: 3.5,
            },
            LineStyle {
                colour: "#1f5fbf",
                width: 3.0,
            },
        );
        let best = self.runs.iter().position(|r| r.best);
        let base = self.runs.iter().position(|r| r.base_case);
        // The others first, then the best, the base case on top.
        let lines: Vec<(usize, LineStyle)> = (0..self.runs.len())
            .filter(|&i| Some(i) != best && Some(i) != base)
            .map(|i| (i, others))
            .chain(best.map(|i| (i, best_style)))
            .chain(base.map(|i| (i, base_style)))
            .collect();
        parallel_coordinates(
            &plot_axes,
            &lines,
            &[
                (base_style, "base case".to_string()),
                (best_style, "best alternative".to_string()),
            ],
        )
    }
}

/// The numeric columns of a table, one value per run, with their ranges.
#[derive(Clone, Debug, PartialEq)]
pub struct Axes {
    pub names: Vec<String>,
    /// The first axis is the loop variable's (it is a number in every run).
    pub variable: bool,
    /// Per axis, one value per run in the table's order.
    pub columns: Vec<Vec<f64>>,
    /// Per axis, the smallest and largest value.
    pub ranges: Vec<(f64, f64)>,
}

impl Axes {
    /// Where `v` falls on axis `k`, 0 at its smallest value and 1 at its largest (0.5 when all
    /// runs have the same value).
    pub fn position(&self, k: usize, v: f64) -> f64 {
        position_on_axis(self.ranges[k], v)
    }
}

/// Where `v` falls on an axis spanning `(lo, hi)`: 0 at `lo`, 1 at `hi`, 0.5 when `lo == hi`.
pub fn position_on_axis((lo, hi): (f64, f64), v: f64) -> f64 {
    if hi > lo {
        (v - lo) / (hi - lo)
    } else {
        0.5
    }
}

/// A number rounded to three significant digits, without trailing zeros (plot ticks).
pub fn significant(v: f64) -> String {
    significant_digits(v, 3)
}

/// `", +4.2 %"`: the change of `x` from `base` for a summary line; empty when `base` is 0 or
/// not finite.
pub fn percent_change(x: f64, base: f64) -> String {
    if base != 0.0 && base.is_finite() {
        format!(", {:+.1} %", 100.0 * (x - base) / base.abs())
    } else {
        String::new()
    }
}

/// A number rounded to `digits` (1 to 15) significant digits, without trailing zeros; in
/// scientific notation below 1e-3 and from 1e6 on.
pub fn significant_digits(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = digits.clamp(1, 15) as i32;
    let magnitude = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&magnitude) {
        let precision = (digits - 1) as usize;
        let text = format!("{v:.precision$e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        return format!("{mantissa}e{exponent}");
    }
    let decimals = (digits - 1 - magnitude).max(0) as usize;
    let step = 10f64.powi(magnitude + 1 - digits);
    let rounded = (v / step).round() * step;
    let text = format!("{rounded:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

pub(crate) fn xml(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A CSV field, quoted when it holds a separator, a quote or a line break (RFC 4180).
fn csv_cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn row(run: usize, variable: f64, energy: f64, rank: Option<f64>) -> Alternative {
        Alternative {
            run,
            base_case: run == 0,
            variable: json!(variable),
            metrics: BTreeMap::from([("energy.total_kwh".to_string(), json!(energy))]),
            stop: false,
            rank,
            best: false,
        }
    }

    fn table(order: RankOrder, runs: Vec<Alternative>) -> AlternativesTable {
        AlternativesTable {
            variable: "photophilic.weight".into(),
            variable_unit: String::new(),
            mode: Mode::Sweep,
            rank_order: order,
            shard: [0, 1],
            metrics: vec!["energy.total_kwh".into()],
            runs,
        }
    }

    #[test]
    fn the_best_run_is_ranked_and_never_the_base_case() {
        let runs = vec![
            row(0, 0.0, 10.0, Some(100.0)),
            row(1, 0.5, 9.0, Some(3.0)),
            row(2, 1.0, 8.0, Some(7.0)),
            row(3, 2.0, 8.5, Some(7.0)),
            row(4, 3.0, 9.5, None),
        ];
        assert_eq!(table(RankOrder::Max, runs.clone()).best_run(), Some(3));
        assert_eq!(table(RankOrder::Min, runs.clone()).best_run(), Some(1));
        let unranked: Vec<_> = runs
            .into_iter()
            .map(|r| Alternative { rank: None, ..r })
            .collect();
        assert_eq!(table(RankOrder::Max, unranked).best_run(), None);
    }

    #[test]
    fn shards_join_by_run_number_with_the_best_marked_again() {
        let a = table(
            RankOrder::Min,
            vec![row(0, 0.0, 10.0, Some(10.0)), row(2, 1.0, 8.0, Some(8.0))],
        );
        let b = table(
            RankOrder::Min,
            vec![row(0, 0.0, 10.0, Some(10.0)), row(1, 0.5, 9.0, Some(2.0))],
        );
        let joined = AlternativesTable::join(&[a, b]).unwrap();
        let runs: Vec<usize> = joined.runs.iter().map(|r| r.run).collect();
        assert_eq!(runs, [0, 1, 2]);
        assert_eq!(joined.shard, [0, 1]);
        assert!(joined.runs[1].best && !joined.runs[0].best && !joined.runs[2].best);
        assert_eq!(
            AlternativesTable::from_json(&joined.to_json()).unwrap(),
            joined
        );
    }

    #[test]
    fn csv_rows_and_axes() {
        let mut t = table(
            RankOrder::Max,
            vec![row(0, 0.0, 10.0, None), row(1, 0.5, 9.0, None)],
        );
        t.runs[1]
            .metrics
            .insert("x.series".into(), json!({ "type": "Numbers" }));
        t.metrics.push("x.series".into());
        assert_eq!(
            t.to_csv(),
            "run,photophilic.weight,energy.total_kwh,x.series,targets_met\nbase,0.0,10.0,,false\n1,0.5,9.0,,false\n"
        );
        let axes = t.axes();
        assert_eq!(axes.names, ["photophilic.weight", "energy.total_kwh"]);
        assert_eq!(axes.ranges, [(0.0, 0.5), (9.0, 10.0)]);
        assert_eq!(axes.position(1, 9.5), 0.5);
    }

    #[test]
    fn summary_names_the_best_run_and_its_change_from_the_base_case() {
        let row = |run: usize, base_case: bool, weight: f64, energy: f64, best: bool| Alternative {
            run,
            base_case,
            variable: json!(weight),
            metrics: BTreeMap::from([("energy.annual_kwh".to_string(), json!(energy))]),
            stop: false,
            rank: Some(-energy),
            best,
        };
        let mut table = AlternativesTable {
            variable: "sun.weight".into(),
            variable_unit: String::new(),
            mode: Mode::Sweep,
            rank_order: RankOrder::Max,
            shard: [0, 1],
            metrics: vec!["energy.annual_kwh".into()],
            runs: vec![
                row(0, true, 0.0, 200_000.0, false),
                row(1, false, 0.5, 190_000.0, false),
                row(2, false, 1.0, 210_000.0, false),
            ],
        };
        table.mark_best();
        // 190 000 against 200 000 is 5 % less.
        assert_eq!(
            table.summary(),
            "best: run 1 of 3 (sun.weight = 0.5)\nenergy.annual_kwh = 190000 (base case 200000, -5.0 %)"
        );
        for r in &mut table.runs {
            r.best = false;
        }
        assert!(table
            .summary()
            .starts_with("no alternative ranked (3 runs)"));
    }

    #[test]
    fn three_significant_digits() {
        assert_eq!(significant(340303.4), "340000");
        assert_eq!(significant(3.46e7), "3.46e7");
        assert_eq!(significant(0.0123456), "0.0123");
        assert_eq!(significant(-1.5), "-1.5");
        assert_eq!(significant(12.0), "12");
        assert_eq!(significant(1.234e-7), "1.23e-7");
        assert_eq!(significant_digits(339_249.0, 4), "339200");
        assert_eq!(significant_digits(0.047_849, 4), "0.04785");
        assert_eq!(significant_digits(2.8176e7, 4), "2.818e7");
        assert_eq!(significant_digits(5.0, 4), "5");
        assert_eq!(significant_digits(-0.25, 1), "-0.3");
    }
}
