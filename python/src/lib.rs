//! `heliform._heliform`: the engine from Python. A [`PyGraph`] holds a graph, its evaluator and
//! its session, so repeated `set`/`get` calls are incremental exactly as in the editor: only
//! what a changed param feeds recomputes. Evaluation runs with the GIL released, on a thread of
//! its own, while the calling thread watches for Ctrl-C and cancels the session's token.

use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, OnceLock};
use std::time::Duration;

use heliform_graph::sweep::{sweep_runs, Setting, Sweep};
use heliform_graph::{
    CancelToken, Evaluation, Evaluator, FilePolicy, Graph, GraphFile, PortRef, Registry, Request,
    Session, Status, Value,
};
use heliform_nodes::design::alternatives::AlternativesTable;
use heliform_nodes::kernels::geometry::mesh::{Field, Mesh};
use heliform_nodes::values::SunPath;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value as Json;

create_exception!(
    heliform,
    HeliformError,
    PyException,
    "Base of Heliform's errors; `node`, `param` and `message` say where and what."
);
create_exception!(
    heliform,
    GraphError,
    HeliformError,
    "A graph that cannot be loaded or edited: a bad file, node, param or link."
);
create_exception!(
    heliform,
    NodeError,
    HeliformError,
    "A node that failed (or was cancelled) while it was evaluated."
);

/// The node library, built once per process.
fn registry() -> Arc<Registry> {
    static REGISTRY: OnceLock<Arc<Registry>> = OnceLock::new();
    REGISTRY
        .get_or_init(|| Arc::new(heliform_nodes::registry()))
        .clone()
}

/// An exception of type `E` with the `node`, `param` and `message` attributes set.
fn error<E: pyo3::PyTypeInfo>(
    py: Python<'_>,
    node: Option<&str>,
    param: Option<&str>,
    message: String,
) -> PyErr {
    let err = PyErr::new::<E, _>(message.clone());
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail.
    let _ = value.setattr("node", node);
    let _ = value.setattr("param", param);
    let _ = value.setattr("message", message);
    err
}

/// A `GraphError` naming the node and param the engine's error names.
fn graph_error(py: Python<'_>, e: &heliform_graph::GraphError, context: &str) -> PyErr {
    use heliform_graph::GraphError as G;
    let (node, param): (Option<&str>, Option<&str>) = match e {
        G::InvalidParam { node, param, .. } | G::MissingParam { node, param } => {
            (Some(node), Some(param))
        }
        G::UnknownParam { node, param, .. } => (Some(node), Some(param)),
        G::DuplicateNode { node }
        | G::NodeField { node, .. }
        | G::UnknownNodeType { node, .. }
        | G::UnknownNode { node, .. }
        | G::UnknownPort { node, .. }
        | G::MissingInput { node, .. } => (Some(node), None),
        _ => (None, None),
    };
    let message = if context.is_empty() {
        e.to_string()
    } else {
        format!("{context}: {e}")
    };
    error::<GraphError>(py, node, param, message)
}

/// A `NodeError` for the failed or cancelled node behind `port` (or the first one), when the
/// evaluation did not produce what was asked.
fn node_failure(py: Python<'_>, evaluation: &Evaluation, wanted: Option<&str>) -> PyErr {
    let failed = evaluation
        .nodes()
        .find(|n| matches!(n.status, Status::Failed | Status::Cancelled));
    match failed {
        Some(n) => {
            let message = n.error.clone().unwrap_or_else(|| n.status.name().into());
            let blocked = match wanted {
                Some(p) if !p.starts_with(&format!("{}.", n.id)) => {
                    format!(" (`{p}` is blocked by it)")
                }
                _ => String::new(),
            };
            error::<NodeError>(
                py,
                Some(n.id),
                n.failed_param.as_deref(),
                format!(
                    "node `{}` ({}) {}: {message}{blocked}",
                    n.id,
                    n.decl.type_name,
                    n.status.name()
                ),
            )
        }
        None => error::<NodeError>(
            py,
            None,
            None,
            format!("`{}` was not computed", wanted.unwrap_or("the graph")),
        ),
    }
}

