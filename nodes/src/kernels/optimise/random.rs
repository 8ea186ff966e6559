//! Random search (Brooks 1958; Bergstra and Bengio 2012): independent points drawn uniformly
//! in the box, evaluated in batches. The baseline any other method must beat at the same
//! budget; it learns nothing from the runs, so it is the same search whatever they give.

use super::{Budget, Evaluate, Problem, Recorder, Rng, Search, SearchError};

#[derive(Clone, Debug)]
pub struct Settings {
    pub seed: u64,
    /// Points per batch (evaluated together, e.g. in parallel).
    pub batch: usize,
    /// Points evaluated first, before the random ones (e.g. a known design).
    pub initial: Vec<Vec<f64>>,
}

/// A point drawn uniformly in the box: a continuous variable uniform between its bounds, a
/// whole-number variable (an integer, a choice's index) equally likely to take each whole number
/// between its bounds.
fn draw(problem: &Problem, rng: &mut Rng) -> Vec<f64> {
    let mut x: Vec<f64> = (0..problem.dimension())
        .map(|i| {
            let (lo, hi) = (problem.lower[i], problem.upper[i]);
            if problem.integer[i] {
                // Each whole number owns the unit interval around it.
                let (first, last) = (lo.ceil(), hi.floor().max(lo.ceil()));
                first - 0.5 + rng.uniform() * (last - first + 1.0)
            } else {
                lo + rng.uniform() * (hi - lo)
            }
        })
        .collect();
    problem.snap(&mut x);
    x
}

/// Evaluates `settings.initial`, then uniform random points, `batch` at a time, until the
/// budget is spent. The k-th point depends only on the seed and k, not on the batch size or
/// on the budget (the last batch is cut at the budget).
pub fn search<F: Evaluate>(
    problem: &Problem,
    settings: &Settings,
    objectives: usize,
    budget: Budget,
    f: &mut F,
) -> Result<Search, SearchError<F::Error>> {
    problem.check().map_err(SearchError::Problem)?;
    let n = problem.dimension();
    if settings.batch == 0 {
        return Err(SearchError::Problem(
            "the batch must hold at least 1 point".into(),
        ));
    }
    if let Some(bad) = settings.initial.iter().find(|x| x.len() != n) {
        return Err(SearchError::Problem(format!(
            "an initial point has {} values for {n} variables",
            bad.len()
        )));
    }
    let mut rng = Rng::new(settings.seed);
    let mut rec = Recorder::new(f, budget, objectives);
    let mut initial = settings.initial.iter().cloned();
    let mut generation = 0;
    let stop = loop {
        if let Some(stop) = rec.exhausted() {
            break stop;
        }
        let size = settings.batch.min(rec.remaining());
        let points: Vec<Vec<f64>> = (0..size)
            .map(|_| match initial.next() {
                Some(mut x) => {
                    problem.snap(&mut x);
                    x
                }
                None => draw(problem, &mut rng),
            })
            .collect();
        rec.batch(points, generation)?;
        generation += 1;
    };
    Ok(rec.finish(stop))
}

#[cfg(test)]
mod tests {
    use super::super::test_problems::unconstrained;
    use super::*;

    fn settings(seed: u64, batch: usize) -> Settings {
        Settings {
            seed,
            batch,
            initial: Vec::new(),
        }
    }

    fn points(s: &Search) -> Vec<Vec<f64>> {
        s.evaluations.iter().map(|e| e.x.clone()).collect()
    }

