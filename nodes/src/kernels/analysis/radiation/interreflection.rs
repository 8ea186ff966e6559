//! Light the shell's underside reflects onto the work plane.
//!
//! The direct irradiation of a work-plane point ([`irradiation_at`](super::irradiation_at)) is
//! the sky it sees through the curtain walls. Under a wide shell lit from its sides that leaves
//! the core dark, although the floor near the walls is bright and the underside sees it. This
//! adds one reflection off the underside, surfaces taken as Lambertian (radiance = rho E / pi):
//!
//! 1. Floor: `E_f` at the centre of each grid cell on the floor (the sky through the walls, the
//!    shell occluding).
//! 2. Underside: each face's inner side (at its centre) receives `E_u = sum_sky v max(0, n.d) V T`
//!    (the sky through the walls, as the direct part) `+ sum_{d down} L(x) max(0, n.d) omega`,
//!    `x` where the ray meets the ground: inside the outline `L = rho_f E_f(x) / pi` of the
//!    floor cell holding `x`; outside it the ground outside seen through the glazing,
//!    `L = T rho_g GHI / pi` (unshaded, as the ground term of the direct part). A downward ray
//!    that meets the shell first counts nothing.
//! 3. Work plane: `E_r(p) = sum_{d up} rho_u E_u(f) / pi max(0, n.d) omega` over the directions
//!    whose first hit is the underside of a triangle of the shell's face `f`.
//!
//! Per face rather than per triangle, so that the result does not depend on how a quad is
//! split.
//!
//! So the paths counted are sky -> underside -> point and sky -> floor -> underside -> point.
//! Not counted: the underside lighting itself (shell to shell), light the curtain walls reflect,
//! a second floor reflection, the context's reflections: `E_r` is a lower bound of the
//! reflected light. The directions of steps 2 and 3 are the Reinhart MF:2 sky's patches split
//! 2 x 2 (2,320 per hemisphere), mirrored below the horizon, each weighted by its solid angle
//! (their cosine-weighted sum is pi to 0.1 % on a horizontal plane).

use super::{
    grid_cells, sky_plan, sky_rays, sky_seen, Enclosure, GridLayout, RadiationError, RayOptions,
    SightPlan, Sightlines,
};
use serde::{Deserialize, Serialize};

use crate::kernels::climate::sky::{sky_patches, CumulativeSky, SkySubdivision};
use crate::kernels::geometry::bvh::Bvh;
use crate::kernels::monitor::{par_map_polled, Cancelled, Monitor};

/// The reflection that brings light onto the work plane: the surfaces' reflectances and how
/// finely the directions gathering it sample the sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reflection {
    /// Floor, 0..1.
    pub floor: f64,
    /// The shell's underside, 0..1.
    pub underside: f64,
    pub directions: GatherDirections,
}

/// The gather directions per hemisphere: Reinhart patches split 2 x 2. The cost of the
/// reflection is proportional to their number; the accuracy trade is measured in
/// docs/environment.md.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GatherDirections {
    /// MF:1, 592 directions (cells of about 6 degrees): the default, within 0.5 % of
    /// `Standard` in every mean and total on the Heimberg shells (docs/environment.md).
    #[default]
    Coarse,
    /// MF:2, 2,320 directions (cells of about 3 degrees, so a lit floor cell's edge is resolved
    /// to a few per cent of its view factor).
    Standard,
    /// MF:4, 9,232 directions (cells of about 1.5 degrees).
    Fine,
}

impl GatherDirections {
    fn subdivision(self) -> SkySubdivision {
        let mf = match self {
            GatherDirections::Coarse => 1,
            GatherDirections::Standard => 2,
            GatherDirections::Fine => 4,
        };
        SkySubdivision::Reinhart { mf }
    }
}

/// The gather directions over the whole sphere: the cells of `directions` and their mirror
/// images, `(unit direction, solid angle sr)`.
pub fn sphere_directions(directions: GatherDirections) -> Vec<([f64; 3], f64)> {
    let patches = sky_patches(directions.subdivision()).expect("MF 1, 2, 4 are valid");
    let up: Vec<([f64; 3], f64)> = patches.iter().flat_map(|p| p.cells(2)).collect();
    let down = up.iter().map(|&(d, w)| ([d[0], d[1], -d[2]], w));
    up.iter().copied().chain(down).collect()
}

