use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params, PortType, Value,
};

use crate::kernels::form::relax::{
    check_start, dynamic_relaxation, force_density, newton_relaxation, tributary_areas, AreaLoad,
    Behaviour, Cancel, Gravity, Network, NodalLoad, Observe, RelaxError, RelaxOptions, RelaxResult,
    RiseScaling, ShapeGuard, Springs, StartFrom, DEFAULT_MAX_VERTEX_ITERATIONS,
};
use std::time::{Duration, Instant};

use crate::kernels::geometry::mesh::{Field, Mesh};
use crate::kernels::site::supports::Supports;
use crate::values::{BEHAVIOUR, MESH, SUPPORTS};

/// Finds the equilibrium shape of the agents: the shell's form.
pub struct Relax;

/// How often a watched Relax shows its shape while it relaxes (a live view draws at 20 Hz).
const PREVIEW_INTERVAL: Duration = Duration::from_millis(50);

/// The `method` param: the equilibrium solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
enum Method {
    DynamicRelaxation,
    ForceDensity,
    Newton,
}

fn optional_number(p: &Params, name: &str) -> Result<Option<f64>, NodeError> {
    let v: Option<f64> = p.parse(name)?;
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(NodeError::param(
            name,
            format!("{x} must be a finite number > 0, or null"),
        )),
        other => Ok(other),
    }
}

fn check(p: &Params) -> Result<(), NodeError> {
    if optional_number(p, "force_density_kn_m")?.is_some() && p.number("rest_length_factor")? != 0.0
    {
        return Err(NodeError::param("force_density_kn_m", "force densities are zero-rest-length springs: leave `rest_length_factor` at 0, or use `stiffness_kn_m`"));
    }
    optional_number(p, "target_rise_m")?;
    optional_number(p, "max_outside_footprint_m")?;
    p.choice::<Method>("method")?;
    p.choice::<RiseScaling>("rise_scaling")?;
    Ok(())
}

