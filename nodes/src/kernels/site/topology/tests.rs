//! Expected values are analytic (grid counts, footprint areas, Euler characteristic of a
//! disc, geometric angle bounds derived in the comments).
use super::*;

/// Checks every structural property the spec requires for a disc-like footprint mesh.
fn check_valid(r: &MeshReport, fp: &Footprint) {
    let m = &r.mesh;
    assert_eq!(r.vertex_count, m.vertex_count());
    assert_eq!(r.face_count, m.face_count());
    // Euler characteristic of a disc: V - E + F = 1.
    let e = m.edges().len() as i64;
    assert_eq!(
        m.vertex_count() as i64 - e + m.face_count() as i64,
        1,
        "Euler"
    );
    // area equals the footprint area
    let rel = (m.area() - fp.area()).abs() / fp.area();
    assert!(rel < 1e-9, "area {} vs {}", m.area(), fp.area());
    // CCW seen from +z: every normal is +z
    for f in 0..m.face_count() {
        let n = m.face_normal(f);
        assert!(n[2] > 1.0 - 1e-12, "face {f} normal {n:?}");
    }
    // manifold: directed edges unique, undirected edges used by at most 2 faces
    let mut dir = Vec::new();
    for f in m.faces() {
        for k in 0..f.len() {
            dir.push((f[k], f[(k + 1) % f.len()]));
        }
    }
    dir.sort();
    let before = dir.len();
    dir.dedup();
    assert_eq!(before, dir.len(), "directed edge used twice");
    // boundary vertices and boundary edge midpoints lie on the outline
    let bv = m.boundary_vertices();
    for (i, &b) in bv.iter().enumerate() {
        if b {
            let p = m.vertices[i];
            let d = fp.distance_to_boundary([p[0], p[1]]);
            assert!(
                d < 1e-9,
                "boundary vertex {i} at {p:?} is {d} m off the outline"
            );
        }
    }
    for [a, b] in m.boundary_edges() {
        let (p, q) = (m.vertices[a as usize], m.vertices[b as usize]);
        let mid = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
        assert!(fp.distance_to_boundary(mid) < 1e-9);
    }
    // every outline corner is a mesh vertex
    for c in &fp.corners {
        assert!(m
            .vertices
            .iter()
            .any(|v| (v[0] - c[0]).abs() < 1e-9 && (v[1] - c[1]).abs() < 1e-9));
    }
    for v in &m.vertices {
        assert_eq!(v[2], 0.0);
    }
}

#[test]
fn heimberg_quad_grid() {
    // Heimberg tennis hall footprint 48 x 72 m (Isler), 2 m cells: 24 x 36 = 864 faces.
    let fp = Footprint::rectangle(48.0, 72.0, 0.0).unwrap();
    let r = mesh_footprint(
        &fp,
        Pattern::Quad,
        Size::EdgeLength(2.0),
        &MeshLimits::default(),
    )
    .unwrap();
    assert_eq!(r.face_count, 24 * 36);
    assert_eq!(r.vertex_count, 25 * 37);
    assert!(r.mesh.faces().all(|f| f.len() == 4));
    check_valid(&r, &fp);
    // aligned with the axes: every coordinate is a multiple of 2 m
    for v in &r.mesh.vertices {
        assert_eq!(v[0] % 2.0, 0.0);
        assert_eq!(v[1] % 2.0, 0.0);
    }
    assert_eq!(r.min_angle_deg, 90.0);
    // every face is a 2 x 2 m square
    for f in 0..r.mesh.face_count() {
        assert!((r.mesh.face_area(f) - 4.0).abs() < 1e-12);
    }
}

