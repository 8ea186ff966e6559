//! `Agents`: the vertices a behaviour acts on, by region of the plan.

use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};
use serde::{Deserialize, Serialize};

use crate::kernels::form::regions::{select, Region, Side};
use crate::kernels::geometry::mesh::Mesh;
use crate::values::MESH;

pub struct Agents;

/// The `region` param.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum RegionKind {
    All,
    Side,
    Boundary,
    Polygon,
    Vertices,
}

impl NodeType for Agents {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Agents",
            1,
            "Form finding",
            "Chooses the agents (mesh vertices) a behaviour acts on, by plan region, directions by true north: \
             `all`; `side`: within `depth_m` of the boundary edges facing `side` (an edge faces the side its \
             outward normal is within 45 degrees of); `boundary`: within `depth_m` of any boundary edge; \
             `polygon`: inside the plan polygon `polygon` ([[x, y], ...] in m); `vertices`: the listed indices. \
             Link `agents` to a Photophilic or Photophobic node's `agents` input.",
        )
        .input("mesh", PortType::Data(MESH), "The mesh Relax relaxes.")
        .param(ParamDecl::choice("region", RegionKind::All).doc("How the agents are chosen."))
        .param(ParamDecl::choice("side", Side::South).doc("`side`: the side of the hall."))
        .param(ParamDecl::number("depth_m", 8.0).range(0.0, 1e6).unit("m").doc("`side`, `boundary`: plan distance from the boundary."))
        .param(ParamDecl::json("polygon", Some(serde_json::json!([]))).unit("m").doc("`polygon`: plan corners [[x, y], ...]."))
        .param(ParamDecl::numbers("vertices", &[]).doc("`vertices`: vertex indices."))
        .output("agents", PortType::Numbers, "The chosen vertex indices, ascending.")
        .output("count", PortType::Number, "How many.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let mesh: &Mesh = ctx.data("mesh")?;
        let depth_m = p.number("depth_m")?;
        let (region, param) = match p.choice("region")? {
            RegionKind::All => (Region::All, "region"),
            RegionKind::Side => (
                Region::Side {
                    side: p.choice("side")?,
                    depth_m,
                },
                "depth_m",
            ),
            RegionKind::Boundary => (
                Region::Boundary {
                    distance_m: depth_m,
                },
                "depth_m",
            ),
            RegionKind::Polygon => {
                let corners: Vec<[f64; 2]> = p.parse("polygon")?.unwrap_or_default();
                (Region::Polygon(corners), "polygon")
            }
            RegionKind::Vertices => {
                let list = p.numbers("vertices")?;
                let out = crate::adapter::whole_numbers(&list, 0.0, u32::MAX as f64 - 1.0)
                    .map_err(|x| {
                        NodeError::param(
                            "vertices",
                            format!("{x} is not a vertex index: give whole numbers from 0"),
                        )
                    })?;
                (Region::Vertices(out), "vertices")
            }
        };
        let agents = select(mesh, &region).map_err(|e| NodeError::param(param, e))?;
        if agents.is_empty() {
            return Err(NodeError::param(param, "selects no vertex of the mesh: widen the region (a larger `depth_m`, another side or polygon)"));
        }
        let count = agents.len();
        Ok(Outputs::new()
            .with(
                "agents",
                Value::numbers(agents.into_iter().map(f64::from).collect::<Vec<f64>>()),
            )
            .with("count", Value::number(count as f64)))
    }
}