impl NodeType for Relax {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "Relax",
            1,
            "Form finding",
            "Relaxes the mesh's vertices (the agents) to equilibrium under springs along the mesh edges, self-weight \
             (density x g x thickness x tributary area of the initial mesh, downward), an area load, and the linked \
             behaviours (Photophilic, Photophobic), with the support vertices held in place (whatever their fixity, \
             which matters only to the structural analysis). The hanging form is mirrored about the support plane \
             into a standing compression shell with `invert`, as Isler did with his hanging fabric models (the sun \
             behaviours then act on the hanging form mirrored too, so the standing shell moves toward or away from \
             the real sun). \
             `method`: `dynamic_relaxation` (explicit, kinetic damping after Barnes, fictitious masses from the \
             stiffnesses so it is stable for any stiffness ratio) or `force_density` (Schek 1974: one sparse Cholesky \
             solve; iterated to a fixed point when behaviours or rest lengths depend on the shape) or `newton` (Newton's \
             method with the sparse tangent stiffness and a line search: a handful of steps where dynamic relaxation \
             needs hundreds; a step it cannot take is finished by dynamic relaxation, said in `notes`). Springs: \
             `stiffness_kn_m` per metre of extension with rest length `rest_length_factor` x initial length (0: a \
             spring of stiffness k is exactly a force density q = k), or `force_density_kn_m` directly. Converged when \
             the free vertices' residual, measured after the last step, is at most `tolerance` x the largest applied \
             load (with no load: x the largest spring force of the initial mesh, said in `notes`); not converging \
             within `max_iterations` is an error naming the residual, unless `allow_unconverged`. When force \
             density's fixed-point iteration stalls (strong behaviours, rest lengths far from 1, tiny loads) dynamic \
             relaxation finishes the solve, said in `notes`. `target_rise_m` scales the loads to reach that rise, \
             each solve of the search starting from the last one's shape; `rise_scaling` says which: `all_loads` \
             (the sun behaviours too, so their share is scaled with the self-weight), `form_loads` (self-weight \
             and area load only: the sun keeps its magnitude and the rise is the target) or `base_form` (the \
             factor that gives the pure form the target rise, kept when the sun behaviours are added: the rise is \
             then theirs, to compare with the pure form at that rise). \
             Refused before solving: vertices with no path to a support (a mechanism), and a worst case of more than \
             `max_vertex_iterations` (free vertices x `max_iterations`). A converged shape whose faces collapse \
             below `min_face_area_fraction` of their area, or (when set) whose vertices leave the initial mesh's plan \
             outline by more than `max_outside_footprint_m`, is an error naming the behaviours and their weights.",
        )
        .input("mesh", PortType::Data(MESH), "The initial mesh (the agents and their connections).")
        .input("supports", PortType::Data(SUPPORTS), "The support vertices, held in place.")
        .many_input("behaviours", PortType::Data(BEHAVIOUR), "Extra behaviours (sun attraction or repulsion).")
        .optional_input("start", PortType::Data(MESH), "A shape of this mesh to start the agents from (the same vertices and faces, the supports where they are), such as the pure form's Relax of the same mesh and supports: a sun-steered form is a perturbation of it, so the first solve needs fewer steps. The springs, loads and supports still come from `mesh`; the result is the same equilibrium to the tolerance. Unlinked: the agents start at `mesh`.")
        .param(ParamDecl::choice("method", Method::DynamicRelaxation).doc("Solver."))
        .param(ParamDecl::number("stiffness_kn_m", 100.0).range(1e-12, 1e15).unit("kN/m").doc("Spring stiffness per metre of extension (the tension control)."))
        .param(ParamDecl::number("rest_length_factor", 0.0).range(0.0, 10.0).doc("Rest length as a fraction of the initial edge length."))
        .param(ParamDecl::json("force_density_kn_m", Some(serde_json::Value::Null)).unit("kN/m").doc("Force density q for every edge (zero rest length); overrides `stiffness_kn_m`."))
        .param(ParamDecl::number("density_kg_m3", 2400.0).range(0.0, 1e6).unit("kg/m3").doc("Material density for the self-weight (25 kN/m3 is 2548 kg/m3)."))
        .param(ParamDecl::number("thickness_m", 0.1).range(0.0, 100.0).unit("m").doc("Shell thickness for the self-weight."))
        .param(ParamDecl::number("area_load_kn_m2", 0.0).range(-1e9, 1e9).unit("kN/m2").doc("Extra vertical load per area of the initial mesh, downward positive."))
        .param(ParamDecl::number("tolerance", 1e-6).range(1e-15, 1.0).doc("Converged when the residual is at most this fraction of the largest load."))
        .param(ParamDecl::integer("max_iterations", 100_000).range(1.0, 1e6).doc("Iteration limit (DR steps, FD fixed-point solves, or Newton steps)."))
        .param(ParamDecl::bool("invert", true).doc("Mirror the hanging form into a standing shell."))
        .param(ParamDecl::json("target_rise_m", Some(serde_json::Value::Null)).unit("m").doc("Scale the loads to reach this rise (null: as loaded)."))
        .param(ParamDecl::choice("rise_scaling", RiseScaling::AllLoads).doc("Which loads `target_rise_m` scales: `all_loads`, `form_loads` (not the sun behaviours), `base_form` (the pure form's factor; the sun then changes the rise)."))
        .param(ParamDecl::bool("allow_unconverged", false).doc("Return the last shape instead of failing when not converged."))
        .param(ParamDecl::number("max_vertex_iterations", DEFAULT_MAX_VERTEX_ITERATIONS).range(1.0, 1e15).doc("Work limit: free vertices x `max_iterations` above this is refused before solving (2e9 is some 15 to 50 s of dynamic relaxation)."))
        .param(ParamDecl::number("min_face_area_fraction", 0.01).range(0.0, 1.0).doc("A face shrinking below this fraction of its initial area is a degenerate shape (0: no check)."))
        .param(ParamDecl::json("max_outside_footprint_m", Some(serde_json::Value::Null)).unit("m").doc("Largest plan distance a vertex may end up outside the initial mesh's outline (null: no check)."))
        .output("mesh", PortType::Data(MESH), "The equilibrium shape, with the vertex field `displacement_m` from the initial mesh.")
        .output("converged", PortType::Bool, "Whether the tolerance was met.")
        .output("iterations", PortType::Number, "Iterations used.")
        .output("residual", PortType::Number, "Largest free-vertex residual as a fraction of the largest load.")
        .output("residual_history", PortType::Numbers, "Relative residual per iteration (the convergence plot).")
        .output("kinetic_energy_history", PortType::Numbers, "Kinetic energy per iteration (dynamic relaxation).")
        .output("edge_forces_kn", PortType::Numbers, "Axial force per edge, kN, tension positive (compression in the inverted shell is negative).")
        .output("rise_m", PortType::Number, "Largest height of the shell above (or depth below) the support plane.")
        .output("load_factor", PortType::Number, "The factor on the form loads that `target_rise_m` found (1 without a target rise).")
        .output("notes", PortType::Text, "How the result was reached when it is not the plain case (a hand-over from force density to dynamic relaxation, the residual's scale without loads), one per line; empty otherwise.")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        check(params).map_err(|e| crate::adapter::param_error(e, "method"))
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        check(p)?;
        let mesh: &Mesh = ctx.data("mesh")?;
        let supports: &Supports = ctx.data("supports")?;
        let edges = mesh.edges();
        let fixed = crate::adapter::support_mask(supports, mesh)?;
        let faces: Vec<Vec<u32>> = mesh.faces().map(|f| f.to_vec()).collect();
        let (springs, gravity, area_load) = network_loads(p, mesh, &edges, &faces)?;
        let mut behaviours: Vec<&dyn Behaviour> = vec![&springs, &gravity, &area_load];
        for v in ctx.inputs("behaviours")? {
            behaviours.push(
                crate::values::behaviour(v)
                    .ok_or_else(|| NodeError::input("behaviours", "is not a behaviour"))?,
            );
        }
        let net = Network {
            positions: &mesh.vertices,
            edges: &edges,
            fixed: &fixed,
            behaviours: &behaviours,
        };
        let given = given_start(ctx, mesh, &fixed)?;
        let start = previous_equilibrium(ctx, mesh);
        let from_input = start.is_none() && given.is_some();
        let start = start.or(given.map(|shape| StartFrom {
            positions: &shape.vertices,
            load_factor: None,
        }));
        let cancelled = || ctx.check_cancelled().is_err();
        // The shape while it relaxes, for a live view: at most every PREVIEW_INTERVAL.
        let shown = std::cell::Cell::new(Instant::now());
        let due = || ctx.previewing() && shown.get().elapsed() >= PREVIEW_INTERVAL;
        let show = |x: &[[f64; 3]]| {
            shown.set(Instant::now());
            if let Ok(m) = Mesh::from_csr(
                x.to_vec(),
                mesh.face_offsets().to_vec(),
                mesh.face_indices().to_vec(),
            ) {
                ctx.preview("mesh", &Value::data(m));
            }
        };
        let opts = RelaxOptions {
            tolerance: p.number("tolerance")?,
            max_iterations: p.integer("max_iterations")? as usize,
            invert: p.bool("invert")?,
            target_rise_m: optional_number(p, "target_rise_m")?,
            rise_scaling: p.choice("rise_scaling")?,
            warm_start: true,
            record_history: ctx.wants("residual_history") || ctx.wants("kinetic_energy_history"),
            max_vertex_iterations: p.number("max_vertex_iterations")?,
            cancel: Cancel(Some(&cancelled)),
            observe: Observe(Some((&due, &show))),
            shape_guard: Some(ShapeGuard {
                faces: &faces,
                min_face_area_fraction: p.number("min_face_area_fraction")?,
                max_outside_footprint_m: optional_number(p, "max_outside_footprint_m")?
                    .unwrap_or(f64::INFINITY),
            }),
            start,
        };
        ctx.check_cancelled()?;
        let mut result: RelaxResult = match p.choice("method")? {
            Method::ForceDensity => force_density(&net, &opts),
            Method::DynamicRelaxation => dynamic_relaxation(&net, &opts),
            Method::Newton => newton_relaxation(&net, &opts),
        }
        .map_err(|e| match e {
            RelaxError::Cancelled { .. } => NodeError::Cancelled,
            RelaxError::WorkLimit { .. } => NodeError::param("max_vertex_iterations", e),
            e => NodeError::failed(e),
        })?;
        if !result.converged && !p.bool("allow_unconverged")? {
            let mut why = result.notes.join("; ");
            if !why.is_empty() {
                why = format!(" ({why})");
            }
            return Err(NodeError::failed(format!(
                "not converged within {} iterations: residual {:.3e} of the load (tolerance {:.1e}){why}; raise `max_iterations` or `tolerance`, or set `allow_unconverged`",
                result.iterations,
                result.residual_kn / result.load_scale_kn.max(f64::MIN_POSITIVE),
                opts.tolerance
            )));
        }
        if from_input {
            result.notes.push(
                "started from the input `start` (the same equilibrium to the tolerance)".into(),
            );
        } else if start.is_some() {
            result.notes.push("started from this node's last equilibrium (an interactive session's warm start: the same shape to the tolerance)".into());
        }
        outputs(mesh, result)
    }
}