/// A Python value as JSON: numbers, bools, strings, None, lists, tuples, dicts with string keys,
/// and anything with `tolist()` (NumPy arrays and scalars).
fn to_json(v: &Bound<'_, PyAny>) -> PyResult<Json> {
    if v.is_none() {
        return Ok(Json::Null);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Json::Bool(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        if let Ok(i) = v.extract::<i64>() {
            return Ok(Json::from(i));
        }
        return Ok(Json::from(v.extract::<f64>()?));
    }
    if v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract()?;
        return serde_json::Number::from_f64(x)
            .map(Json::Number)
            .ok_or_else(|| {
                PyValueError::new_err(format!("{x} is not a finite number; give a finite one"))
            });
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Json::String(s.to_string()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        for (k, item) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("dict keys must be strings"))?;
            map.insert(key, to_json(&item)?);
        }
        return Ok(Json::Object(map));
    }
    if let Ok(l) = v.cast::<PyList>() {
        return l
            .iter()
            .map(|x| to_json(&x))
            .collect::<PyResult<_>>()
            .map(Json::Array);
    }
    if let Ok(t) = v.cast::<PyTuple>() {
        return t
            .iter()
            .map(|x| to_json(&x))
            .collect::<PyResult<_>>()
            .map(Json::Array);
    }
    if v.hasattr("tolist")? {
        return to_json(&v.call_method0("tolist")?);
    }
    Err(PyTypeError::new_err(format!(
        "cannot give a {} to a graph: use numbers, bools, strings, lists or dicts",
        v.get_type().name()?
    )))
}

/// JSON as Python: lists of numbers become NumPy arrays (`arrays`), or stay lists.
fn from_json<'py>(py: Python<'py>, j: &Json, arrays: bool) -> PyResult<Bound<'py, PyAny>> {
    Ok(match j {
        Json::Null => py.None().into_bound(py),
        Json::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Json::Number(n) => match n.as_i64() {
            Some(i) if !n.is_f64() => i.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Json::String(s) => PyString::new(py, s).into_any(),
        Json::Array(items) => {
            let numbers: Option<Vec<f64>> = items.iter().map(|x| x.as_f64()).collect();
            match numbers {
                Some(xs) if arrays && !items.is_empty() => PyArray1::from_vec(py, xs).into_any(),
                _ => {
                    let list = PyList::empty(py);
                    for x in items {
                        list.append(from_json(py, x, arrays)?)?;
                    }
                    list.into_any()
                }
            }
        }
        Json::Object(map) => {
            let d = PyDict::new(py);
            for (k, x) in map {
                d.set_item(k, from_json(py, x, arrays)?)?;
            }
            d.into_any()
        }
    })
}

/// A field's values: n values, or n x components.
fn field_array<'py>(py: Python<'py>, f: &Field) -> PyResult<Bound<'py, PyAny>> {
    let flat = PyArray1::from_slice(py, &f.values);
    if f.components <= 1 {
        return Ok(flat.into_any());
    }
    let rows = f.values.len() / f.components;
    Ok(flat.reshape([rows, f.components])?.into_any())
}

/// A mesh with its result fields, as NumPy arrays (copied out of the engine's value).
#[pyclass(name = "Mesh", module = "heliform", frozen)]
pub struct PyMesh {
    /// n x 3, metres.
    #[pyo3(get)]
    vertices: Py<PyAny>,
    /// Each face's vertex indices: an m x k array when every face has k corners, else a list.
    #[pyo3(get)]
    faces: Py<PyAny>,
    /// Per vertex: name to array (n values, or n x components).
    #[pyo3(get)]
    vertex_fields: Py<PyDict>,
    /// Per face: name to array (m values, or m x components).
    #[pyo3(get)]
    face_fields: Py<PyDict>,
    /// Each field's SI unit, by name (vertex and face fields).
    #[pyo3(get)]
    units: Py<PyDict>,
}

