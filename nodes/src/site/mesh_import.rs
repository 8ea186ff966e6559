use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use crate::kernels::geometry::mesh::MeshLimits;
use crate::kernels::geometry::meshio::read_obj;
use crate::values::MESH;

/// Reads a mesh modelled elsewhere.
pub struct MeshImport;

impl NodeType for MeshImport {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "MeshImport",
            1,
            "Mesh",
            "Reads a Wavefront OBJ file (`v`, and `f` with `i`, `i/t`, `i//n`, `i/t/n` or negative indices; triangles, \
             quads and polygons) into a mesh, in metres, so a shell modelled elsewhere can be analysed. The path is \
             relative to the graph file and may not leave its folder. Errors give the line number.",
        )
        .param(ParamDecl::path("path", &["obj"]).doc("The OBJ file, relative to the graph file."))
        .param(ParamDecl::integer("max_vertices", super::DEFAULT_MAX_VERTICES).range(3.0, 50e6).doc("Largest mesh accepted."))
        .output("mesh", PortType::Data(MESH), "The mesh.")
        .output("vertex_count", PortType::Number, "Vertices.")
        .output("face_count", PortType::Number, "Faces.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let limits = MeshLimits {
            max_vertices: ctx.params().integer("max_vertices")? as usize,
        };
        let (path, bytes) = ctx.read_file("path")?;
        let text = String::from_utf8(bytes).map_err(|e| {
            NodeError::param(
                "path",
                format!("`{}` is not UTF-8 text: {e}", path.display()),
            )
        })?;
        let mesh = read_obj(&text, &limits)
            .map_err(|e| NodeError::param("path", format!("{}: {e}", path.display())))?;
        Ok(Outputs::new()
            .with("vertex_count", Value::number(mesh.vertex_count() as f64))
            .with("face_count", Value::number(mesh.face_count() as f64))
            .with("mesh", Value::data(mesh)))
    }
}
