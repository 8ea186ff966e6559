//! `Optimize`: searches the params of an embedded graph (its body, as the Loop's) for the best
//! values of one or more of its outputs under constraints, with a kernel of
//! [`kernels::optimise`](crate::kernels::optimise); each batch of points is evaluated in
//! parallel, each point from a clone of the evaluator the baseline run warmed.

use std::time::{Duration, Instant};

use heliform_graph::{
    Choice, EvalContext, Evaluator, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params,
    PortType, Request, Value,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value as Json};

use super::loop_body::{validate_body, write_reports, LoopBody};
use super::optimization::{HistoryRow, OptimizationTable, Row, Sense};
use super::optimize_results::{identity, ResultsFile};
use super::parallel_plot::axis_label;
use crate::kernels::optimise::pareto::{history, pareto_set, reference_point};
use crate::kernels::optimise::{
    ego, nelder_mead, nsga2, random, Budget, Evaluation, Problem, Scored, SearchError,
};

pub struct Optimize;

/// What a variable takes.
#[derive(Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum Kind {
    Continuous,
    Integer,
    Choice,
}

/// A body param the search sets.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
struct Variable {
    /// `node.param`.
    param: String,
    #[serde(default = "continuous")]
    kind: Kind,
    #[serde(default)]
    lower: Option<f64>,
    #[serde(default)]
    upper: Option<f64>,
    /// For `choice`: the values the param may take.
    #[serde(default)]
    choices: Vec<Json>,
    /// Shown after the name on plots and in tables, e.g. `m`.
    #[serde(default)]
    unit: Option<String>,
}

fn continuous() -> Kind {
    Kind::Continuous
}

/// A body output to minimise or maximise.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
struct Objective {
    /// `node.port`, a Number.
    output: String,
    sense: Sense,
    #[serde(default)]
    unit: Option<String>,
}

/// A body output that must stay within a bound, or a Bool that must be true.
#[derive(Deserialize, Clone, Debug)]
#[serde(deny_unknown_fields)]
struct Constraint {
    output: String,
    #[serde(default)]
    at_most: Option<f64>,
    #[serde(default)]
    at_least: Option<f64>,
    #[serde(default)]
    unit: Option<String>,
}

#[derive(Deserialize, serde::Serialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
enum Algorithm {
    /// NSGA-II: a Pareto set of any number of objectives.
    Nsga2,
    /// The Nelder-Mead simplex: one objective, from the body's own values.
    NelderMead,
    /// Efficient global optimisation: one expensive objective, on a Gaussian-process surrogate.
    Ego,
    /// Random search: uniform points in the box, the baseline other methods must beat.
    Random,
}

struct Settings {
    variables: Vec<Variable>,
    objectives: Vec<Objective>,
    constraints: Vec<Constraint>,
    algorithm: Algorithm,
    seed: u64,
    population: usize,
    batch: usize,
    initial_points: usize,
    resume: bool,
    max_evaluations: usize,
    max_seconds: f64,
    reference: Option<Vec<f64>>,
}

fn label(name: &str, unit: &Option<String>) -> String {
    axis_label(name, unit.as_deref().unwrap_or(""))
}