impl PyMesh {
    fn new(py: Python<'_>, mesh: &Mesh) -> PyResult<PyMesh> {
        let n = mesh.vertices.len();
        let vertices = PyArray1::from_slice(py, mesh.vertices.as_flattened()).reshape([n, 3])?;
        let offsets = mesh.face_offsets();
        let indices = mesh.face_indices();
        let sizes: Vec<u32> = offsets.windows(2).map(|w| w[1] - w[0]).collect();
        let faces = match sizes.first() {
            Some(&k) if sizes.iter().all(|&s| s == k) && k > 0 => PyArray1::from_slice(py, indices)
                .reshape([sizes.len(), k as usize])?
                .into_any(),
            _ => {
                let list = PyList::empty(py);
                for w in offsets.windows(2) {
                    list.append(PyArray1::from_slice(
                        py,
                        &indices[w[0] as usize..w[1] as usize],
                    ))?;
                }
                list.into_any()
            }
        };
        let units = PyDict::new(py);
        let fields = |fs: &std::collections::BTreeMap<String, Field>| -> PyResult<Py<PyDict>> {
            let d = PyDict::new(py);
            for (name, f) in fs {
                d.set_item(name, field_array(py, f)?)?;
                units.set_item(name, &f.unit)?;
            }
            Ok(d.unbind())
        };
        Ok(PyMesh {
            vertices: vertices.into_any().unbind(),
            faces: faces.unbind(),
            vertex_fields: fields(&mesh.vertex_fields)?,
            face_fields: fields(&mesh.face_fields)?,
            units: units.unbind(),
        })
    }
}

#[pymethods]
impl PyMesh {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let n = self.vertices.bind(py).len()?;
        let m = self.faces.bind(py).len()?;
        let names: Vec<String> = self
            .vertex_fields
            .bind(py)
            .keys()
            .iter()
            .chain(self.face_fields.bind(py).keys().iter())
            .map(|k| k.to_string())
            .collect();
        Ok(format!(
            "Mesh({n} vertices, {m} faces, fields: {})",
            names.join(", ")
        ))
    }
}

/// An engine value as Python: a float, a bool, a str, a NumPy array (Numbers), a [`PyMesh`], or
/// a dict (JSON values and the other domain values; their number lists as arrays).
fn to_python<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    if let Some(x) = v.as_number() {
        return Ok(PyFloat::new(py, x).into_any());
    }
    if let Some(xs) = v.as_numbers() {
        return Ok(PyArray1::from_slice(py, xs).into_any());
    }
    if let Some(b) = v.as_bool() {
        return Ok(PyBool::new(py, b).to_owned().into_any());
    }
    if let Some(t) = v.as_text() {
        return Ok(PyString::new(py, t).into_any());
    }
    if let Some(j) = v.as_json() {
        return from_json(py, j, false);
    }
    if let Some(m) = v.downcast::<Mesh>() {
        return Ok(Bound::new(py, PyMesh::new(py, m)?)?.into_any());
    }
    if let Some(s) = v.downcast::<SunPath>() {
        let d = from_json(py, &v.to_json(), true)?;
        // Directions as n x 3 rather than a list of triples.
        let n = s.direction.len();
        let dirs = PyArray1::from_slice(py, s.direction.as_flattened()).reshape([n, 3])?;
        d.set_item("direction", dirs)?;
        return Ok(d);
    }
    // Weather and the other domain values: their JSON form, number lists as arrays.
    from_json(py, &v.to_json(), true)
}

/// What became of each node in the last evaluation.
#[pyclass(name = "Report", module = "heliform", frozen)]
pub struct PyReport {
    /// Node id to a dict: `type`, `status` (computed, cached, skipped, failed, blocked,
    /// cancelled), `seconds` and `error`.
    #[pyo3(get)]
    nodes: Py<PyDict>,
    /// Every node succeeded (none failed, was blocked or cancelled).
    #[pyo3(get)]
    ok: bool,
    /// Wall time of the evaluation, seconds.
    #[pyo3(get)]
    seconds: f64,
}

