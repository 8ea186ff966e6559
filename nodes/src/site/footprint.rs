use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params, PortType, Value,
};
use serde::Deserialize;

use crate::kernels::site::footprint;
use crate::values::FOOTPRINT;

/// The outline of the building on the ground.
pub struct Footprint;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Rectangle {
    span: f64,
    length: f64,
}

fn shape(params: &Params) -> Result<footprint::Footprint, NodeError> {
    let orientation = params.number("orientation_deg")?;
    let rectangle: Option<Rectangle> = params.parse("rectangle")?;
    let polygon: Option<Vec<[f64; 2]>> = params.parse("polygon")?;
    match (rectangle, polygon) {
        (Some(r), None) => footprint::Footprint::rectangle(r.span, r.length, orientation)
            .map_err(|e| NodeError::param("rectangle", e)),
        (None, Some(p)) => footprint::Footprint::polygon(p, orientation)
            .map_err(|e| NodeError::param("polygon", e)),
        (Some(_), Some(_)) => Err(NodeError::param(
            "polygon",
            "give either `rectangle` or `polygon`, not both",
        )),
        (None, None) => Err(NodeError::param(
            "rectangle",
            "give a `rectangle` ({\"span\": 48, \"length\": 72}) or a `polygon` ([[x, y], ...])",
        )),
    }
}

impl NodeType for Footprint {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Footprint",
            1,
            "Site",
            "The outline of the hall on the ground, in metres: a `rectangle` centred at the origin (`span` across, \
             `length` along the long axis) or a `polygon` of [x, y] corners (at least 3; not self-intersecting). \
             `orientation_deg` turns the long axis clockwise from north (0: the long axis runs north-south, 90: \
             east-west). The model frame is x east, y north, z up; the output is counter-clockwise.",
        )
        .param(ParamDecl::json("rectangle", Some(serde_json::Value::Null)).unit("m").doc("`{\"span\": 48.0, \"length\": 72.0}`, centred at the origin."))
        .param(ParamDecl::json("polygon", Some(serde_json::Value::Null)).unit("m").doc("Corners `[[x, y], ...]` in the footprint's own frame (y along the long axis)."))
        .param(ParamDecl::number("orientation_deg", 0.0).range(-360.0, 360.0).unit("deg").doc("Long axis, clockwise from north."))
        .output("footprint", PortType::Data(FOOTPRINT), "The outline, counter-clockwise, in the model frame.")
        .output("area_m2", PortType::Number, "Footprint area.")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        shape(params)
            .map(|_| ())
            .map_err(|e| crate::adapter::param_error(e, "rectangle"))
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let fp = shape(ctx.params())?;
        let area = fp.area();
        Ok(Outputs::new()
            .with("area_m2", Value::number(area))
            .with("footprint", Value::data(fp)))
    }
}
