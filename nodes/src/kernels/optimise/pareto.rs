//! Pareto dominance under constraints, the non-dominated sort and crowding distance of NSGA-II
//! (Deb, Pratap, Agarwal and Meyarivan 2002), and the hypervolume a set of points dominates.

use std::cmp::Ordering;

use super::{Evaluation, Scored};

/// Whether `a` dominates `b` by Deb's constraint-domination rules: a feasible point beats an
/// infeasible one, of two infeasible points the smaller violation wins, and of two feasible
/// points `a` dominates when it is no worse in every objective and better in one.
pub fn dominates(a: &Scored, b: &Scored) -> bool {
    match (a.feasible(), b.feasible()) {
        (true, false) => true,
        (false, true) => false,
        (false, false) => a.violation < b.violation,
        (true, true) => {
            let mut better = false;
            for (x, y) in a.objectives.iter().zip(&b.objectives) {
                if x > y {
                    return false;
                }
                better |= x < y;
            }
            better
        }
    }
}

/// The fronts of the fast non-dominated sort: front 0 is dominated by no point, front k only by
/// points of the fronts before it. Each front lists indices in increasing order.
pub fn fronts(points: &[&Scored]) -> Vec<Vec<usize>> {
    let n = points.len();
    let mut dominated_by = vec![0usize; n];
    let mut dominating: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            if dominates(points[i], points[j]) {
                dominating[i].push(j);
                dominated_by[j] += 1;
            } else if dominates(points[j], points[i]) {
                dominating[j].push(i);
                dominated_by[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominating[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(current);
        current = next;
    }
    fronts
}

/// The crowding distance of each point of one front (same order as `front`): the sum over the
/// objectives of the normalised gap between its two neighbours; the extremes get infinity so
/// that they are always kept.
pub fn crowding(points: &[&Scored], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    let mut distance = vec![0.0; n];
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let objectives = points[front[0]].objectives.len();
    let mut order: Vec<usize> = (0..n).collect();
    for m in 0..objectives {
        let value = |k: usize| points[front[k]].objectives[m];
        order.sort_by(|&a, &b| value(a).total_cmp(&value(b)).then(a.cmp(&b)));
        let (lo, hi) = (value(order[0]), value(order[n - 1]));
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        if hi > lo {
            for k in 1..n - 1 {
                distance[order[k]] += (value(order[k + 1]) - value(order[k - 1])) / (hi - lo);
            }
        }
    }
    distance
}

/// Indices (increasing) of the feasible points no other feasible point dominates: the Pareto
/// set of `points`. Equal points are all kept.
pub fn pareto_set(points: &[&Scored]) -> Vec<usize> {
    let feasible: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].feasible())
        .collect();
    feasible
        .iter()
        .copied()
        .filter(|&i| !feasible.iter().any(|&j| dominates(points[j], points[i])))
        .collect()
}

/// The area that 2-objective points (both minimised) dominate inside the box up to
/// `reference`, exact. Points not better than the reference in both objectives add nothing.
pub fn hypervolume_2d(points: &[[f64; 2]], reference: [f64; 2]) -> f64 {
    let mut inside: Vec<[f64; 2]> = points
        .iter()
        .copied()
        .filter(|p| p[0] < reference[0] && p[1] < reference[1])
        .collect();
    inside.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut area = 0.0;
    let mut ceiling = reference[1];
    for p in inside {
        if p[1] < ceiling {
            area += (reference[0] - p[0]) * (ceiling - p[1]);
            ceiling = p[1];
        }
    }
    area
}

