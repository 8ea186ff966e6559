//! Plan outline (footprint) of a shell, in metres, x east, y north.
//!
//! A footprint is a simple polygon stored counter-clockwise. It also remembers its
//! `orientation_deg`: the rotation of its long axis clockwise from north (0 = long axis
//! north-south, 90 = east-west). Its local frame (u = span axis, v = long axis) is the world
//! frame rotated clockwise by that angle: world = (u cos t + v sin t, -u sin t + v cos t).
//! Meshing grids are aligned with this frame.
//!
//! Validation (order matters for which error a degenerate input gets): at least 3 corners,
//! finite coordinates, no repeated corners (distance < 1e-9 x size, size = bounding-box
//! diagonal), no self-intersection between non-adjacent edges, area >= 1e-9 x size^2,
//! no corner within 1e-9 x size of the line through its neighbours (collinear, which also
//! catches spikes that fold back). Clockwise input is reversed to CCW.

use thiserror::Error;

/// Relative tolerance (fraction of the bounding-box diagonal) for geometric degeneracy.
pub const REL_TOL: f64 = 1e-9;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum FootprintError {
    #[error("footprint has {0} corners; a polygon needs at least 3")]
    TooFewCorners(usize),
    #[error("footprint corner {index} has a non-finite coordinate {value:?}")]
    NonFinite { index: usize, value: [f64; 2] },
    #[error("parameter '{name}' = {value} is invalid: {why}")]
    BadParameter {
        name: &'static str,
        value: f64,
        why: &'static str,
    },
    #[error("footprint corners {first} and {second} coincide ({point:?}); remove the duplicate")]
    RepeatedCorner {
        first: usize,
        second: usize,
        point: [f64; 2],
    },
    #[error("footprint corner {index} is collinear with its neighbours; remove it (a straight edge needs no middle corner)")]
    CollinearCorner { index: usize },
    #[error("footprint edges {edge_a} and {edge_b} intersect (edge i runs from corner i to corner i+1); the outline must not cross itself")]
    SelfIntersection { edge_a: usize, edge_b: usize },
    #[error("footprint area {area} m^2 is zero or negligible for its size {size} m; the corners are (nearly) on one line")]
    ZeroArea { area: f64, size: f64 },
    #[error("footprint has {0} corners, more than the supported 100000")]
    TooManyCorners(usize),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Footprint {
    /// Counter-clockwise corners in world coordinates (closed implicitly).
    pub corners: Vec<[f64; 2]>,
    /// Rotation of the long (local v) axis clockwise from north, degrees.
    pub orientation_deg: f64,
}

/// (sin, cos) of an angle in degrees, exact for multiples of 90 so axis-aligned footprints
/// have exactly axis-aligned corners.
pub(crate) fn sin_cos_deg(deg: f64) -> (f64, f64) {
    let r = deg.rem_euclid(360.0);
    if r == 0.0 {
        (0.0, 1.0)
    } else if r == 90.0 {
        (1.0, 0.0)
    } else if r == 180.0 {
        (0.0, -1.0)
    } else if r == 270.0 {
        (-1.0, 0.0)
    } else {
        r.to_radians().sin_cos()
    }
}

impl Footprint {
    /// Rectangle centred at the origin: `span_m` along the local u (short) axis, `length_m`
    /// along the local v (long) axis, rotated clockwise by `orientation_deg`.
    pub fn rectangle(
        span_m: f64,
        length_m: f64,
        orientation_deg: f64,
    ) -> Result<Self, FootprintError> {
        for (name, value) in [("span_m", span_m), ("length_m", length_m)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(FootprintError::BadParameter {
                    name,
                    value,
                    why: "must be a finite length > 0 m",
                });
            }
        }
        let (s, l) = (span_m / 2.0, length_m / 2.0);
        Self::polygon(vec![[-s, -l], [s, -l], [s, l], [-s, l]], orientation_deg)
    }

    /// General polygon given in the local frame (v = long axis), rotated about the origin
    /// clockwise by `orientation_deg`. Clockwise input is reversed.
    pub fn polygon(corners: Vec<[f64; 2]>, orientation_deg: f64) -> Result<Self, FootprintError> {
        if !orientation_deg.is_finite() {
            return Err(FootprintError::BadParameter {
                name: "orientation_deg",
                value: orientation_deg,
                why: "must be a finite angle in degrees",
            });
        }
        if corners.len() < 3 {
            return Err(FootprintError::TooFewCorners(corners.len()));
        }
        if corners.len() > 100_000 {
            return Err(FootprintError::TooManyCorners(corners.len()));
        }
        for (index, c) in corners.iter().enumerate() {
            if !(c[0].is_finite() && c[1].is_finite()) {
                return Err(FootprintError::NonFinite { index, value: *c });
            }
        }
        validate_local(&corners)?;
        let (s, c) = sin_cos_deg(orientation_deg);
        let mut world: Vec<[f64; 2]> = corners
            .iter()
            .map(|p| [p[0] * c + p[1] * s, -p[0] * s + p[1] * c])
            .collect();
        if signed_area(&world) < 0.0 {
            world.reverse();
        }
        Ok(Self {
            corners: world,
            orientation_deg,
        })
    }

    /// Area in m^2 (positive).
    pub fn area(&self) -> f64 {
        signed_area(&self.corners).abs()
    }

    /// Perimeter in m.
    pub fn perimeter(&self) -> f64 {
        let n = self.corners.len();
        (0..n)
            .map(|i| dist(self.corners[i], self.corners[(i + 1) % n]))
            .sum()
    }

    /// Area centroid in m.
    pub fn centroid(&self) -> [f64; 2] {
        let n = self.corners.len();
        let o = self.corners[0];
        let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let p = sub(self.corners[i], o);
            let q = sub(self.corners[(i + 1) % n], o);
            let cr = p[0] * q[1] - q[0] * p[1];
            a += cr;
            cx += (p[0] + q[0]) * cr;
            cy += (p[1] + q[1]) * cr;
        }
        [o[0] + cx / (3.0 * a), o[1] + cy / (3.0 * a)]
    }

    /// Point-in-polygon (even-odd); points on the outline count as inside.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let tol = REL_TOL * self.size();
        if self.distance_to_boundary(p) <= tol {
            return true;
        }
        point_in_polygon(p, &self.corners)
    }

    /// Unit vector of the long (local v) axis in world xy: (sin t, cos t).
    pub fn long_axis_direction(&self) -> [f64; 2] {
        let (s, c) = sin_cos_deg(self.orientation_deg);
        [s, c]
    }

    /// World -> local (u, v).
    pub fn to_local(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = sin_cos_deg(self.orientation_deg);
        [p[0] * c - p[1] * s, p[0] * s + p[1] * c]
    }

    /// Local (u, v) -> world.
    pub fn to_world(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = sin_cos_deg(self.orientation_deg);
        [p[0] * c + p[1] * s, -p[0] * s + p[1] * c]
    }

    /// Bounding-box diagonal in m (the length scale for tolerances).
    pub fn size(&self) -> f64 {
        bbox_diag(&self.corners)
    }

    /// Distance from `p` to the outline, m.
    pub fn distance_to_boundary(&self, p: [f64; 2]) -> f64 {
        let n = self.corners.len();
        (0..n)
            .map(|i| seg_dist(p, self.corners[i], self.corners[(i + 1) % n]).0)
            .fold(f64::INFINITY, f64::min)
    }
}

