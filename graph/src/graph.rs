//! The validated graph: node instances and typed links on a petgraph DAG.
//!
//! Every edit goes through a method that checks it (param against its declaration, link types
//! and cycles when the link is made), so a [`Graph`] is always valid and acyclic.

use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::Path;
use std::sync::Arc;

use petgraph::stable_graph::{NodeIndex, StableDiGraph};
use petgraph::visit::{EdgeRef, IntoEdgeReferences, NodeIndexable};
use petgraph::Direction;
use serde_json::Value as Json;
use xxhash_rust::xxh3::xxh3_128;

use crate::error::{FileError, GraphError};
use crate::file::{GraphFile, NodeEntry};
use crate::files::write_atomic;
use crate::json::canonical_json;
use crate::node::{NodeKind, Params, Registry};
use crate::port::PortRef;
use crate::value::{ContentHash, PortType};

pub type NodeId = Arc<str>;

/// A node in a graph: its id, its type and its params.
#[derive(Clone)]
pub struct NodeInstance {
    pub id: NodeId,
    pub kind: NodeKind,
    /// The params as written in the file (saved back as they are).
    explicit: BTreeMap<String, Json>,
    /// All params, defaults filled in: what the node sees.
    params: Params,
    param_hash: ContentHash,
    /// Hash of type, version and params: the part of the cache key that inputs do not change.
    own_key: ContentHash,
    /// The files the node reads (its input `Path` params), whose stamps join the cache key.
    read_paths: Vec<String>,
}

impl NodeInstance {
    pub fn type_name(&self) -> &'static str {
        self.kind.decl.type_name
    }
    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn param_hash(&self) -> ContentHash {
        self.param_hash
    }
    pub(crate) fn own_key(&self) -> ContentHash {
        self.own_key
    }
    pub(crate) fn read_paths(&self) -> &[String] {
        &self.read_paths
    }
}

/// The values of the input `Path` params: the files a node reads.
fn read_paths(kind: &NodeKind, params: &Params) -> Vec<String> {
    kind.decl
        .params
        .iter()
        .filter(|d| matches!(d.kind, crate::decl::ParamKind::Path { output: false, .. }))
        .filter_map(|d| {
            params
                .get(d.name)
                .and_then(|v| v.as_str())
                .map(String::from)
        })
        .collect()
}

/// A link from output `output` of its source to `target` of its target node (declaration indices).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Link {
    pub output: usize,
    pub target: Target,
}

/// What a link feeds: a declared input, or a param promoted to an input (its value is the
/// param's while the link is there, checked against the param's declaration when it arrives).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Target {
    Input(usize),
    Param(usize),
}

/// Where a value comes from: a node and one of its outputs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Source {
    pub node: NodeIndex,
    pub output: usize,
}

/// Facts derived from the structure, rebuilt after each structural edit.
#[derive(Default)]
pub(crate) struct Structure {
    /// Topological order, ties broken by node id, so every listing is deterministic.
    pub order: Vec<NodeIndex>,
    /// `sources[node][input]`: the links feeding each input, in canonical link order.
    pub sources: Vec<Vec<Vec<Source>>>,
    /// `param_sources[node]`: the linked params (declaration index) and their one link each, in
    /// declaration order.
    pub param_sources: Vec<Vec<(usize, Source)>>,
    /// `dependents[node]`: the nodes reading any output of `node`, without repeats.
    pub dependents: Vec<Vec<NodeIndex>>,
    /// `predecessors[node]`: how many distinct nodes `node` reads from.
    pub predecessors: Vec<usize>,
    /// `nodes[node]`: id and declaration, shared with evaluations; `None` for removed nodes.
    pub nodes: Vec<Option<(NodeId, Arc<crate::decl::NodeDecl>)>>,
}

#[derive(Clone)]
pub struct Graph {
    dag: StableDiGraph<NodeInstance, Link>,
    ids: Arc<BTreeMap<NodeId, NodeIndex>>,
    view: BTreeMap<String, Json>,
    structure: Arc<Structure>,
}

fn check_node_id(id: &str) -> Result<(), GraphError> {
    let mut chars = id.chars();
    let valid = id.len() <= 64
        && chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if valid {
        return Ok(());
    }
    let mut suggestion: String = id
        .chars()
        .take(64)
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if !suggestion.starts_with(|c: char| c.is_ascii_lowercase()) {
        suggestion.insert(0, 'n');
    }
    Err(GraphError::InvalidNodeId {
        id: id.into(),
        suggestion,
    })
}

