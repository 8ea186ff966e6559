//! The editor's export action: the graph's files (meshes, tables, plots) written once into a
//! folder the designer chose, as `heliform run GRAPH --out DIR` writes them. Live evaluations
//! write to a per-user folder instead ([`crate::state::editor_files`]), so only this action puts
//! files where the user keeps their work.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::{Instant, SystemTime};

use heliform_graph::{CancelToken, Evaluator, FilePolicy, Graph, Registry, Request, Session};

/// An export running on its own thread.
pub struct Export {
    pub dir: PathBuf,
    pub started: Instant,
    cancel: CancelToken,
    rx: Receiver<Exported>,
}

/// What an export wrote.
#[derive(Debug)]
pub struct Exported {
    /// The files written (or rewritten), sorted.
    pub files: Vec<PathBuf>,
    /// Nodes that failed or were cancelled, with their message.
    pub failed: Vec<(String, String)>,
    pub seconds: f64,
}

impl Export {
    /// Starts evaluating `graph` (its inputs read from `graph_dir`, which holds the file
    /// `graph_file` no node may overwrite) from scratch with the nodes' files going to `dir`,
    /// made if missing.
    pub fn start(
        registry: Arc<Registry>,
        graph: Graph,
        graph_file: Option<&Path>,
        graph_dir: &Path,
        dir: &Path,
    ) -> Result<Export, String> {
        let absolute =
            |p: &Path| std::path::absolute(p).map_err(|e| format!("{}: {e}", p.display()));
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot make the export folder {}: {e}", dir.display()))?;
        let dir = absolute(dir)?;
        let mut files = FilePolicy::new(absolute(graph_dir)?);
        files.out_dir = dir.clone();
        if let Some(f) = graph_file {
            files.protect(&absolute(f)?);
        }
        let cancel = CancelToken::new();
        let mut session = Session::new(registry, files);
        session.cancel = cancel.clone();
        let (tx, rx) = channel();
        let out = dir.clone();
        std::thread::Builder::new()
            .name("heliform-export".into())
            .spawn(move || {
                let (before, start) = (modification_times(&out), Instant::now());
                let e = Evaluator::new().evaluate(&graph, &Request::All, &session);
                let failed = e
                    .nodes()
                    .filter_map(|n| Some((n.id.to_string(), n.error.clone()?)))
                    .collect();
                let _ = tx.send(Exported {
                    files: modification_times(&out)
                        .into_iter()
                        .filter(|(path, t)| before.get(path) != Some(t))
                        .map(|(path, _)| path)
                        .collect(),
                    failed,
                    seconds: start.elapsed().as_secs_f64(),
                });
            })
            .map_err(|e| format!("cannot start the export: {e}"))?;
        Ok(Export {
            dir,
            started: Instant::now(),
            cancel,
            rx,
        })
    }

    /// The result once the export has finished.
    pub fn poll(&self) -> Option<Exported> {
        self.rx.try_recv().ok()
    }

    /// Stops the export at its next check; the result then names the cancelled nodes.
    pub fn stop(&self) {
        self.cancel.cancel();
    }
}

/// The regular files under `dir` with their modification times; links are not followed. A file
/// written by the export is new or has a new time (the file system's clock, so no comparison
/// with this process's clock is needed).
fn modification_times(dir: &Path) -> BTreeMap<PathBuf, SystemTime> {
    let mut found = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let Ok(meta) = std::fs::symlink_metadata(entry.path()) else {
                continue;
            };
            if meta.is_dir() {
                stack.push(entry.path());
            } else if let (true, Ok(t)) = (meta.is_file(), meta.modified()) {
                found.insert(entry.path(), t);
            }
        }
    }
    found
}
