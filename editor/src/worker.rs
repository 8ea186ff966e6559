//! Live evaluation on a background thread.
//!
//! Every edit sends a clone of the graph (cheap: node data is shared) with a fresh
//! [`CancelToken`]; sending cancels the token of the evaluation still running, so the worker drops
//! stale work at the next node boundary (or sooner, where a node polls the token). The worker keeps
//! one [`Evaluator`] for the editor's lifetime, so only what changed recomputes. The UI thread
//! never waits: it polls for results once per frame.

use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use heliform_graph::{
    CancelToken, Evaluation, Evaluator, Graph, Progress, Registry, Request, Session,
};
use heliform_nodes::kernels::geometry::mesh::Mesh;

struct Job {
    graph: Graph,
    generation: u64,
    cancel: CancelToken,
    graph_dir: PathBuf,
}

/// A finished evaluation.
pub struct Done {
    pub generation: u64,
    pub evaluation: Arc<Evaluation>,
    /// Wall time of the whole evaluation, seconds.
    pub seconds: f64,
}

/// What the running evaluation last reported.
#[derive(Clone, Debug, Default)]
pub struct ProgressState {
    /// The node that reported last (independent nodes run at the same time).
    pub node: Option<String>,
    /// The nodes computing now, in the order they started.
    pub running: Vec<String>,
    pub fraction: Option<f32>,
    pub message: String,
    /// Nodes finished computing in this run (cached nodes are not counted).
    pub finished: usize,
    /// The latest intermediate mesh a running node showed (Relax's shape as it relaxes): its
    /// node, the mesh and the mesh's content hash.
    pub preview: Option<(String, Arc<Mesh>, u128)>,
}

type Repaint = Arc<Mutex<Option<egui::Context>>>;

pub struct Worker {
    tx: Option<Sender<Job>>,
    rx: Receiver<Done>,
    cancel: CancelToken,
    generation: u64,
    /// The generation of the last result received.
    received: u64,
    pub progress: Arc<Mutex<ProgressState>>,
    repaint: Repaint,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Worker {
    pub fn new(registry: Arc<Registry>) -> Worker {
        let (tx, job_rx) = channel::<Job>();
        let (done_tx, rx) = channel::<Done>();
        let progress: Arc<Mutex<ProgressState>> = Default::default();
        let repaint: Repaint = Default::default();
        let (p, r) = (progress.clone(), repaint.clone());
        let thread = std::thread::Builder::new()
            .name("heliform-eval".into())
            .spawn(move || run(registry, job_rx, done_tx, p, r))
            .expect("cannot start the evaluation thread");
        Worker {
            tx: Some(tx),
            rx,
            cancel: CancelToken::new(),
            generation: 0,
            received: 0,
            progress,
            repaint,
            thread: Some(thread),
        }
    }

    /// Lets the worker wake the UI when a result or progress arrives.
    pub fn set_context(&self, ctx: &egui::Context) {
        let mut r = self.repaint.lock().unwrap_or_else(|e| e.into_inner());
        if r.is_none() {
            *r = Some(ctx.clone());
        }
    }

    /// Cancels the running evaluation and starts one of `graph`.
    pub fn submit(&mut self, graph: Graph, graph_dir: PathBuf) {
        self.cancel.cancel();
        self.cancel = CancelToken::new();
        self.generation += 1;
        if let Ok(mut p) = self.progress.lock() {
            *p = ProgressState::default();
        }
        if let Some(tx) = &self.tx {
            let _ = tx.send(Job {
                graph,
                generation: self.generation,
                cancel: self.cancel.clone(),
                graph_dir,
            });
        }
    }

    /// Cancels the running evaluation (the Stop button): its nodes still running end as
    /// cancelled at their next check, and the result that arrives says so.
    pub fn stop(&mut self) {
        self.cancel.cancel();
    }

    /// The newest result, if one arrived since the last call; results of superseded graphs are
    /// dropped.
    pub fn poll(&mut self) -> Option<Done> {
        let mut newest = None;
        while let Ok(done) = self.rx.try_recv() {
            if done.generation == self.generation {
                self.received = done.generation;
                newest = Some(done);
            }
        }
        newest
    }

    /// The live mesh of node `id` while the evaluation runs: the last it showed, if any.
    pub fn preview(&self, id: &str) -> Option<(Arc<Mesh>, u128)> {
        if !self.busy() {
            return None;
        }
        let p = self.progress.lock().ok()?;
        p.preview
            .as_ref()
            .filter(|(node, _, _)| node == id)
            .map(|(_, m, h)| (m.clone(), *h))
    }

    /// True while the newest submitted graph has no result yet.
    pub fn busy(&self) -> bool {
        self.received != self.generation
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.cancel.cancel();
        self.tx = None; // ends the worker's loop
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn run(
    registry: Arc<Registry>,
    jobs: Receiver<Job>,
    done: Sender<Done>,
    progress: Arc<Mutex<ProgressState>>,
    repaint: Repaint,
) {
    let mut evaluator = Evaluator::new();
    let wake = {
        let repaint = repaint.clone();
        move || {
            if let Some(ctx) = repaint.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
                ctx.request_repaint();
            }
        }
    };
    while let Ok(mut job) = jobs.recv() {
        // Only the newest graph matters.
        while let Ok(newer) = jobs.try_recv() {
            job = newer;
        }
        if job.cancel.is_cancelled() {
            continue;
        }
        let p = progress.clone();
        let w = wake.clone();
        let listener = move |ev: &Progress| {
            if let Ok(mut s) = p.lock() {
                match ev {
                    Progress::Started { node } => {
                        s.running.push(node.to_string());
                        s.node = Some(node.to_string());
                        s.fraction = None;
                        s.message.clear();
                    }
                    Progress::Working {
                        node,
                        fraction,
                        message,
                    } => {
                        s.node = Some(node.to_string());
                        s.fraction = Some(*fraction);
                        s.message = message.to_string();
                    }
                    Progress::Finished { node, .. } => {
                        s.finished += 1;
                        s.running.retain(|n| n != node);
                        if s.node.as_deref() == Some(*node) {
                            s.node = s.running.last().cloned();
                            s.fraction = None;
                            s.message.clear();
                        }
                    }
                    Progress::Preview { node, value, .. } => {
                        if let Some(m) = value.downcast_arc::<Mesh>() {
                            s.preview = Some((node.to_string(), m, value.content_hash()));
                        }
                    }
                }
            }
            w();
        };
        let mut session =
            Session::new(registry.clone(), crate::state::editor_files(&job.graph_dir));
        session.cancel = job.cancel.clone();
        session.previews = true;
        // A slider moves a little between runs: Relax starts from its last equilibrium.
        session.warm_starts = true;
        session.progress = Some(Arc::new(listener));
        let start = Instant::now();
        let evaluation = evaluator.evaluate(&job.graph, &Request::All, &session);
        let _ = done.send(Done {
            generation: job.generation,
            evaluation: Arc::new(evaluation),
            seconds: start.elapsed().as_secs_f64(),
        });
        wake();
    }
}