fn resolve_params(
    id: &str,
    kind: &NodeKind,
    explicit: &BTreeMap<String, Json>,
) -> Result<Params, GraphError> {
    let decl = &kind.decl;
    let mut params = BTreeMap::new();
    for (name, value) in explicit {
        let Some(p) = decl.param_decl(name) else {
            return Err(GraphError::UnknownParam {
                node: id.into(),
                type_name: decl.type_name.into(),
                param: name.clone(),
                suggestion: crate::error::closest(name, decl.params.iter().map(|p| p.name)),
            });
        };
        p.check(value).map_err(|message| GraphError::InvalidParam {
            node: id.into(),
            param: name.clone(),
            message,
        })?;
        params.insert(name.clone(), value.clone());
    }
    for p in &decl.params {
        if !params.contains_key(p.name) {
            match &p.default {
                Some(d) => params.insert(p.name.to_string(), d.clone()),
                None => {
                    return Err(GraphError::MissingParam {
                        node: id.into(),
                        param: p.name.into(),
                    })
                }
            };
        }
    }
    let params = Params(params);
    kind.imp
        .validate(&params)
        .map_err(|(param, message)| GraphError::InvalidParam {
            node: id.into(),
            param,
            message,
        })?;
    Ok(params)
}

impl Default for Graph {
    fn default() -> Self {
        Graph::new()
    }
}

impl Graph {
    pub fn new() -> Graph {
        Graph {
            dag: StableDiGraph::new(),
            ids: Default::default(),
            view: BTreeMap::new(),
            structure: Default::default(),
        }
    }

