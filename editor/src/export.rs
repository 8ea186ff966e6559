//! The editor's export action: the graph's files (meshes, tables, plots) written once into a
//! folder the designer chose, as `heliform run GRAPH --out DIR` writes them. Live evaluations
//! write to a per-user folder instead ([`crate::state::editor_files`]), so only this action puts
//! files where the user keeps their work.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver, TryRecvError};
use std::sync::Arc;
use std::time::Instant;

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
    /// The files the nodes wrote, as the session recorded them.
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
        std::thread::Builder::new()
            .name("heliform-export".into())
            .spawn(move || {
                let start = Instant::now();
                let e = Evaluator::new().evaluate(&graph, &Request::All, &session);
                let failed = e
                    .nodes()
                    .filter_map(|n| Some((n.id.to_string(), n.error.clone()?)))
                    .collect();
                let _ = tx.send(Exported {
                    files: session.written_files(),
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

    /// The result once the export has finished; an error if its thread ended without one.
    pub fn poll(&self) -> Option<Result<Exported, String>> {
        match self.rx.try_recv() {
            Ok(done) => Some(Ok(done)),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                Some(Err("the export stopped without a result".into()))
            }
        }
    }

    /// Stops the export at its next check; the result then names the cancelled nodes.
    pub fn stop(&self) {
        self.cancel.cancel();
    }
}
