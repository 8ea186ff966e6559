//! Efficient global optimisation (Jones, Schonlau and Welch 1998, "Efficient global optimization
//! of expensive black-box functions", J. Global Optim. 13): for one objective whose evaluations
//! are expensive. A Latin hypercube of points is evaluated first; then each step fits a Gaussian
//! process (ordinary kriging) to every evaluation so far and evaluates the points of largest
//! expected improvement over the best feasible value.
//!
//! - The model: a constant mean, a correlation with one length scale per variable on the unit box
//!   (squared exponential or Matern 5/2), a small nugget on the diagonal so the Cholesky
//!   factorisation stays defined when points crowd (1e-10 of the process variance, raised a
//!   hundredfold at a time if the factorisation still fails). The length scales maximise the
//!   concentrated likelihood (Jones et al. 1998, eq. 4), searched by the Nelder-Mead kernel from
//!   the last fit's scales and a few seeded random starts, each in [0.01, 10].
//! - The expected improvement is maximised over seeded random candidates, the best few polished
//!   by Nelder-Mead; integer and choice variables are rounded before a point is scored, so the
//!   improvement is that of the point that will run, and a point already evaluated is not asked
//!   again.
//! - A batch of `batch` points per step, for a parallel pool, by the kriging believer
//!   (Ginsbourger, Le Riche and Carraro 2010): after each point is chosen, the model takes its
//!   own prediction there as data (same length scales), and the next point is chosen on it.
//! - Constraints by the probability of feasibility (Schonlau, Welch and Jones 1998): each
//!   constraint's signed margin (at most 0 where it holds) is kriged on its own, and the
//!   expected improvement over the best feasible value is weighted by the probability that every
//!   margin is at most 0. Until a feasible point is found the search maximises that probability
//!   alone (feasibility first, as in Deb's rules). When the runs give only the total violation,
//!   it is kriged instead: until a point is feasible the search minimises it (its expected
//!   improvement), after, the weight is the probability that it is at most 0, which is about 1/2
//!   throughout the feasible region (the violation is 0 there): a weaker model, which steers
//!   away from infeasible regions but does not find the boundary as well.
//!
//! Every random number is drawn on the calling thread, so a seed gives the same search whatever
//! evaluates the batches. The choices made for a batch do not depend on the budget left (a
//! batch is cut, never re-chosen), so a longer search starts with the points of a shorter one.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use super::{nelder_mead, Budget, Evaluate, Problem, Recorder, Rng, Scored, Search, SearchError};

/// The correlation between two points at scaled distance `r` (the distance divided by the
/// length scales).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Correlation {
    /// exp(-r^2 / 2): a very smooth model.
    SquaredExponential,
    /// (1 + sqrt5 r + 5 r^2 / 3) exp(-sqrt5 r) (Rasmussen and Williams 2006, eq. 4.17): twice
    /// differentiable, less prone to overshoot than the squared exponential.
    Matern52,
}

#[derive(Clone, Debug)]
pub struct Settings {
    pub seed: u64,
    /// Points of the initial Latin hypercube (at least 2).
    pub initial_points: usize,
    /// Points asked per step (the kriging believer beyond the first).
    pub batch: usize,
    pub correlation: Correlation,
    /// Points already evaluated (e.g. the baseline design) the model starts with; not counted
    /// in the budget and not in the search's evaluations.
    pub known: Vec<(Vec<f64>, Scored)>,
    /// Random starts of the likelihood search besides the last fit.
    pub likelihood_starts: usize,
    /// Random candidates of the expected improvement per variable.
    pub candidates_per_variable: usize,
}

impl Settings {
    pub fn new(seed: u64, initial_points: usize, batch: usize) -> Settings {
        Settings {
            seed,
            initial_points,
            batch,
            correlation: Correlation::Matern52,
            known: Vec::new(),
            likelihood_starts: 3,
            candidates_per_variable: 200,
        }
    }
}

const LENGTH_BOUNDS: (f64, f64) = (0.01, 10.0);

/// An ordinary kriging model on the unit box, for values standardised to mean 0, variance 1.
struct Kriging {
    sites: Vec<Vec<f64>>,
    /// Natural logs of the length scales.
    log_length: Vec<f64>,
    correlation: Correlation,
    nugget: f64,
    cholesky: Cholesky<f64, Dyn>,
    /// R^-1 (y - mu).
    weights: DVector<f64>,
    /// 1' R^-1 1.
    one_r_one: f64,
    mu: f64,
    sigma2: f64,
    /// Minus the concentrated log likelihood (up to a constant).
    objective: f64,
}