    /// Builds and validates a graph from a parsed file.
    pub fn from_file(file: &GraphFile, registry: &Registry) -> Result<Graph, GraphError> {
        let mut g = Graph::new();
        for (id, entry) in &file.nodes {
            g.insert_node(id, &entry.type_name, entry.params.clone(), registry)?;
        }
        let mut links = file.links.clone();
        links.sort();
        for pair in links.windows(2) {
            if pair[0] == pair[1] {
                return Err(GraphError::DuplicateLink {
                    from: pair[0][0].clone(),
                    to: pair[0][1].clone(),
                });
            }
        }
        for [from, to] in &links {
            g.insert_link(from, to, false)?;
        }
        g.rebuild_structure()?;
        g.check_required_inputs()?;
        g.view = file
            .view
            .iter()
            .filter(|(k, _)| g.ids.contains_key(k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(g)
    }

    /// Reads, migrates and validates a graph file.
    pub fn load(path: &Path, registry: &Registry) -> Result<Graph, FileError> {
        let err = |error| FileError {
            path: path.to_path_buf(),
            error,
        };
        let bytes =
            crate::files::read_regular(path, crate::file::MAX_FILE_BYTES as u64).map_err(|e| {
                err(GraphError::Io {
                    path: path.to_path_buf(),
                    message: e.to_string(),
                })
            })?;
        let text = String::from_utf8(bytes).map_err(|e| {
            err(GraphError::Io {
                path: path.to_path_buf(),
                message: format!("not UTF-8 text: {e}"),
            })
        })?;
        let file = GraphFile::parse(&text).map_err(err)?;
        Graph::from_file(&file, registry).map_err(err)
    }

    /// Saves canonically and atomically: a failed save leaves the old file intact.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        write_atomic(path, self.to_file().to_canonical_string().as_bytes())
    }

    /// The file form of this graph (explicit params only, links in canonical order).
    pub fn to_file(&self) -> GraphFile {
        let nodes = self
            .ids
            .iter()
            .map(|(id, &ix)| {
                let n = &self.dag[ix];
                (
                    id.to_string(),
                    NodeEntry {
                        type_name: n.type_name().to_string(),
                        params: n.explicit.clone(),
                    },
                )
            })
            .collect();
        let mut links: Vec<[String; 2]> = self
            .dag
            .edge_references()
            .map(|e| {
                let (s, t) = (&self.dag[e.source()], &self.dag[e.target()]);
                let w = e.weight();
                [
                    PortRef::new(&*s.id, s.kind.decl.outputs[w.output].name).to_string(),
                    PortRef::new(&*t.id, target_name(&t.kind.decl, w.target)).to_string(),
                ]
            })
            .collect();
        links.sort();
        GraphFile {
            nodes,
            links,
            view: self.view.clone(),
        }
    }

    // ----- queries -------------------------------------------------------------------------

    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    pub fn index(&self, id: &str) -> Option<NodeIndex> {
        self.ids.get(id).copied()
    }

    pub fn node(&self, id: &str) -> Option<&NodeInstance> {
        self.index(id).map(|ix| &self.dag[ix])
    }

    pub fn node_at(&self, ix: NodeIndex) -> &NodeInstance {
        &self.dag[ix]
    }

    /// The node at a raw index, `None` for a hole left by a removed node.
    pub(crate) fn node_at_checked(&self, i: usize) -> Option<&NodeInstance> {
        self.dag.node_weight(NodeIndex::new(i))
    }

    /// Node ids in sorted order.
    pub fn ids(&self) -> impl Iterator<Item = &NodeId> {
        self.ids.keys()
    }

    /// One past the largest node index; per-node tables are this long.
    pub(crate) fn index_bound(&self) -> usize {
        self.dag.node_bound()
    }

    pub(crate) fn id_index(&self) -> &Arc<BTreeMap<NodeId, NodeIndex>> {
        &self.ids
    }

    pub(crate) fn structure(&self) -> &Arc<Structure> {
        &self.structure
    }

    /// Node indices in topological order.
    pub fn topological_order(&self) -> &[NodeIndex] {
        &self.structure.order
    }

    pub fn view(&self) -> &BTreeMap<String, Json> {
        &self.view
    }

    /// Looks up `node.port` as an output.
    pub fn output_ref(&self, text: &str) -> Result<(NodeIndex, usize), GraphError> {
        let (node, port) = PortRef::split(text)?;
        let ix = self.existing(text, node)?;
        let n = &self.dag[ix];
        let i = n
            .kind
            .decl
            .output_index(port)
            .ok_or_else(|| self.unknown_port(text, n, port, "output"))?;
        Ok((ix, i))
    }

    /// Looks up `node.port` as an input, or as a param a link may drive.
    fn target_ref(&self, text: &str) -> Result<(NodeIndex, Target), GraphError> {
        let (node, port) = PortRef::split(text)?;
        let ix = self.existing(text, node)?;
        let n = &self.dag[ix];
        let decl = &n.kind.decl;
        if let Some(i) = decl.input_index(port) {
            return Ok((ix, Target::Input(i)));
        }
        match decl.params.iter().position(|p| p.name == port) {
            Some(i) if decl.params[i].link_type().is_some() => Ok((ix, Target::Param(i))),
            Some(_) => Err(GraphError::ParamNotLinkable {
                link: text.into(),
                node: n.id.to_string(),
                param: port.into(),
            }),
            None => Err(self.unknown_port(text, n, port, "input")),
        }
    }

    /// The output (`node.port`) driving param `param` of node `id` through a link, if one does
    /// (the param's own value is then unused).
    pub fn param_linked(&self, id: &str, param: &str) -> Option<String> {
        let ix = self.index(id)?;
        let decl = &self.dag[ix].kind.decl;
        self.structure.param_sources[ix.index()]
            .iter()
            .find(|(p, _)| decl.params[*p].name == param)
            .map(|(_, s)| {
                let src = &self.dag[s.node];
                PortRef::new(&*src.id, src.kind.decl.outputs[s.output].name).to_string()
            })
    }

    fn existing(&self, link: &str, node: &str) -> Result<NodeIndex, GraphError> {
        self.index(node).ok_or_else(|| GraphError::UnknownNode {
            link: link.into(),
            node: node.into(),
            suggestion: crate::error::closest(node, self.ids.keys().map(|k| &**k)),
        })
    }

    fn unknown_port(
        &self,
        link: &str,
        n: &NodeInstance,
        port: &str,
        direction: &'static str,
    ) -> GraphError {
        let decl = &n.kind.decl;
        let quoted = |names: Vec<&str>| match names.is_empty() {
            true => "none".to_string(),
            false => names
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", "),
        };
        let available = if direction == "input" {
            let mut text = quoted(decl.inputs.iter().map(|p| p.name).collect());
            let params: Vec<&str> = decl
                .params
                .iter()
                .filter(|p| p.link_type().is_some())
                .map(|p| p.name)
                .collect();
            if !params.is_empty() {
                text.push_str(&format!(
                    ", and the params a link may drive: {}",
                    quoted(params)
                ));
            }
            text
        } else {
            quoted(decl.outputs.iter().map(|p| p.name).collect())
        };
        GraphError::UnknownPort {
            link: link.into(),
            node: n.id.to_string(),
            type_name: n.type_name().into(),
            port: port.into(),
            direction,
            available,
        }
    }

