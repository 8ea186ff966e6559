//! `Photophilic` and `Photophobic`: one implementation, two declarations.

use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use crate::kernels::form::relax::{SunAttraction, SunResponse};
use crate::kernels::geometry::mesh::Mesh;
use crate::values::{SunPath, BEHAVIOUR, MESH, SUN_PATH};

pub struct SunBehaviour {
    name: &'static str,
    response: SunResponse,
    doc: &'static str,
}

impl SunBehaviour {
    pub const PHOTOPHILIC: SunBehaviour = SunBehaviour {
        name: "Photophilic",
        response: SunResponse::Photophilic,
        doc: "The paper's photophilic behaviour: each chosen sun position (pick them upstream, e.g. a SunPath of \
              morning hours) becomes an attractor point `sphere_radius_m` from the footprint centre along the sun \
              direction, and agents (free mesh vertices) within `threshold_m` of an attractor are pulled toward it \
              with F = strength / N(pt) * D * weight, N(pt) the number of attractors and D = 4 x (1 - x), x = d / threshold_m, \
              the distance factor: 0 at the attractor (an agent that has arrived is not pulled further, so an \
              equilibrium exists), 1 at half the threshold, 0 at the threshold (bounded and continuous). The force follows the agent's current position at every solver step. `weight` 0 gives \
              exactly the pure form-found shape. The footprint centre is the centre of the linked mesh's plan \
              bounding box (the origin when no mesh is linked), at the height of its lowest vertex.",
    };
    pub const PHOTOPHOBIC: SunBehaviour = SunBehaviour {
        name: "Photophobic",
        response: SunResponse::Photophobic,
        doc: "The paper's photophobic behaviour: as Photophilic, but agents within `threshold_m` of an attractor are \
              pushed away from it (e.g. from afternoon sun positions that bring heat gains). F = strength / N(pt) * D \
              * weight with D = 4 x (1 - x), x = d / threshold_m; `weight` 0 gives exactly the pure form-found shape.",
    };
}

impl NodeType for SunBehaviour {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(self.name, 1, "Form finding", self.doc)
            .input("sun", PortType::Data(SUN_PATH), "The sun positions that act (already chosen: hours, days).")
            .optional_input("mesh", PortType::Data(MESH), "The mesh whose plan centre the attractor sphere is centred on.")
            .param(ParamDecl::number("strength", 10.0).range(0.0, 1e9).unit("kN").doc("SunAttractionForce: the total force at full weight, shared among the attractors."))
            .param(ParamDecl::number("weight", 1.0).range(0.0, 1e9).doc("pb(w), the behaviour's weight (fed by the Heuristic node in the design loop)."))
            .param(ParamDecl::number("sphere_radius_m", 60.0).range(1e-3, 1e6).unit("m").doc("Distance of the attractor points from the footprint centre."))
            .param(ParamDecl::number("threshold_m", 60.0).range(1e-3, 1e6).unit("m").doc("Agents farther than this from an attractor feel nothing from it."))
            .output("behaviour", PortType::Data(BEHAVIOUR), "The behaviour, for Relax's `behaviours` input.")
            .output("attractor_count", PortType::Number, "N(pt), the number of attractor points.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let sun: &SunPath = ctx.data("sun")?;
        if sun.is_empty() {
            return Err(NodeError::input(
                "sun",
                "has no positions (all below the horizon?): choose hours when the sun is up",
            ));
        }
        let centre = match ctx.input("mesh")? {
            Some(_) => {
                let mesh: &Mesh = ctx.data("mesh")?;
                let (lo, hi) = mesh
                    .bounds()
                    .ok_or_else(|| NodeError::input("mesh", "is empty"))?;
                [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, lo[2]]
            }
            None => [0.0; 3],
        };
        let r = p.number("sphere_radius_m")?;
        let attractors: Vec<[f64; 3]> = sun
            .direction
            .iter()
            .map(|d| {
                [
                    centre[0] + r * d[0],
                    centre[1] + r * d[1],
                    centre[2] + r * d[2],
                ]
            })
            .collect();
        let count = attractors.len();
        let spec = SunAttraction {
            response: self.response,
            attractors,
            strength_kn: p.number("strength")?,
            threshold_m: p.number("threshold_m")?,
            weight: p.number("weight")?,
            agents: None,
        };
        Ok(Outputs::new()
            .with("attractor_count", Value::number(count as f64))
            .with("behaviour", Value::data(spec)))
    }
}
