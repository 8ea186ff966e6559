//! The hour's solve and the ideal loads (EN ISO 52016-1:2017 6.5.5.2).
//!
//! Each hour the network is solved free-floating; if the air is below the heating (above the
//! cooling) set point, the power at the air node that brings it to the set point is found from
//! the network's response to a unit power, clamped to the most heating or cooling, and added.
//! The standard's second run with 10 W/m2 and its linear interpolation give the same power:
//! the network is linear, so two solves determine it. The matrix is factored once (dense LU);
//! an hour whose external films differ is solved by a low-rank update of it (`HourUpdate`).

use nalgebra::{DMatrix, DVector};

use super::super::hall::Comfort;
use super::super::{check_series, month_of_hour, EnergyError};
use super::assemble::{boundaries, matrix, radiant_shares, rhs, Boundary, Climate};
use super::model::{network, Network, Outside, Zone};

/// Run options of [`simulate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Every node's temperature before the first (warm-up) hour, °C; none: the heating set point.
    pub initial_temperature_c: Option<f64>,
    /// How many times the first 24 h are simulated before the run (0..=365).
    pub warmup_days: usize,
    /// Hour of the (non-leap) year of the first value, for the monthly sums.
    pub start_hour_of_year: usize,
    /// Keep every node's temperature each hour (for the energy balance).
    pub keep_nodes: bool,
    /// Factor each hour's matrix afresh when its films change, in place of the low-rank update
    /// of the first hour's factorisation (the plain path the update is tested against).
    pub factor_every_hour: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            initial_temperature_c: None,
            warmup_days: 7,
            start_hour_of_year: 0,
            keep_nodes: false,
            factor_every_hour: false,
        }
    }
}

/// The year by the hourly method.
#[derive(Debug, Clone, PartialEq)]
pub struct Year {
    /// Heating power to the air node, W (mean over the hour).
    pub heating_w: Vec<f64>,
    /// Cooling power taken from the air node (magnitude), W.
    pub cooling_w: Vec<f64>,
    pub air_temperature_c: Vec<f64>,
    /// Area-weighted mean of the inside faces' temperatures, °C.
    pub mean_radiant_temperature_c: Vec<f64>,
    /// `(theta_air + theta_mrt) / 2` (EN ISO 52016-1:2017 6.5.5.3), °C.
    pub operative_temperature_c: Vec<f64>,
    pub heating_kwh: f64,
    pub cooling_kwh: f64,
    pub monthly_heating_kwh: [f64; 12],
    pub monthly_cooling_kwh: [f64; 12],
    pub comfort: Comfort,
    /// Every node's temperature at the end of each hour, with `keep_nodes`.
    pub node_temperatures_c: Option<Vec<Vec<f64>>>,
    pub network: Network,
}

fn check_inputs(zone: &Zone, climate: &Climate) -> Result<usize, EnergyError> {
    let n = climate.outdoor_c.len();
    if n == 0 {
        return Err(EnergyError::Empty);
    }
    let all = f64::MAX;
    check_series(
        "outdoor_temperature_c",
        climate.outdoor_c,
        n,
        -90.0,
        70.0,
        "must be finite and within -90..=70 °C",
    )?;
    check_series(
        "sky_difference_k",
        climate.sky_difference_k,
        n,
        -100.0,
        150.0,
        "must be finite and within -100..=150 K",
    )?;
    check_series(
        "transmitted_solar_w",
        climate.transmitted_solar_w,
        n,
        0.0,
        all,
        "must be finite and >= 0 W",
    )?;
    check_series(
        "internal_gains_w",
        climate.internal_gains_w,
        n,
        0.0,
        all,
        "must be finite and >= 0 W",
    )?;
    for e in &zone.elements {
        if let Outside::Air(x) = e.outside {
            if let Some(i) = x.irradiance_w_m2 {
                check_series(
                    "irradiance_w_m2",
                    i,
                    n,
                    0.0,
                    all,
                    "must be finite and >= 0 W/m2",
                )?;
            }
            if let Some(v) = x.wind_m_s {
                check_series("wind_m_s", v, n, 0.0, 200.0, "must be finite and >= 0 m/s")?;
            }
        }
    }
    Ok(n)
}

/// The factored matrix of a reference hour, the network's response to 1 W at the air node in
/// it, and, built when first needed, its response to 1 W at each element's outer node.
struct Factored {
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    unit: DVector<f64>,
    bounds: Vec<Boundary>,
    outer_responses: Vec<Option<DVector<f64>>>,
}