fn settings(
    p: &Params,
    registry: &heliform_graph::Registry,
) -> Result<(Settings, LoopBody), NodeError> {
    let mut variables: Vec<Variable> = p.parse("variables")?.unwrap_or_default();
    let objectives: Vec<Objective> = p.parse("objectives")?.unwrap_or_default();
    let constraints: Vec<Constraint> = p.parse("constraints")?.unwrap_or_default();
    if variables.is_empty() {
        return Err(NodeError::param(
            "variables",
            "list at least one `{\"param\": \"node.param\", \"lower\": .., \"upper\": ..}`",
        ));
    }
    if objectives.is_empty() {
        return Err(NodeError::param(
            "objectives",
            "list at least one `{\"output\": \"node.port\", \"sense\": \"minimise\"}`",
        ));
    }
    for v in &variables {
        let bounded = v
            .lower
            .zip(v.upper)
            .filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo <= hi);
        match v.kind {
            Kind::Choice if v.choices.is_empty() => {
                return Err(NodeError::param(
                    "variables",
                    format!("`{}` is a choice: give its `choices`", v.param),
                ))
            }
            Kind::Choice if v.lower.is_some() || v.upper.is_some() => {
                return Err(NodeError::param(
                    "variables",
                    format!("`{}` is a choice: it takes `choices`, not bounds", v.param),
                ))
            }
            Kind::Continuous | Kind::Integer if bounded.is_none() => {
                return Err(NodeError::param(
                    "variables",
                    format!("`{}` needs finite `lower` <= `upper`", v.param),
                ))
            }
            Kind::Integer if v.lower.unwrap_or(0.0).ceil() > v.upper.unwrap_or(0.0).floor() => {
                return Err(NodeError::param(
                    "variables",
                    format!("`{}`: no whole number between its bounds", v.param),
                ))
            }
            _ => {}
        }
    }
    let body_json = p.get("body").cloned().unwrap_or(Json::Null);
    let names: Vec<&str> = variables.iter().map(|v| v.param.as_str()).collect();
    let body = LoopBody::with_variables(&body_json, &names, "variables", registry)?;
    // A variable given no unit takes the one its param declares.
    for (v, declared) in variables.iter_mut().zip(body.variable_units()) {
        if v.unit.is_none() && !declared.is_empty() {
            v.unit = Some(declared.to_string());
        }
    }
    let check_output = |text: &str, param: &str| {
        body.graph()
            .output_ref(text)
            .map(|_| ())
            .map_err(|e| NodeError::param(param, e))
    };
    for o in &objectives {
        check_output(&o.output, "objectives")?;
    }
    for c in &constraints {
        check_output(&c.output, "constraints")?;
    }
    let algorithm: Algorithm = p.choice("algorithm")?;
    let several = matches!(algorithm, Algorithm::Nsga2 | Algorithm::Random);
    if !several && objectives.len() != 1 {
        return Err(NodeError::param(
            "algorithm",
            format!(
                "{} minimises one objective: list one, or use nsga2 for several",
                algorithm.name()
            ),
        ));
    }
    let population = p.integer("population")? as usize;
    if !population.is_multiple_of(2) {
        return Err(NodeError::param("population", "give an even number"));
    }
    let reference: Option<Vec<f64>> = p.parse("reference")?;
    if reference
        .as_ref()
        .is_some_and(|r| r.len() != objectives.len())
    {
        return Err(NodeError::param(
            "reference",
            "give one value per objective, in the objectives' own units",
        ));
    }
    let s = Settings {
        variables,
        objectives,
        constraints,
        algorithm,
        seed: p.integer("seed")? as u64,
        population,
        batch: p.integer("batch")? as usize,
        initial_points: p.integer("initial_points")? as usize,
        resume: p.bool("resume")?,
        max_evaluations: p.integer("max_evaluations")? as usize,
        max_seconds: p.number("max_seconds")?,
        reference,
    };
    Ok((s, body))
}

impl Settings {
    /// The search box: a choice searches the index of its value.
    fn problem(&self) -> Problem {
        let bound = |v: &Variable| match v.kind {
            Kind::Choice => (0.0, (v.choices.len() - 1) as f64),
            _ => (v.lower.unwrap_or(0.0), v.upper.unwrap_or(0.0)),
        };
        Problem {
            lower: self.variables.iter().map(|v| bound(v).0).collect(),
            upper: self.variables.iter().map(|v| bound(v).1).collect(),
            integer: self
                .variables
                .iter()
                .map(|v| v.kind != Kind::Continuous)
                .collect(),
        }
    }

    /// What decides the points a method asks, beyond the variables, objectives and seed: the
    /// results file's header records it.
    fn method_identity(&self) -> Vec<(&'static str, Json)> {
        let mut id = vec![("algorithm", json!(self.algorithm))];
        match self.algorithm {
            Algorithm::Nsga2 => id.push(("population", json!(self.population))),
            Algorithm::NelderMead => {}
            Algorithm::Ego => {
                id.push(("batch", json!(self.batch)));
                id.push(("initial_points", json!(self.initial_points)));
            }
            Algorithm::Random => id.push(("batch", json!(self.batch))),
        }
        id
    }