    // ----- edits ---------------------------------------------------------------------------

    /// Adds a node; its params are checked against its declaration.
    pub fn add_node(
        &mut self,
        id: &str,
        type_name: &str,
        params: BTreeMap<String, Json>,
        registry: &Registry,
    ) -> Result<(), GraphError> {
        self.insert_node(id, type_name, params, registry)?;
        self.rebuild_structure()
    }

    fn insert_node(
        &mut self,
        id: &str,
        type_name: &str,
        explicit: BTreeMap<String, Json>,
        registry: &Registry,
    ) -> Result<(), GraphError> {
        check_node_id(id)?;
        if self.ids.contains_key(id) {
            return Err(GraphError::DuplicateNode { node: id.into() });
        }
        let kind = registry
            .get(type_name)
            .ok_or_else(|| GraphError::UnknownNodeType {
                node: id.into(),
                type_name: type_name.into(),
                suggestion: registry.suggest(type_name),
            })?;
        let params = resolve_params(id, kind, &explicit)?;
        let id: NodeId = id.into();
        let param_hash = hash_params(kind, &params);
        let own_key = own_key(kind, param_hash);
        let ix = self.dag.add_node(NodeInstance {
            id: id.clone(),
            kind: kind.clone(),
            explicit,
            read_paths: read_paths(kind, &params),
            params,
            param_hash,
            own_key,
        });
        Arc::make_mut(&mut self.ids).insert(id, ix);
        Ok(())
    }

    /// Removes a node and its links.
    pub fn remove_node(&mut self, id: &str) -> bool {
        let Some(ix) = Arc::make_mut(&mut self.ids).remove(id) else {
            return false;
        };
        self.dag.remove_node(ix);
        self.view.remove(id);
        self.rebuild_structure()
            .expect("removing a node cannot create a cycle");
        true
    }

    /// Sets a param, checked against its declaration; `None` resets it to its default.
    pub fn set_param(
        &mut self,
        id: &str,
        param: &str,
        value: Option<Json>,
    ) -> Result<(), GraphError> {
        let ix = self.index(id).ok_or_else(|| GraphError::UnknownNode {
            link: PortRef::new(id, param).to_string(),
            node: id.into(),
            suggestion: crate::error::closest(id, self.ids.keys().map(|k| &**k)),
        })?;
        if let Some(from) = self.param_linked(id, param) {
            return Err(GraphError::ParamLinked {
                node: id.into(),
                param: param.into(),
                from,
            });
        }
        let node = &self.dag[ix];
        let mut explicit = node.explicit.clone();
        match value {
            Some(v) => explicit.insert(param.to_string(), v),
            None => explicit.remove(param),
        };
        let params = resolve_params(id, &node.kind, &explicit)?;
        let node = &mut self.dag[ix];
        node.param_hash = hash_params(&node.kind, &params);
        node.own_key = own_key(&node.kind, node.param_hash);
        node.read_paths = read_paths(&node.kind, &params);
        node.params = params;
        node.explicit = explicit;
        Ok(())
    }

    /// Links `from` ("node.output") to `to` ("node.input"): refused when the types do not match,
    /// the input is taken, or the link would close a cycle.
    pub fn connect(&mut self, from: &str, to: &str) -> Result<(), GraphError> {
        self.insert_link(from, to, true)?;
        self.rebuild_structure()
    }

