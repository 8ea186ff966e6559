use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::geometry::meshio::{
    write_obj, write_ply_with, PlyFormat, PlyOptions, PlyScalar,
};
use crate::values::MESH;

/// Writes a mesh, with its result fields, for Rhino, Blender or MeshLab.
pub struct MeshExport;

/// The `ply_encoding` param.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
enum PlyEncoding {
    Ascii,
    Binary,
}

impl NodeType for MeshExport {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "MeshExport",
            1,
            "Mesh",
            "Writes a mesh to OBJ (geometry) or PLY (geometry plus every per-vertex and per-face result field as extra \
             properties), chosen by the file extension. The path is relative to the output folder (`--out`, else the \
             graph's folder) and may not leave it unless allowed on the command line. Written atomically.",
        )
        .input("mesh", PortType::Data(MESH), "The mesh to write.")
        .param(ParamDecl::output_path("path", &["obj", "ply"]).doc("Output file, relative to the output folder."))
        .param(ParamDecl::choice("ply_encoding", PlyEncoding::Binary).doc("PLY encoding (binary little-endian is smaller and exact)."))
        .output("file", PortType::Text, "The path written.")
        .output("bytes", PortType::Number, "Size of the file written.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let mesh: &Mesh = ctx.data("mesh")?;
        let path = ctx.params().text("path")?;
        let bytes = if path.to_ascii_lowercase().ends_with(".obj") {
            write_obj(mesh).into_bytes()
        } else {
            let format = match ctx.params().choice("ply_encoding")? {
                PlyEncoding::Ascii => PlyFormat::Ascii,
                PlyEncoding::Binary => PlyFormat::BinaryLittleEndian,
            };
            write_ply_with(
                mesh,
                PlyOptions {
                    format,
                    scalar: PlyScalar::Double,
                },
            )
        };
        let written = ctx.write_file("path", &bytes)?;
        Ok(Outputs::new()
            .with("file", Value::text(written.display().to_string()))
            .with("bytes", Value::number(bytes.len() as f64)))
    }
}
