//! NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002, "A fast and elitist multiobjective genetic
//! algorithm: NSGA-II", IEEE Trans. Evol. Comp. 6(2)): each generation breeds as many children
//! as there are parents by binary tournament (rank, then crowding), simulated binary crossover
//! and polynomial mutation (both in the bounded form of Deb's reference code), and keeps the
//! best half of parents and children by non-dominated sorting and crowding distance. Constraints
//! enter through the constraint-domination of [`dominates`](super::pareto::dominates).

use super::pareto::{crowding, fronts};
use super::{Budget, Evaluate, Problem, Recorder, Rng, Scored, Search, SearchError};

#[derive(Clone, Debug)]
pub struct Settings {
    /// Parents per generation (even, at least 4).
    pub population: usize,
    pub objectives: usize,
    pub seed: u64,
    /// Probability that a pair of parents is crossed.
    pub crossover_probability: f64,
    /// Distribution index of the crossover (larger: children nearer their parents).
    pub crossover_eta: f64,
    /// Probability that a variable mutates; `None`: one over the number of variables.
    pub mutation_probability: Option<f64>,
    /// Distribution index of the mutation.
    pub mutation_eta: f64,
    /// Points put in the first generation before the random ones (e.g. a known design).
    pub initial: Vec<Vec<f64>>,
}

impl Settings {
    /// The settings of Deb et al. 2002 for real-coded variables: crossover probability 0.9,
    /// mutation probability 1/n, distribution indices 20 and 20.
    pub fn new(population: usize, objectives: usize, seed: u64) -> Settings {
        Settings {
            population,
            objectives,
            seed,
            crossover_probability: 0.9,
            crossover_eta: 20.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            initial: Vec::new(),
        }
    }
}

struct Member {
    x: Vec<f64>,
    scored: Scored,
    rank: usize,
    crowding: f64,
}

/// Searches `problem` for the Pareto set of the objectives `f` gives.
pub fn search<F: Evaluate>(
    problem: &Problem,
    settings: &Settings,
    budget: Budget,
    f: &mut F,
) -> Result<Search, SearchError<F::Error>> {
    problem.check().map_err(SearchError::Problem)?;
    let n = problem.dimension();
    let size = settings.population;
    if size < 4 || !size.is_multiple_of(2) {
        return Err(SearchError::Problem(format!(
            "the population must be even and at least 4, not {size}"
        )));
    }
    if let Some(bad) = settings.initial.iter().find(|x| x.len() != n) {
        return Err(SearchError::Problem(format!(
            "an initial point has {} values for {n} variables",
            bad.len()
        )));
    }
    let mut rng = Rng::new(settings.seed);
    let mut rec = Recorder::new(f, budget, settings.objectives);

    let mut first: Vec<Vec<f64>> = settings.initial.iter().take(size).cloned().collect();
    while first.len() < size {
        first.push(
            (0..n)
                .map(|i| problem.lower[i] + rng.uniform() * (problem.upper[i] - problem.lower[i]))
                .collect(),
        );
    }
    for x in &mut first {
        problem.snap(x);
    }
    first.truncate(rec.remaining());
    let scored = rec.batch(first.clone(), 0)?;
    let mut population: Vec<Member> = first
        .into_iter()
        .zip(scored)
        .map(|(x, scored)| Member {
            x,
            scored,
            rank: 0,
            crowding: 0.0,
        })
        .collect();
    rank(&mut population);

    let pm = settings
        .mutation_probability
        .unwrap_or(1.0 / n as f64)
        .clamp(0.0, 1.0);
    let mut generation = 0;
    let stop = loop {
        if let Some(stop) = rec.exhausted() {
            break stop;
        }
        generation += 1;
        let mut children: Vec<Vec<f64>> = Vec::with_capacity(size);
        while children.len() < size {
            let a = tournament(&population, &mut rng);
            let b = tournament(&population, &mut rng);
            let (mut c1, mut c2) = (population[a].x.clone(), population[b].x.clone());
            if rng.uniform() <= settings.crossover_probability {
                sbx(problem, &mut c1, &mut c2, settings.crossover_eta, &mut rng);
            }
            for c in [&mut c1, &mut c2] {
                mutate(problem, c, pm, settings.mutation_eta, &mut rng);
                problem.snap(c);
            }
            children.push(c1);
            children.push(c2);
        }
        children.truncate(rec.remaining());
        let scored = rec.batch(children.clone(), generation)?;
        population.extend(children.into_iter().zip(scored).map(|(x, scored)| Member {
            x,
            scored,
            rank: 0,
            crowding: 0.0,
        }));
        population = survivors(population, size);
    };
    Ok(rec.finish(stop))
}

/// Sets each member's rank and crowding distance.
fn rank(population: &mut [Member]) {
    let scored: Vec<&Scored> = population.iter().map(|m| &m.scored).collect();
    let fr = fronts(&scored);
    let mut values = vec![(0, 0.0); population.len()];
    for (r, front) in fr.iter().enumerate() {
        for (&i, c) in front.iter().zip(crowding(&scored, front)) {
            values[i] = (r, c);
        }
    }
    for (m, (r, c)) in population.iter_mut().zip(values) {
        m.rank = r;
        m.crowding = c;
    }
}