fn correlate(kind: Correlation, length: &[f64], a: &[f64], b: &[f64]) -> f64 {
    let r2: f64 = a
        .iter()
        .zip(b)
        .zip(length)
        .map(|((x, y), l)| ((x - y) / l).powi(2))
        .sum();
    match kind {
        Correlation::SquaredExponential => (-0.5 * r2).exp(),
        Correlation::Matern52 => {
            let s = (5.0 * r2).sqrt();
            (1.0 + s + s * s / 3.0) * (-s).exp()
        }
    }
}

impl Kriging {
    /// The model through `sites` and `values` with fixed length scales; `None` when the
    /// correlation matrix cannot be factorised even with the largest nugget.
    fn fit(
        sites: &[Vec<f64>],
        values: &[f64],
        log_length: &[f64],
        correlation: Correlation,
    ) -> Option<Kriging> {
        let n = sites.len();
        let length: Vec<f64> = log_length.iter().map(|l| l.exp()).collect();
        let mut r = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..i {
                let c = correlate(correlation, &length, &sites[i], &sites[j]);
                r[(i, j)] = c;
                r[(j, i)] = c;
            }
        }
        let mut nugget = 1e-10;
        let cholesky = loop {
            let mut m = r.clone();
            for i in 0..n {
                m[(i, i)] = 1.0 + nugget;
            }
            if let Some(c) = m.cholesky() {
                break c;
            }
            nugget *= 100.0;
            if nugget > 1e-3 {
                return None;
            }
        };
        let ones = DVector::<f64>::from_element(n, 1.0);
        let y = DVector::<f64>::from_column_slice(values);
        let r_one = cholesky.solve(&ones);
        let one_r_one = ones.dot(&r_one);
        let mu = r_one.dot(&y) / one_r_one;
        let residual = y.add_scalar(-mu);
        let weights = cholesky.solve(&residual);
        let sigma2 = (residual.dot(&weights) / n as f64).max(1e-12);
        let l = cholesky.l_dirty();
        let log_det: f64 = (0..n).map(|i| 2.0 * l[(i, i)].ln()).sum();
        let objective = 0.5 * n as f64 * sigma2.ln() + 0.5 * log_det;
        objective.is_finite().then_some(Kriging {
            sites: sites.to_vec(),
            log_length: log_length.to_vec(),
            correlation,
            nugget,
            cholesky,
            weights,
            one_r_one,
            mu,
            sigma2,
            objective,
        })
    }

    /// The model whose length scales maximise the concentrated likelihood, searched from
    /// `starts` by Nelder-Mead in the log of the scales.
    fn train(
        sites: &[Vec<f64>],
        values: &[f64],
        correlation: Correlation,
        starts: &[Vec<f64>],
    ) -> Option<Kriging> {
        let n = sites[0].len();
        let (lo, hi) = (LENGTH_BOUNDS.0.ln(), LENGTH_BOUNDS.1.ln());
        let box_ = Problem::continuous(vec![lo; n], vec![hi; n]);
        let mut best: Option<Kriging> = None;
        for start in starts {
            let mut f = |pts: &[Vec<f64>]| -> Result<Vec<Scored>, ()> {
                Ok(pts
                    .iter()
                    .map(|p| Scored {
                        objectives: vec![Kriging::fit(sites, values, p, correlation)
                            .map_or(1e300, |k| k.objective)],
                        violation: 0.0,
                        margins: Vec::new(),
                    })
                    .collect())
            };
            let settings = nelder_mead::Settings {
                start: Some(start.clone()),
                step: 0.1,
                value_tolerance: 1e-6,
                point_tolerance: 1e-4,
            };
            let Ok(search) =
                nelder_mead::minimise(&box_, &settings, Budget::evaluations(60 * n), &mut f)
            else {
                continue;
            };
            let Some(e) = search
                .evaluations
                .iter()
                .min_by(|a, b| a.scored.objectives[0].total_cmp(&b.scored.objectives[0]))
            else {
                continue;
            };
            let better = best
                .as_ref()
                .is_none_or(|b| e.scored.objectives[0] < b.objective);
            if better {
                if let Some(k) = Kriging::fit(sites, values, &e.x, correlation) {
                    best = Some(k);
                }
            }
        }
        best
    }

    /// The prediction at `u`: mean and standard deviation (Jones et al. 1998, eqs. 7 and 9).
    fn predict(&self, u: &[f64]) -> (f64, f64) {
        let length: Vec<f64> = self.log_length.iter().map(|l| l.exp()).collect();
        let r = DVector::<f64>::from_iterator(
            self.sites.len(),
            self.sites
                .iter()
                .map(|s| correlate(self.correlation, &length, u, s)),
        );
        let mean = self.mu + r.dot(&self.weights);
        let r_r = self.cholesky.solve(&r);
        let one_r_r: f64 = r_r.iter().sum();
        let s2 = self.sigma2
            * (1.0 + self.nugget - r.dot(&r_r) + (1.0 - one_r_r).powi(2) / self.one_r_one);
        (mean, s2.max(0.0).sqrt())
    }
}

