//! `EdgeLift`: raises a side's free edges toward arches of a target height.

use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use crate::kernels::form::regions::{free_edge_arches, Side};
use crate::kernels::form::relax::EdgeLift as Lift;
use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::site::supports::Supports;
use crate::values::{BEHAVIOUR, MESH, SUPPORTS};

pub struct EdgeLift;

impl NodeType for EdgeLift {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "EdgeLift",
            1,
            "Form finding",
            "Lifts the free edges of one side of the hall (the boundary between two consecutive supports, \
             counted when most of its length faces `side`, by true north) toward a parabolic arch of \
             `arch_height_m` above the supports' mean height: each edge vertex is pulled vertically toward \
             z_s + h 4 s (1 - s), s its arc-length fraction along the span, by a spring of stiffness \
             weight x `stiffness_kn_m`. A higher arch is a larger opening for the curtain wall on that side. \
             The arch is placed for the standing shell (Relax mirrors it onto the hanging form with `invert`); \
             with a stiffness large against the self-weight the edge reaches its target.",
        )
        .input("mesh", PortType::Data(MESH), "The mesh Relax relaxes.")
        .input("supports", PortType::Data(SUPPORTS), "Its supports (the ends of the free edges).")
        .param(ParamDecl::choice("side", Side::South).doc("The side whose free edges are lifted."))
        .param(ParamDecl::number("arch_height_m", 3.0).range(-1e4, 1e4).slider(0.0, 10.0).unit("m").doc("Target height of the arches' crowns above the supports."))
        .param(ParamDecl::number("stiffness_kn_m", 1000.0).range(0.0, 1e12).unit("kN/m").doc("Pull per metre of height error at full weight."))
        .param(ParamDecl::number("weight", 1.0).range(0.0, 1e9).slider(0.0, 10.0).doc("The behaviour's weight."))
        .output("behaviour", PortType::Data(BEHAVIOUR), "The behaviour, for Relax's `behaviours` input.")
        .output("vertex_count", PortType::Number, "How many edge vertices are lifted.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let mesh: &Mesh = ctx.data("mesh")?;
        let supports: &Supports = ctx.data("supports")?;
        let fixed = crate::adapter::support_mask(supports, mesh)?;
        let side: Side = p.choice("side")?;
        let (vertices, target_z_m) =
            free_edge_arches(mesh, &fixed, side, p.number("arch_height_m")?)
                .map_err(|e| NodeError::param("side", e))?;
        if vertices.is_empty() {
            return Err(NodeError::param("side", format!("{side:?}: no free edge between two supports faces this side; choose another side")));
        }
        let count = vertices.len();
        Ok(Outputs::new()
            .with("vertex_count", Value::number(count as f64))
            .with(
                "behaviour",
                Value::data(Lift {
                    vertices,
                    target_z_m,
                    stiffness_kn_per_m: p.number("stiffness_kn_m")?,
                    weight: p.number("weight")?,
                }),
            ))
    }
}