#[test]
fn rotated_grid_follows_orientation() {
    let fp = Footprint::rectangle(48.0, 72.0, 30.0).unwrap();
    let r = mesh_footprint(
        &fp,
        Pattern::Quad,
        Size::EdgeLength(2.0),
        &MeshLimits::default(),
    )
    .unwrap();
    assert_eq!(r.face_count, 864);
    check_valid(&r, &fp);
    // first face edge runs along the span axis (cos30, -sin30) with length 2
    let f = r.mesh.face(0);
    let (a, b) = (
        r.mesh.vertices[f[0] as usize],
        r.mesh.vertices[f[1] as usize],
    );
    let d = [b[0] - a[0], b[1] - a[1]];
    assert!((d[0] - 2.0 * 30f64.to_radians().cos()).abs() < 1e-12);
    assert!((d[1] + 2.0 * 30f64.to_radians().sin()).abs() < 1e-12);
    // orientation 90: long axis east-west, so 36 cells along x
    let fp = Footprint::rectangle(48.0, 72.0, 90.0).unwrap();
    let r = mesh_footprint(
        &fp,
        Pattern::Quad,
        Size::EdgeLength(2.0),
        &MeshLimits::default(),
    )
    .unwrap();
    let (lo, hi) = r.mesh.bounds().unwrap();
    assert_eq!((lo[0], hi[0], lo[1], hi[1]), (-36.0, 36.0, -24.0, 24.0));
}

#[test]
fn divisions_and_triangles() {
    let fp = Footprint::rectangle(10.0, 20.0, 0.0).unwrap();
    let size = Size::Divisions {
        along_span: 4,
        along_length: 5,
    };
    let r = mesh_footprint(&fp, Pattern::Quad, size, &MeshLimits::default()).unwrap();
    assert_eq!((r.face_count, r.vertex_count), (20, 30));
    check_valid(&r, &fp);
    let t = mesh_footprint(&fp, Pattern::Triangle, size, &MeshLimits::default()).unwrap();
    assert_eq!((t.face_count, t.vertex_count), (40, 30));
    assert!(t.mesh.faces().all(|f| f.len() == 3));
    check_valid(&t, &fp);
    // cells 2.5 x 4 m split on the diagonal: smallest angle atan(2.5/4)
    assert!((t.min_angle_deg - (2.5f64 / 4.0).atan().to_degrees()).abs() < 1e-12);
}

fn l_shape() -> Footprint {
    // 30 x 25 m L with a 17 x 13 m notch; dimensions are not multiples of the cell size.
    Footprint::polygon(
        vec![
            [0., 0.],
            [30., 0.],
            [30., 12.],
            [13., 12.],
            [13., 25.],
            [0., 25.],
        ],
        20.0,
    )
    .unwrap()
}

#[test]
fn l_shape_quad_and_triangle() {
    let fp = l_shape();
    // Grid lines pass through every corner coordinate; intervals are 13,17 (u) and 12,13 (v)
    // long, split at spacing len/round(len/2) in [1.857, 2.167] m, so every cell is a
    // rectangle (90 deg) with aspect <= 2.167/1.857, so every triangle angle is >= atan(1.857/2.167) = 40.6 deg.
    let q = mesh_footprint(
        &fp,
        Pattern::Quad,
        Size::EdgeLength(2.0),
        &MeshLimits::default(),
    )
    .unwrap();
    check_valid(&q, &fp);
    assert!((q.min_angle_deg - 90.0).abs() < 1e-6, "{}", q.min_angle_deg);
    // cell counts: u intervals 13 -> 7 (6.5 rounds up), 17 -> 9 (8.5 rounds up);
    // v intervals 12 -> 6, 13 -> 7 (6.5 -> 7). Cells: lower arm 16 x 6 + upper arm 7 x 7.
    assert_eq!(q.face_count, 16 * 6 + 7 * 7);
    let t = mesh_footprint(
        &fp,
        Pattern::Triangle,
        Size::EdgeLength(2.0),
        &MeshLimits::default(),
    )
    .unwrap();
    check_valid(&t, &fp);
    assert_eq!(t.face_count, 2 * (16 * 6 + 7 * 7));
    assert!(t.min_angle_deg > 40.0, "{}", t.min_angle_deg);
}