fn validate_local(c: &[[f64; 2]]) -> Result<(), FootprintError> {
    let n = c.len();
    let size = bbox_diag(c);
    let tol = REL_TOL * size;
    // repeated corners (any pair)
    if size == 0.0 {
        return Err(FootprintError::RepeatedCorner {
            first: 0,
            second: 1,
            point: c[0],
        });
    }
    // sort by x to make the pair search near-linear for large inputs
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| c[a][0].total_cmp(&c[b][0]).then(a.cmp(&b)));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if c[j][0] - c[i][0] > tol {
                break;
            }
            if dist(c[i], c[j]) <= tol {
                return Err(FootprintError::RepeatedCorner {
                    first: i.min(j),
                    second: i.max(j),
                    point: c[i.min(j)],
                });
            }
        }
    }
    // self-intersection of non-adjacent edges
    for a in 0..n {
        for b in a + 2..n {
            if a == 0 && b == n - 1 {
                continue;
            }
            if segments_intersect(c[a], c[(a + 1) % n], c[b], c[(b + 1) % n], tol) {
                return Err(FootprintError::SelfIntersection {
                    edge_a: a,
                    edge_b: b,
                });
            }
        }
    }
    let area = signed_area(c).abs();
    if area < REL_TOL * size * size {
        return Err(FootprintError::ZeroArea { area, size });
    }
    for i in 0..n {
        let p = c[(i + n - 1) % n];
        let q = c[(i + 1) % n];
        if line_dist(c[i], p, q) <= tol {
            return Err(FootprintError::CollinearCorner { index: i });
        }
    }
    Ok(())
}