/// The shell under which light is gathered.
pub struct Underside<'a> {
    /// All triangles of the scene (shell first, then context) in `bvh`.
    pub bvh: &'a Bvh,
    /// How many of the BVH's first triangles are the shell's.
    pub shell_triangles: usize,
    /// Sample points on the underside (one per face of the shell, say) and their unit outward
    /// (upper) normals.
    pub centroids: &'a [[f64; 3]],
    pub outward_normals: &'a [[f64; 3]],
    /// Per shell triangle of the BVH, the sample whose irradiation it reflects.
    pub sample_of: &'a [u32],
    /// Plan outline (counter-clockwise) and the ground plane, m.
    pub outline: &'a [[f64; 2]],
    pub ground_z: f64,
    /// The floor cells' size, m (the work plane's grid spacing).
    pub floor_cell_m: f64,
}

/// What the underside reflects.
#[derive(Clone, Debug, PartialEq)]
pub struct Reflected {
    /// Per work-plane point, Wh/m2 over the sky's period.
    pub on_points_wh_m2: Vec<f64>,
    /// Per sample, the irradiation of the inner side, Wh/m2.
    pub underside_wh_m2: Vec<f64>,
    /// Floor cells' irradiation, Wh/m2, and their layout.
    pub floor_wh_m2: Vec<f64>,
}

/// How many rays [`reflected_on_points`] casts for `points` points, `floor_cells` floor cells
/// and `triangles` shell triangles under a sky of `sky_rays` rays.
pub fn ray_count(
    points: usize,
    floor_cells: usize,
    triangles: usize,
    sky_rays: usize,
    directions: GatherDirections,
) -> f64 {
    let gather = sphere_directions(directions).len() as f64 / 2.0;
    (floor_cells + triangles) as f64 * sky_rays as f64 + (triangles + points) as f64 * gather
}

/// Irradiation reflected by the underside onto upward-facing `points` (see the module doc), the
/// sky seen through `sides`, the floor in cells of `shell.floor_cell_m`.
pub fn reflected_on_points(
    shell: &Underside,
    points: &[[f64; 3]],
    sky: &CumulativeSky,
    opts: &RayOptions,
    sides: &Enclosure,
    reflectance: Reflection,
    monitor: &dyn Monitor,
) -> Result<Reflected, RadiationError> {
    for (name, value) in [
        ("floor_reflectance", reflectance.floor),
        ("underside_reflectance", reflectance.underside),
    ] {
        if !(0.0..=1.0).contains(&value) {
            return Err(RadiationError::BadOption {
                name,
                value,
                hint: "use 0..=1",
            });
        }
    }
    let rays = sky_rays(sky, opts.rays_per_patch_axis)?;
    let off = opts.offset_m;
    let up = [0.0, 0.0, 1.0];
    let (layout, cells) = grid_cells(shell.outline, shell.ground_z, shell.floor_cell_m)?;
    let floor_origins: Vec<[f64; 3]> = cells
        .iter()
        .map(|(_, q)| [q[0], q[1], q[2] + off])
        .collect();
    let plan = sky_plan(shell.bvh, &rays, &floor_origins, |_| up, monitor)?;
    let floor_wh_m2 = par_map_polled(
        cells.len(),
        rays.len(),
        monitor,
        || Sightlines::new(shell.bvh, &plan),
        |occluders, i| sky_seen(i, floor_origins[i], up, &rays, Some(occluders), Some(sides)),
    )?;
    let floor = Floor::new(layout, &cells, &floor_wh_m2, reflectance.floor);
    let outside = sky.ground_on([0.0, 0.0, -1.0]) / std::f64::consts::PI;
    let dirs = sphere_directions(reflectance.directions);
    let from_ground = underside_from_ground(
        shell,
        &dirs,
        off,
        |x| floor.radiance(x),
        outside,
        sides,
        monitor,
    )?;
    let inner = |i: usize| shell.outward_normals[i].map(|x| -x);
    let inner_origins: Vec<[f64; 3]> = (0..shell.centroids.len())
        .map(|i| {
            let (c, n) = (shell.centroids[i], inner(i));
            [c[0] + off * n[0], c[1] + off * n[1], c[2] + off * n[2]]
        })
        .collect();
    let plan = sky_plan(shell.bvh, &rays, &inner_origins, inner, monitor)?;
    let underside_wh_m2 = par_map_polled(
        shell.centroids.len(),
        rays.len(),
        monitor,
        || Sightlines::new(shell.bvh, &plan),
        |occluders, i| {
            let o = inner_origins[i];
            sky_seen(i, o, inner(i), &rays, Some(occluders), Some(sides)) + from_ground[i]
        },
    )?;
    Ok(Reflected {
        on_points_wh_m2: gather_from_underside(
            shell,
            &dirs,
            points,
            off,
            &underside_wh_m2,
            reflectance.underside,
            monitor,
        )?,
        underside_wh_m2,
        floor_wh_m2,
    })
}

