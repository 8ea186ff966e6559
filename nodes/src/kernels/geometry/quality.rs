//! Mesh quality a designer can act on: the triangles' smallest angle and aspect ratio, and the
//! interior vertices whose valence differs from the regular grid's.
//!
//! Aspect ratio of a triangle, as the Verdict library defines it (Stimpson, Ernst, Knupp, Pébay
//! and Thompson, "The Verdict Geometric Quality Library", Sandia report SAND2007-1751, 2007):
//! `L_max / (2 sqrt(3) r)` with `r` the inradius, `= L_max (L_0 + L_1 + L_2) / (4 sqrt(3) A)`;
//! 1 for an equilateral triangle, growing without bound for slivers and needles.
//!
//! Irregular vertex: an interior vertex not surrounded as in a regular grid, that is neither
//! four quads meeting at four edges nor six triangles meeting at six. Flat facets meeting at an
//! irregular vertex do not describe the surface's curvature there as the regular ones do, so
//! results at such vertices depend more on the mesh.

/// The quality figures of a mesh and its triangles.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshQuality {
    /// Smallest interior angle over the triangles, degrees.
    pub min_angle_deg: f64,
    /// Largest aspect ratio over the triangles (1 = equilateral; infinite for a degenerate one).
    pub max_aspect_ratio: f64,
    /// The triangle with the largest aspect ratio.
    pub worst_triangle: usize,
    /// Interior vertices with a valence other than the regular grid's.
    pub irregular_vertices: Vec<u32>,
}

/// Aspect ratio of the triangle `a b c` (see the module doc).
pub fn triangle_aspect_ratio(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let len = |p: [f64; 3], q: [f64; 3]| {
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let l = [len(a, b), len(b, c), len(c, a)];
    let area = 0.5 * norm(cross(sub(b, a), sub(c, a)));
    let l_max = l[0].max(l[1]).max(l[2]);
    let ratio = l_max * (l[0] + l[1] + l[2]) / (4.0 * 3f64.sqrt() * area);
    if ratio.is_finite() {
        ratio
    } else {
        f64::INFINITY
    }
}

/// Smallest interior angle of the triangle `a b c`, degrees (0 for a degenerate one).
pub fn triangle_min_angle_deg(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let angle = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
        let (u, v) = (sub(q, p), sub(r, p));
        let s = norm(cross(u, v));
        let d = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        s.atan2(d).to_degrees()
    };
    angle(a, b, c).min(angle(b, c, a)).min(angle(c, a, b))
}