impl PyReport {
    fn new(py: Python<'_>, e: &Evaluation, seconds: f64) -> PyResult<PyReport> {
        let nodes = PyDict::new(py);
        for n in e.nodes() {
            let d = PyDict::new(py);
            d.set_item("type", n.decl.type_name)?;
            d.set_item("status", n.status.name())?;
            d.set_item("seconds", n.seconds)?;
            d.set_item("error", n.error.as_deref())?;
            nodes.set_item(&**n.id, d)?;
        }
        Ok(PyReport {
            nodes: nodes.unbind(),
            ok: e.succeeded(),
            seconds,
        })
    }

    fn with_status(&self, py: Python<'_>, status: &str) -> PyResult<Vec<String>> {
        let mut ids = vec![];
        for (id, d) in self.nodes.bind(py).iter() {
            if d.get_item("status")?.extract::<String>()? == status {
                ids.push(id.extract()?);
            }
        }
        ids.sort();
        Ok(ids)
    }
}

#[pymethods]
impl PyReport {
    /// The ids of the nodes computed in this evaluation, sorted.
    fn computed(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.with_status(py, "computed")
    }

    /// The ids of the nodes whose results came from the evaluator's cache, sorted.
    fn cached(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        self.with_status(py, "cached")
    }

    /// The status of one node, or None when it was not part of the evaluation.
    fn status(&self, py: Python<'_>, node: &str) -> PyResult<Option<String>> {
        match self.nodes.bind(py).get_item(node)? {
            Some(d) => Ok(Some(d.get_item("status")?.extract()?)),
            None => Ok(None),
        }
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "Report(ok={}, computed={:?}, cached={:?}, seconds={:.3})",
            self.ok,
            self.computed(py)?,
            self.cached(py)?,
            self.seconds
        ))
    }
}

/// How often the waiting thread looks for Ctrl-C while the engine works.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// A graph with its evaluator: set params, get outputs, run.
#[pyclass(name = "Graph", module = "heliform")]
pub struct PyGraph {
    graph: Graph,
    evaluator: Evaluator,
    session: Session,
    /// The last evaluation and whether the graph changed since.
    last: Option<(Evaluation, f64)>,
    changed: bool,
    threads: Option<usize>,
    pool: Option<Arc<rayon::ThreadPool>>,
}