/// The hypervolume of any number of objectives (all minimised) by slicing along the last
/// objective (exact; the cost grows fast with the objectives, fine for the few a design has).
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> f64 {
    let inside: Vec<&Vec<f64>> = points
        .iter()
        .filter(|p| p.iter().zip(reference).all(|(v, r)| v < r))
        .collect();
    match reference.len() {
        0 => 0.0,
        1 => inside
            .iter()
            .map(|p| reference[0] - p[0])
            .fold(0.0, f64::max),
        2 => hypervolume_2d(
            &inside.iter().map(|p| [p[0], p[1]]).collect::<Vec<_>>(),
            [reference[0], reference[1]],
        ),
        m => {
            let mut levels: Vec<f64> = inside.iter().map(|p| p[m - 1]).collect();
            levels.sort_by(f64::total_cmp);
            levels.dedup();
            levels.push(reference[m - 1]);
            let mut volume = 0.0;
            for w in levels.windows(2) {
                let slice: Vec<Vec<f64>> = inside
                    .iter()
                    .filter(|p| p[m - 1] <= w[0])
                    .map(|p| p[..m - 1].to_vec())
                    .collect();
                volume += hypervolume(&slice, &reference[..m - 1]) * (w[1] - w[0]);
            }
            volume
        }
    }
}

/// The state of a search after each generation: the best feasible value of each objective so
/// far and the hypervolume the feasible points so far dominate up to `reference`.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    pub generation: usize,
    /// Evaluations up to and including this generation.
    pub evaluations: usize,
    /// Per objective; `None` while no point is feasible.
    pub best: Vec<Option<f64>>,
    pub hypervolume: f64,
}

/// The progress after each generation of `evaluations` (in the order they were made).
pub fn history(evaluations: &[Evaluation], reference: &[f64]) -> Vec<Progress> {
    let mut out: Vec<Progress> = Vec::new();
    let mut archive: Vec<Vec<f64>> = Vec::new();
    let mut best: Vec<Option<f64>> = vec![None; reference.len()];
    for (k, e) in evaluations.iter().enumerate() {
        if e.scored.feasible() {
            for (b, &v) in best.iter_mut().zip(&e.scored.objectives) {
                *b = Some(b.map_or(v, |b: f64| b.min(v)));
            }
            let o = &e.scored.objectives;
            if !archive.iter().any(|a| weakly_dominates(a, o)) {
                archive.retain(|a| !weakly_dominates(o, a));
                archive.push(o.clone());
            }
        }
        let last_of_generation = evaluations
            .get(k + 1)
            .is_none_or(|n| n.generation != e.generation);
        if last_of_generation {
            out.push(Progress {
                generation: e.generation,
                evaluations: k + 1,
                best: best.clone(),
                hypervolume: hypervolume(&archive, reference),
            });
        }
    }
    out
}

fn weakly_dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y)
}

/// A reference point for the hypervolume of a search that has no given one: the worst
/// feasible value of each objective plus a tenth of its range (or of its size when the range
/// is zero), so that the extremes of the front count. `None` when no point is feasible.
pub fn reference_point(evaluations: &[Evaluation], objectives: usize) -> Option<Vec<f64>> {
    let feasible: Vec<&Vec<f64>> = evaluations
        .iter()
        .filter(|e| e.scored.feasible())
        .map(|e| &e.scored.objectives)
        .collect();
    if feasible.is_empty() {
        return None;
    }
    Some(
        (0..objectives)
            .map(|m| {
                let (lo, hi) = feasible
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |a, o| {
                        (a.0.min(o[m]), a.1.max(o[m]))
                    });
                let span = if hi > lo { hi - lo } else { hi.abs().max(1.0) };
                hi + 0.1 * span
            })
            .collect(),
    )
}

