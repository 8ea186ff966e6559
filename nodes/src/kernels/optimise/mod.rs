//! Optimisation: search a box of design variables for the best values of one or more objectives
//! under constraints. The methods are written here rather than taken from a crate (see
//! docs/optimisation.md for the crates weighed and why): a derivative-free simplex for one
//! objective ([`nelder_mead`]), an evolutionary method for a Pareto set ([`nsga2`]), efficient
//! global optimisation on a Gaussian-process surrogate for one expensive objective ([`ego`]),
//! a uniform random search to measure them against ([`random`]), and the Pareto utilities they
//! share ([`pareto`]).
//!
//! Every method minimises; a caller negates an objective to maximise it. Every method asks for
//! its points in batches (a generation, a simplex) through one evaluation function, so a caller
//! may evaluate a batch in parallel; the random numbers are all drawn on the calling thread in a
//! fixed order, so a seed gives the same search whatever evaluates the batches.

pub mod ego;
pub mod nelder_mead;
pub mod nsga2;
pub mod pareto;
pub mod random;

use std::time::Instant;

/// The box a search stays in, and which variables take whole numbers only (an integer
/// variable, or the index of a choice).
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub integer: Vec<bool>,
}

impl Problem {
    /// A problem of continuous variables.
    pub fn continuous(lower: Vec<f64>, upper: Vec<f64>) -> Problem {
        let integer = vec![false; lower.len()];
        Problem {
            lower,
            upper,
            integer,
        }
    }

    pub fn dimension(&self) -> usize {
        self.lower.len()
    }

    /// Checks the box: as many bounds as variables, finite, lower <= upper.
    pub fn check(&self) -> Result<(), String> {
        let n = self.lower.len();
        if n == 0 {
            return Err("there are no variables".into());
        }
        if self.upper.len() != n || self.integer.len() != n {
            return Err(format!(
                "{n} lower bounds, {} upper bounds and {} integer flags",
                self.upper.len(),
                self.integer.len()
            ));
        }
        for (i, (lo, hi)) in self.lower.iter().zip(&self.upper).enumerate() {
            if !lo.is_finite() || !hi.is_finite() || lo > hi {
                return Err(format!(
                    "variable {i}: the bounds [{lo}, {hi}] must be finite with lower <= upper"
                ));
            }
        }
        Ok(())
    }

    /// The point of the box at unit-box coordinates `u` (0 the lower bound, 1 the upper), moved
    /// into the box and rounded as [`snap`](Problem::snap) does.
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        let mut x: Vec<f64> = u
            .iter()
            .enumerate()
            .map(|(i, &t)| self.lower[i] + t * (self.upper[i] - self.lower[i]))
            .collect();
        self.snap(&mut x);
        x
    }

    /// The unit-box coordinates of `x` (0 for a variable whose bounds are equal).
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .enumerate()
            .map(|(i, &v)| {
                let range = self.upper[i] - self.lower[i];
                if range > 0.0 {
                    (v - self.lower[i]) / range
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// The point moved into the box, whole-number variables rounded (to the nearest whole
    /// number inside the box).
    pub fn snap(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            let (lo, hi) = (self.lower[i], self.upper[i]);
            *v = v.clamp(lo, hi);
            if self.integer[i] {
                *v = v.round().clamp(lo.ceil(), hi.floor().max(lo.ceil()));
            }
        }
    }
}

/// What one evaluation found: the objectives (all minimised) and the total constraint
/// violation (0 when feasible; the amount by which the constraints are broken otherwise, so
/// that Deb's rules can prefer the less infeasible of two infeasible points).
#[derive(Clone, Debug, PartialEq)]
pub struct Scored {
    pub objectives: Vec<f64>,
    pub violation: f64,
    /// Each constraint's signed margin, at most 0 where it holds (e.g. the output minus its
    /// upper bound), for a method that models the constraints one by one (EGO); empty when the
    /// caller gives only the violation.
    pub margins: Vec<f64>,
}

impl Scored {
    pub fn feasible(&self) -> bool {
        self.violation <= 0.0
    }
}

/// One evaluated point of a search.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub x: Vec<f64>,
    pub scored: Scored,
    /// The batch it was asked for in (a generation; for the simplex, each step's batch).
    pub generation: usize,
}

