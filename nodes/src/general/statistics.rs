use heliform_graph::{EvalContext, NodeDecl, NodeError, NodeType, Outputs, PortType, Value};

/// Sum, mean, minimum, maximum and count of a list.
pub struct Statistics;

impl NodeType for Statistics {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Statistics", 1, "General", "Sum, mean, minimum, maximum and count of a list of numbers. The sum is compensated (Neumaier), so a long series sums accurately.")
            .input("list", PortType::Numbers, "The numbers.")
            .output("sum", PortType::Number, "Sum.")
            .output("mean", PortType::Number, "Arithmetic mean.")
            .output("min", PortType::Number, "Smallest item.")
            .output("max", PortType::Number, "Largest item.")
            .output("count", PortType::Number, "Number of items.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let list = ctx
            .required("list")?
            .as_numbers()
            .ok_or_else(|| NodeError::input("list", "is not a list of numbers"))?;
        if list.is_empty() {
            return Err(NodeError::input(
                "list",
                "is empty: the mean, minimum and maximum are undefined",
            ));
        }
        let (mut sum, mut compensation) = (0.0f64, 0.0f64);
        for &x in list {
            let t = sum + x;
            compensation += if sum.abs() >= x.abs() {
                (sum - t) + x
            } else {
                (x - t) + sum
            };
            sum = t;
        }
        let sum = sum + compensation;
        let min = list.iter().copied().fold(f64::INFINITY, f64::min);
        let max = list.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Ok(Outputs::new()
            .with("sum", Value::number(sum))
            .with("mean", Value::number(sum / list.len() as f64))
            .with("min", Value::number(min))
            .with("max", Value::number(max))
            .with("count", Value::number(list.len() as f64)))
    }
}
