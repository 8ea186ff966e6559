//! A Loop's body: the embedded graph and the param the loop sets, evaluated for one value of that
//! param at a time. The Loop runs it for every alternative; the editor runs it again for the
//! alternative a user picks (the Loop keeps only the best one's mesh). Both go through
//! [`LoopBody::run`], so a re-run computes exactly what the Loop computed for that value.

use heliform_graph::{
    Evaluation, Evaluator, Graph, GraphFile, NodeError, PortRef, Registry, Request, Session,
};
use serde_json::Value as Json;

/// The body graph with its loop variable, checked to be one of the body's params.
#[derive(Clone)]
pub struct LoopBody {
    graph: Graph,
    variable: PortRef,
}

impl LoopBody {
    /// Builds the body from the Loop's `body` param (a graph file's JSON) and its `variable`
    /// param (`node.param`). Errors name the Loop param at fault.
    pub fn new(body: &Json, variable: &str, registry: &Registry) -> Result<LoopBody, NodeError> {
        let file = GraphFile::parse(&body.to_string()).map_err(|e| NodeError::param("body", e))?;
        let graph = Graph::from_file(&file, registry).map_err(|e| NodeError::param("body", e))?;
        let variable = PortRef::parse(variable).map_err(|e| NodeError::param("variable", e))?;
        graph
            .node(&variable.node)
            .and_then(|n| n.kind.decl.param_decl(&variable.port))
            .ok_or_else(|| {
                NodeError::param("variable", format!("the body has no param `{variable}`"))
            })?;
        Ok(LoopBody { graph, variable })
    }

    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The body param the loop sets.
    pub fn variable(&self) -> &PortRef {
        &self.variable
    }

    /// Evaluates what `request` asks of the body with the variable set to `value`, reusing what
    /// `evaluator` has cached from earlier runs (the loop-invariant nodes compute once). A body
    /// node that fails makes the run an error naming that node and the value.
    pub fn run(
        &mut self,
        evaluator: &mut Evaluator,
        value: &Json,
        request: &Request,
        session: &Session,
    ) -> Result<Evaluation, NodeError> {
        let v = &self.variable;
        self.graph
            .set_param(&v.node, &v.port, Some(value.clone()))
            .map_err(|e| NodeError::param("values", e))?;
        let e = evaluator.evaluate(&self.graph, request, session);
        if let Some(failed) = e.nodes().find(|n| n.error.is_some()) {
            return Err(NodeError::failed(format!(
                "body node `{}` ({}) with {v} = {value}: {}",
                failed.id,
                failed.decl.type_name,
                failed.error.as_deref().unwrap_or("")
            )));
        }
        Ok(e)
    }
}