/// When a search stops: after `evaluations` points, or at `deadline` (checked between batches,
/// so a batch started before the deadline finishes).
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    pub evaluations: usize,
    pub deadline: Option<Instant>,
}

impl Budget {
    pub fn evaluations(evaluations: usize) -> Budget {
        Budget {
            evaluations,
            deadline: None,
        }
    }

    fn out_of_time(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// Why a search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The evaluation budget is spent.
    Evaluations,
    /// The time budget is spent.
    Time,
    /// The method met its own convergence test.
    Converged,
}

/// A finished search: every evaluation in the order they were asked for, and why it stopped.
#[derive(Clone, Debug)]
pub struct Search {
    pub evaluations: Vec<Evaluation>,
    pub stop: Stop,
}

/// A search's failure: the evaluation function's own error, or a problem that cannot be
/// searched.
#[derive(Debug, PartialEq)]
pub enum SearchError<E> {
    Evaluate(E),
    Problem(String),
}

/// Evaluates points in batches; the answers come back in the order of the points.
pub trait Evaluate {
    type Error;
    fn evaluate(&mut self, points: &[Vec<f64>]) -> Result<Vec<Scored>, Self::Error>;
}

impl<E, F: FnMut(&[Vec<f64>]) -> Result<Vec<Scored>, E>> Evaluate for F {
    type Error = E;
    fn evaluate(&mut self, points: &[Vec<f64>]) -> Result<Vec<Scored>, E> {
        self(points)
    }
}

/// The bookkeeping every method shares: evaluates a batch within the budget and records it.
struct Recorder<'a, F> {
    f: &'a mut F,
    budget: Budget,
    objectives: usize,
    evaluations: Vec<Evaluation>,
}

impl<'a, F: Evaluate> Recorder<'a, F> {
    fn new(f: &'a mut F, budget: Budget, objectives: usize) -> Self {
        Recorder {
            f,
            budget,
            objectives,
            evaluations: Vec::new(),
        }
    }

    fn remaining(&self) -> usize {
        self.budget
            .evaluations
            .saturating_sub(self.evaluations.len())
    }

    /// Why the search must stop before its next batch, if it must.
    fn exhausted(&self) -> Option<Stop> {
        if self.remaining() == 0 {
            Some(Stop::Evaluations)
        } else if self.budget.out_of_time() {
            Some(Stop::Time)
        } else {
            None
        }
    }

    /// Evaluates `points` (already in the box) as one batch.
    fn batch(
        &mut self,
        points: Vec<Vec<f64>>,
        generation: usize,
    ) -> Result<Vec<Scored>, SearchError<F::Error>> {
        let scored = self.f.evaluate(&points).map_err(SearchError::Evaluate)?;
        if scored.len() != points.len() {
            return Err(SearchError::Problem(format!(
                "{} points were evaluated into {} results",
                points.len(),
                scored.len()
            )));
        }
        for s in &scored {
            if s.objectives.len() != self.objectives {
                return Err(SearchError::Problem(format!(
                    "an evaluation gave {} objectives, not {}",
                    s.objectives.len(),
                    self.objectives
                )));
            }
            if s.objectives.iter().chain(&s.margins).any(|v| v.is_nan()) || s.violation.is_nan() {
                return Err(SearchError::Problem(
                    "an evaluation gave NaN (not a number)".into(),
                ));
            }
        }
        self.evaluations
            .extend(points.into_iter().zip(&scored).map(|(x, s)| Evaluation {
                x,
                scored: s.clone(),
                generation,
            }));
        Ok(scored)
    }

    fn finish(self, stop: Stop) -> Search {
        Search {
            evaluations: self.evaluations,
            stop,
        }
    }
}

/// A small seeded generator (SplitMix64, Steele, Lea and Flood 2014): the search's only source
/// of randomness, so a seed reproduces a search exactly on any machine.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }
}

#[cfg(test)]
pub(crate) mod test_problems;
