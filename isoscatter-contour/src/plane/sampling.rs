//! Samples along the isoline segments: a global lattice of lines, and ownership by the
//! stencil's owned box.
//!
//! # The scheme
//! A segment is projected onto the axis `k` along which it is longest and receives one
//! sample where it crosses each lattice line `x_k = (i + ½) h` of that axis (the same lines
//! for every segment of every stencil, unit-square coordinates). A segment takes the lines
//! from its start included to its end excluded, so along a chain of segments that keep their
//! axis every line is crossed once: no duplicates at shared vertices, no gaps.
//!
//! * **Density**: one sample per `h` of projected length, so per arc length between `1/h`
//!   (a segment along the axis) and `1/(√2 h)` (at 45°): uniform within a factor √2; along
//!   an isoline consecutive samples are at most `√2 h` apart (where the axis changes, up to
//!   about `2h`).
//!
//! # Ownership
//! Only samples inside the stencil's owned box are kept, by the half-open rule of
//! [`OwnedBox2`] (the 2D twin of [`crate::sampling::OwnedBox`]): `min <= p < max` per axis,
//! the upper side closed on the upper side of the covered box T. The owned boxes tile T, so
//! every point of the plane is sampled by exactly one stencil.

use isoscatter_core::plane::{Aabb2, Point2};

/// A stencil's owned box with the half-open rule (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnedBox2 {
    /// The box.
    pub aabb: Aabb2,
    /// Per axis, whether the upper side is closed (it lies on the upper side of T).
    pub closed_max: [bool; 2],
}

impl OwnedBox2 {
    /// The owned box `owned` of a plan whose boxes tile `covered`.
    pub fn new(owned: Aabb2, covered: &Aabb2) -> Self {
        Self {
            aabb: owned,
            closed_max: [0, 1].map(|a| owned.max[a] >= covered.max[a]),
        }
    }

    /// Whether `p` belongs to this box by the half-open rule.
    #[inline]
    pub fn contains(&self, p: &Point2) -> bool {
        (0..2).all(|a| {
            self.aabb.min[a] <= p[a]
                && (p[a] < self.aabb.max[a] || (self.closed_max[a] && p[a] <= self.aabb.max[a]))
        })
    }
}

/// The parameter interval `[t0, t1] ⊂ [0, 1]` of the segment `a → b` inside the closed box
/// `b` (Liang–Barsky), or `None` when they do not meet. `t0 == 0` exactly when `a` lies in
/// the closed box and `t1 == 1` exactly when `b` does, so consecutive segments of a chain
/// agree on whether their shared vertex is inside.
pub fn clip(a: &Point2, b: &Point2, bx: &Aabb2) -> Option<(f64, f64)> {
    let a_in = bx.contains(a);
    let b_in = bx.contains(b);
    if a_in && b_in {
        return Some((0.0, 1.0));
    }
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..2 {
        if d[k] == 0.0 {
            if a[k] < bx.min[k] || a[k] > bx.max[k] {
                return None;
            }
            continue;
        }
        let (u, v) = ((bx.min[k] - a[k]) / d[k], (bx.max[k] - a[k]) / d[k]);
        let (lo, hi) = if u < v { (u, v) } else { (v, u) };
        t0 = t0.max(lo);
        t1 = t1.min(hi);
    }
    if a_in {
        t0 = 0.0;
    } else if t0 == 0.0 {
        t0 = f64::MIN_POSITIVE;
    }
    if b_in {
        t1 = 1.0;
    } else if t1 == 1.0 {
        t1 = 1.0 - f64::EPSILON;
    }
    if t0 > t1 {
        return None;
    }
    Some((t0, t1))
}