impl PyGraph {
    fn with_graph(
        py: Python<'_>,
        graph: Graph,
        base: &Path,
        file: Option<&Path>,
        out_dir: Option<PathBuf>,
        allow_paths: Vec<PathBuf>,
        threads: Option<usize>,
    ) -> PyResult<PyGraph> {
        let absolute = |p: &Path| {
            std::path::absolute(p)
                .map_err(|e| error::<GraphError>(py, None, None, format!("{}: {e}", p.display())))
        };
        let mut files = FilePolicy::new(absolute(base)?);
        if let Some(f) = file {
            // No node may overwrite the graph file.
            files.protect(&absolute(f)?);
        }
        if let Some(out) = out_dir {
            std::fs::create_dir_all(&out).map_err(|e| {
                error::<GraphError>(
                    py,
                    None,
                    None,
                    format!("out_dir {}: cannot create it: {e}", out.display()),
                )
            })?;
            files.out_dir = absolute(&out)?;
        }
        files.allowed = allow_paths
            .iter()
            .map(|p| absolute(p))
            .collect::<PyResult<_>>()?;
        let pool = match threads {
            None => None,
            Some(0) => return Err(PyValueError::new_err("threads must be at least 1")),
            Some(n) => Some(Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| PyValueError::new_err(format!("threads={n}: {e}")))?,
            )),
        };
        Ok(PyGraph {
            graph,
            evaluator: Evaluator::new(),
            session: Session::new(registry(), files),
            last: None,
            changed: true,
            threads,
            pool,
        })
    }

    /// Evaluates `request` with the GIL released, on a thread of its own; Ctrl-C in the calling
    /// thread cancels the evaluation (the nodes check the session's token) and raises
    /// `KeyboardInterrupt` once the engine has stopped.
    fn evaluate(&mut self, py: Python<'_>, request: &Request) -> PyResult<()> {
        // A fresh token: an earlier interrupt must not cancel this evaluation.
        self.session.cancel = CancelToken::new();
        let cancel = self.session.cancel.clone();
        let (graph, evaluator, session) = (&self.graph, &mut self.evaluator, &self.session);
        let pool = self.pool.clone();
        let (result, interrupt) = std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel();
            scope.spawn(move || {
                let start = std::time::Instant::now();
                let e = match &pool {
                    Some(p) => p.install(|| evaluator.evaluate(graph, request, session)),
                    None => evaluator.evaluate(graph, request, session),
                };
                let _ = tx.send((e, start.elapsed().as_secs_f64()));
            });
            // A receiver is not Sync; the waits below hold it through a mutex only they use.
            let rx = std::sync::Mutex::new(rx);
            let wait = |timeout| {
                rx.lock()
                    .expect("only this thread waits")
                    .recv_timeout(timeout)
            };
            let mut interrupt = None;
            loop {
                match py.detach(|| wait(SIGNAL_POLL)) {
                    Ok(done) => return (done, interrupt),
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if interrupt.is_none() {
                            if let Err(e) = py.check_signals() {
                                cancel.cancel();
                                interrupt = Some(e);
                            }
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        // The evaluation thread panicked; the scope re-raises that panic.
                        panic!("the evaluation thread ended without a result");
                    }
                }
            }
        });
        self.last = Some(result);
        self.changed = false;
        match interrupt {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn last(&self) -> Option<&Evaluation> {
        self.last.as_ref().map(|(e, _)| e)
    }

    fn set_json(&mut self, py: Python<'_>, port: &str, value: Option<Json>) -> PyResult<()> {
        let (node, param) = PortRef::split(port).map_err(|e| graph_error(py, &e, ""))?;
        self.graph
            .set_param(node, param, value)
            .map_err(|e| graph_error(py, &e, ""))?;
        self.changed = true;
        Ok(())
    }

    /// The cached value of `port` from the last evaluation, if the graph has not changed since.
    fn cached_output(&self, port: &str) -> Option<&Value> {
        if self.changed {
            return None;
        }
        self.last().and_then(|e| e.output(port))
    }

    /// Evaluates the sweep runs `runs` (indices into the Cartesian product of `sweeps`) and
    /// returns one row per run: its index, the values set, whether it succeeded, each metric's
    /// summary (as in `heliform run --report`) and its seconds.
    fn sweep_rows(
        &mut self,
        py: Python<'_>,
        sweeps: &[Sweep],
        metrics: &[String],
        runs: &[usize],
    ) -> PyResult<Vec<Json>> {
        let all: Vec<Vec<Setting>> = sweep_runs(sweeps);
        let request = Request::outputs(&self.graph, metrics.iter().map(|m| m.as_str()))
            .map_err(|e| graph_error(py, &e, "metrics"))?;
        let mut rows = Vec::with_capacity(runs.len());
        for &k in runs {
            let settings = all.get(k).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "run {k}: the sweep has {} runs (0 to {})",
                    all.len(),
                    all.len().saturating_sub(1)
                ))
            })?;
            for s in settings {
                self.graph
                    .set_param(&s.node, &s.param, Some(s.value.clone()))
                    .map_err(|e| graph_error(py, &e, "sweep"))?;
            }
            self.changed = true;
            self.evaluate(py, &request)?;
            let (e, seconds) = self.last.as_ref().expect("just evaluated");
            let set: serde_json::Map<String, Json> = settings
                .iter()
                .map(|s| (PortRef::new(&s.node, &s.param).to_string(), s.value.clone()))
                .collect();
            let values: serde_json::Map<String, Json> = metrics
                .iter()
                .map(|m| {
                    (
                        m.clone(),
                        e.output(m).map(|v| v.summary()).unwrap_or(Json::Null),
                    )
                })
                .collect();
            rows.push(serde_json::json!({
                "run": k, "set": set, "ok": e.succeeded(), "metrics": values, "seconds": seconds,
            }));
        }
        Ok(rows)
    }
}

