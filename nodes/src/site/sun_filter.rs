//! `SunFilter`: keeps the sun positions in azimuth and altitude windows, months and hours.

use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

use crate::kernels::climate::sun::selection::SunSelection;
use crate::values::{SunPath, SUN_PATH};

pub struct SunFilter;

fn whole_numbers(values: Vec<f64>, name: &str, lo: u32, hi: u32) -> Result<Vec<u32>, NodeError> {
    crate::adapter::whole_numbers(&values, lo as f64, hi as f64)
        .map_err(|x| NodeError::param(name, format!("{x} is not a whole number from {lo} to {hi}")))
}

impl NodeType for SunFilter {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "SunFilter",
            1,
            "Site and sun",
            "Keeps the sun positions of a SunPath whose azimuth (clockwise from north; `azimuth_from_deg` > \
             `azimuth_to_deg` wraps through north) and altitude lie in the windows, in the listed `months` and \
             `hours` (of the local clock the SunPath was made for; empty lists keep all): the sun a behaviour \
             should react to, e.g. low eastern morning sun, or the summer afternoon.",
        )
        .input("sun", PortType::Data(SUN_PATH), "The sun positions.")
        .param(ParamDecl::number("azimuth_from_deg", 0.0).range(0.0, 360.0).unit("deg").doc("Azimuth window start."))
        .param(ParamDecl::number("azimuth_to_deg", 360.0).range(0.0, 360.0).unit("deg").doc("Azimuth window end."))
        .param(ParamDecl::number("altitude_min_deg", 0.0).range(-90.0, 90.0).unit("deg").doc("Lowest altitude kept."))
        .param(ParamDecl::number("altitude_max_deg", 90.0).range(-90.0, 90.0).unit("deg").doc("Highest altitude kept."))
        .param(ParamDecl::numbers("months", &[]).doc("Months 1 to 12 kept (empty: all)."))
        .param(ParamDecl::numbers("hours", &[]).doc("Hours 0 to 23 of the local clock kept (empty: all)."))
        .output("sun", PortType::Data(SUN_PATH), "The positions kept.")
        .output("count", PortType::Number, "How many.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let sun: &SunPath = ctx.data("sun")?;
        let (from, to) = (p.number("azimuth_from_deg")?, p.number("azimuth_to_deg")?);
        let (lo, hi) = (p.number("altitude_min_deg")?, p.number("altitude_max_deg")?);
        if lo > hi {
            return Err(NodeError::param(
                "altitude_min_deg",
                format!("{lo} is above altitude_max_deg {hi}: swap them"),
            ));
        }
        let selection = SunSelection {
            azimuth_deg: (
                from,
                if to == 360.0 && from == 0.0 {
                    360.0
                } else {
                    to
                },
            ),
            altitude_deg: (lo, hi),
            months: whole_numbers(p.numbers("months")?, "months", 1, 12)?,
            hours: whole_numbers(p.numbers("hours")?, "hours", 0, 23)?,
            utc_offset_h: sun.utc_offset_h,
        };
        let kept = sun.select(|i| {
            selection.keeps(sun.time_utc_s[i], sun.azimuth_deg[i], sun.altitude_deg[i])
        });
        let count = kept.len();
        Ok(Outputs::new()
            .with("count", Value::number(count as f64))
            .with("sun", Value::data(kept)))
    }
}
