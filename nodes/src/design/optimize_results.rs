//! Optimize's results file: JSON Lines, a header naming the search (its variables, objectives,
//! constraints, method and its settings, seed, and a hash of the body), then one line per body
//! run, appended as the run completes. A search started again with `resume` reads the file,
//! refuses it when it names another search, and takes the recorded runs instead of running the
//! body again; the methods ask for the same points in the same order, so the search continues
//! where it stopped and ends as an uninterrupted one would.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;

use heliform_graph::{
    append_regular, canonical_json, has_extension, read_regular, write_atomic, EvalContext, Hasher,
    NodeError,
};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value as Json};

use super::optimize::Outcome;

const PARAM: &str = "results_path";
/// The first line's key and format version.
const FORMAT: &str = "heliform_optimize_results";

/// One recorded body run: its place in the search, its point (search-box coordinates) and what
/// it gave.
#[derive(Serialize, Deserialize, Clone, Debug)]
struct Record {
    index: usize,
    x: Vec<f64>,
    #[serde(flatten)]
    outcome: Outcome,
}

pub(super) struct ResultsFile {
    rel: String,
    file: Mutex<File>,
    done: BTreeMap<usize, Record>,
}

/// The search's identity as the header records it: the params that decide which points are
/// asked and what they give (not the budget, which a resumed search may raise).
pub(super) fn identity(ctx: &EvalContext, method: &[(&str, Json)]) -> Json {
    let p = ctx.params();
    let body = p.get("body").cloned().unwrap_or(Json::Null);
    let mut h = Hasher::new();
    h.update(canonical_json(&body).as_bytes());
    let mut id = json!({
        "body": format!("{:016x}", h.digest()),
        "variables": p.get("variables").cloned().unwrap_or(Json::Null),
        "objectives": p.get("objectives").cloned().unwrap_or(Json::Null),
        "constraints": p.get("constraints").cloned().unwrap_or(Json::Null),
        "seed": p.get("seed").cloned().unwrap_or(Json::Null),
    });
    for (k, v) in method {
        id[*k] = v.clone();
    }
    id
}

fn error(message: impl std::fmt::Display) -> NodeError {
    NodeError::param(PARAM, message)
}

impl ResultsFile {
    /// Opens the results file named by `results_path`, if set: a new search writes a new file
    /// (atomically, replacing an old one); with `resume` an existing file is read, checked
    /// against `identity`, rewritten (atomically) with its complete records in order, and then
    /// appended to.
    pub(super) fn open(
        ctx: &EvalContext,
        identity: &Json,
        resume: bool,
    ) -> Result<Option<ResultsFile>, NodeError> {
        let Some(rel) = ctx.params().parse::<String>(PARAM)? else {
            if resume {
                return Err(NodeError::param(
                    "resume",
                    "resuming needs the `results_path` of the search to continue",
                ));
            }
            return Ok(None);
        };
        if !has_extension(&rel, &["jsonl"]) {
            return Err(error(format!("`{rel}` does not end in .jsonl")));
        }
        let path: PathBuf = ctx.session().files.resolve_write(&rel).map_err(error)?;
        let header = json!({ "heliform_optimize_results": 1, "search": identity });
        let mut done = BTreeMap::new();
        if resume && std::fs::symlink_metadata(&path).is_ok() {
            let bytes = read_regular(&path, ctx.session().files.max_read_bytes)
                .map_err(|e| error(format!("cannot read `{rel}`: {e}")))?;
            let text = String::from_utf8_lossy(&bytes);
            let mut lines = text.split_inclusive('\n').peekable();
            let first: Json = lines
                .next()
                .and_then(|l| serde_json::from_str(l).ok())
                .ok_or_else(|| {
                    error(format!(
                        "`{rel}` does not start with an Optimize results header; give the file \
                         a search wrote, or set `resume` to false to start again"
                    ))
                })?;
            if first.get(FORMAT) != Some(&json!(1)) {
                return Err(error(format!(
                    "`{rel}` is not an Optimize results file (format 1)"
                )));
            }
            if let Some(key) = differs(&first["search"], identity) {
                return Err(NodeError::param(
                    "resume",
                    format!(
                        "`{rel}` was written by another search: its `{key}` differs from this \
                         node's; restore the search's params, give another `results_path`, or \
                         set `resume` to false to start again"
                    ),
                ));
            }
            while let Some(line) = lines.next() {
                let last = lines.peek().is_none();
                match serde_json::from_str::<Record>(line) {
                    Ok(r) => {
                        done.insert(r.index, r);
                    }
                    // An interrupted write leaves its line unfinished, only the last one.
                    Err(_) if last && !line.ends_with('\n') => {}
                    Err(e) => {
                        return Err(error(format!(
                            "`{rel}` has a damaged line ({e}): give the file as the search \
                             wrote it"
                        )))
                    }
                }
            }
        }
        let mut text = serde_json::to_string(&header).expect("plain JSON") + "\n";
        for r in done.values() {
            text += &(serde_json::to_string(r).expect("plain JSON") + "\n");
        }
        write_atomic(&path, text.as_bytes())
            .map_err(|e| error(format!("cannot write `{rel}`: {e}")))?;
        let file =
            append_regular(&path).map_err(|e| error(format!("cannot append to `{rel}`: {e}")))?;
        Ok(Some(ResultsFile {
            rel,
            file: Mutex::new(file),
            done,
        }))
    }

    /// The recorded outcome of the search's `index`-th run, if the file has it; an error when
    /// the file's point there is not `x` (the file came from another search).
    pub(super) fn recorded(&self, index: usize, x: &[f64]) -> Result<Option<Outcome>, NodeError> {
        let Some(r) = self.done.get(&index) else {
            return Ok(None);
        };
        if r.x != x {
            return Err(NodeError::param(
                "resume",
                format!(
                    "`{}` records run {} at {:?}, but this search asks {:?} there: the file \
                     belongs to another search; set `resume` to false to start again",
                    self.rel, index, r.x, x
                ),
            ));
        }
        Ok(Some(r.outcome.clone()))
    }

    /// Appends one run as a line and hands it to the operating system at once (a killed
    /// process loses no completed run), then flushes it to the disk.
    pub(super) fn append(
        &self,
        index: usize,
        x: &[f64],
        outcome: &Outcome,
    ) -> Result<(), NodeError> {
        let record = Record {
            index,
            x: x.to_vec(),
            outcome: outcome.clone(),
        };
        let line = serde_json::to_string(&record).expect("plain JSON") + "\n";
        let mut file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        file.write_all(line.as_bytes())
            .and_then(|_| file.sync_data())
            .map_err(|e| error(format!("cannot append to `{}`: {e}", self.rel)))
    }
}

/// The first key (in the order written) whose value differs between two identities.
fn differs(recorded: &Json, current: &Json) -> Option<String> {
    let keys = current
        .as_object()
        .into_iter()
        .flat_map(|o| o.keys())
        .chain(recorded.as_object().into_iter().flat_map(|o| o.keys()));
    for k in keys {
        if recorded.get(k) != current.get(k) {
            return Some(k.clone());
        }
    }
    None
}