/// Calls `emit` with each lattice sample of the segment `a → b` (spacing `h`, start
/// included, end excluded, in order from `a`) that `owned` contains. Returns the count.
///
/// # Examples
/// ```
/// use isoscatter_contour::internals::plane::{sample_segment, OwnedBox2};
/// use isoscatter_core::plane::{Aabb2, Point2};
/// let all = Aabb2::new(Point2::new(-1.0, -1.0), Point2::new(2.0, 2.0));
/// let mut xs = Vec::new();
/// let n = sample_segment(&Point2::new(0.0, 0.0), &Point2::new(1.0, 0.3), 0.25,
///                        &OwnedBox2::new(all, &all), |p| xs.push(p.x));
/// assert_eq!(n, 4);
/// assert_eq!(xs, [0.125, 0.375, 0.625, 0.875]);
/// ```
pub fn sample_segment(
    a: &Point2,
    b: &Point2,
    h: f64,
    owned: &OwnedBox2,
    mut emit: impl FnMut(Point2),
) -> usize {
    let d = b - a;
    let k = d.iamax();
    if d[k] == 0.0 || !d[k].is_finite() {
        return 0;
    }
    let j = 1 - k;
    let ob = &owned.aabb;
    // The lattice lines of axis k within the segment's extent and the owned box's.
    let (lo, hi) = (a[k].min(b[k]).max(ob.min[k]), a[k].max(b[k]).min(ob.max[k]));
    if lo > hi {
        return 0;
    }
    // One index of slack on each side: the divisions round; the exact tests below decide.
    let (i0, i1) = ((lo / h - 0.5).floor() as i64, (hi / h - 0.5).ceil() as i64);
    let mut count = 0;
    let mut one = |i: i64| {
        let s = (i as f64 + 0.5) * h;
        let taken = if d[k] > 0.0 {
            a[k] <= s && s < b[k]
        } else {
            b[k] < s && s <= a[k]
        };
        if !taken {
            return;
        }
        let mut q = Point2::origin();
        q[k] = s;
        q[j] = a[j] + d[j] * ((s - a[k]) / d[k]);
        if owned.contains(&q) {
            count += 1;
            emit(q);
        }
    };
    if d[k] > 0.0 {
        for i in i0..=i1 {
            one(i);
        }
    } else {
        for i in (i0..=i1).rev() {
            one(i);
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn everything() -> OwnedBox2 {
        let b = Aabb2::new(Point2::new(-10.0, -10.0), Point2::new(10.0, 10.0));
        OwnedBox2::new(b, &b)
    }

    #[test]
    fn half_open_boxes_partition_the_plane() {
        let cov = Aabb2::new(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0));
        let boxes = [
            OwnedBox2::new(Aabb2::new(cov.min, Point2::new(0.5, 0.5)), &cov),
            OwnedBox2::new(
                Aabb2::new(Point2::new(0.5, 0.0), Point2::new(1.0, 0.5)),
                &cov,
            ),
            OwnedBox2::new(
                Aabb2::new(Point2::new(0.0, 0.5), Point2::new(0.5, 1.0)),
                &cov,
            ),
            OwnedBox2::new(Aabb2::new(Point2::new(0.5, 0.5), cov.max), &cov),
        ];
        for p in [
            Point2::new(0.5, 0.5),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 0.0),
            Point2::new(0.5, 1.0),
            Point2::new(1.0, 0.2),
            Point2::new(0.3, 0.5),
        ] {
            assert_eq!(boxes.iter().filter(|b| b.contains(&p)).count(), 1, "{p:?}");
        }
    }

    #[test]
    fn clip_agrees_with_containment_of_the_ends() {
        let bx = Aabb2::new(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0));
        let (a, b) = (Point2::new(-0.5, 0.5), Point2::new(0.5, 0.5));
        assert_eq!(clip(&a, &b, &bx), Some((0.5, 1.0)));
        assert_eq!(clip(&b, &a, &bx), Some((0.0, 0.5)));
        let (t0, t1) = clip(&Point2::new(-0.5, 0.5), &Point2::new(1.5, 0.5), &bx).unwrap();
        assert!((t0 - 0.25).abs() < 1e-15 && (t1 - 0.75).abs() < 1e-15);
        assert_eq!(
            clip(&Point2::new(-0.5, 2.0), &Point2::new(2.0, 1.5), &bx),
            None
        );
    }

    proptest! {
        /// A polyline whose segments all run along +x takes each lattice line exactly once
        /// between its first and last vertex.
        #[test]
        fn chains_take_every_lattice_line_once(
            steps in proptest::collection::vec((0.001f64..0.2, -0.1f64..0.1), 1..20),
            h in 0.01f64..0.1,
            x0 in 0.0f64..0.3,
        ) {
            let mut pts = vec![Point2::new(x0, 0.5)];
            for (dx, dy) in &steps {
                let p = *pts.last().unwrap();
                let dy = dy.clamp(-0.99 * dx, 0.99 * dx); // keep x the longest axis
                pts.push(Point2::new(p.x + dx, p.y + dy));
            }
            let mut xs = Vec::new();
            for w in pts.windows(2) {
                sample_segment(&w[0], &w[1], h, &everything(), |q| xs.push(q.x));
            }
            let (first, last) = (pts[0].x, pts.last().unwrap().x);
            let expected: Vec<f64> = (0..1000).map(|i| (i as f64 + 0.5) * h)
                .filter(|&s| first <= s && s < last).collect();
            prop_assert_eq!(xs, expected);
        }
    }
}