/// Values standardised to mean 0 and standard deviation 1 (1 when they are all equal).
struct Scale {
    mean: f64,
    sd: f64,
}

impl Scale {
    fn of(values: &[f64]) -> Scale {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        let sd = if var > 0.0 { var.sqrt() } else { 1.0 };
        Scale { mean, sd }
    }

    fn to(&self, v: f64) -> f64 {
        (v - self.mean) / self.sd
    }
}

/// The standard normal distribution function.
fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// The expected improvement below `best` of a normal prediction (Jones et al. 1998, eq. 15).
fn expected_improvement(best: f64, mean: f64, sd: f64) -> f64 {
    let gain = best - mean;
    if sd <= 1e-12 {
        return gain.max(0.0);
    }
    let z = gain / sd;
    let density = (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
    (gain * normal_cdf(z) + sd * density).max(0.0)
}

/// One kriged quantity (the objective, or the violation): its scale and model.
struct Model {
    scale: Scale,
    kriging: Kriging,
}

impl Model {
    fn train(
        sites: &[Vec<f64>],
        raw: &[f64],
        correlation: Correlation,
        starts: &[Vec<f64>],
    ) -> Option<Model> {
        let scale = Scale::of(raw);
        let values: Vec<f64> = raw.iter().map(|v| scale.to(*v)).collect();
        let kriging = Kriging::train(sites, &values, correlation, starts)?;
        Some(Model { scale, kriging })
    }

    /// The same length scales through the sites and values (scaled) given.
    fn refit(&self, sites: &[Vec<f64>], values: &[f64]) -> Option<Model> {
        let kriging = Kriging::fit(
            sites,
            values,
            &self.kriging.log_length,
            self.kriging.correlation,
        )?;
        Some(Model {
            scale: Scale {
                mean: self.scale.mean,
                sd: self.scale.sd,
            },
            kriging,
        })
    }
}

/// How the constraints are modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Constraints {
    None,
    /// Each constraint's signed margin, kriged on its own.
    Margins,
    /// The total violation, kriged (when the runs give no margins).
    Violation,
}

