use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params, PortType, Value,
};

use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::site::supports::{resolve_supports, SupportRule};
use crate::values::{MESH, SUPPORTS};

/// Chooses the supported vertices and what each support holds.
pub struct Supports;

fn rules(p: &Params) -> Result<Vec<SupportRule>, NodeError> {
    let rules: Vec<SupportRule> = p.parse("rules")?.unwrap_or_default();
    if rules.is_empty() {
        return Err(NodeError::param(
            "rules",
            "give at least one rule, e.g. [{\"select\": \"corners\", \"fix\": \"pinned\"}]",
        ));
    }
    Ok(rules)
}

impl NodeType for Supports {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Supports",
            1,
            "Site",
            "Selects support vertices on a mesh with `rules`, a list of `{\"select\": ..., \"fix\": ...}`. Selectors: \
             `\"corners\"` (boundary vertices where the outline turns by more than 30 degrees), `\"boundary\"`, \
             `{\"along_long_edges\": N}` (N equally spaced points on each of the two long edges, corners included, \
             snapped to the nearest boundary vertex: Heimberg's 10 supports are 5 per side), \
             `{\"nearest\": [[x, y, z], ...]}`, `{\"plane\": {\"axis\": \"x\", \"value\": 0.0, \"tolerance\": 1e-6}}`, \
             `{\"indices\": [...]}`. `fix` is `\"pinned\"` (translations), `\"fixed\"` (translations and rotations) or \
             a list from `ux uy uz rx ry rz`. A vertex chosen by several rules is fixed in the union of their \
             directions; a rule that selects nothing is an error.",
        )
        .input("mesh", PortType::Data(MESH), "The mesh to support.")
        .param(ParamDecl::json("rules", None).doc("The support rules."))
        .output("supports", PortType::Data(SUPPORTS), "Supported vertices with their fixed directions, by vertex.")
        .output("count", PortType::Number, "Number of supported vertices.")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        rules(params)
            .map(|_| ())
            .map_err(|e| crate::adapter::param_error(e, "rules"))
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let rules = rules(ctx.params())?;
        let mesh: &Mesh = ctx.data("mesh")?;
        let supports = resolve_supports(mesh, &rules).map_err(|e| NodeError::param("rules", e))?;
        Ok(Outputs::new()
            .with("count", Value::number(supports.entries.len() as f64))
            .with("supports", Value::data(supports)))
    }
}