/// The best `size` of parents and children: whole fronts in order, the last one cut by
/// crowding distance (the most isolated kept; ties by index, so the cut is deterministic).
fn survivors(mut all: Vec<Member>, size: usize) -> Vec<Member> {
    rank(&mut all);
    let mut order: Vec<usize> = (0..all.len()).collect();
    order.sort_by(|&a, &b| {
        all[a]
            .rank
            .cmp(&all[b].rank)
            .then(all[b].crowding.total_cmp(&all[a].crowding))
            .then(a.cmp(&b))
    });
    order.truncate(size);
    order.sort_unstable();
    let mut keep = vec![false; all.len()];
    for i in order {
        keep[i] = true;
    }
    let mut kept: Vec<Member> = all
        .into_iter()
        .zip(keep)
        .filter_map(|(m, k)| k.then_some(m))
        .collect();
    // Crowding is measured within the survivors' own fronts for the next tournaments.
    rank(&mut kept);
    kept
}

/// Binary tournament by the crowded comparison: the lower rank, then the larger crowding.
fn tournament(population: &[Member], rng: &mut Rng) -> usize {
    let a = rng.below(population.len());
    let b = rng.below(population.len());
    let (ma, mb) = (&population[a], &population[b]);
    if ma.rank < mb.rank || (ma.rank == mb.rank && ma.crowding >= mb.crowding) {
        a
    } else {
        b
    }
}