/// Minimises the single objective `f` gives over `problem`'s box.
pub fn minimise<F: Evaluate>(
    problem: &Problem,
    settings: &Settings,
    budget: Budget,
    f: &mut F,
) -> Result<Search, SearchError<F::Error>> {
    problem.check().map_err(SearchError::Problem)?;
    let n = problem.dimension();
    if settings.initial_points < 2 {
        return Err(SearchError::Problem(format!(
            "the initial design needs at least 2 points, not {}",
            settings.initial_points
        )));
    }
    if settings.batch == 0 {
        return Err(SearchError::Problem(
            "the batch needs at least 1 point".into(),
        ));
    }
    if let Some((x, _)) = settings.known.iter().find(|(x, _)| x.len() != n) {
        return Err(SearchError::Problem(format!(
            "a known point has {} values for {n} variables",
            x.len()
        )));
    }
    let to_x = |u: &[f64]| problem.from_unit(u);
    let to_u = |x: &[f64]| problem.to_unit(x);
    // A point as it will run, in unit-box coordinates.
    let snapped = |u: &[f64]| to_u(&to_x(u));

    let mut rng = Rng::new(settings.seed);
    let mut rec = Recorder::new(f, budget, 1);
    let mut sites: Vec<Vec<f64>> = Vec::new();
    let mut data: Vec<Scored> = Vec::new();
    for (x, s) in &settings.known {
        if s.objectives.len() != 1 {
            return Err(SearchError::Problem(
                "a known point has more than one objective".into(),
            ));
        }
        sites.push(to_u(x));
        data.push(s.clone());
    }

    // The Latin hypercube: each variable's range cut in as many strata as points, one point in
    // each, the strata paired at random.
    let m = settings.initial_points;
    let mut design: Vec<Vec<f64>> = vec![vec![0.0; n]; m];
    for i in 0..n {
        let mut strata: Vec<usize> = (0..m).collect();
        for k in (1..m).rev() {
            strata.swap(k, rng.below(k + 1));
        }
        for (point, s) in design.iter_mut().zip(strata) {
            point[i] = (s as f64 + rng.uniform()) / m as f64;
        }
    }
    let mut first: Vec<Vec<f64>> = design.iter().map(|u| to_x(u)).collect();
    first.truncate(rec.remaining());
    let scored = rec.batch(first.clone(), 0)?;
    for (x, s) in first.iter().zip(scored) {
        sites.push(to_u(x));
        data.push(s);
    }

    // The last fits' length scales: the objective's, then each constraint model's.
    let mut last: Vec<Option<Vec<f64>>> = Vec::new();
    let mut generation = 0;
    let stop = loop {
        if let Some(stop) = rec.exhausted() {
            break stop;
        }
        generation += 1;
        // What is kriged: the objective, then each constraint's margin when every run gives
        // them, else the total violation once some run broke a constraint.
        let margins = data[0].margins.len();
        let mut series: Vec<Vec<f64>> = vec![data.iter().map(|s| s.objectives[0]).collect()];
        let by_margin = margins > 0 && data.iter().all(|s| s.margins.len() == margins);
        if by_margin {
            for j in 0..margins {
                series.push(data.iter().map(|s| s.margins[j]).collect());
            }
        } else if data.iter().any(|s| s.violation > 0.0) {
            series.push(data.iter().map(|s| s.violation).collect());
        }
        last.resize(series.len(), None);
        let (lo, hi) = (LENGTH_BOUNDS.0.ln(), LENGTH_BOUNDS.1.ln());
        let mut models: Vec<Option<Model>> = Vec::new();
        for (values, last) in series.iter().zip(last.iter_mut()) {
            let mut starts = vec![last.clone().unwrap_or_else(|| vec![0.2f64.ln(); n])];
            for _ in 0..settings.likelihood_starts {
                starts.push((0..n).map(|_| lo + rng.uniform() * (hi - lo)).collect());
            }
            let m = Model::train(&sites, values, settings.correlation, &starts);
            *last = m.as_ref().map(|m| m.kriging.log_length.clone());
            models.push(m);
        }
        // A constraint model that could not be fitted counts as no information (probability 1).
        let constraint_kind = if by_margin {
            Constraints::Margins
        } else if series.len() > 1 {
            Constraints::Violation
        } else {
            Constraints::None
        };

        // The believer's data: the sites, and each series scaled as its model sees it.
        let mut b_sites = sites.clone();
        let mut b_values: Vec<Vec<f64>> = series
            .iter()
            .zip(&models)
            .map(|(v, m)| match m {
                Some(m) => v.iter().map(|x| m.scale.to(*x)).collect(),
                None => Vec::new(),
            })
            .collect();
        let mut feasible_best: Option<f64> = data
            .iter()
            .filter(|s| s.feasible())
            .map(|s| s.objectives[0])
            .min_by(f64::total_cmp);
        let mut least_violation = data
            .iter()
            .map(|s| s.violation)
            .fold(f64::INFINITY, f64::min);

        let mut batch: Vec<Vec<f64>> = Vec::new();
        for _ in 0..settings.batch {
            // The probability that every constraint holds at u (1 without constraint models).
            let feasible_probability = |u: &[f64]| -> f64 {
                models[1..]
                    .iter()
                    .flatten()
                    .map(|m| {
                        let (mean, sd) = m.kriging.predict(u);
                        let zero = m.scale.to(0.0);
                        if sd <= 1e-12 {
                            (mean <= zero) as u8 as f64
                        } else {
                            normal_cdf((zero - mean) / sd)
                        }
                    })
                    .product()
            };
            let acquisition = |u: &[f64]| -> (f64, f64) {
                let u = snapped(u);
                let objective = models[0].as_ref();
                let sd = objective.map_or(0.0, |o| o.kriging.predict(&u).1);
                match (objective, feasible_best, constraint_kind) {
                    (Some(o), Some(best), _) => {
                        let (mean, sd) = o.kriging.predict(&u);
                        let ei = expected_improvement(o.scale.to(best), mean, sd);
                        (ei * feasible_probability(&u), sd)
                    }
                    // Nothing feasible yet: feasibility first (Deb's rule).
                    (_, None, Constraints::Margins) => (feasible_probability(&u), sd),
                    (_, None, Constraints::Violation) => match &models[1] {
                        Some(v) => {
                            let (mean, sd) = v.kriging.predict(&u);
                            (
                                expected_improvement(v.scale.to(least_violation), mean, sd),
                                sd,
                            )
                        }
                        None => (0.0, sd),
                    },
                    _ => (0.0, sd),
                }
            };
            let chosen = maximise(
                n,
                settings,
                &mut rng,
                &acquisition,
                &snapped,
                &b_sites,
                &sites,
            );
            let u = snapped(&chosen);
            // The kriging believer: the models' own predictions at the chosen point become data.
            let predicted: Vec<Option<f64>> = models
                .iter()
                .map(|m| m.as_ref().map(|m| m.kriging.predict(&u).0))
                .collect();
            let raw = |k: usize| {
                let m = models[k].as_ref()?;
                Some(m.scale.mean + m.scale.sd * predicted[k]?)
            };
            let believed_feasible = match constraint_kind {
                Constraints::None => true,
                Constraints::Margins => (1..models.len()).all(|k| raw(k).is_none_or(|g| g <= 0.0)),
                Constraints::Violation => raw(1).is_none_or(|v| v <= 0.0),
            };
            if constraint_kind == Constraints::Violation {
                if let Some(v) = raw(1) {
                    least_violation = least_violation.min(v.max(0.0));
                }
            }
            if believed_feasible {
                if let (Some(f), Some(best)) = (raw(0), feasible_best) {
                    feasible_best = Some(best.min(f));
                }
            }
            for (values, p) in b_values.iter_mut().zip(&predicted) {
                if let Some(p) = p {
                    values.push(*p);
                }
            }
            b_sites.push(u.clone());
            batch.push(to_x(&u));
            if batch.len() < settings.batch {
                models = models
                    .into_iter()
                    .zip(&b_values)
                    .map(|(m, v)| m.and_then(|m| m.refit(&b_sites, v)))
                    .collect();
            }
        }
        batch.truncate(rec.remaining());
        let scored = rec.batch(batch.clone(), generation)?;
        for (x, s) in batch.iter().zip(scored) {
            sites.push(to_u(x));
            data.push(s);
        }
    };
    Ok(rec.finish(stop))
}

