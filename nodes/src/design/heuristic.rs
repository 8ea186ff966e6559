//! The paper's heuristic, pb(w) = (tE(i, Base) + tR(i, Base)) / disp(t) - sum Pnlty(i), made
//! dimensionless:
//! - tE = E_base / E_i: above 1 when alternative i needs less energy than the base case;
//! - tR = R_i / R_base: above 1 when more radiation reaches the floor under the shell;
//! - disp = d_i / d_base: above 1 when the alternative deflects more;
//! - the score (tE + tR) / (2 disp) is 1 for the base case itself, rises as an alternative beats
//!   the base on energy and radiation, falls as its displacement grows;
//! - penalties, each 0 when satisfied: (d_i - d_allow) / d_allow above the allowable displacement,
//!   (s_i - s_allow) / s_allow above the allowable von Mises stress, and the fraction of agents
//!   (vertices) outside the footprint or below the ground, times `agent_penalty`.
//!
//! weight = weight_scale x max(0, score - penalties): the new weight of the photophilic behaviour.

use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::site::footprint::Footprint;
use crate::values::{FOOTPRINT, MESH};

/// One alternative's results and the base case's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    pub base_energy_kwh: f64,
    pub energy_kwh: f64,
    pub base_radiation_kwh_m2: f64,
    pub radiation_kwh_m2: f64,
    pub base_displacement_m: f64,
    pub displacement_m: f64,
    pub max_von_mises_pa: f64,
    /// Share of the agents outside the footprint or below the ground, 0..1.
    pub agents_out: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    pub allowable_displacement_m: f64,
    pub allowable_von_mises_pa: f64,
    pub agent_penalty: f64,
    pub energy_reduction_pct: f64,
    pub radiation_increase_pct: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms {
    pub energy: f64,
    pub radiation: f64,
    pub displacement: f64,
    pub score: f64,
    pub penalty: f64,
    pub energy_change_pct: f64,
    pub radiation_change_pct: f64,
    pub targets_met: bool,
}

/// The heuristic's terms. `Err` names the input that makes it undefined.
pub fn score(s: &Scores, t: &Targets) -> Result<Terms, (&'static str, String)> {
    for (name, v) in [
        ("base_energy_kwh", s.base_energy_kwh),
        ("energy_kwh", s.energy_kwh),
        ("base_radiation_kwh_m2", s.base_radiation_kwh_m2),
        ("base_displacement_m", s.base_displacement_m),
        ("displacement_m", s.displacement_m),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err((
                name,
                format!("is {v}; the heuristic divides by it, so it must be a finite number > 0"),
            ));
        }
    }
    if !(s.radiation_kwh_m2.is_finite() && s.radiation_kwh_m2 >= 0.0) {
        return Err((
            "radiation_kwh_m2",
            format!("is {}; give a finite number >= 0", s.radiation_kwh_m2),
        ));
    }
    let energy = s.base_energy_kwh / s.energy_kwh;
    let radiation = s.radiation_kwh_m2 / s.base_radiation_kwh_m2;
    let displacement = s.displacement_m / s.base_displacement_m;
    let score = (energy + radiation) / (2.0 * displacement);
    let over = |value: f64, allowed: f64| {
        if allowed > 0.0 && value > allowed {
            (value - allowed) / allowed
        } else {
            0.0
        }
    };
    let penalty = over(s.displacement_m, t.allowable_displacement_m)
        + over(s.max_von_mises_pa, t.allowable_von_mises_pa)
        + t.agent_penalty * s.agents_out;
    let energy_change_pct = 100.0 * (s.energy_kwh - s.base_energy_kwh) / s.base_energy_kwh;
    let radiation_change_pct =
        100.0 * (s.radiation_kwh_m2 - s.base_radiation_kwh_m2) / s.base_radiation_kwh_m2;
    let targets_met = -energy_change_pct >= t.energy_reduction_pct
        && radiation_change_pct >= t.radiation_increase_pct
        && (t.allowable_displacement_m <= 0.0 || s.displacement_m <= t.allowable_displacement_m)
        && (t.allowable_von_mises_pa <= 0.0 || s.max_von_mises_pa <= t.allowable_von_mises_pa)
        && s.agents_out == 0.0;
    Ok(Terms {
        energy,
        radiation,
        displacement,
        score,
        penalty,
        energy_change_pct,
        radiation_change_pct,
        targets_met,
    })
}

/// The share of `mesh`'s vertices outside the footprint (in plan) or below the ground.
fn agents_out(mesh: &Mesh, footprint: Option<&Footprint>, ground_z: f64) -> f64 {
    let tolerance = 1e-6 * footprint.map_or(1.0, |f| f.size().max(1.0));
    let out = mesh
        .vertices
        .iter()
        .filter(|v| {
            v[2] < ground_z - tolerance
                || footprint.is_some_and(|f| {
                    !f.contains([v[0], v[1]]) && f.distance_to_boundary([v[0], v[1]]) > tolerance
                })
        })
        .count();
    out as f64 / mesh.vertex_count().max(1) as f64
}

