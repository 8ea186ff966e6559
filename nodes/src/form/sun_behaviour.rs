//! `Photophilic` and `Photophobic`: one implementation, two declarations.

use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};
use serde::{Deserialize, Serialize};

use crate::kernels::form::relax::{tributary_areas, Exposure, SunAttraction, SunRays, SunResponse};
use crate::kernels::geometry::mesh::Mesh;
use crate::values::{SunPath, BEHAVIOUR, MESH, SUN_PATH};

pub struct SunBehaviour {
    name: &'static str,
    response: SunResponse,
    doc: &'static str,
}

/// The `field` param: how the sun acts on the agents.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Field {
    /// The paper's point attractors `sphere_radius_m` from the footprint centre.
    Attractors,
    /// A field parallel to the sun's rays.
    Rays,
}

impl SunBehaviour {
    pub const PHOTOPHILIC: SunBehaviour = SunBehaviour {
        name: "Photophilic",
        response: SunResponse::Photophilic,
        doc: "Pulls agents (free mesh vertices) toward the chosen sun positions (pick them upstream: a SunPath, \
              narrowed by SunFilter). `field` `attractors` is the paper's behaviour: each sun position becomes an \
              attractor point `sphere_radius_m` from the footprint centre along the sun direction, and agents within \
              `threshold_m` of an attractor are pulled toward it with F = strength / N(pt) * D * weight, N(pt) the \
              number of attractors and D = 4 x (1 - x), x = d / threshold_m: 0 at the attractor (an agent that has \
              arrived is not pulled further, so an equilibrium exists), 1 at half the threshold, 0 at the threshold. \
              The footprint centre is the centre of the linked mesh's plan bounding box (the origin when no mesh is \
              linked), at the height of its lowest vertex. `field` `rays` is a force field parallel to the sun's \
              rays, as sunlight is: agent i of tributary area A_i gets strength x weight x A_i / A x the mean of \
              e x (the unit vector toward the sun) over the sun positions, A the agents' area, e = 1 (`exposure` \
              `uniform`: the forces add up to strength x weight along the mean sun direction) or the cosine of \
              incidence on the shell's upper side at the agent (`lit`: only lit agents move; needs the mesh). \
              `agents` (from an Agents node) limits the behaviour to some vertices. The force follows the agents' \
              current positions at every solver step. `weight` 0 gives exactly the pure form-found shape.",
    };
    pub const PHOTOPHOBIC: SunBehaviour = SunBehaviour {
        name: "Photophobic",
        response: SunResponse::Photophobic,
        doc: "As Photophilic, but the agents are pushed away from the sun positions (e.g. afternoon sun that brings \
              heat gains): with `field` `attractors` F = strength / N(pt) * D * weight away from each attractor \
              within `threshold_m`, D = 4 x (1 - x), x = d / threshold_m; with `field` `rays` a force against the \
              sun's rays. `weight` 0 gives exactly the pure form-found shape.",
    };
}

/// The agent list from the optional `agents` input: vertex indices of the linked mesh.
fn agents(ctx: &EvalContext, vertex_count: Option<usize>) -> Result<Option<Vec<u32>>, NodeError> {
    let Some(v) = ctx.input("agents")? else {
        return Ok(None);
    };
    let list = v
        .as_numbers()
        .ok_or_else(|| NodeError::input("agents", "is not a list of vertex indices"))?;
    let last = vertex_count.map_or(u32::MAX as f64, |n| n as f64 - 1.0);
    crate::adapter::whole_numbers(list, 0.0, last)
        .map(Some)
        .map_err(|x| NodeError::input("agents", format!("{x} is not a vertex of the linked mesh: make the agents from the mesh Relax relaxes (an Agents node)")))
}

impl NodeType for SunBehaviour {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(self.name, 1, "Form finding", self.doc)
            .input("sun", PortType::Data(SUN_PATH), "The sun positions that act (already chosen: hours, days).")
            .optional_input("mesh", PortType::Data(MESH), "The mesh Relax relaxes: the attractors' centre, and the agents' areas and normals for `rays` (needed there).")
            .optional_input("agents", PortType::Numbers, "The vertices the behaviour acts on (an Agents node); all when not linked.")
            .param(ParamDecl::choice("field", Field::Attractors).doc("`attractors`: the paper's attractor points around the footprint; `rays`: a field parallel to the sun's rays."))
            .param(ParamDecl::number("strength", 10.0).range(0.0, 1e9).slider(0.0, 50.0).unit("kN").doc("SunAttractionForce: the total force at full weight (shared among the attractors; with `rays` and uniform exposure, the sum over the agents)."))
            .param(ParamDecl::number("weight", 1.0).range(0.0, 1e9).slider(0.0, 2.0).doc("pb(w), the behaviour's weight (fed by the Heuristic node in the design loop)."))
            .param(ParamDecl::number("sphere_radius_m", 60.0).range(1e-3, 1e6).unit("m").doc("`attractors`: distance of the attractor points from the footprint centre."))
            .param(ParamDecl::number("threshold_m", 60.0).range(1e-3, 1e6).unit("m").doc("`attractors`: agents farther than this from an attractor feel nothing from it."))
            .param(ParamDecl::choice("exposure", Exposure::Uniform).doc("`rays`: `uniform` (every agent alike) or `lit` (by the cosine of incidence on the upper side; unlit agents feel nothing)."))
            .output("behaviour", PortType::Data(BEHAVIOUR), "The behaviour, for Relax's `behaviours` input.")
            .output("attractor_count", PortType::Number, "N(pt), the number of sun positions (attractor points or ray directions).")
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
        let mesh: Option<&Mesh> = match ctx.input("mesh")? {
            Some(_) => Some(ctx.data("mesh")?),
            None => None,
        };
        let agents = agents(ctx, mesh.map(Mesh::vertex_count))?;
        let (strength_kn, weight) = (p.number("strength")?, p.number("weight")?);
        let count = sun.direction.len();
        let behaviour = match p.choice::<Field>("field")? {
            Field::Attractors => {
                let centre = match mesh {
                    Some(mesh) => {
                        let (lo, hi) = mesh
                            .bounds()
                            .ok_or_else(|| NodeError::input("mesh", "is empty"))?;
                        [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, lo[2]]
                    }
                    None => [0.0; 3],
                };
                let r = p.number("sphere_radius_m")?;
                let attractors = sun
                    .direction
                    .iter()
                    .map(|d| std::array::from_fn(|c| centre[c] + r * d[c]))
                    .collect();
                Value::data(SunAttraction {
                    response: self.response,
                    attractors,
                    strength_kn,
                    threshold_m: p.number("threshold_m")?,
                    weight,
                    agents,
                })
            }
            Field::Rays => {
                let mesh = mesh.ok_or_else(|| {
                    NodeError::input("mesh", "is needed with `field` `rays` (the agents' areas): link the mesh Relax relaxes")
                })?;
                let faces: Vec<Vec<u32>> = mesh.faces().map(<[u32]>::to_vec).collect();
                let areas_m2 = tributary_areas(&mesh.vertices, &faces)
                    .map_err(|e| NodeError::input("mesh", e))?;
                Value::data(SunRays {
                    directions: sun.direction.clone(),
                    response: self.response,
                    strength_kn,
                    weight,
                    exposure: p.choice("exposure")?,
                    areas_m2,
                    faces,
                    agents,
                    upper_side: 1.0,
                })
            }
        };
        Ok(Outputs::new()
            .with("attractor_count", Value::number(count as f64))
            .with("behaviour", behaviour))
    }
}