fn pentagon(r: f64, orientation: f64) -> Footprint {
    // regular pentagon, apex on +v, bottom edge parallel to u
    let c: Vec<[f64; 2]> = (0..5)
        .map(|k| {
            let a = (90.0 + 72.0 * k as f64).to_radians();
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    Footprint::polygon(c, orientation).unwrap()
}

#[test]
fn pentagon_quad_and_triangle() {
    // The regular pentagon's edges make 0, 72 and 36 deg with the grid lines, so cut cells
    // have corner angles of at least 18 deg (90 - 72) before snapping; snapping moves a vertex
    // by at most 0.3 h_min, and we require >= 15 deg after it (spec's bound).
    for &(rad, h, orient) in &[(20.0, 2.0, 0.0), (20.0, 1.5, 33.0), (7.3, 1.0, 0.0)] {
        let fp = pentagon(rad, orient);
        for pat in [Pattern::Quad, Pattern::Triangle] {
            let r = mesh_footprint(&fp, pat, Size::EdgeLength(h), &MeshLimits::default()).unwrap();
            check_valid(&r, &fp);
            assert!(
                r.min_angle_deg >= 15.0,
                "{pat:?} R={rad} h={h}: min angle {}",
                r.min_angle_deg
            );
        }
    }
}

#[test]
fn rhombus_on_square_counts() {
    // 10 x 10 m, 5 x 5 divisions: diamond diagonals 2 m. Lattice (half-units 0..10) points
    // with i+j even are vertices (61); centres with i+j odd: 40 full diamonds inside,
    // 5 half-diamonds (triangles) on each side.
    let fp = Footprint::rectangle(10.0, 10.0, 0.0).unwrap();
    let size = Size::Divisions {
        along_span: 5,
        along_length: 5,
    };
    let r = mesh_footprint(&fp, Pattern::Rhombus, size, &MeshLimits::default()).unwrap();
    check_valid(&r, &fp);
    assert_eq!(r.vertex_count, 61);
    assert_eq!(r.face_count, 60);
    assert_eq!(r.mesh.faces().filter(|f| f.len() == 4).count(), 40);
    assert_eq!(r.mesh.faces().filter(|f| f.len() == 3).count(), 20);
    // diamond angles: 90 deg (square diamonds), triangles 45 deg
    assert!((r.min_angle_deg - 45.0).abs() < 1e-9);
}

#[test]
fn hexagon_on_rectangle() {
    // span 8*sqrt(3), length 15, edge 1: 8 columns, 10 rows of regular hexagons.
    let fp = Footprint::rectangle(8.0 * 3f64.sqrt(), 15.0, 0.0).unwrap();
    let r = mesh_footprint(
        &fp,
        Pattern::Hexagon,
        Size::EdgeLength(1.0),
        &MeshLimits::default(),
    )
    .unwrap();
    check_valid(&r, &fp);
    let bv = r.mesh.boundary_vertices();
    let mut interior_hex = 0;
    for f in r.mesh.faces() {
        if f.iter().all(|&i| !bv[i as usize]) {
            assert_eq!(f.len(), 6);
            interior_hex += 1;
            for k in 0..6 {
                let (a, b) = (
                    r.mesh.vertices[f[k] as usize],
                    r.mesh.vertices[f[(k + 1) % 6] as usize],
                );
                let l = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
                assert!((l - 1.0).abs() < 1e-12, "edge {l}");
            }
        }
    }
    // Row r spans v in [1.5r - 1, 1.5r + 1]: rows 1..=9 lie inside [0, 15]. Odd rows hold 8
    // whole hexagons whose outer two touch u = 0 / u = span with a vertex (so they count as
    // boundary faces): 6 interior; even rows hold 7 whole hexagons clear of the sides.
    // 5 odd rows x 6 + 4 even rows x 7 = 58.
    assert_eq!(interior_hex, 58);
    // hexagons on an L shape stay valid
    let l = l_shape();
    let r = mesh_footprint(
        &l,
        Pattern::Hexagon,
        Size::EdgeLength(1.0),
        &MeshLimits::default(),
    )
    .unwrap();
    check_valid(&r, &l);
    let r = mesh_footprint(
        &l,
        Pattern::Rhombus,
        Size::EdgeLength(1.0),
        &MeshLimits::default(),
    )
    .unwrap();
    check_valid(&r, &l);
    let p = pentagon(10.0, 12.0);
    for pat in [Pattern::Hexagon, Pattern::Rhombus] {
        let r = mesh_footprint(&p, pat, Size::EdgeLength(1.0), &MeshLimits::default()).unwrap();
        check_valid(&r, &p);
    }
}

#[test]
fn limits_and_bad_sizes() {
    let fp = Footprint::rectangle(48.0, 72.0, 0.0).unwrap();
    let lim = MeshLimits::default();
    // 1 mm cells: 48001 x 72001 = 3.46e9 vertices, refused before allocating
    match mesh_footprint(&fp, Pattern::Quad, Size::EdgeLength(1e-3), &lim) {
        Err(TopologyError::TooManyVertices { requested, limit }) => {
            assert_eq!(limit, 4_000_000);
            assert!(requested > 4_000_000);
        }
        other => panic!("{other:?}"),
    }
    let small = MeshLimits { max_vertices: 924 };
    // 925 vertices needed for the Heimberg grid
    assert!(matches!(
        mesh_footprint(&fp, Pattern::Quad, Size::EdgeLength(2.0), &small),
        Err(TopologyError::TooManyVertices {
            requested: 925,
            limit: 924
        })
    ));
    for pat in [Pattern::Hexagon, Pattern::Rhombus, Pattern::Triangle] {
        assert!(matches!(
            mesh_footprint(&fp, pat, Size::EdgeLength(1e-4), &lim),
            Err(TopologyError::TooManyVertices { .. })
        ));
    }
    let l = l_shape();
    assert!(matches!(
        mesh_footprint(&l, Pattern::Quad, Size::EdgeLength(1e-4), &lim),
        Err(TopologyError::TooManyVertices { .. })
    ));
    assert!(matches!(
        mesh_footprint(&fp, Pattern::Quad, Size::EdgeLength(0.0), &lim),
        Err(TopologyError::BadEdgeLength(_))
    ));
    assert!(matches!(
        mesh_footprint(&fp, Pattern::Quad, Size::EdgeLength(f64::NAN), &lim),
        Err(TopologyError::BadEdgeLength(_))
    ));
    assert!(matches!(
        mesh_footprint(
            &fp,
            Pattern::Quad,
            Size::Divisions {
                along_span: 0,
                along_length: 3
            },
            &lim
        ),
        Err(TopologyError::BadDivisions { .. })
    ));
}

#[test]
fn size_and_pattern_deserialize() {
    let s: Size = serde_json::from_str(r#"{"edge_length": 2.0}"#).unwrap();
    assert_eq!(s, Size::EdgeLength(2.0));
    let s: Size =
        serde_json::from_str(r#"{"divisions": {"along_span": 3, "along_length": 4}}"#).unwrap();
    assert_eq!(
        s,
        Size::Divisions {
            along_span: 3,
            along_length: 4
        }
    );
    let p: Pattern = serde_json::from_str(r#""hexagon""#).unwrap();
    assert_eq!(p, Pattern::Hexagon);
}

// ---- Extremes ----

#[test]
fn the_size_estimate_counts_both_axes() {
    // 10 km square at 1 mm: (1e7 + 1)^2 = 1.0e14 vertices, not the 1e7 + 1 of one axis.
    let fp = Footprint::rectangle(10_000.0, 10_000.0, 0.0).unwrap();
    match mesh_footprint(
        &fp,
        Pattern::Quad,
        Size::EdgeLength(1e-3),
        &MeshLimits::default(),
    ) {
        Err(TopologyError::TooManyVertices { requested, .. }) => {
            assert_eq!(requested, 10_000_001usize * 10_000_001)
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn no_vertex_outside_a_footprint_with_a_tiny_spike() {
    // A 48 x 72 m rectangle with a 1e-6 m outward spike on its east side.
    let fp = Footprint::polygon(
        vec![
            [0.0, 0.0],
            [48.0, 0.0],
            [48.0, 30.0],
            [48.000001, 30.5],
            [48.0, 31.0],
            [48.0, 72.0],
            [0.0, 72.0],
        ],
        0.0,
    )
    .unwrap();
    for pattern in [
        Pattern::Hexagon,
        Pattern::Rhombus,
        Pattern::Quad,
        Pattern::Triangle,
    ] {
        let r = mesh_footprint(&fp, pattern, Size::EdgeLength(2.0), &MeshLimits::default())
            .unwrap_or_else(|e| panic!("{pattern:?}: {e}"));
        let tol = crate::kernels::site::footprint::REL_TOL * fp.size();
        for (i, v) in r.mesh.vertices.iter().enumerate() {
            assert!(
                fp.contains([v[0], v[1]]),
                "{pattern:?}: vertex {i} at {v:?} is {} m outside (tolerance {tol})",
                fp.distance_to_boundary([v[0], v[1]])
            );
        }
        // The bump turns the outline by 2 atan(1e-6 / 0.5) = 2.3e-4 deg: it forces no small
        // angle, so any sliver would be the mesher's own.
        assert!(
            r.slivers.is_none() && r.min_angle_deg > SLIVER_ANGLE_DEG,
            "{pattern:?}: {} {:?}",
            r.min_angle_deg,
            r.slivers
        );
    }
}

#[test]
fn a_slit_narrower_than_any_allowed_cell_says_so() {
    // A 1 cm slit, 20 m deep, into a 48 x 72 m rectangle: cells of 5 mm would need about
    // 925 x (2 / 0.005)^2 = 1.5e8 vertices, over the 4e6 limit, so the error must not advise
    // a smaller edge length alone.
    let fp = Footprint::polygon(
        vec![
            [0.0, 0.0],
            [24.0, 0.0],
            [24.0, 20.0],
            [24.01, 20.0],
            [24.01, 0.0],
            [48.0, 0.0],
            [48.0, 72.0],
            [0.0, 72.0],
        ],
        0.0,
    )
    .unwrap();
    let lim = MeshLimits::default();
    let e = mesh_footprint(&fp, Pattern::Quad, Size::EdgeLength(2.0), &lim).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("1.000e-2 m wide") && msg.contains("raise max_vertices"),
        "{msg}"
    );
    // ... and the size it names is indeed refused by the limit.
    assert!(matches!(
        mesh_footprint(&fp, Pattern::Quad, Size::EdgeLength(0.005), &lim),
        Err(TopologyError::TooManyVertices { .. })
    ));
}

#[test]
fn slivers_the_outline_forces_are_reported_as_such() {
    // A 1000-gon of radius 30 m: corners 0.19 m apart, so at 2 m cells some faces join three
    // consecutive corners. Such a triangle's angles at the two outer corners are half the
    // turning angle, 360 / 1000 / 2 = 0.18 deg, the smallest any face on this outline can have.
    let n = 1000;
    let corners: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let t = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            [30.0 * t.cos(), 30.0 * t.sin()]
        })
        .collect();
    let fp = Footprint::polygon(corners, 0.0).unwrap();
    let r = mesh_footprint(
        &fp,
        Pattern::Triangle,
        Size::EdgeLength(2.0),
        &MeshLimits::default(),
    )
    .unwrap();
    check_valid(&r, &fp);
    let s = r.slivers.as_ref().expect("slivers are reported");
    assert!(r.min_angle_deg < SLIVER_ANGLE_DEG && r.min_angle_deg >= 0.18 - 1e-9);
    assert!(s.on_outline, "{s}");
    assert!(s.count >= 1);
    assert!(
        (s.worst_at[0].hypot(s.worst_at[1]) - 30.0).abs() < 0.5,
        "{s}"
    );
    assert!(s.to_string().contains("simplify the outline"), "{s}");
}

#[test]
fn slivers_from_stretched_cells_are_reported_as_the_pattern() {
    // A 1 x 100 m rectangle in 1 x 1 divisions, triangulated: both triangles have the angle
    // atan(1 / 100) = 0.573 deg.
    let fp = Footprint::rectangle(1.0, 100.0, 0.0).unwrap();
    let size = Size::Divisions {
        along_span: 1,
        along_length: 1,
    };
    let r = mesh_footprint(&fp, Pattern::Triangle, size, &MeshLimits::default()).unwrap();
    assert!((r.min_angle_deg - (0.01f64).atan().to_degrees()).abs() < 1e-9);
    let s = r.slivers.expect("slivers are reported");
    assert_eq!(s.count, 2);
    assert!(!s.on_outline);
    assert!(s.to_string().contains("smaller edge length"), "{s}");
    // The same rectangle in 1 m quads has right angles only: nothing to report.
    let quads = mesh_footprint(
        &fp,
        Pattern::Quad,
        Size::EdgeLength(1.0),
        &MeshLimits::default(),
    )
    .unwrap();
    assert_eq!(quads.slivers, None);
}