    /// `check_cycle: false` defers the cycle check to [`Graph::rebuild_structure`] (bulk loads).
    fn insert_link(&mut self, from: &str, to: &str, check_cycle: bool) -> Result<(), GraphError> {
        let (src, output) = self.output_ref(from)?;
        let (dst, target) = self.target_ref(to)?;
        let out_ty: PortType = self.dag[src].kind.decl.outputs[output].ty;
        let decl = &self.dag[dst].kind.decl;
        let (in_ty, many) = match target {
            Target::Input(i) => (decl.inputs[i].ty, decl.inputs[i].many),
            Target::Param(i) => (
                decl.params[i].link_type().expect("checked by target_ref"),
                false,
            ),
        };
        if !in_ty.accepts(out_ty) {
            return Err(GraphError::TypeMismatch {
                from: from.into(),
                from_type: out_ty,
                to: to.into(),
                to_type: in_ty,
            });
        }
        let mut feeding = self
            .dag
            .edges_directed(dst, Direction::Incoming)
            .filter(|e| e.weight().target == target);
        if feeding
            .clone()
            .any(|e| e.source() == src && e.weight().output == output)
        {
            return Err(GraphError::DuplicateLink {
                from: from.into(),
                to: to.into(),
            });
        }
        if !many {
            if let Some(e) = feeding.next() {
                let s = &self.dag[e.source()];
                let existing =
                    PortRef::new(&*s.id, s.kind.decl.outputs[e.weight().output].name).to_string();
                return Err(GraphError::InputTaken {
                    to: to.into(),
                    existing,
                });
            }
        }
        if let Some(path) = check_cycle.then(|| self.path(dst, src)).flatten() {
            let mut names: Vec<String> = vec![self.dag[src].id.to_string()];
            names.extend(path.iter().map(|&ix| self.dag[ix].id.to_string()));
            return Err(GraphError::Cycle { path: names });
        }
        self.dag.add_edge(src, dst, Link { output, target });
        Ok(())
    }

    /// Removes the link `from` -> `to`; false when there is none.
    pub fn disconnect(&mut self, from: &str, to: &str) -> Result<bool, GraphError> {
        let (src, output) = self.output_ref(from)?;
        let (dst, target) = self.target_ref(to)?;
        let edge = self
            .dag
            .edges_directed(dst, Direction::Incoming)
            .find(|e| e.source() == src && *e.weight() == Link { output, target })
            .map(|e| e.id());
        let Some(edge) = edge else { return Ok(false) };
        self.dag.remove_edge(edge);
        self.rebuild_structure()?;
        Ok(true)
    }

    /// Sets the editor state of a node (never read by the evaluator).
    pub fn set_view(&mut self, id: &str, state: Json) {
        if self.ids.contains_key(id) {
            self.view.insert(id.to_string(), state);
        }
    }

    /// A path `from` -> ... -> `to` (both included), if there is one.
    fn path(&self, from: NodeIndex, to: NodeIndex) -> Option<Vec<NodeIndex>> {
        let mut parent: BTreeMap<NodeIndex, NodeIndex> = BTreeMap::new();
        let mut queue = VecDeque::from([from]);
        let mut seen = BTreeSet::from([from]);
        while let Some(n) = queue.pop_front() {
            if n == to {
                let mut path = vec![n];
                let mut cur = n;
                while let Some(&p) = parent.get(&cur) {
                    path.push(p);
                    cur = p;
                }
                path.reverse();
                return Some(path);
            }
            for next in self.dag.neighbors_directed(n, Direction::Outgoing) {
                if seen.insert(next) {
                    parent.insert(next, n);
                    queue.push_back(next);
                }
            }
        }
        None
    }