/// Per sample, the irradiation of the underside from the ground below it: the
/// downward directions that meet the ground before the shell, each bringing the radiance
/// `floor(x)` of the floor at the plan point `x` where it lands, or, off the floor (`None`),
/// `outside` times the curtain walls' transmittance on the way out.
pub fn underside_from_ground(
    shell: &Underside,
    dirs: &[([f64; 3], f64)],
    offset_m: f64,
    floor: impl Fn([f64; 2]) -> Option<f64> + Sync,
    outside: f64,
    sides: &Enclosure,
    monitor: &dyn Monitor,
) -> Result<Vec<f64>, Cancelled> {
    // About half the downward directions leave each sample's inner side.
    let down: Vec<([f64; 3], f64)> = dirs.iter().copied().filter(|(d, _)| d[2] < 0.0).collect();
    let inner = |i: usize| shell.outward_normals[i].map(|x| -x);
    let origins: Vec<[f64; 3]> = (0..shell.centroids.len())
        .map(|i| {
            let (c, n) = (shell.centroids[i], inner(i));
            [
                c[0] + offset_m * n[0],
                c[1] + offset_m * n[1],
                c[2] + offset_m * n[2],
            ]
        })
        .collect();
    // The ray along `d` from origin `i` meets the ground after t, traced if it leaves the inner
    // side and goes down.
    let ground = |i: usize, d: [f64; 3]| (shell.ground_z - origins[i][2]) / d[2];
    let reaching = |j: usize, i: usize| {
        let (d, n) = (down[j].0, inner(i));
        (n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0.0 && ground(i, d) > 0.0).then(|| ground(i, d))
    };
    let dirs: Vec<[f64; 3]> = down.iter().map(|r| r.0).collect();
    let plan = SightPlan::any_hits(shell.bvh, &dirs, &origins, reaching, monitor)?;
    par_map_polled(
        shell.centroids.len(),
        down.len() / 2,
        monitor,
        || Sightlines::new(shell.bvh, &plan),
        |occluders, i| {
            let (o, n) = (origins[i], inner(i));
            let walls = sides.seen_from(o);
            let cos = |d: [f64; 3]| n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
            let ground = |d: [f64; 3]| ground(i, d);
            let mut blocked = occluders.from(i, o, |j| reaching(j, i));
            let mut e = 0.0;
            for (j, &(d, w)) in down.iter().enumerate() {
                let cos = cos(d);
                if cos <= 0.0 {
                    continue;
                }
                let t = ground(d);
                if t <= 0.0 || blocked(j, d) {
                    continue;
                }
                let x = [o[0] + t * d[0], o[1] + t * d[1]];
                let radiance = floor(x).unwrap_or_else(|| outside * walls.factor(d));
                e += radiance * cos * w;
            }
            e
        },
    )
}

/// Irradiation of upward-facing `points` by the underside, each shell triangle's inner side
/// reflecting `reflectance` of its sample's `underside_wh_m2` diffusely.
pub fn gather_from_underside(
    shell: &Underside,
    dirs: &[([f64; 3], f64)],
    points: &[[f64; 3]],
    offset_m: f64,
    underside_wh_m2: &[f64],
    reflectance: f64,
    monitor: &dyn Monitor,
) -> Result<Vec<f64>, Cancelled> {
    let rho = reflectance / std::f64::consts::PI;
    let up: Vec<([f64; 3], f64)> = dirs.iter().copied().filter(|(d, _)| d[2] > 0.0).collect();
    let dirs: Vec<[f64; 3]> = up.iter().map(|r| r.0).collect();
    let origins: Vec<[f64; 3]> = points
        .iter()
        .map(|p| [p[0], p[1], p[2] + offset_m])
        .collect();
    let plan = SightPlan::closest_hits(shell.bvh, &dirs);
    par_map_polled(
        points.len(),
        up.len(),
        monitor,
        || Sightlines::new(shell.bvh, &plan),
        |occluders, i| {
            let o = origins[i];
            let mut closest = occluders.closest_from(o, |_| Some(f64::INFINITY));
            let mut e = 0.0;
            for (j, &(d, w)) in up.iter().enumerate() {
                let Some((_, t)) = closest(j, d) else {
                    continue;
                };
                if t >= shell.shell_triangles {
                    continue;
                }
                let k = shell.sample_of[t] as usize;
                // Only the inner side reflects the light gathered for it.
                let m = shell.outward_normals[k];
                if m[0] * d[0] + m[1] * d[1] + m[2] * d[2] <= 0.0 {
                    continue;
                }
                e += rho * underside_wh_m2[k] * d[2] * w;
            }
            e
        },
    )
}