/// The point of the unit box of largest `acquisition` (its value, and the prediction's standard
/// deviation for ties) among seeded random candidates, the best few polished by Nelder-Mead,
/// whose rounded point is not one of `taken`. When nothing improves anywhere (every value 0),
/// the point of largest uncertainty; when every candidate is taken, a random one.
fn maximise(
    n: usize,
    settings: &Settings,
    rng: &mut Rng,
    acquisition: &dyn Fn(&[f64]) -> (f64, f64),
    snapped: &dyn Fn(&[f64]) -> Vec<f64>,
    taken: &[Vec<f64>],
    evaluated: &[Vec<f64>],
) -> Vec<f64> {
    let count = settings.candidates_per_variable * n;
    let mut candidates: Vec<Vec<f64>> = (0..count)
        .map(|_| (0..n).map(|_| rng.uniform()).collect())
        .collect();
    // Near the evaluated points too: the improvement is often largest close to the best.
    for _ in 0..count / 4 {
        let centre = &evaluated[rng.below(evaluated.len())];
        candidates.push(
            centre
                .iter()
                .map(|c| (c + 0.1 * (rng.uniform() - 0.5)).clamp(0.0, 1.0))
                .collect(),
        );
    }
    let is_taken = |u: &[f64]| {
        let s = snapped(u);
        taken
            .iter()
            .any(|t| t.iter().zip(&s).all(|(a, b)| (a - b).abs() <= 1e-9))
    };
    let scores: Vec<(f64, f64)> = candidates.iter().map(|u| acquisition(u)).collect();
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| {
        scores[b]
            .0
            .total_cmp(&scores[a].0)
            .then(scores[b].1.total_cmp(&scores[a].1))
            .then(a.cmp(&b))
    });
    let improving = scores[order[0]].0 > 0.0;
    if !improving {
        // Nothing improves: the most uncertain free candidate.
        order.sort_by(|&a, &b| scores[b].1.total_cmp(&scores[a].1).then(a.cmp(&b)));
        return order
            .iter()
            .map(|&i| candidates[i].clone())
            .find(|u| !is_taken(u))
            .unwrap_or_else(|| candidates[order[0]].clone());
    }
    // Polish the best few free candidates.
    let unit = Problem::continuous(vec![0.0; n], vec![1.0; n]);
    let mut best: Option<(f64, Vec<f64>)> = None;
    for &i in order.iter().filter(|&&i| !is_taken(&candidates[i])).take(3) {
        let mut f = |pts: &[Vec<f64>]| -> Result<Vec<Scored>, ()> {
            Ok(pts
                .iter()
                .map(|u| Scored {
                    objectives: vec![if is_taken(u) { 0.0 } else { -acquisition(u).0 }],
                    violation: 0.0,
                    margins: Vec::new(),
                })
                .collect())
        };
        let s = nelder_mead::Settings {
            start: Some(candidates[i].clone()),
            step: 0.02,
            value_tolerance: 1e-12,
            point_tolerance: 1e-6,
        };
        if let Ok(search) = nelder_mead::minimise(&unit, &s, Budget::evaluations(40 * n), &mut f) {
            for e in search.evaluations {
                let value = -e.scored.objectives[0];
                if value > 0.0 && best.as_ref().is_none_or(|(b, _)| value > *b) {
                    best = Some((value, e.x));
                }
            }
        }
    }
    if let Some((_, u)) = best {
        return u;
    }
    order
        .iter()
        .map(|&i| candidates[i].clone())
        .find(|u| !is_taken(u))
        .unwrap_or_else(|| (0..n).map(|_| rng.uniform()).collect())
}

