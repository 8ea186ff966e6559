//! The Nelder-Mead simplex method for one objective in a box, derivative-free: the simplex
//! moves by reflection, expansion, contraction and shrinking (Nelder and Mead 1965, in the
//! order of Lagarias, Reeds, Wright and Wright 1998), with the dimension-adapted coefficients
//! of Gao and Han 2012 (the classic 1, 2, 1/2, 1/2 in two dimensions). Points are projected
//! into the box; constraints compare points by Deb's rules ([`compare_single`]), so the
//! simplex first walks to the feasible region and then down the objective.

use std::cmp::Ordering;

use super::pareto::compare_single;
use super::{Budget, Evaluate, Problem, Recorder, Scored, Search, SearchError, Stop};

#[derive(Clone, Debug)]
pub struct Settings {
    /// The starting point; the centre of the box when `None`.
    pub start: Option<Vec<f64>>,
    /// The initial simplex's edge as a fraction of each variable's range.
    pub step: f64,
    /// Converged when the simplex's values differ by at most this...
    pub value_tolerance: f64,
    /// ...and its vertices by at most this fraction of each variable's range.
    pub point_tolerance: f64,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            start: None,
            step: 0.1,
            value_tolerance: 1e-10,
            point_tolerance: 1e-8,
        }
    }
}

struct Vertex {
    /// Position in the unit box (the search's own coordinates).
    u: Vec<f64>,
    scored: Scored,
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
    let to_x = |u: &[f64]| problem.from_unit(u);
    let start: Vec<f64> = match &settings.start {
        Some(x0) if x0.len() != n => {
            return Err(SearchError::Problem(format!(
                "the start has {} values for {n} variables",
                x0.len()
            )))
        }
        Some(x0) => problem
            .to_unit(x0)
            .into_iter()
            .map(|t| t.clamp(0.0, 1.0))
            .collect(),
        None => vec![0.5; n],
    };
    // Each edge of the first simplex points into the box.
    let mut simplex_u = vec![start.clone()];
    for i in 0..n {
        let mut u = start.clone();
        u[i] += if u[i] + settings.step <= 1.0 {
            settings.step
        } else {
            -settings.step
        };
        simplex_u.push(u);
    }
    let mut rec = Recorder::new(f, budget, 1);
    let mut generation = 0;
    let take = rec.remaining().min(n + 1);
    let scored = rec.batch(simplex_u[..take].iter().map(|u| to_x(u)).collect(), 0)?;
    if take < n + 1 {
        return Ok(rec.finish(Stop::Evaluations));
    }
    let mut simplex: Vec<Vertex> = simplex_u
        .into_iter()
        .zip(scored)
        .map(|(u, scored)| Vertex { u, scored })
        .collect();

    let nf = n as f64;
    let (expand, contract, shrink) = if n >= 2 {
        (1.0 + 2.0 / nf, 0.75 - 1.0 / (2.0 * nf), 1.0 - 1.0 / nf)
    } else {
        (2.0, 0.5, 0.5)
    };
    let order = |a: &Vertex, b: &Vertex| compare_single(&a.scored, &b.scored);
    let stop = loop {
        simplex.sort_by(order);
        if converged(&simplex, settings) {
            break Stop::Converged;
        }
        if let Some(stop) = rec.exhausted() {
            break stop;
        }
        generation += 1;
        let centroid: Vec<f64> = (0..n)
            .map(|i| simplex[..n].iter().map(|v| v.u[i]).sum::<f64>() / nf)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&simplex[n].u)
                .map(|(c, w)| (c + t * (c - w)).clamp(0.0, 1.0))
                .collect()
        };
        let one = |rec: &mut Recorder<F>, u: Vec<f64>| -> Result<Vertex, SearchError<F::Error>> {
            let scored = rec.batch(vec![to_x(&u)], generation)?.remove(0);
            Ok(Vertex { u, scored })
        };
        let reflected = one(&mut rec, along(1.0))?;
        let accepted = if order(&reflected, &simplex[0]) == Ordering::Less {
            if rec.remaining() == 0 {
                Some(reflected)
            } else {
                let expanded = one(&mut rec, along(expand))?;
                Some(if order(&expanded, &reflected) == Ordering::Less {
                    expanded
                } else {
                    reflected
                })
            }
        } else if order(&reflected, &simplex[n - 1]) == Ordering::Less {
            Some(reflected)
        } else if rec.remaining() == 0 {
            None
        } else if order(&reflected, &simplex[n]) == Ordering::Less {
            let outside = one(&mut rec, along(contract))?;
            (order(&outside, &reflected) != Ordering::Greater).then_some(outside)
        } else {
            let inside = one(&mut rec, along(-contract))?;
            (order(&inside, &simplex[n]) == Ordering::Less).then_some(inside)
        };
        match accepted {
            Some(v) => simplex[n] = v,
            None => {
                if rec.remaining() < n {
                    break Stop::Evaluations;
                }
                let best = simplex[0].u.clone();
                let moved: Vec<Vec<f64>> = simplex[1..]
                    .iter()
                    .map(|v| {
                        v.u.iter()
                            .zip(&best)
                            .map(|(x, b)| b + shrink * (x - b))
                            .collect()
                    })
                    .collect();
                let scored = rec.batch(moved.iter().map(|u| to_x(u)).collect(), generation)?;
                for (k, (u, s)) in moved.into_iter().zip(scored).enumerate() {
                    simplex[k + 1] = Vertex { u, scored: s };
                }
            }
        }
    };
    Ok(rec.finish(stop))
}

