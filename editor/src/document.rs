//! The document being edited: the engine [`Graph`] (the source of truth), where it is saved, its
//! undo history, the autosave and the clipboard.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use heliform_graph::Graph;

use super::state::snake;

/// The graph, its file, its history and autosave.
pub struct Document {
    pub graph: Graph,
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
        self.graph.to_file().to_canonical_string()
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
