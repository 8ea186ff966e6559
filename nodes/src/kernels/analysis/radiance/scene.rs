//! The Radiance scene description (`.rad`) of the scene the fast models trace: the shell's
//! triangles, the floor inside its plan outline, the context meshes and, when asked for, the
//! curtain walls closing the sides.

use std::fmt::Write as _;

use crate::kernels::analysis::scene::Scene;

/// The curtain walls: the vertical faces of the outline's prism from the ground up to
/// `top_z_m`, as the fast models' [`Enclosure`](crate::kernels::analysis::radiation::Enclosure)
/// takes them (a ray that leaves the outline below `top_z_m` passes the glazing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurtainWalls {
    pub top_z_m: f64,
    /// Straight-through transmittance, the same at every angle (as the fast models').
    pub transmittance: f64,
    /// Mirror reflectance of the glass.
    pub reflectance: f64,
}

/// Reflectances (grey, Lambertian: Radiance's `plastic` without specular part) of the scene's
/// surfaces, both sides alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surfaces {
    pub shell: f64,
    pub floor: f64,
    pub context: f64,
    pub walls: Option<CurtainWalls>,
}

/// The `.rad` text of `scene` with `surfaces`.
pub fn scene_rad(scene: &Scene, surfaces: &Surfaces) -> String {
    let mut out = String::with_capacity(scene.triangles.len() * 160 + 1024);
    for (name, r) in [
        ("shell_mat", surfaces.shell),
        ("floor_mat", surfaces.floor),
        ("context_mat", surfaces.context),
    ] {
        let _ = writeln!(out, "void plastic {name}\n0\n0\n5 {r} {r} {r} 0 0\n");
    }
    let v = &scene.vertices;
    for (i, t) in scene.triangles.iter().enumerate() {
        let (mat, name, k) = if i < scene.shell_triangles {
            ("shell_mat", "shell", i)
        } else {
            ("context_mat", "context", i - scene.shell_triangles)
        };
        polygon(
            &mut out,
            mat,
            &format!("{name}_{k}"),
            t.map(|j| v[j as usize]),
        );
    }
    let z = scene.ground_z;
    let floor: Vec<[f64; 3]> = scene.outline.iter().map(|c| [c[0], c[1], z]).collect();
    polygon(&mut out, "floor_mat", "floor", floor);
    if let Some(w) = surfaces.walls {
        // Mirror reflection and straight-through transmission, constant over angle: BRTDfunc
        // with constant expressions and no diffuse parts.
        let (t, r) = (w.transmittance, w.reflectance);
        let _ = writeln!(
            out,
            "void BRTDfunc glazing_mat\n10 {r} {r} {r} {t} {t} {t} 0 0 0 .\n0\n9 0 0 0 0 0 0 0 0 0\n"
        );
        let n = scene.outline.len();
        for i in 0..n {
            let (a, b) = (scene.outline[i], scene.outline[(i + 1) % n]);
            let quad = [
                [a[0], a[1], z],
                [b[0], b[1], z],
                [b[0], b[1], w.top_z_m],
                [a[0], a[1], w.top_z_m],
            ];
            polygon(&mut out, "glazing_mat", &format!("wall_{i}"), quad);
        }
    }
    out
}

pub(super) fn polygon(
    out: &mut String,
    material: &str,
    name: &str,
    corners: impl AsRef<[[f64; 3]]>,
) {
    let corners = corners.as_ref();
    let _ = writeln!(
        out,
        "{material} polygon {name}\n0\n0\n{}",
        3 * corners.len()
    );
    for c in corners {
        let _ = writeln!(out, "  {} {} {}", c[0], c[1], c[2]);
    }
    out.push('\n');
}

/// Sensor lines for `rtrace -I` and `rcontrib -I`: each point moved `offset_m` along its
/// normal (off its own surface, as the fast models' rays start), then the normal.
pub fn sensors(points: &[[f64; 3]], normals: &[[f64; 3]], offset_m: f64) -> String {
    let mut out = String::with_capacity(points.len() * 64);
    for (p, n) in points.iter().zip(normals) {
        let o = [0, 1, 2].map(|k| p[k] + offset_m * n[k]);
        let _ = writeln!(out, "{} {} {} {} {} {}", o[0], o[1], o[2], n[0], n[1], n[2]);
    }
    out
}