fn converged(simplex: &[Vertex], settings: &Settings) -> bool {
    let best = &simplex[0];
    let values_close = simplex.iter().all(|v| {
        v.scored.feasible() == best.scored.feasible()
            && (v.scored.objectives[0] - best.scored.objectives[0]).abs()
                <= settings.value_tolerance
            && (v.scored.violation - best.scored.violation).abs() <= settings.value_tolerance
    });
    let points_close = simplex.iter().all(|v| {
        v.u.iter()
            .zip(&best.u)
            .all(|(a, b)| (a - b).abs() <= settings.point_tolerance)
    });
    values_close && points_close
}

#[cfg(test)]
mod tests {
    use super::super::test_problems::{rosenbrock, sphere, unconstrained};
    use super::*;

    fn best(search: &Search) -> &super::super::Evaluation {
        search
            .evaluations
            .iter()
            .min_by(|a, b| compare_single(&a.scored, &b.scored))
            .expect("evaluated")
    }

    #[test]
    fn rosenbrock_from_the_classic_start_reaches_one_one() {
        // Rosenbrock 1960: the minimum is 0 at (1, 1); the classic start (-1.2, 1). Budget and
        // tolerance fixed beforehand: 1000 evaluations, |x - (1, 1)| < 1e-4.
        let p = Problem::continuous(vec![-5.0; 2], vec![5.0; 2]);
        let s = Settings {
            start: Some(vec![-1.2, 1.0]),
            ..Settings::default()
        };
        let search = minimise(
            &p,
            &s,
            Budget::evaluations(1000),
            &mut unconstrained(rosenbrock),
        )
        .unwrap();
        let b = best(&search);
        assert!(search.evaluations.len() <= 1000);
        assert!(
            (b.x[0] - 1.0).abs() < 1e-4 && (b.x[1] - 1.0).abs() < 1e-4,
            "{:?}",
            b.x
        );
        assert!(b.scored.objectives[0] < 1e-8);
    }

    #[test]
    fn sphere_in_five_dimensions_and_against_a_bound() {
        // The sphere sum (x_i - c_i)^2: minimum 0 at c. Budget 3000 evaluations, value < 1e-8.
        let p = Problem::continuous(vec![-5.0; 5], vec![5.0; 5]);
        let c = [1.0, -2.0, 0.5, 3.0, -0.25];
        let f = |x: &[f64]| sphere(x, &c);
        let search = minimise(
            &p,
            &Settings::default(),
            Budget::evaluations(3000),
            &mut unconstrained(f),
        )
        .unwrap();
        assert!(best(&search).scored.objectives[0] < 1e-8);
        // With the centre outside the box [-1, 1]^5 the minimum is c projected on the box:
        // (1, -1, 0.5, 1, -0.25), value 1 + 4 = 5 (the clipped coordinates' squared gaps).
        let p = Problem::continuous(vec![-1.0; 5], vec![1.0; 5]);
        let search = minimise(
            &p,
            &Settings::default(),
            Budget::evaluations(3000),
            &mut unconstrained(f),
        )
        .unwrap();
        let b = best(&search);
        assert!((b.scored.objectives[0] - 5.0).abs() < 1e-6, "{:?}", b);
        for (x, want) in b.x.iter().zip([1.0, -1.0, 0.5, 1.0, -0.25]) {
            assert!((x - want).abs() < 1e-3, "{:?}", b.x);
        }
    }

    #[test]
    fn a_constraint_moves_the_minimum_to_its_boundary() {
        // Minimise x^2 + y^2 subject to x + y >= 1: the minimum is 1/2 at (1/2, 1/2)
        // (Lagrange). Budget 2000 evaluations; value within 1e-4, constraint held.
        let p = Problem::continuous(vec![-3.0; 2], vec![3.0; 2]);
        let mut f = |pts: &[Vec<f64>]| -> Result<Vec<Scored>, ()> {
            Ok(pts
                .iter()
                .map(|x| Scored {
                    objectives: vec![x[0] * x[0] + x[1] * x[1]],
                    violation: (1.0 - x[0] - x[1]).max(0.0),
                    margins: Vec::new(),
                })
                .collect())
        };
        let search = minimise(&p, &Settings::default(), Budget::evaluations(2000), &mut f).unwrap();
        let b = best(&search);
        assert!(b.scored.feasible());
        assert!((b.scored.objectives[0] - 0.5).abs() < 1e-4, "{:?}", b);
    }

    #[test]
    fn the_budget_is_never_exceeded_and_integers_stay_whole() {
        let mut p = Problem::continuous(vec![-10.0; 3], vec![10.0; 3]);
        p.integer[1] = true;
        let c = [0.3, 2.6, -1.0];
        let search = minimise(
            &p,
            &Settings::default(),
            Budget::evaluations(17),
            &mut unconstrained(|x| sphere(x, &c)),
        )
        .unwrap();
        assert_eq!(search.evaluations.len(), 17);
        assert_eq!(search.stop, Stop::Evaluations);
        assert!(search.evaluations.iter().all(|e| e.x[1].fract() == 0.0));
        let search = minimise(
            &p,
            &Settings::default(),
            Budget::evaluations(2000),
            &mut unconstrained(|x| sphere(x, &c)),
        )
        .unwrap();
        assert_eq!(best(&search).x[1], 3.0);
    }
}
