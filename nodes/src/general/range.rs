use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

/// Evenly spaced numbers, for sweeps and series.
pub struct Range;

/// The largest list a `Range` makes, so that a small file cannot ask for gigabytes.
pub const MAX_COUNT: i64 = 10_000_000;

impl NodeType for Range {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Range", 1, "General", "`count` evenly spaced numbers from `start` to `end`, both included (`count` 1 gives `start`).")
            .param(ParamDecl::number("start", 0.0).on_canvas().doc("First number."))
            .param(ParamDecl::number("end", 1.0).on_canvas().doc("Last number."))
            .param(ParamDecl::integer("count", 11).range(1.0, MAX_COUNT as f64).on_canvas().doc("How many numbers."))
            .output("values", PortType::Numbers, "The numbers.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let (start, end, count) = (
            p.number("start")?,
            p.number("end")?,
            p.integer("count")? as usize,
        );
        let step = if count > 1 {
            (end - start) / (count - 1) as f64
        } else {
            0.0
        };
        // Computed from the index, not accumulated, so the last value is exactly `end`.
        let values: Vec<f64> = (0..count)
            .map(|i| {
                if i + 1 == count && count > 1 {
                    end
                } else {
                    start + step * i as f64
                }
            })
            .collect();
        Ok(Outputs::new().with("values", Value::numbers(values)))
    }
}
