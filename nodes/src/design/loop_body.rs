//! A design loop's body: the embedded graph and the params the loop sets, evaluated for one set
//! of values of those params at a time. The Loop (one param) runs it for every alternative, the
//! Optimize node (several) for every point of its search; the editor runs it again for the
//! alternative a user picks (the Loop keeps only the best one's mesh). All go through
//! [`LoopBody::run_all`], so a re-run computes exactly what the loop computed for those values.

use heliform_graph::{
    EvalContext, Evaluation, Evaluator, Graph, GraphFile, NodeError, Params, PortRef, Registry,
    Request, Session,
};
use serde_json::Value as Json;

/// The body graph with its loop variables, checked to be params of the body.
#[derive(Clone)]
pub struct LoopBody {
    graph: Graph,
    variables: Vec<PortRef>,
    /// The loop param that names the variables, for errors.
    variables_param: &'static str,
}

impl LoopBody {
    /// Builds the body from the Loop's `body` param (a graph file's JSON) and its `variable`
    /// param (`node.param`). Errors name the Loop param at fault.
    pub fn new(body: &Json, variable: &str, registry: &Registry) -> Result<LoopBody, NodeError> {
        LoopBody::with_variables(body, &[variable], "variable", registry)
    }

    /// Builds the body with several variables, named by the loop param `param`.
    pub fn with_variables(
        body: &Json,
        variables: &[&str],
        param: &'static str,
        registry: &Registry,
    ) -> Result<LoopBody, NodeError> {
        let file = GraphFile::parse(&body.to_string()).map_err(|e| NodeError::param("body", e))?;
        let graph = Graph::from_file(&file, registry).map_err(|e| NodeError::param("body", e))?;
        let variables = variables
            .iter()
            .map(|text| {
                let v = PortRef::parse(text).map_err(|e| NodeError::param(param, e))?;
                graph
                    .node(&v.node)
                    .and_then(|n| n.kind.decl.param_decl(&v.port))
                    .ok_or_else(|| {
                        NodeError::param(param, format!("the body has no param `{v}`"))
                    })?;
                Ok(v)
            })
            .collect::<Result<Vec<_>, NodeError>>()?;
        Ok(LoopBody {
            graph,
            variables,
            variables_param: param,
        })
    }

    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The (first) body param the loop sets.
    pub fn variable(&self) -> &PortRef {
        &self.variables[0]
    }

    /// The body params the loop sets.
    pub fn variables(&self) -> &[PortRef] {
        &self.variables
    }

    /// The unit each variable's param declares (empty when dimensionless), for labels.
    pub fn variable_units(&self) -> Vec<&'static str> {
        self.variables
            .iter()
            .map(|v| {
                self.graph
                    .node(&v.node)
                    .and_then(|n| n.kind.decl.param_decl(&v.port))
                    .map_or("", |d| d.unit)
            })
            .collect()
    }

    /// Evaluates what `request` asks of the body with the (first) variable set to `value`.
    pub fn run(
        &mut self,
        evaluator: &mut Evaluator,
        value: &Json,
        request: &Request,
        session: &Session,
    ) -> Result<Evaluation, NodeError> {
        self.run_all(
            evaluator,
            std::slice::from_ref(value),
            "values",
            request,
            session,
        )
    }

    /// Evaluates what `request` asks of the body with the variables set to `values` (in the
    /// order of [`variables`](Self::variables); a value refused by its param is an error
    /// naming the loop param `values_param`), reusing what `evaluator` has cached from earlier
    /// runs (the loop-invariant nodes compute once). A body node that fails makes the run an
    /// error naming that node and the values.
    pub fn run_all(
        &mut self,
        evaluator: &mut Evaluator,
        values: &[Json],
        values_param: &str,
        request: &Request,
        session: &Session,
    ) -> Result<Evaluation, NodeError> {
        if values.len() != self.variables.len() {
            return Err(NodeError::param(
                self.variables_param,
                format!(
                    "{} values for {} variables",
                    values.len(),
                    self.variables.len()
                ),
            ));
        }
        for (v, value) in self.variables.iter().zip(values) {
            self.graph
                .set_param(&v.node, &v.port, Some(value.clone()))
                .map_err(|e| NodeError::param(values_param, e))?;
        }
        let e = evaluator.evaluate(&self.graph, request, session);
        if let Some(failed) = e.nodes().find(|n| n.error.is_some()) {
            let set: Vec<String> = self
                .variables
                .iter()
                .zip(values)
                .map(|(v, value)| format!("{v} = {value}"))
                .collect();
            return Err(NodeError::failed(format!(
                "body node `{}` ({}) with {}: {}",
                failed.id,
                failed.decl.type_name,
                set.join(", "),
                failed.error.as_deref().unwrap_or("")
            )));
        }
        Ok(e)
    }
}

/// A design loop's `validate`: the body's shape only (it is checked against the full registry
/// when the node runs).
pub(super) fn validate_body(params: &Params) -> Result<(), (String, String)> {
    let body = params.get("body").cloned().unwrap_or(Json::Null);
    GraphFile::parse(&body.to_string())
        .map(|_| ())
        .map_err(|e| ("body".to_string(), e.to_string()))
}

/// A report of a design loop's table, written when its (optional) path param is set.
pub(super) type Report<T> = (&'static str, fn(&T) -> String);

/// Writes each report whose path param is set, inside the output folder.
pub(super) fn write_reports<T>(
    ctx: &EvalContext,
    table: &T,
    reports: &[Report<T>],
) -> Result<(), NodeError> {
    for (param, report) in reports {
        // The path params are optional, so they are JSON.
        if let Some(rel) = ctx.params().parse::<String>(param)? {
            ctx.write_file_at(param, &rel, report(table).as_bytes())?;
        }
    }
    Ok(())
}
