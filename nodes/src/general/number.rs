use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

/// A constant number, the slider of the editor.
pub struct Number;

impl NodeType for Number {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new("Number", 1, "General", "A number set by hand: a slider in the editor, `--set id.value=...` on the command line.")
            .param(ParamDecl::number("value", 0.0).on_canvas().doc("The number."))
            .output("value", PortType::Number, "The number.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        Ok(Outputs::new().with("value", Value::number(ctx.params().number("value")?)))
    }
}