/// Reads `node.param=values` sweeps from a Python dict (or list of pairs), in order.
fn parse_sweeps(variables: &Bound<'_, PyAny>) -> PyResult<Vec<Sweep>> {
    let pairs: Vec<(String, Bound<'_, PyAny>)> = match variables.cast::<PyDict>() {
        Ok(d) => d
            .iter()
            .map(|(k, v)| Ok((k.extract::<String>()?, v)))
            .collect::<PyResult<_>>()?,
        Err(_) => variables.extract()?,
    };
    let mut seen = std::collections::BTreeSet::new();
    pairs
        .into_iter()
        .map(|(port, values)| {
            let (node, param) = PortRef::split(&port)
                .map_err(|e| PyValueError::new_err(format!("sweep variable `{port}`: {e}")))?;
            if !seen.insert(port.clone()) {
                return Err(PyValueError::new_err(format!(
                    "sweep variable `{port}` is given twice; give all its values once"
                )));
            }
            let values = match to_json(&values)? {
                Json::Array(v) if !v.is_empty() => v,
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "sweep variable `{port}`: give a non-empty list of values"
                    )))
                }
            };
            Ok(Sweep {
                node: node.to_string(),
                param: param.to_string(),
                values,
            })
        })
        .collect()
}

#[pymethods]
impl PyGraph {
    /// Loads a graph: `source` is a path to a graph file, a dict in the graph file's format, or
    /// the file's JSON text. Files nodes read or write resolve against the graph's folder (the
    /// current folder for a dict), `out_dir` if given; `allow_paths` lets nodes reach other
    /// paths. `threads` sets the engine's worker threads (default: one per core).
    #[new]
    #[pyo3(signature = (source, *, out_dir=None, allow_paths=vec![], threads=None))]
    fn py_new(
        py: Python<'_>,
        source: &Bound<'_, PyAny>,
        out_dir: Option<PathBuf>,
        allow_paths: Vec<PathBuf>,
        threads: Option<usize>,
    ) -> PyResult<PyGraph> {
        let registry = registry();
        let parse = |text: &str, context: &str| -> PyResult<Graph> {
            let file = GraphFile::parse(text).map_err(|e| graph_error(py, &e, context))?;
            Graph::from_file(&file, &registry).map_err(|e| graph_error(py, &e, context))
        };
        // A dict or the file's JSON text: files resolve against the current folder.
        let text = match source.cast::<PyDict>() {
            Ok(d) => Some(to_json(d.as_any())?.to_string()),
            Err(_) => source
                .cast::<PyString>()
                .ok()
                .map(|s| s.to_string())
                .filter(|s| s.trim_start().starts_with('{')),
        };
        if let Some(text) = text {
            let graph = parse(&text, "")?;
            return PyGraph::with_graph(
                py,
                graph,
                Path::new("."),
                None,
                out_dir,
                allow_paths,
                threads,
            );
        }
        let path: PathBuf = source.extract().map_err(|_| {
            PyTypeError::new_err("Graph(source): give a path, a dict or the graph's JSON text")
        })?;
        let bytes =
            heliform_graph::read_regular(&path, heliform_graph::file::MAX_FILE_BYTES as u64)
                .map_err(|e| {
                    error::<GraphError>(
                        py,
                        None,
                        None,
                        format!("{}: cannot read: {e}", path.display()),
                    )
                })?;
        let text = String::from_utf8(bytes).map_err(|e| {
            error::<GraphError>(
                py,
                None,
                None,
                format!("{}: not UTF-8 text: {e}", path.display()),
            )
        })?;
        let graph = parse(&text, &path.display().to_string())?;
        let base = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        PyGraph::with_graph(py, graph, &base, Some(&path), out_dir, allow_paths, threads)
    }