/// Simulated binary crossover (Deb and Agrawal 1995), bounded: each variable crosses with
/// probability 1/2, the spread drawn so that children stay in the box.
fn sbx(problem: &Problem, c1: &mut [f64], c2: &mut [f64], eta: f64, rng: &mut Rng) {
    for i in 0..c1.len() {
        let (lo, hi) = (problem.lower[i], problem.upper[i]);
        // Both draws are made for every variable so the stream does not depend on the values.
        let (cross, u, swap) = (rng.uniform(), rng.uniform(), rng.uniform());
        if cross > 0.5 || (c1[i] - c2[i]).abs() <= 1e-14 {
            continue;
        }
        let (y1, y2) = (c1[i].min(c2[i]), c1[i].max(c2[i]));
        let spread = |beta: f64| {
            let alpha = 2.0 - beta.powf(-(eta + 1.0));
            if u <= 1.0 / alpha {
                (u * alpha).powf(1.0 / (eta + 1.0))
            } else {
                (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
            }
        };
        let b1 = spread(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
        let b2 = spread(1.0 + 2.0 * (hi - y2) / (y2 - y1));
        let a = (0.5 * ((y1 + y2) - b1 * (y2 - y1))).clamp(lo, hi);
        let b = (0.5 * ((y1 + y2) + b2 * (y2 - y1))).clamp(lo, hi);
        (c1[i], c2[i]) = if swap <= 0.5 { (b, a) } else { (a, b) };
    }
}

/// Polynomial mutation (Deb and Goyal 1996), bounded.
fn mutate(problem: &Problem, x: &mut [f64], probability: f64, eta: f64, rng: &mut Rng) {
    for (i, v) in x.iter_mut().enumerate() {
        let (lo, hi) = (problem.lower[i], problem.upper[i]);
        let (m, u) = (rng.uniform(), rng.uniform());
        if m > probability || hi <= lo {
            continue;
        }
        let (d1, d2) = ((*v - lo) / (hi - lo), (hi - *v) / (hi - lo));
        let power = 1.0 / (eta + 1.0);
        let dq = if u <= 0.5 {
            let val = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
            val.powf(power) - 1.0
        } else {
            let val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
            1.0 - val.powf(power)
        };
        *v = (*v + dq * (hi - lo)).clamp(lo, hi);
    }
}

#[cfg(test)]
mod tests {
    use rayon::prelude::*;

    use super::super::pareto::{hypervolume_2d, pareto_set};
    use super::super::test_problems::{constr, constr_front, zdt};
    use super::super::Evaluation;
    use super::*;

    fn zdt_eval(second: bool) -> impl FnMut(&[Vec<f64>]) -> Result<Vec<Scored>, ()> {
        move |pts: &[Vec<f64>]| {
            Ok(pts
                .par_iter()
                .map(|x| Scored {
                    objectives: zdt(x, second).to_vec(),
                    violation: 0.0,
                    margins: Vec::new(),
                })
                .collect())
        }
    }

    fn front(search: &Search) -> Vec<&Evaluation> {
        let scored: Vec<&Scored> = search.evaluations.iter().map(|e| &e.scored).collect();
        pareto_set(&scored)
            .into_iter()
            .map(|i| &search.evaluations[i])
            .collect()
    }

    fn hv(front: &[&Evaluation]) -> f64 {
        let p: Vec<[f64; 2]> = front
            .iter()
            .map(|e| [e.scored.objectives[0], e.scored.objectives[1]])
            .collect();
        hypervolume_2d(&p, [1.1, 1.1])
    }

    /// ZDT with n = 30 variables, population 100, 250 generations (25 000 evaluations), as in
    /// Deb et al. 2002. The true front's hypervolume to (1.1, 1.1), integrated by hand:
    /// ZDT1 int_0^1 (1.1 - 1 + sqrt(f1)) df1 + 0.1 * 1.1 = 0.1 + 2/3 + 0.11 = 0.87667;
    /// ZDT2 0.1 + 1/3 + 0.11 = 0.54333. Tolerance fixed beforehand: at least 98 % of it, and
    /// every point of the found front within 0.01 of the true front's f2 at its f1.
    fn zdt_case(second: bool, true_hv: f64) {
        let p = Problem::continuous(vec![0.0; 30], vec![1.0; 30]);
        let s = Settings::new(100, 2, 7);
        let search = search(&p, &s, Budget::evaluations(25_000), &mut zdt_eval(second)).unwrap();
        assert_eq!(search.evaluations.len(), 25_000);
        let f = front(&search);
        let reached = hv(&f);
        assert!(
            reached >= 0.98 * true_hv,
            "hypervolume {reached} of {true_hv}"
        );
        for e in &f {
            let f1 = e.scored.objectives[0];
            let want = if second {
                1.0 - f1 * f1
            } else {
                1.0 - f1.sqrt()
            };
            assert!(
                (e.scored.objectives[1] - want).abs() <= 0.01,
                "{:?}",
                e.scored
            );
        }
    }

    #[test]
    fn zdt1_front_and_hypervolume() {
        zdt_case(false, 0.1 + 2.0 / 3.0 + 0.11);
    }

    #[test]
    fn zdt2_front_and_hypervolume() {
        zdt_case(true, 0.1 + 1.0 / 3.0 + 0.11);
    }

    #[test]
    fn constr_front_is_feasible_and_on_the_true_front() {
        // Deb et al. 2002's CONSTR with their setup: population 100, 250 generations. Every
        // front point must be feasible and within 0.01 (Euclidean, in objective space) of the
        // true front, sampled at 20 000 points, and the front must span f1 from below 0.40 to
        // above 0.99 (true: 7/18 = 0.389 to 1). The distance, not the relative error in f2:
        // where the front is steep (slope -7 / f1^2, about -46 at its left end) a point a hair
        // off in f1 is far off in f2.
        let p = Problem::continuous(vec![0.1, 0.0], vec![1.0, 5.0]);
        let mut f = |pts: &[Vec<f64>]| -> Result<Vec<Scored>, ()> {
            Ok(pts.iter().map(|x| constr(x)).collect())
        };
        let search = search(
            &p,
            &Settings::new(100, 2, 3),
            Budget::evaluations(25_000),
            &mut f,
        )
        .unwrap();
        let fr = front(&search);
        assert!(fr.len() > 20);
        let truth: Vec<[f64; 2]> = (0..=20_000)
            .map(|k| {
                let f1 = 7.0 / 18.0 + (1.0 - 7.0 / 18.0) * k as f64 / 20_000.0;
                [f1, constr_front(f1)]
            })
            .collect();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for e in &fr {
            assert!(e.scored.feasible());
            let (f1, f2) = (e.scored.objectives[0], e.scored.objectives[1]);
            let distance = truth
                .iter()
                .map(|t| (t[0] - f1).hypot(t[1] - f2))
                .fold(f64::INFINITY, f64::min);
            assert!(distance <= 0.01, "({f1}, {f2}) is {distance} off the front");
            lo = lo.min(f1);
            hi = hi.max(f1);
        }
        assert!(lo < 0.40 && hi > 0.99, "{lo} {hi}");
    }

    #[test]
    fn one_and_two_threads_give_the_same_search() {
        let p = Problem::continuous(vec![0.0; 10], vec![1.0; 10]);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                search(
                    &p,
                    &Settings::new(20, 2, 11),
                    Budget::evaluations(500),
                    &mut zdt_eval(false),
                )
                .unwrap()
                .evaluations
            })
        };
        assert_eq!(run(1), run(2));
    }

    #[test]
    fn bad_settings_are_refused() {
        let p = Problem::continuous(vec![0.0; 2], vec![1.0; 2]);
        let e = search(
            &p,
            &Settings::new(5, 2, 0),
            Budget::evaluations(10),
            &mut zdt_eval(false),
        );
        assert!(matches!(e, Err(SearchError::Problem(m)) if m.contains("even")));
        let bad = Problem::continuous(vec![1.0, 0.0], vec![0.0, 1.0]);
        let e = search(
            &bad,
            &Settings::new(4, 2, 0),
            Budget::evaluations(10),
            &mut zdt_eval(false),
        );
        assert!(matches!(e, Err(SearchError::Problem(m)) if m.contains("lower <= upper")));
    }
}
