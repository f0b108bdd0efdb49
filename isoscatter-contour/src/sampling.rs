//! Point sampling of the initial triangles: a global lattice, rasterized.
//!
//! # The scheme
//! Each triangle is projected along the axis `k` where its normal is largest (the plane in
//! which it has the largest area), and receives one sample at every point of the global 2D
//! lattice `((i + ½) h, (j + ½) h)` of that plane which its projection contains; the sample
//! is the point of the triangle above that lattice point. The lattice is the same for every
//! triangle of every stencil (unit-cube coordinates), so the result depends on no order.
//!
//! * **Density**: one sample per `h²` of projected area, so per surface area between
//!   `1/h²` (a triangle facing the axis) and `1/(√3 h²)` (a triangle at equal angles to all
//!   three axes): uniform within a factor √3. Tiny triangles get zero or one sample, exactly
//!   in proportion to their projected area, never a cluster.
//! * **Shared edges, no gaps and no duplicates**: the point-in-triangle test uses exact
//!   predicates (`robust::orient2d`) and the top-left rule for lattice points exactly on an
//!   edge, so two triangles that share an edge and project along the same axis split the
//!   lattice points between them exactly: each point goes to exactly one of them. (Where the
//!   projection axis changes from one triangle to the next, the sampling pattern changes too,
//!   with gaps and near pairs no larger than the lattice spacing.)
//! * **Splat radius**: a surface point lies within `h/√2` (half the lattice cell's diagonal)
//!   of a lattice point in the projection plane, that is within `h / (√2 cos θ)` on the
//!   triangle, `θ` the angle between the triangle's normal and the axis: that is the radius
//!   given to the sample, `0.71 h` to `1.22 h`, so that the splats cover the surface.
//!
//! # Ownership
//! Only samples inside the stencil's owned box are kept, by the half-open rule of
//! [`OwnedBox`]: the owned boxes tile the covered box T, so every point of space is sampled
//! by exactly one stencil. The rule is the mesh crate's (`StencilView::owns`: `lo <= x < hi`,
//! `x == hi` only on the far face of T); here the closed faces are found from the union of
//! the owned boxes, which is T.
//!
//! One measure-zero case escapes: a piece of surface lying exactly *on* a shared face of two
//! owned boxes, made of triangles whose vertices all sit exactly at the isovalue (a field that
//! is exactly `iso` on a plane through cell centres). The triangles belong to the stencil on
//! the low side of the face (the tie rule puts the tied vertices inside), but the face is
//! owned by the stencil on the high side, which has no triangle there. Moving the plane off
//! the face, by any amount, restores the cover.

use isoscatter_core::{Aabb, Point3};
use robust::Coord;

/// A stencil's owned box with the half-open rule: `min <= p < max` on each axis, the upper
/// face closed (`p <= max`) where it lies on the upper face of the covered box T, so that the
/// owned boxes of a plan partition T exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnedBox {
    /// The box.
    pub aabb: Aabb,
    /// Per axis, whether the upper face is closed.
    pub closed_max: [bool; 3],
}

impl OwnedBox {
    /// The owned box `owned` of a plan whose boxes tile `covered`.
    pub fn new(owned: Aabb, covered: &Aabb) -> Self {
        Self {
            aabb: owned,
            closed_max: [0, 1, 2].map(|a| owned.max[a] >= covered.max[a]),
        }
    }

    /// Whether `p` belongs to this box by the half-open rule.
    #[inline]
    pub fn contains(&self, p: &Point3) -> bool {
        (0..3).all(|a| {
            self.aabb.min[a] <= p[a]
                && (p[a] < self.aabb.max[a] || (self.closed_max[a] && p[a] <= self.aabb.max[a]))
        })
    }
}

/// A sample on a triangle: its position and splat radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The point on the triangle, unit-cube coordinates.
    pub position: Point3,
    /// The splat radius (see the module docs).
    pub radius: f64,
}

#[inline]
fn top_left(dx: f64, dy: f64) -> bool {
    // For a counterclockwise triangle, an edge with direction d owns the lattice points on it
    // when d points "down" or exactly "left"; the opposite direction then never does.
    dy < 0.0 || (dy == 0.0 && dx < 0.0)
}