    /// Sets `node.param` to `value` (numbers, bools, strings, lists, dicts, NumPy arrays);
    /// None resets it to its default. Raises GraphError for an unknown node or param or a value
    /// the param refuses.
    fn set(&mut self, py: Python<'_>, port: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let value = if value.is_none() {
            None
        } else {
            Some(to_json(value)?)
        };
        self.set_json(py, port, value)
    }

    /// The current value of `node.param` (its default when not set).
    fn param<'py>(&self, py: Python<'py>, port: &str) -> PyResult<Bound<'py, PyAny>> {
        let (node, param) = PortRef::split(port).map_err(|e| graph_error(py, &e, ""))?;
        let n = self.graph.node(node).ok_or_else(|| {
            error::<GraphError>(py, Some(node), None, format!("there is no node `{node}`"))
        })?;
        match n.params().get(param) {
            Some(v) => from_json(py, v, false),
            None => Err(error::<GraphError>(
                py,
                Some(node),
                Some(param),
                format!("node `{node}` ({}) has no param `{param}`", n.type_name()),
            )),
        }
    }

    /// The value of output `node.port`, evaluating only what it needs and what changed since
    /// the last evaluation. Raises NodeError when the node (or one it reads from) fails.
    fn get<'py>(&mut self, py: Python<'py>, port: &str) -> PyResult<Bound<'py, PyAny>> {
        if let Some(v) = self.cached_output(port) {
            return to_python(py, v);
        }
        let request = Request::outputs(&self.graph, [port]).map_err(|e| graph_error(py, &e, ""))?;
        self.evaluate(py, &request)?;
        let e = self.last().expect("just evaluated");
        match e.output(port) {
            Some(v) => to_python(py, v),
            None => Err(node_failure(py, e, Some(port))),
        }
    }

    /// The report-style summary of output `node.port` (as in `heliform run --report`).
    fn summary<'py>(&mut self, py: Python<'py>, port: &str) -> PyResult<Bound<'py, PyAny>> {
        if self.cached_output(port).is_none() {
            let request =
                Request::outputs(&self.graph, [port]).map_err(|e| graph_error(py, &e, ""))?;
            self.evaluate(py, &request)?;
        }
        let e = self.last().expect("evaluated");
        match e.output(port) {
            Some(v) => from_json(py, &v.summary(), false),
            None => Err(node_failure(py, e, Some(port))),
        }
    }

    /// Evaluates every node (incrementally) and returns the report. Raises NodeError naming
    /// the first node that failed unless `check` is False.
    #[pyo3(signature = (*, check=true))]
    fn run(&mut self, py: Python<'_>, check: bool) -> PyResult<PyReport> {
        self.evaluate(py, &Request::All)?;
        let (e, seconds) = self.last.as_ref().expect("just evaluated");
        if check && !e.succeeded() {
            return Err(node_failure(py, e, None));
        }
        PyReport::new(py, e, *seconds)
    }

    /// The report of the last evaluation (by `get` or `run`), or None before the first.
    #[getter]
    fn report(&self, py: Python<'_>) -> PyResult<Option<PyReport>> {
        self.last
            .as_ref()
            .map(|(e, s)| PyReport::new(py, e, *s))
            .transpose()
    }

    /// The node ids, in topological order.
    #[getter]
    fn node_ids(&self) -> Vec<String> {
        self.graph
            .topological_order()
            .iter()
            .map(|&ix| self.graph.node_at(ix).id.to_string())
            .collect()
    }

    /// The graph in the graph file's format, as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.graph.to_file().to_canonical_string();
        let j: Json = serde_json::from_str(&text).expect("a graph file is JSON");
        from_json(py, &j, false)
    }

    /// The graph file's canonical JSON text (what `save` writes and a worker loads).
    fn to_json(&self) -> String {
        self.graph.to_file().to_canonical_string()
    }

    /// Writes the graph file atomically.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.graph.save(&path).map_err(|e| {
            PyErr::from(std::io::Error::new(
                e.kind(),
                format!("{}: {e}", path.display()),
            ))
        })
    }

    /// Forgets every cached result (the next evaluation computes everything).
    fn clear_cache(&mut self) {
        self.evaluator.clear();
        self.last = None;
        self.changed = true;
    }

    /// Evaluates runs of a sweep on this graph's warm evaluator. `variables` maps `node.param`
    /// to its values (several: every combination, the first outermost, as `heliform run
    /// --sweep`); `runs` are indices into those combinations (default: all). Returns one dict
    /// per run: `run`, `set`, `ok`, `metrics` (each `node.port`'s report summary), `seconds`.
    #[pyo3(name = "sweep_rows", signature = (variables, metrics, runs=None))]
    fn sweep_rows_py<'py>(
        &mut self,
        py: Python<'py>,
        variables: &Bound<'py, PyAny>,
        metrics: Vec<String>,
        runs: Option<Vec<usize>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let sweeps = parse_sweeps(variables)?;
        let count = heliform_graph::sweep::run_count(&sweeps)
            .ok_or_else(|| PyValueError::new_err("the sweep has too many runs to count"))?;
        let runs = runs.unwrap_or_else(|| (0..count).collect());
        let rows = self.sweep_rows(py, &sweeps, &metrics, &runs)?;
        from_json(py, &Json::Array(rows), false)
    }

    /// The alternatives table of the Loop node `node`, evaluating only shard `shard` = (i, n)
    /// of its sweep (every n-th value from i; (0, 1): all), as `heliform run --shard i/n` does.
    #[pyo3(signature = (node, shard=(0, 1)))]
    fn loop_table<'py>(
        &mut self,
        py: Python<'py>,
        node: &str,
        shard: (usize, usize),
    ) -> PyResult<Bound<'py, PyAny>> {
        if shard.1 == 0 || shard.0 >= shard.1 {
            return Err(PyValueError::new_err(format!(
                "shard {shard:?}: give (i, n) with 0 <= i < n"
            )));
        }
        let port = format!("{node}.alternatives");
        let request =
            Request::outputs(&self.graph, [port.as_str()]).map_err(|e| graph_error(py, &e, ""))?;
        // The evaluator's cache does not know the shard: a different shard starts afresh.
        if self.session.shard != shard {
            self.evaluator.clear();
            self.session.shard = shard;
        }
        self.evaluate(py, &request)?;
        let e = self.last().expect("just evaluated");
        match e.output(&port) {
            Some(v) => from_json(py, &v.to_json(), false),
            None => Err(node_failure(py, e, Some(&port))),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Graph({} nodes{})",
            self.graph.len(),
            self.threads
                .map(|t| format!(", threads={t}"))
                .unwrap_or_default()
        )
    }
}

