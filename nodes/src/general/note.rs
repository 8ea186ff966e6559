use heliform_graph::{EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl};

/// A note on the canvas, as Grasshopper's scribble: text for whoever reads the graph.
pub struct Note;

impl NodeType for Note {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Note",
            1,
            "General",
            "A note for whoever reads the graph: what a part of it does, where its numbers come from. Computes nothing; the editor shows its text on the canvas.",
        )
        .param(
            ParamDecl::text("text", "")
                .on_canvas()
                .doc("The note's text (several lines allowed)."),
        )
    }

    fn evaluate(&self, _ctx: &EvalContext) -> Result<Outputs, NodeError> {
        Ok(Outputs::new())
    }
}