    /// The body param values of a point of the search box.
    fn values(&self, x: &[f64]) -> Vec<Json> {
        self.variables
            .iter()
            .zip(x)
            .map(|(v, &t)| match v.kind {
                Kind::Continuous => json!(t),
                Kind::Integer => json!(t as i64),
                Kind::Choice => v.choices[t as usize].clone(),
            })
            .collect()
    }

    /// The search-box point of the body's own param values (for the baseline and a start).
    fn point(&self, values: &[Json]) -> Option<Vec<f64>> {
        self.variables
            .iter()
            .zip(values)
            .map(|(v, value)| match v.kind {
                Kind::Choice => v.choices.iter().position(|c| c == value).map(|i| i as f64),
                _ => value.as_f64(),
            })
            .collect()
    }
}

/// What one body run gave: objectives and constraint outputs in the body's units.
#[derive(Serialize, Deserialize, Clone, Debug)]
pub(super) struct Outcome {
    objectives: Vec<f64>,
    constraints: Vec<f64>,
    violation: f64,
}

fn run_point(
    s: &Settings,
    body: &mut LoopBody,
    evaluator: &mut Evaluator,
    values: &[Json],
    ctx: &EvalContext,
) -> Result<Outcome, NodeError> {
    let e = body.run_all(evaluator, values, "variables", &Request::All, ctx.session())?;
    let number = |port: &str, param: &str| -> Result<f64, NodeError> {
        let v = e
            .output(port)
            .ok_or_else(|| NodeError::param(param, format!("the body did not produce `{port}`")))?;
        v.as_number()
            .or_else(|| v.as_bool().map(|b| b as u8 as f64))
            .filter(|x| !x.is_nan())
            .ok_or_else(|| {
                NodeError::param(
                    param,
                    format!("`{port}` is not a number (it must be a Number or Bool)"),
                )
            })
    };
    let objectives = s
        .objectives
        .iter()
        .map(|o| number(&o.output, "objectives"))
        .collect::<Result<Vec<_>, _>>()?;
    let mut violation = 0.0;
    let mut constraints = Vec::new();
    for c in &s.constraints {
        let v = number(&c.output, "constraints")?;
        violation += match (c.at_most, c.at_least) {
            (None, None) => (v == 0.0) as u8 as f64,
            (hi, lo) => {
                hi.map_or(0.0, |hi| (v - hi).max(0.0)) + lo.map_or(0.0, |lo| (lo - v).max(0.0))
            }
        };
        constraints.push(v);
    }
    Ok(Outcome {
        objectives,
        constraints,
        violation,
    })
}

/// A run as the kernels see it: the objectives minimised, the violation, and each bound's
/// signed margin (at most 0 where it holds; a Bool that must be true: 1/2 - its value).
fn scored_of(s: &Settings, o: &Outcome) -> Scored {
    let mut margins = Vec::new();
    for (c, &v) in s.constraints.iter().zip(&o.constraints) {
        match (c.at_most, c.at_least) {
            (None, None) => margins.push(0.5 - v),
            (hi, lo) => {
                margins.extend(hi.map(|hi| v - hi));
                margins.extend(lo.map(|lo| lo - v));
            }
        }
    }
    Scored {
        objectives: minimised(s, &o.objectives),
        violation: o.violation,
        margins,
    }
}

/// The objectives as the kernels minimise them.
fn minimised(s: &Settings, objectives: &[f64]) -> Vec<f64> {
    s.objectives
        .iter()
        .zip(objectives)
        .map(|(o, &v)| if o.sense == Sense::Maximise { -v } else { v })
        .collect()
}