    fn check_required_inputs(&self) -> Result<(), GraphError> {
        for &ix in &self.structure.order {
            let n = &self.dag[ix];
            for (i, input) in n.kind.decl.inputs.iter().enumerate() {
                if input.required && self.structure.sources[ix.index()][i].is_empty() {
                    return Err(GraphError::MissingInput {
                        node: n.id.to_string(),
                        type_name: n.type_name().into(),
                        input: input.name.into(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Recomputes the topological order and the per-input source lists; `Err` names a cycle.
    fn rebuild_structure(&mut self) -> Result<(), GraphError> {
        let bound = self.dag.node_bound();
        let mut sources: Vec<Vec<Vec<Source>>> = vec![Vec::new(); bound];
        let mut param_sources: Vec<Vec<(usize, Source)>> = vec![Vec::new(); bound];
        let mut dependents: Vec<Vec<NodeIndex>> = vec![Vec::new(); bound];
        let mut indegree = vec![0usize; bound];
        for ix in self.dag.node_indices() {
            let n = &self.dag[ix];
            let mut per_input = vec![Vec::new(); n.kind.decl.inputs.len()];
            let mut per_param = Vec::new();
            let mut incoming: Vec<_> = self.dag.edges_directed(ix, Direction::Incoming).collect();
            // Canonical link order: by source id, then source output.
            incoming.sort_by(|a, b| {
                (&self.dag[a.source()].id, a.weight().output)
                    .cmp(&(&self.dag[b.source()].id, b.weight().output))
            });
            let mut from: BTreeSet<NodeIndex> = BTreeSet::new();
            for e in incoming {
                let source = Source {
                    node: e.source(),
                    output: e.weight().output,
                };
                match e.weight().target {
                    Target::Input(i) => per_input[i].push(source),
                    Target::Param(p) => per_param.push((p, source)),
                }
                from.insert(e.source());
            }
            per_param.sort_by_key(|&(p, _)| p);
            indegree[ix.index()] = from.len();
            for s in from {
                dependents[s.index()].push(ix);
            }
            sources[ix.index()] = per_input;
            param_sources[ix.index()] = per_param;
        }
        // Kahn's algorithm with a queue ordered by node id.
        let mut ready: BTreeSet<(NodeId, NodeIndex)> = self
            .dag
            .node_indices()
            .filter(|ix| indegree[ix.index()] == 0)
            .map(|ix| (self.dag[ix].id.clone(), ix))
            .collect();
        let predecessors = indegree.clone();
        let mut order = Vec::with_capacity(self.ids.len());
        while let Some((_, ix)) = ready.pop_first() {
            order.push(ix);
            for &d in &dependents[ix.index()] {
                indegree[d.index()] -= 1;
                if indegree[d.index()] == 0 {
                    ready.insert((self.dag[d].id.clone(), d));
                }
            }
        }
        if order.len() < self.ids.len() {
            return Err(self.find_cycle(&indegree, &sources, &param_sources));
        }
        let nodes = (0..bound)
            .map(|i| {
                self.node_at_checked(i)
                    .map(|n| (n.id.clone(), n.kind.decl.clone()))
            })
            .collect();
        self.structure = Arc::new(Structure {
            order,
            sources,
            param_sources,
            dependents,
            predecessors,
            nodes,
        });
        Ok(())
    }

    /// Names a cycle among the nodes Kahn's algorithm could not order (indegree left > 0):
    /// each of them has an unordered predecessor, so walking predecessors must repeat a node.
    fn find_cycle(
        &self,
        indegree: &[usize],
        sources: &[Vec<Vec<Source>>],
        param_sources: &[Vec<(usize, Source)>],
    ) -> GraphError {
        let stuck = |ix: NodeIndex| indegree[ix.index()] > 0;
        let mut cur = self
            .ids
            .values()
            .copied()
            .find(|&ix| stuck(ix))
            .expect("a cycle leaves nodes unordered");
        let mut walk: Vec<NodeIndex> = Vec::new();
        while !walk.contains(&cur) {
            walk.push(cur);
            cur = sources[cur.index()]
                .iter()
                .flatten()
                .chain(param_sources[cur.index()].iter().map(|(_, s)| s))
                .map(|s| s.node)
                .filter(|&s| stuck(s))
                .min()
                .expect("an unordered predecessor");
        }
        let start = walk
            .iter()
            .position(|&n| n == cur)
            .expect("the repeated node is in the walk");
        let mut cycle: Vec<String> = walk[start..]
            .iter()
            .rev()
            .map(|&ix| self.dag[ix].id.to_string())
            .collect();
        // Start at the smallest id, so the message does not depend on where the walk began.
        let first = (0..cycle.len())
            .min_by_key(|&i| &cycle[i])
            .expect("a cycle has nodes");
        cycle.rotate_left(first);
        cycle.push(cycle[0].clone());
        GraphError::Cycle { path: cycle }
    }
}

fn own_key(kind: &NodeKind, param_hash: ContentHash) -> ContentHash {
    let mut bytes = kind.decl.type_name.as_bytes().to_vec();
    bytes.extend_from_slice(&kind.decl.version.to_le_bytes());
    bytes.extend_from_slice(&param_hash.to_le_bytes());
    xxh3_128(&bytes)
}

/// The hash of what the node sees of its params: an embedded graph's `view` (its editor layout)
/// is left out, so moving a node inside a body does not recompute the loop around it.
fn hash_params(kind: &NodeKind, params: &Params) -> ContentHash {
    let mut map: serde_json::Map<String, Json> = params.0.clone().into_iter().collect();
    for p in &kind.decl.params {
        if let (crate::decl::ParamKind::Graph, Some(Json::Object(body))) =
            (&p.kind, map.get_mut(p.name))
        {
            body.remove("view");
        }
    }
    xxh3_128(canonical_json(&Json::Object(map)).as_bytes())
}

/// The name of what a link feeds: an input's or a param's.
fn target_name(decl: &crate::decl::NodeDecl, target: Target) -> &'static str {
    match target {
        Target::Input(i) => decl.inputs[i].name,
        Target::Param(i) => decl.params[i].name,
    }
}