/// Orders two scored points for a single objective by Deb's rules: feasible before infeasible,
/// infeasible by violation, feasible by the objective.
pub fn compare_single(a: &Scored, b: &Scored) -> Ordering {
    match (a.feasible(), b.feasible()) {
        (true, false) => Ordering::Less,
        (false, true) => Ordering::Greater,
        (false, false) => a.violation.total_cmp(&b.violation),
        (true, true) => a.objectives[0].total_cmp(&b.objectives[0]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(o: &[f64], violation: f64) -> Scored {
        Scored {
            objectives: o.to_vec(),
            violation,
            margins: Vec::new(),
        }
    }

    #[test]
    fn deb_rules_order_feasible_then_violation_then_objectives() {
        assert!(dominates(&s(&[9.0, 9.0], 0.0), &s(&[0.0, 0.0], 0.1)));
        assert!(dominates(&s(&[9.0], 0.1), &s(&[0.0], 0.2)));
        assert!(dominates(&s(&[1.0, 2.0], 0.0), &s(&[1.0, 3.0], 0.0)));
        assert!(!dominates(&s(&[1.0, 2.0], 0.0), &s(&[1.0, 2.0], 0.0)));
        assert!(!dominates(&s(&[1.0, 3.0], 0.0), &s(&[2.0, 2.0], 0.0)));
    }

    #[test]
    fn fronts_layer_the_points() {
        let p = [
            s(&[1.0, 4.0], 0.0),
            s(&[2.0, 2.0], 0.0),
            s(&[3.0, 3.0], 0.0),
            s(&[4.0, 1.0], 0.0),
            s(&[5.0, 5.0], 0.0),
            s(&[0.0, 0.0], 1.0),
        ];
        let r: Vec<&Scored> = p.iter().collect();
        assert_eq!(fronts(&r), vec![vec![0, 1, 3], vec![2], vec![4], vec![5]]);
        assert_eq!(pareto_set(&r), vec![0, 1, 3]);
        // The middle point of the first front: gaps (4 - 1) / 3 and (4 - 1) / 3.
        let c = crowding(&r, &[0, 1, 3]);
        assert!(c[0].is_infinite() && c[2].is_infinite());
        assert!((c[1] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn hypervolume_of_a_staircase_is_its_area() {
        // Three steps to (4, 4), counted by hand from the left: (1,3) adds (4-1)(4-3) = 3,
        // (2,2) adds (4-2)(3-2) = 2, (3,1) adds (4-3)(2-1) = 1; (5,0) and (2.5,2.5) add nothing.
        let p = [[3.0, 1.0], [1.0, 3.0], [2.0, 2.0], [5.0, 0.0], [2.5, 2.5]];
        assert!((hypervolume_2d(&p, [4.0, 4.0]) - 6.0).abs() < 1e-12);
        let v: Vec<Vec<f64>> = p.iter().map(|p| p.to_vec()).collect();
        assert!((hypervolume(&v, &[4.0, 4.0]) - 6.0).abs() < 1e-12);
        // One point in 3-D: the box to the reference.
        assert!((hypervolume(&[vec![1.0, 2.0, 3.0]], &[2.0, 4.0, 7.0]) - 8.0).abs() < 1e-12);
        // Two boxes overlapping in 3-D: 1x2x4 + 2x1x4 - 1x1x4 (inclusion-exclusion).
        let two = [vec![1.0, 2.0, 3.0], vec![0.0, 3.0, 3.0]];
        assert!((hypervolume(&two, &[2.0, 4.0, 7.0]) - 12.0).abs() < 1e-12);
    }

    #[test]
    fn history_tracks_best_and_hypervolume_per_generation() {
        let e = |o: [f64; 2], v: f64, g: usize| Evaluation {
            x: vec![],
            scored: s(&o, v),
            generation: g,
        };
        let evals = [
            e([3.0, 3.0], 0.0, 0),
            e([0.0, 0.0], 1.0, 0),
            e([1.0, 3.0], 0.0, 1),
            e([3.0, 1.0], 0.0, 1),
        ];
        let h = history(&evals, &[4.0, 4.0]);
        assert_eq!(h.len(), 2);
        assert_eq!(h[0].evaluations, 2);
        assert_eq!(h[0].best, vec![Some(3.0), Some(3.0)]);
        assert!((h[0].hypervolume - 1.0).abs() < 1e-12);
        assert_eq!(h[1].best, vec![Some(1.0), Some(1.0)]);
        // (1,3) and (3,1) to (4,4): 3 + 3 less their 1x1 overlap; (3,3) is dominated.
        assert!((h[1].hypervolume - 5.0).abs() < 1e-12);
    }
}