fn factor(
    zone: &Zone,
    net: &Network,
    bounds: Vec<Boundary>,
    hour: usize,
) -> Result<Factored, EnergyError> {
    let m: DMatrix<f64> = matrix(zone, net, &bounds);
    let lu = m.lu();
    let mut e = DVector::zeros(net.capacity_j_k.len());
    e[net.air] = 1.0;
    let unit = lu
        .solve(&e)
        .filter(|u| u.iter().all(|x| x.is_finite()) && u[net.air] > 0.0)
        .ok_or(EnergyError::SingularNetwork { hour })?;
    Ok(Factored {
        lu,
        unit,
        outer_responses: vec![None; bounds.len()],
        bounds,
    })
}

/// The hour's films differ from the reference hour's only on the diagonal at the outer nodes
/// (`M = M_0 + U D U^T`, `U` the outer nodes' unit vectors, `D` the conductances' changes), so
/// `M^-1 v = y - Z (I + D U^T Z)^-1 D U^T y` with `y = M_0^-1 v`, `Z = M_0^-1 U` (the Woodbury
/// identity in the form that allows a zero change): a few solves with the one factorisation in
/// place of a factorisation an hour.
struct HourUpdate {
    /// The changed elements (index in the network's elements), their outer node and change, W/K.
    changed: Vec<(usize, usize, f64)>,
    small: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl Factored {
    /// The update to hour `bounds`, or none when it cannot be one (a changed air share).
    fn update(
        &mut self,
        net: &Network,
        bounds: &[Boundary],
    ) -> Option<Result<Option<HourUpdate>, ()>> {
        let mut changed = Vec::new();
        for (k, (a, b)) in self.bounds.iter().zip(bounds).enumerate() {
            if a.conductance_w_k == b.conductance_w_k {
                continue;
            }
            if a.air_share != 0.0 || b.air_share != 0.0 {
                return None;
            }
            changed.push((
                k,
                net.elements[k].outer,
                b.conductance_w_k - a.conductance_w_k,
            ));
        }
        if changed.is_empty() {
            return Some(Ok(None));
        }
        for &(k, outer, _) in &changed {
            if self.outer_responses[k].is_none() {
                let mut e = DVector::zeros(net.capacity_j_k.len());
                e[outer] = 1.0;
                match self.lu.solve(&e) {
                    Some(z) if z.iter().all(|v| v.is_finite()) => self.outer_responses[k] = Some(z),
                    _ => return Some(Err(())),
                }
            }
        }
        let m = changed.len();
        let small = DMatrix::from_fn(m, m, |i, j| {
            let (_, outer_i, d_i) = changed[i];
            let z_j = self.outer_responses[changed[j].0]
                .as_ref()
                .expect("solved above");
            f64::from(u8::from(i == j)) + d_i * z_j[outer_i]
        })
        .lu();
        Some(Ok(Some(HourUpdate { changed, small })))
    }

    /// `M^-1 v` for the hour from `y = M_0^-1 v`.
    fn corrected(&self, update: &HourUpdate, mut y: DVector<f64>) -> Option<DVector<f64>> {
        let rhs = DVector::from_iterator(
            update.changed.len(),
            update.changed.iter().map(|&(_, outer, d)| d * y[outer]),
        );
        let c = update.small.solve(&rhs)?;
        for (&(k, _, _), c_k) in update.changed.iter().zip(c.iter()) {
            y.axpy(-c_k, self.outer_responses[k].as_ref()?, 1.0);
        }
        Some(y)
    }
}

/// Simulate the zone hour by hour (EN ISO 52016-1:2017 6.5) and return its heating and cooling.
pub fn simulate(zone: &Zone, climate: &Climate, options: &Options) -> Result<Year, EnergyError> {
    let net = network(zone)?;
    let n_h = check_inputs(zone, climate)?;
    if options.warmup_days > 365 {
        return Err(EnergyError::InvalidParameter {
            name: "warmup_days",
            value: options.warmup_days as f64,
            expected: "must be <= 365",
        });
    }
    let t0 = options
        .initial_temperature_c
        .unwrap_or(zone.heating_setpoint_c);
    if !(t0.is_finite() && (-90.0..=100.0).contains(&t0)) {
        return Err(EnergyError::InvalidParameter {
            name: "initial_temperature_c",
            value: t0,
            expected: "must be finite and within -90..=100 °C",
        });
    }
    let shares = radiant_shares(zone, &net);
    let (t_h, t_c) = (zone.heating_setpoint_c, zone.cooling_setpoint_c);
    let mut factored: Option<Factored> = None;
    // One hour from `previous`: the node temperatures and the power to the air (+ heating).
    let mut step = |h: usize,
                    previous: &DVector<f64>|
     -> Result<(DVector<f64>, f64), EnergyError> {
        let bounds = boundaries(zone, &net, climate, h);
        let singular = EnergyError::SingularNetwork { hour: h };
        // Only the conductances enter the matrix; the sources differ every hour.
        let update = match factored.as_mut() {
            Some(f) if !options.factor_every_hour => f.update(&net, &bounds),
            Some(f) => f
                .bounds
                .iter()
                .zip(&bounds)
                .all(|(a, b)| a.conductance_w_k == b.conductance_w_k && a.air_share == b.air_share)
                .then_some(Ok(None)),
            None => None,
        };
        let update = match update {
            Some(Ok(u)) => u,
            Some(Err(())) => return Err(singular),
            None => {
                factored = Some(factor(zone, &net, bounds.clone(), h)?);
                None
            }
        };
        let f = factored.as_ref().expect("factored above");
        let b = rhs(zone, &net, &bounds, &shares, climate, h, previous);
        let (free, unit) = match &update {
            None => (f.lu.solve(&b), Some(f.unit.clone())),
            Some(u) => (
                f.lu.solve(&b).and_then(|y| f.corrected(u, y)),
                f.corrected(u, f.unit.clone()),
            ),
        };
        let finite = |x: &DVector<f64>| x.iter().all(|v| v.is_finite());
        let (Some(free), Some(unit)) = (free.filter(finite), unit.filter(finite)) else {
            return Err(singular);
        };
        if unit[net.air] <= 0.0 {
            return Err(singular);
        }
        let t_air = free[net.air];
        let set = if t_air < t_h {
            t_h
        } else if t_air > t_c {
            t_c
        } else {
            return Ok((free, 0.0));
        };
        let power = ((set - t_air) / unit[net.air]).clamp(-zone.max_cooling_w, zone.max_heating_w);
        Ok((free + unit * power, power))
    };

    let nodes = net.capacity_j_k.len();
    let mut state = DVector::from_element(nodes, t0);
    for _ in 0..options.warmup_days {
        for h in 0..n_h.min(24) {
            state = step(h, &state)?.0;
        }
    }
    let mut year = Year {
        heating_w: Vec::with_capacity(n_h),
        cooling_w: Vec::with_capacity(n_h),
        air_temperature_c: Vec::with_capacity(n_h),
        mean_radiant_temperature_c: Vec::with_capacity(n_h),
        operative_temperature_c: Vec::with_capacity(n_h),
        heating_kwh: 0.0,
        cooling_kwh: 0.0,
        monthly_heating_kwh: [0.0; 12],
        monthly_cooling_kwh: [0.0; 12],
        comfort: Comfort::of(&[], t_h, t_c),
        node_temperatures_c: options.keep_nodes.then(|| Vec::with_capacity(n_h)),
        network: net.clone(),
    };
    let mut hour_of_year = options.start_hour_of_year % 8760;
    for h in 0..n_h {
        let (next, power) = step(h, &state)?;
        state = next;
        let t_air = state[net.air];
        let mrt = if net.inside_area_m2 > 0.0 {
            net.elements
                .iter()
                .map(|e| e.area_m2 * state[e.inner])
                .sum::<f64>()
                / net.inside_area_m2
        } else {
            t_air
        };
        let (heat, cool) = (power.max(0.0), (-power).max(0.0));
        year.heating_w.push(heat);
        year.cooling_w.push(cool);
        year.air_temperature_c.push(t_air);
        year.mean_radiant_temperature_c.push(mrt);
        year.operative_temperature_c.push(0.5 * (t_air + mrt));
        let m = month_of_hour(hour_of_year);
        year.monthly_heating_kwh[m] += heat / 1000.0;
        year.monthly_cooling_kwh[m] += cool / 1000.0;
        hour_of_year = (hour_of_year + 1) % 8760;
        if let Some(kept) = year.node_temperatures_c.as_mut() {
            kept.push(state.iter().copied().collect());
        }
    }
    year.heating_kwh = year.heating_w.iter().sum::<f64>() / 1000.0;
    year.cooling_kwh = year.cooling_w.iter().sum::<f64>() / 1000.0;
    year.comfort = Comfort::of(&year.operative_temperature_c, t_h, t_c);
    Ok(year)
}
