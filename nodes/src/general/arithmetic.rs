//! `Add`, `Subtract`, `Multiply`, `Divide`: one implementation, one declaration each.

use heliform_graph::{EvalContext, NodeDecl, NodeError, NodeType, Outputs, PortType, Value};

/// A binary operation on numbers.
pub struct Arithmetic {
    name: &'static str,
    doc: &'static str,
    apply: fn(f64, f64) -> Result<f64, &'static str>,
}

pub const OPERATIONS: [Arithmetic; 4] = [
    Arithmetic {
        name: "Add",
        doc: "a + b.",
        apply: |a, b| Ok(a + b),
    },
    Arithmetic {
        name: "Subtract",
        doc: "a - b.",
        apply: |a, b| Ok(a - b),
    },
    Arithmetic {
        name: "Multiply",
        doc: "a * b.",
        apply: |a, b| Ok(a * b),
    },
    Arithmetic {
        name: "Divide",
        doc: "a / b; fails when b is 0.",
        apply: |a, b| {
            if b == 0.0 {
                Err("division by zero: `b` is 0")
            } else {
                Ok(a / b)
            }
        },
    },
];

impl NodeType for Arithmetic {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(self.name, 1, "General", self.doc)
            .input("a", PortType::Number, "First operand.")
            .input("b", PortType::Number, "Second operand.")
            .output("value", PortType::Number, "The result.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let (a, b) = (ctx.number("a")?, ctx.number("b")?);
        let value = (self.apply)(a, b).map_err(|e| NodeError::input("b", e))?;
        Ok(Outputs::new().with("value", Value::number(value)))
    }
}