pub(crate) fn signed_area(c: &[[f64; 2]]) -> f64 {
    let n = c.len();
    if n == 0 {
        return 0.0;
    }
    let o = c[0];
    let mut a = 0.0;
    for i in 0..n {
        let p = sub(c[i], o);
        let q = sub(c[(i + 1) % n], o);
        a += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * a
}

pub(crate) fn bbox_diag(c: &[[f64; 2]]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in c {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2)).sqrt()
}

pub(crate) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

pub(crate) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Even-odd test: whether `p` lies inside the polygon `corners` (either orientation; a point on
/// an edge may fall either way).
pub(crate) fn point_in_polygon(p: [f64; 2], corners: &[[f64; 2]]) -> bool {
    let n = corners.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (corners[i], corners[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from p to segment ab and the closest point.
pub(crate) fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> (f64, [f64; 2]) {
    let d = sub(b, a);
    let l2 = d[0] * d[0] + d[1] * d[1];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * d[0], a[1] + t * d[1]];
    (dist(p, q), q)
}

/// Distance from p to the infinite line through a and b.
fn line_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = sub(b, a);
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if l == 0.0 {
        return dist(p, a);
    }
    ((p[0] - a[0]) * d[1] - (p[1] - a[1]) * d[0]).abs() / l
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Segments ab and cd intersect or come within `tol` of each other.
fn segments_intersect(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2], tol: f64) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    seg_dist(c, a, b).0 <= tol
        || seg_dist(d, a, b).0 <= tol
        || seg_dist(a, c, d).0 <= tol
        || seg_dist(b, c, d).0 <= tol
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_orientation() {
        // orientation 0: long axis north-south, so the 72 m length runs along y.
        let f = Footprint::rectangle(48.0, 72.0, 0.0).unwrap();
        assert_eq!(
            f.corners,
            vec![[-24., -36.], [24., -36.], [24., 36.], [-24., 36.]]
        );
        assert_eq!(f.area(), 48.0 * 72.0);
        assert_eq!(f.perimeter(), 240.0);
        assert_eq!(f.centroid(), [0.0, 0.0]);
        assert_eq!(f.long_axis_direction(), [0.0, 1.0]);
        // orientation 90: long axis east-west.
        let g = Footprint::rectangle(48.0, 72.0, 90.0).unwrap();
        let xs: Vec<f64> = g.corners.iter().map(|c| c[0].abs()).collect();
        assert_eq!(xs, vec![36.0; 4]);
        assert_eq!(g.long_axis_direction(), [1.0, 0.0]);
        // 30 deg clockwise from north: long axis direction (sin 30, cos 30).
        let h = Footprint::rectangle(2.0, 4.0, 30.0).unwrap();
        let d = h.long_axis_direction();
        assert!((d[0] - 0.5).abs() < 1e-15 && (d[1] - 0.75f64.sqrt()).abs() < 1e-15);
        assert!((h.area() - 8.0).abs() < 1e-12);
        // corner (1, 2) local -> world (cos30 + 2 sin30, -sin30 + 2 cos30)
        let w = h.to_world([1.0, 2.0]);
        assert!((w[0] - (0.75f64.sqrt() + 1.0)).abs() < 1e-14);
        assert!((w[1] - (-0.5 + 2.0 * 0.75f64.sqrt())).abs() < 1e-14);
        let back = h.to_local(w);
        assert!((back[0] - 1.0).abs() < 1e-14 && (back[1] - 2.0).abs() < 1e-14);
    }

    #[test]
    fn clockwise_is_reversed_and_contains() {
        let f = Footprint::polygon(vec![[0., 0.], [0., 1.], [1., 1.], [1., 0.]], 0.0).unwrap();
        assert!(signed_area(&f.corners) > 0.0);
        assert!(f.contains([0.5, 0.5]));
        assert!(f.contains([1.0, 0.5]));
        assert!(!f.contains([1.5, 0.5]));
        // L-shape: the notch is outside
        let l = Footprint::polygon(
            vec![[0., 0.], [2., 0.], [2., 1.], [1., 1.], [1., 2.], [0., 2.]],
            0.0,
        )
        .unwrap();
        assert!(!l.contains([1.5, 1.5]));
        assert_eq!(l.area(), 3.0);
        // centroid of the L: (area-weighted) squares at (0.5,0.5),(1.5,0.5),(0.5,1.5) -> (5/6, 5/6)
        let c = l.centroid();
        assert!((c[0] - 5.0 / 6.0).abs() < 1e-15 && (c[1] - 5.0 / 6.0).abs() < 1e-15);
    }

    #[test]
    fn degenerate_footprints() {
        use FootprintError::*;
        assert_eq!(
            Footprint::polygon(vec![[0., 0.], [1., 0.]], 0.0),
            Err(TooFewCorners(2))
        );
        assert!(matches!(
            Footprint::polygon(vec![[0., 0.], [1., f64::NAN], [0., 1.]], 0.0),
            Err(NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            Footprint::polygon(vec![[0., 0.], [1., 0.], [1., 1.], [1., 0.], [0., 1.]], 0.0),
            Err(RepeatedCorner {
                first: 1,
                second: 3,
                ..
            })
        ));
        assert_eq!(
            Footprint::polygon(vec![[0., 0.], [1., 0.], [2., 0.], [2., 1.], [0., 1.]], 0.0),
            Err(CollinearCorner { index: 1 })
        );
        // bow-tie: edge 0 (0,0)-(1,1) crosses edge 2 (1,0)-(0,1)
        assert_eq!(
            Footprint::polygon(vec![[0., 0.], [1., 1.], [1., 0.], [0., 1.]], 0.0),
            Err(SelfIntersection {
                edge_a: 0,
                edge_b: 2
            })
        );
        assert!(matches!(
            Footprint::polygon(vec![[0., 0.], [1., 0.], [0.5, 1e-12]], 0.0),
            Err(ZeroArea { .. })
        ));
        assert!(matches!(
            Footprint::rectangle(0.0, 1.0, 0.0),
            Err(BadParameter { name: "span_m", .. })
        ));
        assert!(matches!(
            Footprint::rectangle(1.0, 1.0, f64::INFINITY),
            Err(BadParameter {
                name: "orientation_deg",
                ..
            })
        ));
        let e = Footprint::polygon(vec![[0., 0.], [1., 1.], [1., 0.], [0., 1.]], 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("edges 0 and 2"), "{e}");
    }
}
