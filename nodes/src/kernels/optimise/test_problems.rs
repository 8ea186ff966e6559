//! Published test problems with known optima and fronts.

use super::Scored;

/// Rosenbrock 1960: minimum 0 at (1, ..., 1).
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// The sphere centred on `c`: minimum 0 at `c`.
pub fn sphere(x: &[f64], c: &[f64]) -> f64 {
    x.iter().zip(c).map(|(a, b)| (a - b).powi(2)).sum()
}

/// Branin (Branin 1972; Dixon and Szego 1978, "The global optimization problem: an
/// introduction"; as in Jones, Schonlau and Welch 1998) on [-5, 10] x [0, 15]: minimum 0.397887
/// at (-pi, 12.275), (pi, 2.275) and (9.42478, 2.475).
pub fn branin(x: &[f64]) -> f64 {
    use std::f64::consts::PI;
    let (b, c, t) = (5.1 / (4.0 * PI * PI), 5.0 / PI, 1.0 / (8.0 * PI));
    (x[1] - b * x[0] * x[0] + c * x[0] - 6.0).powi(2) + 10.0 * (1.0 - t) * x[0].cos() + 10.0
}

/// Hartmann-3 (Hartman 1973; Dixon and Szego 1978) on [0, 1]^3: minimum -3.86278 at
/// (0.114614, 0.555649, 0.852547).
pub fn hartmann3(x: &[f64]) -> f64 {
    const ALPHA: [f64; 4] = [1.0, 1.2, 3.0, 3.2];
    const A: [[f64; 3]; 4] = [
        [3.0, 10.0, 30.0],
        [0.1, 10.0, 35.0],
        [3.0, 10.0, 30.0],
        [0.1, 10.0, 35.0],
    ];
    const P: [[f64; 3]; 4] = [
        [0.3689, 0.1170, 0.2673],
        [0.4699, 0.4387, 0.7470],
        [0.1091, 0.8732, 0.5547],
        [0.0381, 0.5743, 0.8828],
    ];
    -(0..4)
        .map(|i| {
            let s: f64 = (0..3).map(|j| A[i][j] * (x[j] - P[i][j]).powi(2)).sum();
            ALPHA[i] * (-s).exp()
        })
        .sum::<f64>()
}

/// An evaluation function for one unconstrained objective, point by point.
pub fn unconstrained(
    f: impl Fn(&[f64]) -> f64,
) -> impl FnMut(&[Vec<f64>]) -> Result<Vec<Scored>, ()> {
    move |pts: &[Vec<f64>]| {
        Ok(pts
            .iter()
            .map(|x| Scored {
                objectives: vec![f(x)],
                violation: 0.0,
                margins: Vec::new(),
            })
            .collect())
    }
}

/// ZDT1 and ZDT2 (Zitzler, Deb and Thiele 2000, "Comparison of multiobjective evolutionary
/// algorithms: empirical results", Evolutionary Computation 8(2)): x in [0, 1]^n, f1 = x1,
/// g = 1 + 9 sum(x2..xn) / (n - 1), f2 = g (1 - sqrt(f1 / g)) for ZDT1 and g (1 - (f1 / g)^2)
/// for ZDT2. The true front is g = 1: f2 = 1 - sqrt(f1) and f2 = 1 - f1^2.
pub fn zdt(x: &[f64], second: bool) -> [f64; 2] {
    let f1 = x[0];
    let g = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64;
    let r = f1 / g;
    let h = if second { 1.0 - r * r } else { 1.0 - r.sqrt() };
    [f1, g * h]
}

/// CONSTR (Deb, Pratap, Agarwal and Meyarivan 2002, IEEE Trans. Evol. Comp. 6(2), Table V):
/// minimise f1 = x1 and f2 = (1 + x2) / x1 with x1 in [0.1, 1], x2 in [0, 5], subject to
/// x2 + 9 x1 >= 6 and -x2 + 9 x1 >= 1. The front: f2 = (7 - 9 f1) / f1 for f1 in
/// [7/18, 2/3] (x2 = 6 - 9 x1) and f2 = 1 / f1 for f1 in [2/3, 1] (x2 = 0).
pub fn constr(x: &[f64]) -> Scored {
    let g1 = x[1] + 9.0 * x[0] - 6.0;
    let g2 = -x[1] + 9.0 * x[0] - 1.0;
    Scored {
        objectives: vec![x[0], (1.0 + x[1]) / x[0]],
        violation: (-g1).max(0.0) + (-g2).max(0.0),
        margins: Vec::new(),
    }
}

pub fn constr_front(f1: f64) -> f64 {
    if f1 < 2.0 / 3.0 {
        (7.0 - 9.0 * f1) / f1
    } else {
        1.0 / f1
    }
}