impl NodeType for Optimize {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Optimize",
            1,
            "Design loop",
            "Searches an embedded graph, its `body` (a graph file, as the Loop's), for the values of several of its \
             params (`variables`: `{\"param\": \"node.param\", \"lower\": .., \"upper\": .., \"kind\": \"continuous\" | \
             \"integer\" | \"choice\", \"choices\": [..], \"unit\": \"m\"}`) that minimise or maximise one or more of \
             its outputs (`objectives`: `{\"output\": \"node.port\", \"sense\": \"minimise\" | \"maximise\"}`) under \
             `constraints` (`{\"output\": \"fe.max_displacement_m\", \"at_most\": 0.05}`, `at_least`, or a Bool output \
             alone, which must be true; a point breaking them is infeasible and ranked by how far it breaks them, \
             Deb's rules). `algorithm: nsga2` (NSGA-II, Deb et al. 2002) finds a Pareto set; `nelder_mead` \
             minimises one objective from the body's own values; `ego` (efficient global optimisation, Jones et al. \
             1998) minimises one objective whose runs are expensive, on a Gaussian-process model of the runs so far, \
             `batch` points a step after a Latin hypercube of `initial_points`; `random` runs the body's own values, \
             then uniform random points in the box, `batch` at a time (the baseline a method must beat). The body first runs as given (the baseline); \
             each generation's points then run in parallel, each from a clone of the evaluator the baseline warmed, \
             so what does not depend on the variables computes once. The search stops after `max_evaluations` \
             body runs or `max_seconds` (0: no time limit; a time limit makes the result depend on the machine). \
             With a `seed`, the result is the same on any number of threads. Outputs every evaluation, the Pareto \
             set, the best feasible point of each objective and the history (best values and hypervolume per \
             generation); with `csv_path` (Design Explorer's `in:`/`out:` columns), `json_path`, `svg_path` (the \
             first two objectives' scatter with the front and the baseline) or `pareto_svg_path` (the Pareto set \
             and the baseline in parallel coordinates) set, writes them in the output folder. With `results_path` \
             set, every run is appended to that file as it completes, and `resume: true` continues an interrupted \
             search from it without running again what it holds.",
        )
        .param(ParamDecl::graph("body").doc("The embedded graph: a graph file's JSON."))
        .param(ParamDecl::json("variables", Some(json!([]))).doc("The body params searched, with their bounds or choices."))
        .param(ParamDecl::json("objectives", Some(json!([]))).doc("The body outputs minimised or maximised."))
        .param(ParamDecl::json("constraints", Some(json!([]))).doc("Bounds on body outputs, or Bool outputs that must be true."))
        .param(ParamDecl::choice("algorithm", Algorithm::Nsga2).doc("NSGA-II for a Pareto set, the Nelder-Mead simplex for one objective, EGO for one expensive objective, or a random search of the box."))
        .param(ParamDecl::integer("seed", 1).range(0.0, 9.0e15).doc("Seeds the search's random numbers."))
        .param(ParamDecl::integer("population", 20).range(4.0, 10_000.0).doc("NSGA-II: points per generation (even)."))
        .param(ParamDecl::integer("batch", 2).range(1.0, 1000.0).doc("EGO and random: points per step, run in parallel (EGO: after the first, each on the model's own prediction at the points before it, the kriging believer)."))
        .param(ParamDecl::integer("initial_points", 10).range(2.0, 100_000.0).doc("EGO: points of the Latin hypercube evaluated before the model is first fitted."))
        .param(ParamDecl::integer("max_evaluations", 200).range(1.0, 1.0e7).doc("Most body runs of the search (the baseline not counted)."))
        .param(ParamDecl::number("max_seconds", 0.0).range(0.0, 1.0e7).doc("Time limit of the search in seconds, checked between generations (0: none)."))
        .param(ParamDecl::json("reference", Some(Json::Null)).doc("The hypervolume's reference point, one value per objective in its units; by default the worst feasible values plus a tenth of their range."))
        .param(ParamDecl::optional_output_path("csv_path", &["csv"]).doc("Write every evaluation as CSV here (in the output folder)."))
        .param(ParamDecl::optional_output_path("json_path", &["json"]).doc("Write the whole table (evaluations, history) as JSON here."))
        .param(ParamDecl::optional_output_path("svg_path", &["svg"]).doc("Write the scatter of the first two objectives here."))
        .param(ParamDecl::optional_output_path("pareto_svg_path", &["svg"]).doc("Write the Pareto set in parallel coordinates (variables and objectives as axes) here."))
        .param(ParamDecl::optional_output_path("results_path", &["jsonl"]).doc("Append every body run here (JSON Lines) as it completes, after a header naming the search."))
        .param(ParamDecl::bool("resume", false).doc("Continue the search recorded in `results_path`: its runs are taken from the file, not run again, and the search ends as an uninterrupted one would (raise `max_evaluations` to search further). The file must be this search's (same body, variables, objectives, constraints, algorithm and its settings, seed)."))
        .output("evaluations", PortType::Json, "Every evaluation: variables, objectives, constraints, feasible, generation, pareto.")
        .output("pareto", PortType::Json, "The feasible evaluations no other feasible one dominates, each design once.")
        .output("best", PortType::Json, "Per objective, the best feasible evaluation (null when none is feasible).")
        .output("history", PortType::Json, "Per generation: evaluations so far, the best feasible value of each objective and the hypervolume.")
        .output("count", PortType::Number, "Body runs of the search (the baseline not counted).")
        .output("summary", PortType::Text, "Runs, feasible runs and the Pareto set's size; per objective the best feasible value against the baseline and the variables that gave it.")
        .output("table", PortType::Json, "The whole table, as `json_path` writes it.")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        validate_body(params)
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let max = p.integer("max_evaluations")?.max(0) as u64;
        ctx.plan_evaluations("max_evaluations", 1 + max)?;
        let (s, mut body) = settings(p, &ctx.session().registry)?;
        let problem = s.problem();

        // The baseline: the body's own values, which also warms the evaluator.
        let own: Vec<Json> = body
            .variables()
            .iter()
            .map(|v| {
                body.graph()
                    .node(&v.node)
                    .and_then(|n| n.params().get(&v.port).cloned())
                    .unwrap_or(Json::Null)
            })
            .collect();
        let mut evaluator = Evaluator::new();
        let base = run_point(&s, &mut body, &mut evaluator, &own, ctx)?;
        let start = s.point(&own);

        let deadline =
            (s.max_seconds > 0.0).then(|| Instant::now() + Duration::from_secs_f64(s.max_seconds));
        let budget = Budget {
            evaluations: s.max_evaluations,
            deadline,
        };
        let results = ResultsFile::open(ctx, &identity(ctx, &s.method_identity()), s.resume)?;
        let mut outcomes: Vec<Outcome> = Vec::new();
        let mut evaluate = |points: &[Vec<f64>]| -> Result<Vec<Scored>, NodeError> {
            ctx.check_cancelled()?;
            ctx.progress(
                outcomes.len() as f32 / s.max_evaluations.max(1) as f32,
                "optimising",
            );
            let offset = outcomes.len();
            let runs: Vec<Result<Outcome, NodeError>> = points
                .par_iter()
                .enumerate()
                .map(|(k, x)| {
                    if let Some(r) = &results {
                        if let Some(o) = r.recorded(offset + k, x)? {
                            return Ok(o);
                        }
                    }
                    let (mut body, mut ev) = (body.clone(), evaluator.clone());
                    let o = run_point(&s, &mut body, &mut ev, &s.values(x), ctx)?;
                    if let Some(r) = &results {
                        r.append(offset + k, x, &o)?;
                    }
                    Ok(o)
                })
                .collect();
            let mut scored = Vec::with_capacity(runs.len());
            for r in runs {
                let o = r?;
                scored.push(scored_of(&s, &o));
                outcomes.push(o);
            }
            Ok(scored)
        };
        let search = match s.algorithm {
            Algorithm::Nsga2 => {
                let mut settings = nsga2::Settings::new(s.population, s.objectives.len(), s.seed);
                settings.initial = start.clone().into_iter().collect();
                nsga2::search(&problem, &settings, budget, &mut evaluate)
            }
            Algorithm::NelderMead => {
                let settings = nelder_mead::Settings {
                    start: start.clone(),
                    ..nelder_mead::Settings::default()
                };
                nelder_mead::minimise(&problem, &settings, budget, &mut evaluate)
            }
            Algorithm::Ego => {
                let mut settings = ego::Settings::new(s.seed, s.initial_points, s.batch);
                // The baseline has run: the model starts with it.
                settings.known = start
                    .clone()
                    .map(|x| (x, scored_of(&s, &base)))
                    .into_iter()
                    .collect();
                ego::minimise(&problem, &settings, budget, &mut evaluate)
            }
            Algorithm::Random => {
                let settings = random::Settings {
                    seed: s.seed,
                    batch: s.batch,
                    initial: start.clone().into_iter().collect(),
                };
                random::search(
                    &problem,
                    &settings,
                    s.objectives.len(),
                    budget,
                    &mut evaluate,
                )
            }
        }
        .map_err(|e| match e {
            SearchError::Evaluate(e) => e,
            SearchError::Problem(m) => NodeError::param("variables", m),
        })?;
        let table = table(&s, &search.evaluations, &outcomes, own, base);
        write_reports(
            ctx,
            &table,
            &[
                ("csv_path", OptimizationTable::to_csv),
                ("json_path", |t| {
                    serde_json::to_string_pretty(&t.to_json()).expect("plain JSON") + "\n"
                }),
                ("svg_path", OptimizationTable::scatter_svg),
                (
                    "pareto_svg_path",
                    OptimizationTable::parallel_coordinates_svg,
                ),
            ],
        )?;
        let rows = |f: &dyn Fn(&Row) -> bool| {
            Json::Array(
                table
                    .rows
                    .iter()
                    .filter(|r| f(r))
                    .map(|r| json!(r))
                    .collect(),
            )
        };
        let best: Vec<Json> = (0..s.objectives.len())
            .map(|k| table.best(k).map_or(Json::Null, |r| json!(r)))
            .collect();
        Ok(Outputs::new()
            .with("evaluations", Value::json(rows(&|_| true)))
            .with("pareto", Value::json(rows(&|r| r.pareto)))
            .with("best", Value::json(Json::Array(best)))
            .with("history", Value::json(json!(table.history)))
            .with("count", Value::number(table.rows.len() as f64))
            .with("summary", Value::text(table.summary()))
            .with("table", Value::json(table.to_json())))
    }
}

