use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params, PortType, Value,
};
use serde::Deserialize;

use crate::kernels::geometry::mesh::MeshLimits;
use crate::kernels::site::footprint::Footprint;
use crate::kernels::site::topology::{mesh_footprint, Pattern, Size};
use crate::values::{FOOTPRINT, MESH};

/// Discretises a footprint into the agents' initial mesh.
pub struct Topology;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Divisions {
    span: usize,
    length: usize,
}

fn settings(p: &Params) -> Result<(Pattern, Size, MeshLimits), NodeError> {
    let pattern: Pattern = p.choice("pattern")?;
    let size = match p.parse::<Divisions>("divisions")? {
        Some(d) if d.span == 0 || d.length == 0 => {
            return Err(NodeError::param(
                "divisions",
                "both counts must be at least 1",
            ))
        }
        Some(d) => Size::Divisions {
            along_span: d.span,
            along_length: d.length,
        },
        None => Size::EdgeLength(p.number("edge_length_m")?),
    };
    let limits = MeshLimits {
        max_vertices: p.integer("max_vertices")? as usize,
    };
    Ok((pattern, size, limits))
}

impl NodeType for Topology {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Topology",
            1,
            "Site",
            "Meshes a footprint in its plane (z = 0) with one of the paper's four discretisations: `quad` (orthogonal \
             grid along the footprint's axes), `triangle` (each quad split in two), `rhombus` (a diamond grid at 45 \
             degrees) or `hexagon`. Cells are `edge_length_m` across, or `divisions` gives the counts across the span \
             and along the length. On a rectangle the grid is exact (48 x 72 m at 2 m: 24 x 36 quads); on any other \
             outline boundary vertices lie on the polygon, no vertex lies outside it, and cut cells shorter than \
             about half a cell are collapsed into their neighbours. Slivers the outline itself forces (a spike, \
             corners closer than a cell along a finely sampled curve) cannot be collapsed without changing the \
             outline: `min_angle_deg` gives the smallest angle and `notes` says where faces under 10 degrees are and \
             what removes them. A request above `max_vertices` is refused before any memory is used.",
        )
        .input("footprint", PortType::Data(FOOTPRINT), "The outline to mesh.")
        .param(ParamDecl::choice("pattern", Pattern::Quad).doc("Cell pattern."))
        .param(ParamDecl::number("edge_length_m", 2.0).range(1e-3, 1e4).slider(0.5, 10.0).unit("m").doc("Target cell size."))
        .param(ParamDecl::json("divisions", Some(serde_json::Value::Null)).doc("`{\"span\": 24, \"length\": 36}`: cell counts; overrides `edge_length_m`."))
        .param(ParamDecl::integer("max_vertices", super::DEFAULT_MAX_VERTICES).range(3.0, 50e6).doc("Largest mesh allowed."))
        .output("mesh", PortType::Data(MESH), "The mesh: vertices, faces (counter-clockwise from above), in the footprint plane.")
        .output("vertex_count", PortType::Number, "Vertices (the agents).")
        .output("face_count", PortType::Number, "Faces.")
        .output("min_angle_deg", PortType::Number, "Smallest interior angle of any face: the sliver check.")
        .output("notes", PortType::Text, "Faces with an angle under 10 degrees: how many, where the worst is, and whether the outline forces it or the cell pattern does; empty otherwise.")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        settings(params)
            .map(|_| ())
            .map_err(|e| crate::adapter::param_error(e, "divisions"))
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let (pattern, size, limits) = settings(ctx.params())?;
        let fp: &Footprint = ctx.data("footprint")?;
        let param = if matches!(size, Size::Divisions { .. }) {
            "divisions"
        } else {
            "edge_length_m"
        };
        let report =
            mesh_footprint(fp, pattern, size, &limits).map_err(|e| NodeError::param(param, e))?;
        Ok(Outputs::new()
            .with("vertex_count", Value::number(report.vertex_count as f64))
            .with("face_count", Value::number(report.face_count as f64))
            .with("min_angle_deg", Value::number(report.min_angle_deg))
            .with(
                "notes",
                Value::text(report.slivers.map(|s| s.to_string()).unwrap_or_default()),
            )
            .with("mesh", Value::data(report.mesh)))
    }
}
