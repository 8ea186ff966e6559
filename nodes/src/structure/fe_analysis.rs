use heliform_graph::{
    EvalContext, NodeDecl, NodeError, NodeType, Outputs, ParamDecl, Params, PortType, Value,
};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::kernels::analysis::fe::mesh_analysis::{
    analyse_mesh, Engine, MeshAnalysisError, MeshAnalysisOptions, QuadSplit, StressSampling,
};
use crate::kernels::analysis::fe::pad_outline::PadOutline;
use crate::kernels::analysis::fe::pads::PadHold;
use crate::kernels::analysis::fe::{
    available_memory_bytes, BearingError, FeError, LoadLumping, Loads, Material, QuadElement,
    SolverOptions,
};
use crate::kernels::geometry::mesh::Mesh;
use crate::kernels::site::supports::Supports;
use crate::values::{MESH, SUPPORTS};

/// Linear-elastic shell analysis of a mesh on its supports.
pub struct FeAnalysis;

/// The `material` param.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
enum MaterialChoice {
    #[serde(rename = "concrete_4000psi")]
    Concrete4000Psi,
    #[serde(rename = "c30_37")]
    C30_37,
    #[serde(rename = "custom")]
    Custom,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointLoad {
    /// Applied at the vertex nearest this point, m.
    at: [f64; 3],
    force_kn: [f64; 3],
}

fn material(p: &Params) -> Result<Material, NodeError> {
    Ok(match p.choice("material")? {
        MaterialChoice::Concrete4000Psi => Material::concrete_4000psi(),
        MaterialChoice::C30_37 => Material::c30_37(),
        MaterialChoice::Custom => Material {
            youngs_modulus_pa: p.number("youngs_modulus_pa")?,
            poisson_ratio: p.number("poisson_ratio")?,
            density_kg_m3: p.number("density_kg_m3")?,
        },
    })
}

fn nearest(mesh: &Mesh, at: [f64; 3]) -> u32 {
    let d2 =
        |v: &[f64; 3]| (v[0] - at[0]).powi(2) + (v[1] - at[1]).powi(2) + (v[2] - at[2]).powi(2);
    (0..mesh.vertex_count())
        .min_by(|&a, &b| d2(&mesh.vertices[a]).total_cmp(&d2(&mesh.vertices[b])))
        .unwrap_or(0) as u32
}

impl NodeType for FeAnalysis {
    fn declare(&self) -> NodeDecl {
        NodeDecl::new(
            "FEAnalysis",
            1,
            "Structure",
            "Linear-elastic finite-element analysis of the shell, as the paper's structural-analysis agent (Karamba in \
             Grasshopper): MITC4 shell quads on the quad faces (or the quads split into triangles: `quad_split`) and flat \
             triangular shell elements on the triangles, combining DKT plate \
             bending (Batoz, Bathe and Ho 1980) with Allman's membrane with drilling rotations (1984), six degrees of \
             freedom per vertex, solved with a sparse Cholesky factorisation. Verified on the Scordelis-Lo roof, the \
             pinched cylinder and hemisphere, and Timoshenko's plates (see docs/structure.md). Loads: self-weight \
             (density x 9.81 x thickness per area of surface), a vertical area load, point loads at the vertices \
             nearest given points. Supports fix the directions the Supports node chose. Von Mises stress is at the \
             element centroid and, recovered, at the vertices, at the top, middle and bottom fibres (sigma = N/t +- 6M/t^2, plane stress). An \
             unsupported direction or part is an error naming the directions and vertices. `engine = calculix` solves the \
             same model with CalculiX instead, the reference check of a chosen design (see the `engine` param).",
        )
        .input("mesh", PortType::Data(MESH), "The shell's mid-surface.")
        .input("supports", PortType::Data(SUPPORTS), "Supported vertices and their fixed directions.")
        .param(ParamDecl::number("thickness_m", 0.1).range(1e-4, 10.0).unit("m").doc("Shell thickness (Heimberg: 100 mm)."))
        .param(ParamDecl::choice("material", MaterialChoice::Concrete4000Psi).doc("`concrete_4000psi`: E = 57000 sqrt(f'c) psi (ACI 318) = 24.9 GPa, nu 0.2, 2400 kg/m3; `c30_37`: Eurocode 2 Ecm 33 GPa, nu 0.2, 2500 kg/m3; `custom`: the three params below."))
        .param(ParamDecl::number("youngs_modulus_pa", 30e9).range(1.0, 1e13).unit("Pa").doc("Young's modulus (custom material)."))
        .param(ParamDecl::number("poisson_ratio", 0.2).range(-0.99, 0.49).doc("Poisson's ratio (custom material)."))
        .param(ParamDecl::number("density_kg_m3", 2400.0).range(0.0, 1e6).unit("kg/m3").doc("Density (custom material)."))
        .param(ParamDecl::bool("self_weight", true).doc("Include the self-weight."))
        .param(ParamDecl::number("area_load_kn_m2", 0.0).range(-1e9, 1e9).unit("kN/m2").doc("Vertical load per area of surface, downward positive (e.g. snow, finishes, the insulation)."))
        .param(ParamDecl::json("point_loads", Some(json!([]))).doc("`[{\"at\": [x, y, z], \"force_kn\": [fx, fy, fz]}]`, each at the nearest vertex."))
        .param(ParamDecl::integer("max_dofs", 3_000_000).range(6.0, 1e8).doc("Largest model (6 per vertex) analysed; a sparse factorisation needs roughly 2 kB per degree of freedom."))
        .param(ParamDecl::choice("load_lumping", LoadLumping::ThirdArea).doc("How a triangle's area load (self-weight, area load) is shared among its vertices: `third_area`: a third each (the consistent load of linear shape functions); `dual_cell`: by the vertices' dual (mixed Voronoi) cells (Meyer et al. 2003), the share a flat-facet membrane carries at a vertex of any valence. On union-jack meshes (vertices with 8 triangles) `dual_cell` is much closer at the irregular vertices; on right-triangle grids it moves load off the domain's corners (see docs/structure.md)."))
        .param(ParamDecl::choice("quad_split", QuadSplit::Quad4).doc("How a quad face is analysed: `shorter_diagonal`: two along the shorter diagonal; `centre`: four around a node at the mean of its corners (twice the nodes; on a shallow dome meshed from a square grid and on the Scordelis-Lo roof closer to the converged value than either diagonal at every density from 16 divisions, best with `load_lumping = dual_cell`; see docs/structure.md). `quad4` (default): no split, each quad face is one MITC4 shell quad (Dvorkin and Bathe 1984, with an Allman-type membrane with drilling rotations, warped quads on their mean plane, a non-convex or degenerate quad face kept as its two triangles with a note; on the dome as close as CalculiX S4 from 16 divisions, see docs/structure.md); triangle faces stay DKT + Allman triangles; `engine = calculix` takes the quads as CalculiX S4 shells when every face is a quad the element takes, else every face as S6 triangles (quads split along the shorter diagonal, with a note). Results stay per vertex and face of the mesh."))
        .param(ParamDecl::number("support_pad_radius_m", 0.0).range(0.0, 1e4).unit("m").doc("Gives each support a physical size: the pad of analysed vertices within this distance (straight-line, reached along the mesh without leaving that distance, each in the pad of its nearest support) is held as `support_pad` says. A point support is a singularity (displacement next to it grows as the mesh is refined, stress without bound); a footing's radius makes both converge. Meant for point supports: around a line of supports it holds a band. 0: each support holds its own vertex only (a point support)."))
        .param(ParamDecl::choice("support_pad", PadHold::EachVertex).doc("How a support's pad is held: `each_vertex`: every pad vertex fixed in its support's directions (the shell cast into a footing that does not move); `rigid_footing`: the pad moves with the support vertex as one rigid body, fixed in the support's directions there (on a pinned support the footing turns on its bearing; the reactions are the footing's, at the support vertex; not for `engine = calculix`); `bearing`: an elastic bearing (Winkler foundation of modulus `pad_bearing_stiffness_n_m3`) under the part of the shell inside the pad's ball, in the support's fixed translations, integrated over the elements' own shape functions so that it bears on the same region at every mesh; the support vertex is not held itself; the reactions are the bearing's, summed at the support vertex; pads must not overlap; not for `engine = calculix`."))
        .param(ParamDecl::choice("support_pad_outline", PadOutline::Conforming).doc("Which part of the shell a pad holds. `vertices`: the mesh's vertices within `support_pad_radius_m`, so the held region (its outline half an element inside the circle) grows towards the disc as the mesh is refined and the results move with it. `conforming`: the disc: the faces the pad's circle crosses are cut along it before the analysis (each edge's crossing of the circle a new vertex, held; a crossing within 5 % of an edge from its end taken at that end; the pieces triangles and quads), so the pad holds the same disc at every mesh up to its chords. The results stay per vertex and face of the mesh (a cut face reports the largest of its pieces); the outline's vertices are analysed, not reported. With `engine = calculix` the cut faces' triangles make the deck S6 triangles throughout."))
        .param(ParamDecl::number("pad_bearing_stiffness_n_m3", 1.0e8).range(1.0, 1e16).unit("N/m3").doc("Subgrade modulus k_s of `support_pad = bearing`: the pressure per metre of settlement under the footing, in every fixed translation. Typical values (Bowles, Foundation Analysis and Design, 5th ed., Table 9-1): loose sand 4.8-16 MN/m3, medium dense sand 9.6-80, dense sand 64-128, clayey soil 12-48 (over 48 above 800 kPa); the default 1e8 is dense sand. A footing block of concrete on rock is about its E over its depth (33 GPa / 1 m = 3.3e10). As k_s grows the bearing holds every vertex of every element it touches (a mesh-dependent region again), so keep it a footing's, not a wall's."))
        .param(ParamDecl::number("stress_exclusion_radius_m", 0.0).range(0.0, 1e4).unit("m").doc("The support zones that `max_von_mises_outside_supports_pa` leaves out: around each support vertex the shell within `support_pad_radius_m` plus this distance (straight-line, reached along the mesh as a pad is). With `recovered_vertices` the maximum is over the vertices outside the zones and the points where the mesh's edges leave a zone (the vertex values interpolated along the edge), so it does not move with where the first vertex past the zone's edge falls; with `face_centres` over the faces none of whose vertices is in a zone. 0 (and no pads): only the support vertices are left out (with `face_centres` the faces touching them); 0 with pads: the stress at the pads' edges."))
        .param(ParamDecl::choice("stress_sampling", StressSampling::RecoveredVertices).doc("Where `min_von_mises_pa`, `max_von_mises_pa` and `max_von_mises_outside_supports_pa` are taken. `recovered_vertices` (default): at the vertices, from the membrane forces and moments recovered there by superconvergent patch recovery (Zienkiewicz and Zhu 1992: per vertex a linear least-squares fit to the element-centre resultants of its elements in its tangent frame; a boundary vertex from its interior neighbours' fits), so a stress rising towards a free edge or a support is taken at the edge, not a third of an element inside it; on a simply supported plate nearer Navier's maximum than the face centres at every mesh (see docs/structure.md). `recovered_gauss_points`: the same recovery with the quads sampled at their 2 x 2 Gauss points and a boundary vertex fitted to its own patch first; not superconvergent for the bilinear quads (on a cantilever strip a linear moment is no longer exact: 2.5 % low at the root with half-metre quads on 10 m), kept to compare; the Gauss-point resultants add about 10 % to the analysis with curved quads. `face_centres`: the element centres, each face's largest. The per-face fields and `von_mises_pa` stay at the centres, the per-vertex ones are the recovered values."))
        .param(ParamDecl::number("max_memory_gb", 0.0).range(0.0, 1e6).unit("GB").doc("Largest memory the assembly and the sparse factorisation may take, checked against an estimate before either allocates; 0: 80 % of the memory available when the analysis starts."))
        .param(ParamDecl::number("drilling_alpha", 1e-3).range(1e-8, 1.0).doc("Drilling stabilisation (x G t A); results change by <0.1% over 1e-5 to 1e-1."))
        .param(ParamDecl::choice("quad_element", QuadElement::Flat).doc("Which shell quad solves the quad faces with `quad_split = quad4` (triangle faces stay DKT + Allman triangles). `flat` (default): the MITC4 plate with an Allman-type drilling membrane on each quad's mean plane, rigid links to its warped corners. `curved`: the degenerated-continuum MITC4 (Dvorkin and Bathe 1984) on the surface through the corners with the mesh's vertex normals as directors, four incompatible membrane modes and a drilling penalty `drilling_alpha`; on the shallow dome and the Scordelis-Lo roof no worse than CalculiX S4 on the same quads at every density from 8 to 64 divisions (the flat quad: from 16), 1.05 to 1.2 times the flat quad's time in the Heimberg node; on the Heimberg conforming pads its largest displacement converges like the flat quad's (+0.66 % against +0.75 % from a 1 m to a 0.5 m mesh), its stress on the free edge more slowly on a smooth shell (see docs/structure.md, \"The curved quad\" and \"Supports with a size\"). The heliform engine's only."))
        .param(ParamDecl::choice("engine", Engine::Heliform).doc("Who solves the model. `heliform`: the fast solver above, for searches. `calculix`: CalculiX (`ccx`, the binary named by the environment variable HELIFORM_CALCULIX, else `ccx` on PATH; never from the graph file; `apt-get install calculix-ccx`), with each triangle as a quadratic S6 shell (mid-side nodes at the flat edges' mid-points), or, with `quad_split = quad4` on a mesh of quads only, each quad as an S4 (CalculiX's bilinear shell), the same material, thickness, supports and loads, run in a temporary folder with one thread and a time limit of 60 s + 0.05 s per vertex. Its displacements are CalculiX's at the vertices; its stresses are the integration-point stresses averaged per element and extrapolated to the top and bottom fibres (3-D von Mises); reactions are CalculiX's forces (moments 0). CalculiX gives no rotations: the output mesh has no `rotation_rad` field. `max_dofs`, `max_memory_gb`, `drilling_alpha` and `load_lumping` are the heliform solver's. See docs/structure.md for the calibration against the heliform solver."))
        .output("mesh", PortType::Data(MESH), "The mesh with fields `displacement_m`, `rotation_rad` (vertices; heliform engine only) and `von_mises_{top,mid,bottom,max}_pa` (faces, element centres), `recovered_von_mises_{top,mid,bottom,max}_pa` (vertices, recovered; top = the side of the vertex normal).")
        .output("max_displacement_m", PortType::Number, "Largest translation.")
        .output("max_displacement_vertex", PortType::Number, "Where it is.")
        .output("min_von_mises_pa", PortType::Number, "Smallest von Mises stress over faces and fibres.")
        .output("max_von_mises_pa", PortType::Number, "Largest von Mises stress over all faces and fibres, the support zones included (next to a point support it grows without bound as the mesh is refined).")
        .output("max_von_mises_outside_supports_pa", PortType::Number, "Largest von Mises stress over the fibres outside the support zones (see `stress_exclusion_radius_m`: with pads and 0, at the pads' edges): the recovered vertex field, linear along the mesh's edges, over the vertices outside the zones and the points where edges leave a zone (or with `face_centres` over the faces); 0 if everything is in a zone (a note says so).")
        .output("max_von_mises_outside_supports_at", PortType::Numbers, "Where that stress is, m: the vertex or the point on an edge at a zone's boundary, or with `face_centres` the mean of its face's vertices; empty if everything is in a zone.")
        .output("pad_vertices", PortType::Number, "Vertices held by the supports and their pads.")
        .output("displacement_m", PortType::Numbers, "Translation magnitude per vertex.")
        .output("von_mises_pa", PortType::Numbers, "Largest fibre von Mises stress per face (element centres).")
        .output("von_mises_vertex_pa", PortType::Numbers, "Largest fibre von Mises stress per vertex, from the recovered membrane forces and moments (see `stress_sampling`).")
        .output("reactions", PortType::Json, "Per support: vertex, force (N) and moment (N m).")
        .output("reaction_sum_n", PortType::Numbers, "Sum of reaction forces Fx, Fy, Fz (N); balances the applied load.")
        .output("applied_load_n", PortType::Numbers, "Sum of applied forces Fx, Fy, Fz (N).")
        .output("strain_energy_j", PortType::Number, "Strain energy, J.")
        .output("min_angle_deg", PortType::Number, "Smallest angle of the analysed triangles (quads split), degrees.")
        .output("max_aspect_ratio", PortType::Number, "Largest aspect ratio of the analysed triangles (Verdict's: 1 for an equilateral triangle; over about 5 the element is stiffer than the surface it stands for).")
        .output("irregular_vertices", PortType::Number, "Interior vertices not surrounded as in a regular grid (neither four quads nor six triangles), where the facets misrepresent the curvature.")
        .output("notes", PortType::Text, "Where the result is likely to depend on the mesh, one per line: supports that hold a single vertex (a point support is a singularity: its displacement and stress grow as the mesh is refined), irregular vertices, triangles of poor shape, needle triangles merged away (an edge under 1e-4 of the triangle's longest: its two vertices become one and the triangle carries no stiffness), quad faces the MITC4 quad cannot take analysed as two triangles; empty otherwise.")
    }