/// The heuristic as a node.
pub struct Heuristic;

impl NodeType for Heuristic {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Heuristic",
            1,
            "Design loop",
            "The paper's heuristic pb(w) = (tE + tR) / disp - sum of penalties, dimensionless: tE = E_base / E (energy \
             of the base case over the alternative's), tR = R / R_base (radiation under the shell), disp = d / d_base \
             (maximum displacement); the score (tE + tR) / (2 disp) is 1 for the base case, rises as the alternative \
             beats it on energy and radiation and falls as it deflects more. Penalties: (d - d_allow) / d_allow above \
             `allowable_displacement_m` (the paper's 5 cm), the same for von Mises above `allowable_von_mises_pa`, and \
             `agent_penalty` times the share of agents outside the footprint or below the ground. `weight` = \
             `weight_scale` x max(0, score - penalties), the next weight of the photophilic behaviour. `targets_met` \
             when energy falls by `target_energy_reduction_pct`, radiation under the shell rises by \
             `target_radiation_increase_pct`, and the displacement and stress are allowable.",
        )
        .input("base_energy_kwh", PortType::Number, "Annual energy of the base case.")
        .input("energy_kwh", PortType::Number, "Annual energy of the alternative.")
        .input("base_radiation_kwh_m2", PortType::Number, "Radiation under the base case's shell.")
        .input("radiation_kwh_m2", PortType::Number, "Radiation under the alternative's shell.")
        .input("base_displacement_m", PortType::Number, "Maximum displacement of the base case.")
        .input("displacement_m", PortType::Number, "Maximum displacement of the alternative.")
        .optional_input("max_von_mises_pa", PortType::Number, "The alternative's largest von Mises stress.")
        .optional_input("mesh", PortType::Data(MESH), "The alternative's shell, for the agent penalty.")
        .optional_input("footprint", PortType::Data(FOOTPRINT), "The footprint the agents should stay over.")
        .param(ParamDecl::number("weight_scale", 1.0).range(0.0, 1e9).slider(0.0, 2.0).doc("The weight that a score of 1 (the base case) gives."))
        .param(ParamDecl::number("allowable_displacement_m", 0.05).range(0.0, 100.0).unit("m").doc("Allowable maximum displacement (paper: 5 cm; 0: no limit)."))
        .param(ParamDecl::number("allowable_von_mises_pa", 0.0).range(0.0, 1e12).unit("Pa").doc("Allowable von Mises stress (0: no limit)."))
        .param(ParamDecl::number("agent_penalty", 1.0).range(0.0, 1e6).doc("Penalty per unit share of misplaced agents."))
        .param(ParamDecl::number("target_energy_reduction_pct", 0.0).range(-1000.0, 100.0).unit("%").doc("Target reduction of annual energy."))
        .param(ParamDecl::number("target_radiation_increase_pct", 0.0).range(-100.0, 1e6).unit("%").doc("Target increase of radiation under the shell."))
        .output("weight", PortType::Number, "The next behaviour weight.")
        .output("score", PortType::Number, "(tE + tR) / (2 disp), 1 for the base case.")
        .output("penalty", PortType::Number, "Sum of the penalties.")
        .output("energy_term", PortType::Number, "tE = E_base / E.")
        .output("radiation_term", PortType::Number, "tR = R / R_base.")
        .output("displacement_term", PortType::Number, "disp = d / d_base.")
        .output("energy_change_pct", PortType::Number, "Change of annual energy against the base case.")
        .output("radiation_change_pct", PortType::Number, "Change of radiation under the shell against the base case.")
        .output("targets_met", PortType::Bool, "Whether every target holds.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let optional = |name: &str| -> Result<f64, NodeError> {
            match ctx.input(name)? {
                Some(v) => v
                    .as_number()
                    .ok_or_else(|| NodeError::input(name, "is not a number")),
                None => Ok(0.0),
            }
        };
        let out = match ctx.input("mesh")? {
            Some(_) => {
                let mesh: &Mesh = ctx.data("mesh")?;
                let footprint: Option<&Footprint> = match ctx.input("footprint")? {
                    Some(_) => Some(ctx.data("footprint")?),
                    None => None,
                };
                // The ground is the support plane: the lowest of the initial shell is at z = 0.
                agents_out(mesh, footprint, 0.0)
            }
            None => 0.0,
        };
        let scores = Scores {
            base_energy_kwh: ctx.number("base_energy_kwh")?,
            energy_kwh: ctx.number("energy_kwh")?,
            base_radiation_kwh_m2: ctx.number("base_radiation_kwh_m2")?,
            radiation_kwh_m2: ctx.number("radiation_kwh_m2")?,
            base_displacement_m: ctx.number("base_displacement_m")?,
            displacement_m: ctx.number("displacement_m")?,
            max_von_mises_pa: optional("max_von_mises_pa")?,
            agents_out: out,
        };
        let targets = Targets {
            allowable_displacement_m: p.number("allowable_displacement_m")?,
            allowable_von_mises_pa: p.number("allowable_von_mises_pa")?,
            agent_penalty: p.number("agent_penalty")?,
            energy_reduction_pct: p.number("target_energy_reduction_pct")?,
            radiation_increase_pct: p.number("target_radiation_increase_pct")?,
        };
        let t = score(&scores, &targets)
            .map_err(|(input, message)| NodeError::input(input, message))?;
        let weight = p.number("weight_scale")? * (t.score - t.penalty).max(0.0);
        Ok(Outputs::new()
            .with("weight", Value::number(weight))
            .with("score", Value::number(t.score))
            .with("penalty", Value::number(t.penalty))
            .with("energy_term", Value::number(t.energy))
            .with("radiation_term", Value::number(t.radiation))
            .with("displacement_term", Value::number(t.displacement))
            .with("energy_change_pct", Value::number(t.energy_change_pct))
            .with(
                "radiation_change_pct",
                Value::number(t.radiation_change_pct),
            )
            .with("targets_met", Value::bool(t.targets_met)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TARGETS: Targets = Targets {
        allowable_displacement_m: 0.05,
        allowable_von_mises_pa: 0.0,
        agent_penalty: 1.0,
        energy_reduction_pct: 10.0,
        radiation_increase_pct: 50.0,
    };

    #[test]
    fn the_base_case_scores_one() {
        let s = Scores {
            base_energy_kwh: 800.0,
            energy_kwh: 800.0,
            base_radiation_kwh_m2: 100.0,
            radiation_kwh_m2: 100.0,
            base_displacement_m: 0.02,
            displacement_m: 0.02,
            max_von_mises_pa: 0.0,
            agents_out: 0.0,
        };
        let t = score(&s, &TARGETS).unwrap();
        assert_eq!((t.score, t.penalty, t.targets_met), (1.0, 0.0, false));
    }

    #[test]
    fn hand_computed_alternative() {
        // The paper's reported best alternative: energy -12 %, radiation under the shell +102 %,
        // displacement from 1.38 cm to 2.76 cm (doubled). By hand: tE = 1 / 0.88 = 1.136364,
        // tR = 2.02, disp = 2, score = (1.136364 + 2.02) / 4 = 0.789091; no penalty (< 5 cm).
        let s = Scores {
            base_energy_kwh: 786_400.0,
            energy_kwh: 786_400.0 * 0.88,
            base_radiation_kwh_m2: 135.79,
            radiation_kwh_m2: 135.79 * 2.02,
            base_displacement_m: 0.0138,
            displacement_m: 0.0276,
            max_von_mises_pa: 0.0,
            agents_out: 0.0,
        };
        let t = score(&s, &TARGETS).unwrap();
        assert!((t.energy - 1.0 / 0.88).abs() < 1e-12);
        assert!((t.score - (1.0 / 0.88 + 2.02) / 4.0).abs() < 1e-12);
        assert!((t.score - 0.789091).abs() < 1e-6);
        assert!(
            (t.energy_change_pct + 12.0).abs() < 1e-9
                && (t.radiation_change_pct - 102.0).abs() < 1e-9
        );
        assert!(t.targets_met);
        // At 7.5 cm the displacement penalty is (0.075 - 0.05) / 0.05 = 0.5 and the target fails.
        let t = score(
            &Scores {
                displacement_m: 0.075,
                ..s
            },
            &TARGETS,
        )
        .unwrap();
        assert!((t.penalty - 0.5).abs() < 1e-12 && !t.targets_met);
        // A quarter of the agents outside the footprint: penalty 0.25 x agent_penalty.
        let t = score(
            &Scores {
                agents_out: 0.25,
                ..s
            },
            &TARGETS,
        )
        .unwrap();
        assert!((t.penalty - 0.25).abs() < 1e-12 && !t.targets_met);
    }

    #[test]
    fn undefined_inputs_are_named() {
        let s = Scores {
            base_energy_kwh: 0.0,
            energy_kwh: 1.0,
            base_radiation_kwh_m2: 1.0,
            radiation_kwh_m2: 1.0,
            base_displacement_m: 1.0,
            displacement_m: 1.0,
            max_von_mises_pa: 0.0,
            agents_out: 0.0,
        };
        assert_eq!(score(&s, &TARGETS).unwrap_err().0, "base_energy_kwh");
        assert_eq!(
            score(
                &Scores {
                    base_energy_kwh: 1.0,
                    displacement_m: f64::NAN,
                    ..s
                },
                &TARGETS
            )
            .unwrap_err()
            .0,
            "displacement_m"
        );
    }
}