#[cfg(test)]
mod tests {
    use super::super::test_problems::{branin, hartmann3, sphere, unconstrained};
    use super::*;

    fn best(search: &Search) -> f64 {
        search
            .evaluations
            .iter()
            .filter(|e| e.scored.feasible())
            .map(|e| e.scored.objectives[0])
            .fold(f64::INFINITY, f64::min)
    }

    fn branin_problem() -> Problem {
        Problem::continuous(vec![-5.0, 0.0], vec![10.0, 15.0])
    }

    #[test]
    fn branin_reaches_its_minimum_in_forty_evaluations() {
        // Branin (Dixon and Szego 1978; Jones et al. 1998): minimum 0.397887 at (-pi, 12.275),
        // (pi, 2.275) and (9.42478, 2.475). Budget and tolerance fixed beforehand: 40
        // evaluations (10 of them the Latin hypercube), best within 1e-2 of the minimum.
        let search = minimise(
            &branin_problem(),
            &Settings::new(1, 10, 1),
            Budget::evaluations(40),
            &mut unconstrained(branin),
        )
        .unwrap();
        assert_eq!(search.evaluations.len(), 40);
        let b = best(&search);
        assert!((b - 0.397887).abs() <= 1e-2, "best {b}");
    }

    #[test]
    fn branin_in_batches_of_two_and_with_the_squared_exponential() {
        // Batches of two by the kriging believer: budget 50 evaluations, within 1e-2; the
        // squared-exponential correlation, one point a step: 40 evaluations, within 1e-2.
        let search = minimise(
            &branin_problem(),
            &Settings::new(2, 10, 2),
            Budget::evaluations(50),
            &mut unconstrained(branin),
        )
        .unwrap();
        assert!(search.evaluations[10..]
            .chunks(2)
            .all(|c| c.iter().all(|e| e.generation == c[0].generation)));
        let b = best(&search);
        assert!((b - 0.397887).abs() <= 1e-2, "batches of two: best {b}");
        let mut s = Settings::new(3, 10, 1);
        s.correlation = Correlation::SquaredExponential;
        let search = minimise(
            &branin_problem(),
            &s,
            Budget::evaluations(40),
            &mut unconstrained(branin),
        )
        .unwrap();
        let b = best(&search);
        assert!(
            (b - 0.397887).abs() <= 1e-2,
            "squared exponential: best {b}"
        );
    }