/// The quality of `triangles` (the analysed triangulation) on a mesh whose faces are given by
/// `faces` (for the valences: quads count as quads, not as the triangles they are split into).
pub fn mesh_quality<'a>(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    faces: impl Iterator<Item = &'a [u32]>,
    boundary: &[bool],
) -> MeshQuality {
    let mut min_angle_deg = 180.0f64;
    let mut max_aspect_ratio = 0.0f64;
    let mut worst_triangle = 0;
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|i| vertices[i as usize]);
        min_angle_deg = min_angle_deg.min(triangle_min_angle_deg(a, b, c));
        let ratio = triangle_aspect_ratio(a, b, c);
        if ratio > max_aspect_ratio {
            max_aspect_ratio = ratio;
            worst_triangle = t;
        }
    }
    // Per vertex: incident quads, triangles and other polygons.
    let mut around = vec![[0u32; 3]; vertices.len()];
    for f in faces {
        let kind = match f.len() {
            4 => 0,
            3 => 1,
            _ => 2,
        };
        for &v in f {
            around[v as usize][kind] += 1;
        }
    }
    let irregular_vertices = around
        .iter()
        .enumerate()
        .filter(|&(v, n)| !boundary[v] && !matches!(n, [4, 0, 0] | [0, 6, 0]))
        .map(|(v, _)| v as u32)
        .collect();
    MeshQuality {
        min_angle_deg,
        max_aspect_ratio,
        worst_triangle,
        irregular_vertices,
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::geometry::mesh::Mesh;

    #[test]
    fn aspect_ratio_and_angle_of_known_triangles() {
        let s3 = 3f64.sqrt();
        // Equilateral: 1 and 60 deg by definition.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, s3 / 2.0, 0.0]);
        assert!((triangle_aspect_ratio(a, b, c) - 1.0).abs() < 1e-12);
        assert!((triangle_min_angle_deg(a, b, c) - 60.0).abs() < 1e-12);
        // Right isosceles with legs 1: L_max = sqrt 2, perimeter 2 + sqrt 2, area 1/2, so
        // (sqrt 2 + 1) / sqrt 3 = 1.3938; smallest angle 45 deg.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        let expected = (2f64.sqrt() + 1.0) / s3;
        assert!((triangle_aspect_ratio(a, b, c) - expected).abs() < 1e-12);
        assert!((triangle_min_angle_deg(a, b, c) - 45.0).abs() < 1e-12);
        // A needle (base 1e-6, height 1), tilted out of the plane: 2 atan(0.5e-6) rad apex and
        // an aspect ratio of about 1 x 2 / (4 sqrt 3 x 0.5e-6) = 5.8e5.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1e-6, 0.0, 0.0], [0.5e-6, 0.6, 0.8]);
        let apex = 2.0 * (0.5e-6f64).atan().to_degrees();
        assert!((triangle_min_angle_deg(a, b, c) / apex - 1.0).abs() < 1e-6);
        let ratio = triangle_aspect_ratio(a, b, c);
        assert!(
            (ratio / (2.0 / (4.0 * s3 * 0.5e-6)) - 1.0).abs() < 1e-5,
            "{ratio}"
        );
        // Degenerate: three points on a line.
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
        assert_eq!(triangle_aspect_ratio(a, b, c), f64::INFINITY);
        assert_eq!(triangle_min_angle_deg(a, b, c), 0.0);
    }

    /// A 2 x 2 grid of unit quads (vertices 0..9, row by row).
    fn grid_vertices() -> Vec<[f64; 3]> {
        (0..9)
            .map(|i| [(i % 3) as f64, (i / 3) as f64, 0.0])
            .collect()
    }

    fn quality(mesh: &Mesh) -> MeshQuality {
        mesh_quality(
            &mesh.vertices,
            &mesh.triangles(),
            mesh.faces(),
            &mesh.boundary_vertices(),
        )
    }

    #[test]
    fn a_regular_quad_grid_has_no_irregular_vertex() {
        let quads: Vec<Vec<u32>> = vec![
            vec![0, 1, 4, 3],
            vec![1, 2, 5, 4],
            vec![3, 4, 7, 6],
            vec![4, 5, 8, 7],
        ];
        let mesh = Mesh::new(grid_vertices(), &quads).unwrap();
        let q = quality(&mesh);
        // Vertex 4, the only interior one, joins four quads.
        assert!(q.irregular_vertices.is_empty());
        // Each unit square splits into two right isosceles triangles.
        assert!((q.min_angle_deg - 45.0).abs() < 1e-9);
        assert!((q.max_aspect_ratio - (2f64.sqrt() + 1.0) / 3f64.sqrt()).abs() < 1e-9);
    }

    #[test]
    fn union_jack_centres_and_the_valence_8_vertex_are_irregular() {
        // Each quad split into four triangles around its centre (vertices 9..12): the centres
        // join four triangles and vertex 4 eight, all five interior vertices are irregular.
        let mut vertices = grid_vertices();
        let quads = [[0, 1, 4, 3], [1, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]];
        let mut faces = Vec::new();
        for q in quads {
            let c = vertices.len() as u32;
            let p = q.map(|i| vertices[i as usize]);
            vertices.push([(p[0][0] + p[2][0]) / 2.0, (p[0][1] + p[2][1]) / 2.0, 0.0]);
            for k in 0..4 {
                faces.push(vec![q[k], q[(k + 1) % 4], c]);
            }
        }
        let mesh = Mesh::new(vertices, &faces).unwrap();
        let mut irregular = quality(&mesh).irregular_vertices;
        irregular.sort();
        assert_eq!(irregular, vec![4, 9, 10, 11, 12]);
        // The same grid's quads split along one diagonal give six triangles at vertex 4.
        let tris: Vec<Vec<u32>> = quads
            .iter()
            .flat_map(|q| [vec![q[0], q[1], q[2]], vec![q[2], q[3], q[0]]])
            .collect();
        let mesh = Mesh::new(grid_vertices(), &tris).unwrap();
        assert!(quality(&mesh).irregular_vertices.is_empty());
    }
}