    #[test]
    fn uniform_moments_and_whole_numbers_equally_likely() {
        // Analytic: a uniform variable on [a, b] has mean (a + b) / 2 and variance
        // (b - a)^2 / 12; a whole number drawn uniformly from {-2, ..., 2} (bounds -2.5, 2.4)
        // and a choice index from {0, 1, 2} each take every value with probability 1/5, 1/3.
        // Tolerances fixed beforehand: 20 000 points; the mean within 0.01 (b - a) and the
        // variance within 3 % (more than four standard errors each); each frequency within
        // 0.015 of its probability (about five standard errors).
        let problem = Problem {
            lower: vec![-1.0, 2.0, -2.5, 0.0],
            upper: vec![3.0, 2.5, 2.4, 2.0],
            integer: vec![false, false, true, true],
        };
        let n = 20_000;
        let mut f = unconstrained(|_| 0.0);
        let s = search(
            &problem,
            &settings(7, 16),
            1,
            Budget::evaluations(n),
            &mut f,
        )
        .unwrap();
        let xs = points(&s);
        assert_eq!(xs.len(), n);
        for (i, (a, b)) in [(-1.0, 3.0), (2.0, 2.5)].into_iter().enumerate() {
            let mean = xs.iter().map(|x| x[i]).sum::<f64>() / n as f64;
            let var = xs.iter().map(|x| (x[i] - mean).powi(2)).sum::<f64>() / n as f64;
            assert!((mean - (a + b) / 2.0).abs() < 0.01 * (b - a), "{i}: {mean}");
            let exact = (b - a) * (b - a) / 12.0;
            assert!(
                (var / exact - 1.0).abs() < 0.03,
                "{i}: {var} against {exact}"
            );
            assert!(xs.iter().all(|x| (a..=b).contains(&x[i])));
        }
        for (i, values) in [
            (2, vec![-2.0, -1.0, 0.0, 1.0, 2.0]),
            (3, vec![0.0, 1.0, 2.0]),
        ] {
            for v in &values {
                let share = xs.iter().filter(|x| x[i] == *v).count() as f64 / n as f64;
                let p = 1.0 / values.len() as f64;
                assert!((share - p).abs() < 0.015, "{i} = {v}: {share}");
            }
            assert!(xs.iter().all(|x| values.contains(&x[i])), "{i}");
        }
    }

    #[test]
    fn best_of_n_matches_the_order_statistic() {
        // Minimise |x| on [-1, 1]: |x| is uniform on [0, 1], so the best of N points has the
        // expectation 1 / (N + 1) (the smallest of N uniform numbers) and the standard
        // deviation about 1 / (N + 1). Mean over 400 seeds of the best of 99: 0.01, with a
        // standard error of 0.0005; tolerance fixed beforehand: 0.002.
        let problem = Problem::continuous(vec![-1.0], vec![1.0]);
        let seeds = 400;
        let mean = (0..seeds)
            .map(|seed| {
                let mut f = unconstrained(|x| x[0].abs());
                let s = search(
                    &problem,
                    &settings(seed, 4),
                    1,
                    Budget::evaluations(99),
                    &mut f,
                )
                .unwrap();
                s.evaluations
                    .iter()
                    .map(|e| e.scored.objectives[0])
                    .fold(f64::INFINITY, f64::min)
            })
            .sum::<f64>()
            / seeds as f64;
        assert!((mean - 0.01).abs() < 0.002, "{mean}");
    }

    #[test]
    fn the_points_depend_on_the_seed_only() {
        // The initial point first, then the same random points whatever the batch size and
        // the budget; another seed gives other points.
        let problem = Problem {
            lower: vec![0.0, 0.0],
            upper: vec![1.0, 4.0],
            integer: vec![false, true],
        };
        let run = |seed: u64, batch: usize, n: usize| {
            let mut f = unconstrained(|x| x[0]);
            let s = Settings {
                initial: vec![vec![0.25, 3.2]],
                ..settings(seed, batch)
            };
            search(&problem, &s, 1, Budget::evaluations(n), &mut f).unwrap()
        };
        let a = run(3, 1, 30);
        let b = run(3, 7, 30);
        let c = run(3, 4, 50);
        assert_eq!(points(&a), points(&b));
        assert_eq!(points(&a)[..], points(&c)[..30]);
        assert_eq!(points(&a)[0], vec![0.25, 3.0]);
        assert_ne!(points(&run(4, 1, 30))[1..], points(&a)[1..]);
        // Batches: 7 points each, the last cut at the budget.
        let sizes: Vec<usize> = (0..5)
            .map(|g| b.evaluations.iter().filter(|e| e.generation == g).count())
            .collect();
        assert_eq!(sizes, [7, 7, 7, 7, 2]);
        assert_eq!(b.stop, super::super::Stop::Evaluations);
    }
}