    fn validate(&self, params: &Params) -> Result<(), (String, String)> {
        params
            .parse::<Vec<PointLoad>>("point_loads")
            .map(|_| ())
            .map_err(|e| crate::adapter::param_error(e, "point_loads"))
    }

    fn evaluate(&self, ctx: &EvalContext) -> Result<Outputs, NodeError> {
        let p = ctx.params();
        let mesh: &Mesh = ctx.data("mesh")?;
        let supports: &Supports = ctx.data("supports")?;
        let point_loads: Vec<PointLoad> = p.parse("point_loads")?.unwrap_or_default();
        let loads = Loads {
            self_weight: p.bool("self_weight")?,
            area_load_pa: p.number("area_load_kn_m2")? * 1000.0,
            point_loads: point_loads
                .iter()
                .map(|l| (nearest(mesh, l.at), l.force_kn.map(|f| f * 1000.0)))
                .collect(),
        };
        let dofs = 6 * mesh.vertex_count();
        let max_dofs = p.integer("max_dofs")? as usize;
        if dofs > max_dofs {
            return Err(NodeError::param("max_dofs", format!("the mesh has {} vertices, {dofs} degrees of freedom, above the limit {max_dofs}: coarsen the mesh or raise `max_dofs`", mesh.vertex_count())));
        }
        let fixity: Vec<(u32, [bool; 6])> = supports
            .entries
            .iter()
            .map(|(v, f)| (*v, f.as_array()))
            .collect();
        let options = MeshAnalysisOptions {
            engine: p.choice("engine")?,
            quad_split: p.choice("quad_split")?,
            thickness_m: p.number("thickness_m")?,
            material: material(p)?,
            support_pad_radius_m: p.number("support_pad_radius_m")?,
            support_pad: p.choice("support_pad")?,
            pad_outline: p.choice("support_pad_outline")?,
            pad_bearing_stiffness_n_m3: p.number("pad_bearing_stiffness_n_m3")?,
            stress_exclusion_radius_m: p.number("stress_exclusion_radius_m")?,
            stress_sampling: p.choice("stress_sampling")?,
            solver: SolverOptions {
                drilling_alpha: p.number("drilling_alpha")?,
                memory_limit_bytes: memory_limit(p.number("max_memory_gb")?),
                load_lumping: p.choice("load_lumping")?,
                quad_element: p.choice("quad_element")?,
                ..Default::default()
            },
        };
        let a = analyse_mesh(mesh, &fixity, &loads, &options, ctx).map_err(node_error)?;
        let r = &a.results;
        let reactions: Vec<serde_json::Value> = r
            .reactions
            .iter()
            .map(|(v, f)| json!({ "vertex": v, "force_n": [f[0], f[1], f[2]], "moment_nm": [f[3], f[4], f[5]] }))
            .collect();
        Ok(Outputs::new()
            .with("max_displacement_m", Value::number(a.max_displacement_m))
            .with(
                "max_displacement_vertex",
                Value::number(a.max_displacement_vertex as f64),
            )
            .with("min_von_mises_pa", Value::number(a.min_von_mises_pa))
            .with("max_von_mises_pa", Value::number(a.max_von_mises_pa))
            .with(
                "max_von_mises_outside_supports_pa",
                Value::number(a.outside_supports.map_or(0.0, |o| o.0)),
            )
            .with(
                "max_von_mises_outside_supports_at",
                Value::numbers(a.outside_supports.map_or(vec![], |o| o.1.to_vec())),
            )
            .with("pad_vertices", Value::number(a.pad_vertices as f64))
            .with("displacement_m", Value::numbers(a.displacement_m))
            .with("von_mises_pa", Value::numbers(a.face_von_mises_pa))
            .with("von_mises_vertex_pa", Value::numbers(a.vertex_von_mises_pa))
            .with("reactions", Value::json(json!(reactions)))
            .with(
                "reaction_sum_n",
                Value::numbers(r.reaction_sum[..3].to_vec()),
            )
            .with(
                "applied_load_n",
                Value::numbers(r.applied_load_sum[..3].to_vec()),
            )
            .with("strain_energy_j", Value::number(r.strain_energy_j))
            .with("min_angle_deg", Value::number(a.quality.min_angle_deg))
            .with(
                "max_aspect_ratio",
                Value::number(a.quality.max_aspect_ratio),
            )
            .with(
                "irregular_vertices",
                Value::number(a.quality.irregular_vertices.len() as f64),
            )
            .with("notes", Value::text(a.notes.join("\n")))
            .with("mesh", Value::data(a.mesh)))
    }
}

/// The node error of a kernel error, naming the param to change.
fn node_error(e: MeshAnalysisError) -> NodeError {
    match e {
        MeshAnalysisError::SupportVertex { .. } | MeshAnalysisError::Mesh(_) => {
            NodeError::failed(e)
        }
        MeshAnalysisError::EngineTakesNoPads(_) => NodeError::param("support_pad", e),
        MeshAnalysisError::Bearing(e @ BearingError::Stiffness { .. }) => {
            NodeError::param("pad_bearing_stiffness_n_m3", e)
        }
        MeshAnalysisError::Bearing(e) => NodeError::param("support_pad_radius_m", e),
        MeshAnalysisError::NotConvexQuad { .. } => NodeError::param("quad_split", e),
        MeshAnalysisError::Fe(e) => fe_error(e),
        MeshAnalysisError::Calculix(e) => NodeError::param("engine", e),
        MeshAnalysisError::Cancelled => NodeError::Cancelled,
    }
}

/// The node error of a kernel error: the memory limit names its param.
fn fe_error(e: FeError) -> NodeError {
    match e {
        FeError::MemoryLimit {
            stage,
            needed_gb,
            limit_gb,
            free_dofs,
        } => NodeError::param(
            "max_memory_gb",
            format!("the {stage} needs about {needed_gb:.2} GB for {free_dofs} free degrees of freedom, above the limit of {limit_gb:.2} GB: coarsen the mesh or raise `max_memory_gb` (0 = 80 % of the available memory)"),
        ),
        e => NodeError::failed(e),
    }
}

/// The memory limit of `max_memory_gb` (0: 80 % of the memory available now), bytes.
fn memory_limit(max_memory_gb: f64) -> Option<f64> {
    if max_memory_gb > 0.0 {
        Some(max_memory_gb * 1e9)
    } else {
        available_memory_bytes().map(|b| 0.8 * b)
    }
}