/// Calls `emit` for each lattice sample of triangle `tri` (spacing `h`) inside `owned`.
/// Returns the number of samples emitted. A degenerate triangle (zero area) gets none.
///
/// # Examples
/// ```
/// use isoscatter_contour::internals::{sample_triangle, OwnedBox};
/// use isoscatter_core::{Aabb, Point3};
/// // A unit right triangle in the plane z = 0.3, lattice spacing 0.1: area 0.5 gives about
/// // 0.5 / 0.01 = 50 samples (exactly the lattice points under it).
/// let tri = [Point3::new(0.0, 0.0, 0.3), Point3::new(1.0, 0.0, 0.3), Point3::new(0.0, 1.0, 0.3)];
/// let all = Aabb::new(Point3::new(-1.0, -1.0, -1.0), Point3::new(2.0, 2.0, 2.0));
/// let n = sample_triangle(&tri, 0.1, &OwnedBox::new(all, &all), |_| {});
/// assert_eq!(n, 45); // (i + ½)/10 + (j + ½)/10 < 1: i + j <= 8
/// ```
pub fn sample_triangle(
    tri: &[Point3; 3],
    h: f64,
    owned: &OwnedBox,
    mut emit: impl FnMut(Sample),
) -> usize {
    let [a, mut b, mut c] = *tri;
    let n = (b - a).cross(&(c - a));
    let k = n.iamax();
    if n[k] == 0.0 || !n[k].is_finite() {
        return 0;
    }
    let (u, v) = ((k + 1) % 3, (k + 2) % 3);
    let mut nk = n[k];
    if nk < 0.0 {
        std::mem::swap(&mut b, &mut c);
        nk = -nk;
    }
    let n = (b - a).cross(&(c - a));
    let radius = h * std::f64::consts::FRAC_1_SQRT_2 * n.norm() / nk;
    let p2 = |p: &Point3| Coord { x: p[u], y: p[v] };
    let tri2 = [p2(&a), p2(&b), p2(&c)];
    let ob = &owned.aabb;
    let lo_u = tri2
        .iter()
        .map(|p| p.x)
        .fold(f64::INFINITY, f64::min)
        .max(ob.min[u]);
    let hi_u = tri2
        .iter()
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max)
        .min(ob.max[u]);
    let lo_v = tri2
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min)
        .max(ob.min[v]);
    let hi_v = tri2
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max)
        .min(ob.max[v]);
    if lo_u > hi_u || lo_v > hi_v {
        return 0;
    }
    // One index of slack on each side: the divisions round; the exact tests below decide.
    let (i0, i1) = (
        (lo_u / h - 0.5).floor() as i64,
        (hi_u / h - 0.5).ceil() as i64,
    );
    let (j0, j1) = (
        (lo_v / h - 0.5).floor() as i64,
        (hi_v / h - 0.5).ceil() as i64,
    );
    let edges = [(tri2[0], tri2[1]), (tri2[1], tri2[2]), (tri2[2], tri2[0])];
    let owns = edges.map(|(x, y)| top_left(y.x - x.x, y.y - x.y));
    let mut count = 0;
    for j in j0..=j1 {
        let pv = (j as f64 + 0.5) * h;
        for i in i0..=i1 {
            let pu = (i as f64 + 0.5) * h;
            let p = Coord { x: pu, y: pv };
            let inside = edges.iter().zip(owns).all(|(&(x, y), own)| {
                let o = robust::orient2d(x, y, p);
                o > 0.0 || (o == 0.0 && own)
            });
            if !inside {
                continue;
            }
            let mut q = Point3::origin();
            q[u] = pu;
            q[v] = pv;
            q[k] = a[k] - (n[u] * (pu - a[u]) + n[v] * (pv - a[v])) / n[k];
            if owned.contains(&q) {
                count += 1;
                emit(Sample {
                    position: q,
                    radius,
                });
            }
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn everything() -> OwnedBox {
        let b = Aabb::new(
            Point3::new(-10.0, -10.0, -10.0),
            Point3::new(10.0, 10.0, 10.0),
        );
        OwnedBox::new(b, &b)
    }

    fn collect(tri: &[Point3; 3], h: f64, owned: &OwnedBox) -> Vec<Point3> {
        let mut v = Vec::new();
        sample_triangle(tri, h, owned, |s| v.push(s.position));
        v
    }

    #[test]
    fn a_square_split_in_two_gets_each_lattice_point_once() {
        // The square [0, 1]² at z = 0.2 with lattice spacing 0.25: the lattice points
        // (i + ½)/4 lie on the diagonal x = y for i = j: the tie rule gives them to one side.
        let (p00, p10, p01, p11) = (
            Point3::new(0.0, 0.0, 0.2),
            Point3::new(1.0, 0.0, 0.2),
            Point3::new(0.0, 1.0, 0.2),
            Point3::new(1.0, 1.0, 0.2),
        );
        let h = 0.25;
        let a = collect(&[p00, p10, p11], h, &everything());
        let b = collect(&[p00, p11, p01], h, &everything());
        assert_eq!(a.len() + b.len(), 16);
        for p in &a {
            assert!(!b.contains(p));
        }
        // Opposite orientation (a flipped triangle) samples the same points.
        let a2 = collect(&[p00, p11, p10], h, &everything());
        assert_eq!(a, a2);
    }

    #[test]
    fn samples_lie_on_the_triangle_and_in_the_owned_box() {
        let tri = [
            Point3::new(0.1, 0.2, 0.3),
            Point3::new(0.9, 0.35, 0.5),
            Point3::new(0.4, 0.8, 0.9),
        ];
        let ob = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(0.5, 0.5, 0.5));
        let cov = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0));
        let owned = OwnedBox::new(ob, &cov);
        let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0])).normalize();
        let pts = collect(&tri, 0.02, &owned);
        assert!(!pts.is_empty());
        for p in pts {
            assert!((p - tri[0]).dot(&n).abs() < 1e-12);
            assert!(owned.contains(&p));
        }
    }

    #[test]
    fn half_open_boxes_partition_space() {
        let cov = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 1.0));
        let left = OwnedBox::new(Aabb::new(cov.min, Point3::new(0.5, 1.0, 1.0)), &cov);
        let right = OwnedBox::new(Aabb::new(Point3::new(0.5, 0.0, 0.0), cov.max), &cov);
        for p in [
            Point3::new(0.5, 0.5, 0.5),
            Point3::new(1.0, 1.0, 1.0),
            Point3::new(0.0, 0.0, 0.0),
        ] {
            assert!(left.contains(&p) ^ right.contains(&p), "{p:?}");
        }
    }

    proptest! {
        /// A fan of triangles around a vertex, all facing +z, partitions the lattice points of
        /// the polygon: each is sampled exactly once (no gaps, no duplicates on shared edges).
        #[test]
        fn fans_partition_the_lattice(
            cx in 0.3f64..0.7, cy in 0.3f64..0.7,
            radii in proptest::collection::vec(0.2f64..0.45, 5..9),
            h in 0.01f64..0.05,
            snap in proptest::bool::ANY,
        ) {
            let m = radii.len();
            let mut ring: Vec<Point3> = (0..m).map(|i| {
                let t = i as f64 / m as f64 * std::f64::consts::TAU;
                Point3::new(cx + radii[i] * t.cos(), cy + radii[i] * t.sin(), 0.1 * t.sin())
            }).collect();
            let mut centre = Point3::new(cx, cy, 0.05);
            if snap {
                // Put vertices on lattice points and lattice lines to exercise the ties.
                let s = |x: f64| ((x / h - 0.5).round() + 0.5) * h;
                centre.x = s(centre.x);
                centre.y = s(centre.y);
                for p in ring.iter_mut().step_by(2) { p.x = s(p.x); }
            }
            let mut all = Vec::new();
            for i in 0..m {
                let tri = [centre, ring[i], ring[(i + 1) % m]];
                sample_triangle(&tri, h, &everything(), |s| all.push((s.position.x, s.position.y)));
            }
            let n = all.len();
            all.sort_by(|a, b| a.partial_cmp(b).unwrap());
            all.dedup();
            prop_assert_eq!(all.len(), n, "a lattice point was sampled twice");
            // Every lattice point inside the polygon (away from its boundary) is sampled.
            let inside_poly = |x: f64, y: f64| (0..m).all(|i| {
                let (a, b) = (ring[i], ring[(i + 1) % m]);
                (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x) > 1e-9
            });
            for i in 0..(1.0 / h) as i64 {
                for j in 0..(1.0 / h) as i64 {
                    let (x, y) = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
                    if inside_poly(x, y) {
                        prop_assert!(all.binary_search_by(|q| q.partial_cmp(&(x, y)).unwrap()).is_ok(),
                            "lattice point {} {} not sampled", x, y);
                    }
                }
            }
        }
    }
}
