//! The document being edited: the engine [`Graph`] (the source of truth), where it is saved, its
//! undo history, the autosave and the clipboard.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use std::collections::{BTreeMap, BTreeSet};

use heliform_graph::{Graph, GraphFile, NodeEntry, PortRef, Registry};
use serde_json::Value as Json;

use super::state::snake;

/// Nodes of types this build does not have (Grasshopper's missing components): kept as the file
/// had them, with the links that touch them and their layout, shown as placeholders, and
/// written back on every save, so opening a file from a newer build loses nothing.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Missing {
    pub nodes: BTreeMap<String, NodeEntry>,
    pub links: Vec<[String; 2]>,
    pub view: BTreeMap<String, Json>,
}

impl Missing {
    /// Takes the nodes of unknown types out of `file`, with their links and layout.
    pub fn split(file: &mut GraphFile, registry: &Registry) -> Missing {
        let unknown: BTreeSet<String> = file
            .nodes
            .iter()
            .filter(|(_, e)| registry.get(&e.type_name).is_none())
            .map(|(id, _)| id.clone())
            .collect();
        let mut missing = Missing::default();
        if unknown.is_empty() {
            return missing;
        }
        let touches = |link: &[String; 2]| {
            link.iter()
                .any(|end| PortRef::split(end).is_ok_and(|(node, _)| unknown.contains(node)))
        };
        let (kept, links): (Vec<_>, Vec<_>) = file.links.drain(..).partition(|l| touches(l));
        missing.links = kept;
        file.links = links;
        for id in &unknown {
            if let Some(entry) = file.nodes.remove(id) {
                missing.nodes.insert(id.clone(), entry);
            }
            if let Some(v) = file.view.remove(id) {
                missing.view.insert(id.clone(), v);
            }
        }
        missing
    }

    /// `file` with the missing nodes, links and layout put back.
    pub fn merge_into(&self, file: &mut GraphFile) {
        file.nodes
            .extend(self.nodes.iter().map(|(k, v)| (k.clone(), v.clone())));
        file.links.extend(self.links.iter().cloned());
        file.links.sort();
        file.view
            .extend(self.view.iter().map(|(k, v)| (k.clone(), v.clone())));
    }

    /// The port names the kept links use on node `id`, as inputs (`input`) or outputs.
    pub fn ports(&self, id: &str, input: bool) -> Vec<String> {
        let end = usize::from(input);
        let names: BTreeSet<String> = self
            .links
            .iter()
            .filter_map(|l| PortRef::split(&l[end]).ok())
            .filter(|(node, _)| *node == id)
            .map(|(_, port)| port.to_string())
            .collect();
        names.into_iter().collect()
    }

    /// Forgets node `id` (deleted on the canvas) and its links.
    pub fn remove(&mut self, id: &str) -> bool {
        let found = self.nodes.remove(id).is_some();
        self.view.remove(id);
        self.links.retain(|l| {
            l.iter()
                .all(|end| PortRef::split(end).map_or(true, |(n, _)| n != id))
        });
        found
    }
}

/// The graph, its file, its history and autosave.
pub struct Document {
    pub graph: Graph,
    /// Nodes of unknown types, kept for the file.
    pub missing: Missing,
    pub path: Option<PathBuf>,
    /// The folder the graph's relative paths start from when it has no file of its own (an
    /// embedded body: its enclosing file's folder).
    pub folder: Option<PathBuf>,
    /// Links of the graph, as in the file, refreshed on every edit.
    pub links: Vec<[String; 2]>,
    /// Canonical graph-file texts, oldest first.
    pub(crate) history: Vec<String>,
    pub(crate) hist_pos: usize,
    /// The graph changed since the last history entry.
    pub(crate) unsettled: bool,
    pub(crate) saved_text: String,
    pub(crate) clipboard: Option<String>,
    pub(crate) last_autosave: Instant,
    pub(crate) autosaved_text: String,
    pub autosave_interval: Duration,
}

impl Document {
    /// An untitled document holding `graph`, whose canonical text is `text`.
    pub fn new(graph: Graph, text: String) -> Document {
        Document {
            graph,
            missing: Missing::default(),
            path: None,
            folder: None,
            links: vec![],
            history: vec![text.clone()],
            hist_pos: 0,
            unsettled: false,
            saved_text: text.clone(),
            clipboard: None,
            last_autosave: Instant::now(),
            autosaved_text: text,
            autosave_interval: Duration::from_secs(10),
        }
    }

    pub fn graph_dir(&self) -> PathBuf {
        self.path
            .as_ref()
            .and_then(|p| p.parent())
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .or_else(|| self.folder.clone())
            .unwrap_or_else(|| std::env::current_dir().unwrap_or_else(|_| PathBuf::from(".")))
    }

    pub fn canonical_text(&self) -> String {
        self.text_of(&self.graph)
    }

    /// The file text of `graph` (this document's graph or an edited copy) with the nodes of
    /// unknown types put back.
    pub fn text_of(&self, graph: &Graph) -> String {
        let mut file = graph.to_file();
        self.missing.merge_into(&mut file);
        file.to_canonical_string()
    }

    /// After an edit of nodes, params or links: the links again, and a history entry due.
    pub fn changed(&mut self) {
        self.links = self.graph.to_file().links;
        self.unsettled = true;
    }

    /// The graph as it is now is the whole history and counts as saved (after open or new).
    pub fn start_history(&mut self) {
        let text = self.canonical_text();
        self.history = vec![text.clone()];
        self.hist_pos = 0;
        self.unsettled = false;
        self.saved_text = text;
    }

    pub fn is_dirty(&self) -> bool {
        self.unsettled || self.history[self.hist_pos] != self.saved_text
    }

    pub fn can_undo(&self) -> bool {
        self.hist_pos > 0 || self.unsettled
    }

    pub fn can_redo(&self) -> bool {
        self.hist_pos + 1 < self.history.len()
    }

    /// A node id not yet in the graph, from the type name.
    pub fn fresh_id(&self, type_name: &str) -> String {
        let base = snake(type_name);
        let base: String = base.chars().take(58).collect();
        if self.graph.node(&base).is_none() {
            return base;
        }
        (2..)
            .map(|i| format!("{base}_{i}"))
            .find(|id| self.graph.node(id).is_none())
            .expect("an unbounded range always has a free id")
    }
}