/// The union of the alternatives tables of one Loop's shards: rows by run number, the best
/// marked again over all of them (as `heliform merge` joins them).
#[pyfunction]
fn join_tables<'py>(
    py: Python<'py>,
    tables: Vec<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let tables = tables
        .iter()
        .map(|t| {
            AlternativesTable::from_json(&to_json(t)?)
                .map_err(|e| PyValueError::new_err(format!("not an alternatives table: {e}")))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let joined = AlternativesTable::join(&tables)
        .ok_or_else(|| PyValueError::new_err("join_tables: give at least one table"))?;
    from_json(py, &joined.to_json(), false)
}

/// The declarations of every node type (or of one): ports, params with their defaults and
/// ranges, and docs, as `heliform nodes --json` prints them.
#[pyfunction]
#[pyo3(signature = (type_name=None))]
fn nodes<'py>(py: Python<'py>, type_name: Option<&str>) -> PyResult<Bound<'py, PyAny>> {
    let registry = registry();
    let decls: Vec<Json> = match type_name {
        Some(name) => {
            let kind = registry.lookup(name).map_err(PyValueError::new_err)?;
            vec![serde_json::to_value(&*kind.decl).expect("declarations are plain JSON")]
        }
        None => registry
            .kinds()
            .map(|k| serde_json::to_value(&*k.decl).expect("declarations are plain JSON"))
            .collect(),
    };
    from_json(py, &Json::Array(decls), false)
}

#[pymodule]
fn _heliform(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyGraph>()?;
    m.add_class::<PyMesh>()?;
    m.add_class::<PyReport>()?;
    m.add("HeliformError", py.get_type::<HeliformError>())?;
    m.add("GraphError", py.get_type::<GraphError>())?;
    m.add("NodeError", py.get_type::<NodeError>())?;
    m.add_function(wrap_pyfunction!(nodes, m)?)?;
    m.add_function(wrap_pyfunction!(join_tables, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