/// The search as the typed table: rows in evaluation order, the Pareto set marked, the history
/// with its reference point.
fn table(
    s: &Settings,
    evaluations: &[Evaluation],
    outcomes: &[Outcome],
    own: Vec<Json>,
    base: Outcome,
) -> OptimizationTable {
    let scored: Vec<&Scored> = evaluations.iter().map(|e| &e.scored).collect();
    // NSGA-II can breed a design it has already evaluated: the set lists each design once, at
    // its first evaluation.
    let mut pareto = vec![false; evaluations.len()];
    let mut designs = std::collections::HashSet::new();
    for i in pareto_set(&scored) {
        let bits: Vec<u64> = evaluations[i].x.iter().map(|v| v.to_bits()).collect();
        pareto[i] = designs.insert(bits);
    }
    let m = s.objectives.len();
    let reference = s
        .reference
        .as_ref()
        .map(|r| minimised(s, r))
        .or_else(|| reference_point(evaluations, m))
        .unwrap_or_else(|| vec![0.0; m]);
    let history = history(evaluations, &reference)
        .into_iter()
        .map(|h| HistoryRow {
            generation: h.generation,
            evaluations: h.evaluations,
            best: h
                .best
                .iter()
                .zip(&s.objectives)
                .map(|(b, o)| b.map(|v| if o.sense == Sense::Maximise { -v } else { v }))
                .collect(),
            hypervolume: h.hypervolume,
        })
        .collect();
    OptimizationTable {
        variables: s
            .variables
            .iter()
            .map(|v| label(&v.param, &v.unit))
            .collect(),
        objectives: s
            .objectives
            .iter()
            .map(|o| label(&o.output, &o.unit))
            .collect(),
        senses: s.objectives.iter().map(|o| o.sense).collect(),
        constraints: s
            .constraints
            .iter()
            .map(|c| label(&c.output, &c.unit))
            .collect(),
        baseline: Row {
            index: 0,
            generation: 0,
            variables: own,
            feasible: base.violation <= 0.0,
            objectives: base.objectives,
            constraints: base.constraints,
            pareto: false,
        },
        rows: evaluations
            .iter()
            .zip(outcomes)
            .enumerate()
            .map(|(i, (e, o))| Row {
                index: i + 1,
                generation: e.generation,
                variables: s.values(&e.x),
                objectives: o.objectives.clone(),
                constraints: o.constraints.clone(),
                feasible: e.scored.feasible(),
                pareto: pareto[i],
            })
            .collect(),
        reference,
        history,
    }
}
