//! A soft height constraint: chosen vertices (a free edge) are pulled toward target heights.

use super::behaviours::{check_finite, check_index, Behaviour, BehaviourKind};
use super::RelaxError;

/// Pulls each chosen vertex vertically toward its target height with a spring of stiffness
/// `w x k`: `F_z = w k (z_t - z)` (kN). With `k` large against the loads the vertices reach their
/// targets (the error is the other forces at the vertex over `w k`). A steering behaviour: the
/// targets are placed for the standing shell and mirrored onto the hanging form with `invert`.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeLift {
    /// The vertices pulled.
    pub vertices: Vec<u32>,
    /// Their target heights z_t (m), in the frame of the standing shell.
    pub target_z_m: Vec<f64>,
    /// k, kN per m of height error.
    pub stiffness_kn_per_m: f64,
    /// w, dimensionless (>= 0).
    pub weight: f64,
}

impl Behaviour for EdgeLift {
    fn kind(&self) -> BehaviourKind {
        BehaviourKind::Steering
    }
    fn name(&self) -> &str {
        "EdgeLift"
    }
    fn describe(&self) -> String {
        format!(
            "EdgeLift (weight {}, stiffness {} kN/m, {} vertices)",
            self.weight,
            self.stiffness_kn_per_m,
            self.vertices.len()
        )
    }
    fn mirrored(&self, plane_z_m: f64) -> Option<Box<dyn Behaviour>> {
        let mut m = self.clone();
        m.target_z_m
            .iter_mut()
            .for_each(|z| *z = 2.0 * plane_z_m - *z);
        Some(Box::new(m))
    }
    fn validate(&self, n: usize) -> Result<(), RelaxError> {
        if self.target_z_m.len() != self.vertices.len() {
            return Err(RelaxError::LengthMismatch {
                what: "EdgeLift target_z_m (one per vertex)".into(),
                expected: self.vertices.len(),
                got: self.target_z_m.len(),
            });
        }
        for (k, &v) in self.vertices.iter().enumerate() {
            check_index("EdgeLift vertices", k, v, n)?;
            check_finite("EdgeLift target_z_m", k, self.target_z_m[k])?;
        }
        let k = self.stiffness_kn_per_m;
        if !(k.is_finite() && k >= 0.0 && self.weight.is_finite() && self.weight >= 0.0) {
            return Err(RelaxError::InvalidParameter {
                name: "EdgeLift stiffness_kn_per_m / weight".into(),
                value: k * self.weight,
                reason: "both finite and >= 0".into(),
            });
        }
        Ok(())
    }
    fn accumulate(&self, x: &[[f64; 3]], force: &mut [[f64; 3]], stiffness: Option<&mut [f64]>) {
        let k = self.weight * self.stiffness_kn_per_m;
        if k == 0.0 {
            return;
        }
        for (&v, &z) in self.vertices.iter().zip(&self.target_z_m) {
            force[v as usize][2] += k * (z - x[v as usize][2]);
        }
        if let Some(st) = stiffness {
            for &v in &self.vertices {
                st[v as usize] += k;
            }
        }
    }
    fn is_position_dependent(&self) -> bool {
        self.weight * self.stiffness_kn_per_m != 0.0
    }
}