/// The floor cells' radiance, looked up by plan position.
struct Floor {
    layout: GridLayout,
    /// Per cell of the layout: the radiance of the floor cell, if it is inside the outline.
    radiance: Vec<Option<f64>>,
}

impl Floor {
    fn new(
        layout: GridLayout,
        cells: &[(usize, [f64; 3])],
        wh_m2: &[f64],
        reflectance: f64,
    ) -> Floor {
        let mut radiance = vec![None; layout.n[0] * layout.n[1]];
        for ((k, _), e) in cells.iter().zip(wh_m2) {
            radiance[*k] = Some(reflectance * e / std::f64::consts::PI);
        }
        Floor { layout, radiance }
    }

    fn radiance(&self, x: [f64; 2]) -> Option<f64> {
        self.layout.cell_of(x).and_then(|k| self.radiance[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::monitor::Unmonitored;

    /// View factor from a point to the rectangle `[0, x] x [0, y]` in a parallel plane at
    /// distance `h`, the point facing it above the corner (Howell's catalogue, configuration
    /// B-3: differential area to a parallel rectangle).
    fn corner_view_factor(x: f64, y: f64, h: f64) -> f64 {
        let (a, b) = (x / h, y / h);
        let (sa, sb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
        (a / sa * (b / sa).atan() + b / sb * (a / sb).atan()) / (2.0 * std::f64::consts::PI)
    }

    /// The same to `[x1, x2] x [y1, y2]` in plan relative to the point, by superposing corners.
    fn view_factor(x1: f64, x2: f64, y1: f64, y2: f64, h: f64) -> f64 {
        let g = |x: f64, y: f64| x.signum() * y.signum() * corner_view_factor(x.abs(), y.abs(), h);
        g(x2, y2) - g(x1, y2) - g(x2, y1) + g(x1, y1)
    }

    fn plate(z: f64, half: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        (
            vec![
                [-half, -half, z],
                [half, -half, z],
                [half, half, z],
                [-half, half, z],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn the_gather_directions_integrate_the_cosine_to_pi() {
        // A uniform radiance L on a hemisphere gives pi L on the plane facing it. Reinhart MF:m
        // has 144 m^2 patches and a cap; split 2 x 2 (the cap 8 x 2) that is 576 m^2 + 16
        // directions per hemisphere. Each cell is one midpoint in altitude, a second-order rule:
        // halving the cells (MF:1 -> 2 -> 4) divides the error on the horizontal plane by
        // about 4. On a vertical plane the cells along its horizon lie half behind it (cut off
        // at cos = 0): bounded by 1 % for the coarse cells, 0.5 % for the others.
        let mut horizontal_errors = Vec::new();
        for (directions, count, vertical) in [
            (GatherDirections::Coarse, 592, 1e-2),
            (GatherDirections::Standard, 2320, 5e-3),
            (GatherDirections::Fine, 9232, 5e-3),
        ] {
            let dirs = sphere_directions(directions);
            assert_eq!(dirs.len(), 2 * count, "{directions:?}");
            let error = |n: [f64; 3]| {
                let s: f64 = dirs
                    .iter()
                    .map(|(d, w)| (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]).max(0.0) * w)
                    .sum();
                s / std::f64::consts::PI - 1.0
            };
            let (up, down) = (error([0.0, 0.0, 1.0]), error([0.0, 0.0, -1.0]));
            assert!((up - down).abs() < 1e-12, "{directions:?}: {up} {down}");
            let side = error([1.0, 0.0, 0.0]);
            assert!(side.abs() < vertical, "{directions:?}: {side}");
            horizontal_errors.push(up.abs());
        }
        assert!(horizontal_errors[1] < 1e-3, "{horizontal_errors:?}");
        for w in horizontal_errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!((3.5..4.5).contains(&ratio), "{horizontal_errors:?}");
        }
    }

    #[test]
    fn a_point_under_a_uniformly_lit_ceiling_receives_its_view_factor() {
        // A 10 x 10 m ceiling 5 m above the point, its underside irradiated uniformly with
        // 1000 Wh/m2 and reflecting 0.5: E = 0.5 x 1000 x F, F = 0.5541 (four corner terms of
        // Howell B-3 with a = b = 1; 1 - F = 0.4459, the sky view the radiation tests use).
        let (v, t) = plate(5.0, 5.0);
        let bvh = Bvh::build(&v, &t).unwrap();
        let f = view_factor(-5.0, 5.0, -5.0, 5.0, 5.0);
        assert!((f - 0.5541).abs() < 1e-4, "{f}");
        let shell = Underside {
            bvh: &bvh,
            shell_triangles: 2,
            centroids: &[[0.0; 3]; 2],
            outward_normals: &[[0.0, 0.0, 1.0]; 2],
            sample_of: &[0, 1],
            outline: &[[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]],
            ground_z: 0.0,
            floor_cell_m: 1.0,
        };
        let dirs = sphere_directions(GatherDirections::Standard);
        let e = gather_from_underside(
            &shell,
            &dirs,
            &[[0.0, 0.0, 0.0], [3.0, 1.0, 2.0]],
            1e-3,
            &[1000.0; 2],
            0.5,
            &Unmonitored,
        )
        .unwrap();
        // Right under the centre the plate's edges lie at 45 degrees, through the centres of a
        // row of 3.1 degree gather cells (band 7 of MF:2 split in two), so that whole row counts
        // as hit: the worst case of the cell rule, +0.8 % here; elsewhere 0.5 %.
        assert!((e[0] / (500.0 * f) - 1.0).abs() < 1e-2, "{}", e[0]);
        // Off centre, 3 m under the plate: the rectangle [-8, 2] x [-6, 4] relative to the point.
        let f2 = view_factor(-8.0, 2.0, -6.0, 4.0, 3.0);
        assert!(
            (e[1] / (500.0 * f2) - 1.0).abs() < 5e-3,
            "{} vs {}",
            e[1],
            500.0 * f2
        );
        // Seen from above (the outer side), the plate reflects nothing onto a point.
        let e = gather_from_underside(
            &shell,
            &dirs,
            &[[0.0, 0.0, 6.0]],
            1e-3,
            &[1000.0; 2],
            0.5,
            &Unmonitored,
        )
        .unwrap();
        assert_eq!(e[0], 0.0);
    }

    #[test]
    fn the_underside_receives_the_floors_radiance_times_its_view_factor() {
        // A lit square of the floor [-4, 4] x [-4, 4] of radiance 100 / pi (a floor of
        // exitance 100 Wh/m2), dark elsewhere and no ground outside: the underside of a ceiling
        // 4 m up at the point (x, y) receives 100 F, F to the square as seen from that point.
        let (v, t) = plate(4.0, 10.0);
        let bvh = Bvh::build(&v, &t).unwrap();
        let centroids = [[0.0, 0.0, 4.0], [2.0, -3.0, 4.0]];
        let shell = Underside {
            bvh: &bvh,
            shell_triangles: 2,
            centroids: &centroids,
            outward_normals: &[[0.0, 0.0, 1.0]; 2],
            sample_of: &[0, 1],
            outline: &[[-10.0, -10.0], [10.0, -10.0], [10.0, 10.0], [-10.0, 10.0]],
            ground_z: 0.0,
            floor_cell_m: 1.0,
        };
        let sides = Enclosure {
            footprint: shell.outline.to_vec(),
            side_height_m: 4.0,
            side_transmittance: 0.8,
        };
        let lit = |x: [f64; 2]| {
            (x[0].abs() < 4.0 && x[1].abs() < 4.0).then_some(100.0 / std::f64::consts::PI)
        };
        let dirs = sphere_directions(GatherDirections::Standard);
        let e = underside_from_ground(
            &shell,
            &dirs,
            1e-3,
            |x| Some(lit(x).unwrap_or(0.0)),
            0.0,
            &sides,
            &Unmonitored,
        )
        .unwrap();
        for (c, e) in centroids.iter().zip(&e) {
            let f = view_factor(-4.0 - c[0], 4.0 - c[0], -4.0 - c[1], 4.0 - c[1], 4.0);
            // The directions' cells straddle the square's edges: 2 % with 3 degree cells.
            assert!(
                (e / (100.0 * f) - 1.0).abs() < 0.02,
                "{c:?}: {e} vs {}",
                100.0 * f
            );
        }
        // Off the floor everywhere: the ground outside, through the walls where the ray leaves
        // below the shell's edge (here every downward ray leaves through them or meets the
        // floor inside): a uniform outside radiance L with no floor gives tau pi L F_outside.
        let dirs = sphere_directions(GatherDirections::Standard);
        let e = underside_from_ground(&shell, &dirs, 1e-3, |_| None, 1.0, &sides, &Unmonitored)
            .unwrap();
        assert!(
            (e[0] / (0.8 * std::f64::consts::PI) - 1.0).abs() < 3e-3,
            "{}",
            e[0]
        );
    }
}