/// This node's last equilibrium, when the session offers it and it was found on a mesh of the
/// same connectivity (a slider moved a weight or a load, not the mesh).
fn previous_equilibrium<'a>(ctx: &EvalContext<'a>, mesh: &Mesh) -> Option<StartFrom<'a>> {
    let shape: &Mesh = ctx.previous_output("mesh")?.downcast()?;
    let load_factor = ctx.previous_output("load_factor")?.as_number()?;
    let same = shape.vertices.len() == mesh.vertices.len()
        && shape.face_offsets() == mesh.face_offsets()
        && shape.face_indices() == mesh.face_indices();
    same.then_some(StartFrom {
        positions: &shape.vertices,
        load_factor: Some(load_factor),
    })
}

/// The shape linked to `start`, checked against `mesh` and its held vertices `fixed`.
fn given_start<'c>(
    ctx: &'c EvalContext,
    mesh: &Mesh,
    fixed: &[bool],
) -> Result<Option<&'c Mesh>, NodeError> {
    if ctx.input("start")?.is_none() {
        return Ok(None);
    }
    let shape: &Mesh = ctx.data("start")?;
    let faces_differ =
        shape.face_offsets() != mesh.face_offsets() || shape.face_indices() != mesh.face_indices();
    check_start(&mesh.vertices, fixed, &shape.vertices)
        .and_then(|()| {
            if faces_differ {
                Err(RelaxError::StartMismatch {
                    reason: "has other faces than the mesh".into(),
                })
            } else {
                Ok(())
            }
        })
        .map_err(|e| NodeError::input("start", e))?;
    Ok(Some(shape))
}