    #[test]
    fn hartmann3_reaches_its_minimum_in_fifty_evaluations() {
        // Hartmann-3 (Hartman 1973; Dixon and Szego 1978; Jones et al. 1998): minimum -3.86278
        // at (0.114614, 0.555649, 0.852547) in [0, 1]^3. Budget and tolerance fixed beforehand:
        // 50 evaluations (15 of them the Latin hypercube), best within 2e-2 of the minimum.
        let search = minimise(
            &Problem::continuous(vec![0.0; 3], vec![1.0; 3]),
            &Settings::new(1, 15, 1),
            Budget::evaluations(50),
            &mut unconstrained(hartmann3),
        )
        .unwrap();
        let b = best(&search);
        assert!((b + 3.86278).abs() <= 2e-2, "best {b}");
    }

    #[test]
    fn a_constraint_moves_the_minimum_to_its_boundary() {
        // Minimise x^2 + y^2 subject to x + y >= 1 in [-3, 3]^2: 1/2 at (1/2, 1/2) (Lagrange).
        // Budget and tolerance fixed beforehand: 40 evaluations, feasible, within 2e-2; with
        // the constraint's margin kriged, and with only the total violation.
        for with_margin in [true, false] {
            let mut f = |pts: &[Vec<f64>]| -> Result<Vec<Scored>, ()> {
                Ok(pts
                    .iter()
                    .map(|x| {
                        let margin = 1.0 - x[0] - x[1];
                        Scored {
                            objectives: vec![x[0] * x[0] + x[1] * x[1]],
                            violation: margin.max(0.0),
                            margins: if with_margin { vec![margin] } else { vec![] },
                        }
                    })
                    .collect())
            };
            let search = minimise(
                &Problem::continuous(vec![-3.0; 2], vec![3.0; 2]),
                &Settings::new(4, 10, 1),
                Budget::evaluations(40),
                &mut f,
            )
            .unwrap();
            let b = best(&search);
            assert!((b - 0.5).abs() <= 2e-2, "margin {with_margin}: best {b}");
        }
    }

    #[test]
    fn integers_stay_whole_no_point_runs_twice_and_a_seed_repeats() {
        // The sphere centred on (2, -3) over the whole numbers of [-5, 5]^2: the minimum 0 is at
        // a grid point. Budget fixed beforehand: 30 of the 121 points.
        let mut p = Problem::continuous(vec![-5.0; 2], vec![5.0; 2]);
        p.integer = vec![true, true];
        let f = |x: &[f64]| sphere(x, &[2.0, -3.0]);
        let run = || {
            minimise(
                &p,
                &Settings::new(9, 6, 2),
                Budget::evaluations(30),
                &mut unconstrained(f),
            )
            .unwrap()
        };
        let search = run();
        assert!(search
            .evaluations
            .iter()
            .all(|e| e.x.iter().all(|v| v.fract() == 0.0)));
        let mut xs: Vec<Vec<u64>> = search
            .evaluations
            .iter()
            .map(|e| e.x.iter().map(|v| v.to_bits()).collect())
            .collect();
        xs.sort();
        xs.dedup();
        assert_eq!(xs.len(), 30, "a point ran twice");
        assert_eq!(best(&search), 0.0);
        assert_eq!(run().evaluations, search.evaluations);
    }

    #[test]
    fn a_shorter_search_is_the_start_of_a_longer_one() {
        // The batch is cut at the budget, never chosen differently: 23 evaluations are the
        // first 23 of 30 (in batches of 2, so the cut falls inside a batch).
        let run = |budget| {
            minimise(
                &branin_problem(),
                &Settings::new(5, 7, 2),
                Budget::evaluations(budget),
                &mut unconstrained(branin),
            )
            .unwrap()
            .evaluations
        };
        let (short, long) = (run(23), run(30));
        assert_eq!(short[..], long[..23]);
    }

    #[test]
    fn bad_settings_are_refused() {
        let e = minimise(
            &branin_problem(),
            &Settings::new(1, 1, 1),
            Budget::evaluations(10),
            &mut unconstrained(branin),
        );
        assert!(matches!(e, Err(SearchError::Problem(m)) if m.contains("at least 2")));
    }
}
