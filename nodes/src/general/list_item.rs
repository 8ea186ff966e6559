use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, PortType, Value,
};

/// One item of a list of numbers.
pub struct ListItem;

impl NodeType for ListItem {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "ListItem",
            1,
            "General",
            "The item at `index` of a list (negative counts from the end: -1 is the last).",
        )
        .input("list", PortType::Numbers, "The list.")
        .param(
            ParamDecl::integer("index", 0)
                .on_canvas()
                .doc("Position, from 0."),
        )
        .output("value", PortType::Number, "The item.")
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let list = ctx
            .required("list")?
            .as_numbers()
            .ok_or_else(|| NodeError::input("list", "is not a list of numbers"))?;
        let index = ctx.params().integer("index")?;
        let len = list.len() as i64;
        let at = if index < 0 { len + index } else { index };
        if !(0..len).contains(&at) {
            return Err(NodeError::param(
                "index",
                format!(
                    "{index} is outside the list of {len} items (valid: {} to {})",
                    -len,
                    len - 1
                ),
            ));
        }
        Ok(Outputs::new().with("value", Value::number(list[at as usize])))
    }
}