/// The springs along the edges and the self-weight and area load on the initial mesh's
/// tributary areas.
fn network_loads(
    p: &Params,
    mesh: &Mesh,
    edges: &[[u32; 2]],
    faces: &[Vec<u32>],
) -> Result<(Springs, NodalLoad, NodalLoad), NodeError> {
    let relax_err = |param: &'static str| move |e: RelaxError| NodeError::param(param, e);
    let areas = tributary_areas(&mesh.vertices, faces).map_err(relax_err("mesh"))?;
    let springs = match optional_number(p, "force_density_kn_m")? {
        Some(q) => Springs::force_densities(edges, &[q]),
        None => Springs::new(
            &mesh.vertices,
            edges,
            &[p.number("stiffness_kn_m")?],
            p.number("rest_length_factor")?,
        ),
    }
    .map_err(relax_err("stiffness_kn_m"))?;
    let gravity = Gravity::nodal_load(&areas, p.number("density_kg_m3")?, p.number("thickness_m")?)
        .map_err(relax_err("density_kg_m3"))?;
    let area_load = AreaLoad::nodal_load(&areas, p.number("area_load_kn_m2")?)
        .map_err(relax_err("area_load_kn_m2"))?;
    Ok((springs, gravity, area_load))
}

/// The relaxed mesh (with its displacement field) and the convergence record.
fn outputs(mesh: &Mesh, result: RelaxResult) -> Result<Outputs, NodeError> {
    let scale = result.load_scale_kn.max(f64::MIN_POSITIVE);
    let mut shape = Mesh::from_csr(
        result.positions.clone(),
        mesh.face_offsets().to_vec(),
        mesh.face_indices().to_vec(),
    )
    .map_err(NodeError::failed)?;
    let moved: Vec<f64> = result
        .positions
        .iter()
        .zip(&mesh.vertices)
        .flat_map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
        .collect();
    shape
        .set_vertex_field(
            "displacement_m",
            Field {
                components: 3,
                unit: "m".into(),
                values: moved,
            },
        )
        .map_err(NodeError::failed)?;
    let residuals: Vec<f64> = result
        .history
        .iter()
        .map(|h| h.residual_kn / scale)
        .collect();
    let kinetic: Vec<f64> = result.history.iter().map(|h| h.kinetic_energy).collect();
    Ok(Outputs::new()
        .with("converged", Value::bool(result.converged))
        .with("iterations", Value::number(result.iterations as f64))
        .with("residual", Value::number(result.residual_kn / scale))
        .with("residual_history", Value::numbers(residuals))
        .with("kinetic_energy_history", Value::numbers(kinetic))
        .with("edge_forces_kn", Value::numbers(result.edge_forces_kn))
        .with("rise_m", Value::number(result.rise_m))
        .with("load_factor", Value::number(result.load_factor))
        .with("notes", Value::text(result.notes.join("\n")))
        .with("mesh", Value::data(shape)))
}
