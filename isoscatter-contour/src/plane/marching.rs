//! Marching triangles: the initial segment approximation of `F = iso` over one stencil's
//! triangulation, from the vertex values.
//!
//! # The tie rule
//! As in 3D ([`crate::marching`]): a vertex is *inside* when its value is `>= iso`, outside
//! when `< iso`. Neighbouring triangles agree on every shared edge, so the segments of one
//! stencil form chains without cracks or duplicates; a crossed edge has values that differ,
//! so the crossing parameter is finite and lies in `[0, 1]`.
//!
//! # Orientation and canonical crossings
//! Every segment runs with the higher values on its **left** (its direction is the gradient
//! turned clockwise by 90°). The rule is combinatorial, not geometric: walking a triangle
//! counterclockwise, the segment starts at the crossing of the edge that goes from inside to
//! outside and ends at the crossing of the edge that goes from outside to inside. Two
//! triangles sharing an edge traverse it in opposite directions, so a crossing is the end of
//! one segment and the start of the next: the segments chain head to tail, and the chains
//! (and the polylines made of them) are oriented, even through zero-length segments at tied
//! vertices. A crossing is computed from its edge's lower-indexed end, so both triangles
//! compute the same bits.

use isoscatter_core::plane::Point2;
use robust::Coord;

/// One segment of the initial approximation (unit-square coordinates), higher values on
/// its left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Start and end: crossings of triangle edges.
    pub ends: [Point2; 2],
    /// The edge each end lies on, `(lower index, higher index)` into the stencil's points:
    /// the end of one segment is the start of the next on the same edge.
    pub edges: [(u32, u32); 2],
}

/// The crossing of `F = iso` on the edge `{a, b}` (one end inside, one outside), computed from
/// the lower-indexed end.
#[inline]
pub fn crossing(a: u32, b: u32, points: &[Point2], values: &[f64], iso: f64) -> Point2 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let (pl, ph) = (points[lo as usize], points[hi as usize]);
    let (vl, vh) = (values[lo as usize], values[hi as usize]);
    let t = ((iso - vl) / (vh - vl)).clamp(0.0, 1.0);
    pl + (ph - pl) * t
}

#[inline]
fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Appends the segment of `F = iso` in triangle `tri` (indices into `points` and `values`,
/// either orientation) to `out`, if it is crossed. Returns whether a segment was appended.
/// A triangle of zero area (exactly) gets none.
///
/// # Examples
/// ```
/// use isoscatter_contour::internals::plane::march_triangle;
/// use isoscatter_core::plane::Point2;
/// let pts = [Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, 1.0)];
/// let mut out = Vec::new();
/// // v = x at iso 0.5: the segment x = 0.5, running downward (higher values on its left).
/// assert!(march_triangle(&[0, 1, 2], &pts, &[0.0, 1.0, 0.0], 0.5, &mut out));
/// assert_eq!(out[0].ends, [Point2::new(0.5, 0.5), Point2::new(0.5, 0.0)]);
/// assert!(!march_triangle(&[0, 1, 2], &pts, &[1.0, 1.0, 0.5], 0.5, &mut out));
/// ```
pub fn march_triangle(
    tri: &[u32; 3],
    points: &[Point2],
    values: &[f64],
    iso: f64,
    out: &mut Vec<Segment>,
) -> bool {
    let inside = tri.map(|v| values[v as usize] >= iso);
    if inside[0] == inside[1] && inside[1] == inside[2] {
        return false;
    }
    let c = |v: u32| {
        let p = points[v as usize];
        Coord { x: p.x, y: p.y }
    };
    let o = robust::orient2d(c(tri[0]), c(tri[1]), c(tri[2]));
    if o == 0.0 {
        return false;
    }
    let t = if o > 0.0 {
        *tri
    } else {
        [tri[0], tri[2], tri[1]]
    };
    let ins = if o > 0.0 {
        inside
    } else {
        [inside[0], inside[2], inside[1]]
    };
    let (mut from, mut to) = (None, None);
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let (ia, ib) = (ins[k], ins[(k + 1) % 3]);
        if ia && !ib {
            from = Some((a, b));
        } else if !ia && ib {
            to = Some((a, b));
        }
    }
    let (Some((a0, b0)), Some((a1, b1))) = (from, to) else {
        return false;
    };
    out.push(Segment {
        ends: [
            crossing(a0, b0, points, values, iso),
            crossing(a1, b1, points, values, iso),
        ],
        edges: [key(a0, b0), key(a1, b1)],
    });
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::plane::Vector2;

    #[test]
    fn segments_lie_on_the_linear_isoline_with_higher_values_on_the_left() {
        let pts = [
            Point2::new(0.1, 0.2),
            Point2::new(0.9, 0.3),
            Point2::new(0.4, 0.8),
        ];
        let g = Vector2::new(1.0, 2.0);
        let vals: Vec<f64> = pts.iter().map(|p| p.coords.dot(&g)).collect();
        for tri in [[0, 1, 2], [0, 2, 1], [2, 1, 0]] {
            for iso in [0.6, 0.9, 1.2, 1.7] {
                let mut out = Vec::new();
                assert!(march_triangle(&tri, &pts, &vals, iso, &mut out));
                let s = out[0];
                for e in s.ends {
                    approx::assert_abs_diff_eq!(e.coords.dot(&g), iso, epsilon = 1e-12);
                }
                let d = s.ends[1] - s.ends[0];
                // left of d is (-d.y, d.x)
                assert!(Vector2::new(-d.y, d.x).dot(&g) > 0.0);
            }
        }
    }

    #[test]
    fn neighbouring_triangles_chain_head_to_tail() {
        // A square split in two; v = x + y, iso crosses the diagonal.
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
        ];
        let vals: Vec<f64> = pts.iter().map(|p| p.x + 0.5 * p.y).collect();
        let mut out = Vec::new();
        assert!(march_triangle(&[0, 1, 2], &pts, &vals, 0.7, &mut out));
        assert!(march_triangle(&[0, 2, 3], &pts, &vals, 0.7, &mut out));
        let (a, b) = (out[0], out[1]);
        let shared = (0, 2);
        assert!(
            (a.edges[1] == shared && b.edges[0] == shared && a.ends[1] == b.ends[0])
                || (b.edges[1] == shared && a.edges[0] == shared && b.ends[1] == a.ends[0])
        );
    }

    #[test]
    fn ties_follow_the_inside_rule() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(0.0, 1.0),
        ];
        let mut out = Vec::new();
        assert!(!march_triangle(&[0, 1, 2], &pts, &[0.5; 3], 0.5, &mut out));
        // One vertex below, two tied: a segment between the tied vertices.
        assert!(march_triangle(
            &[0, 1, 2],
            &pts,
            &[0.0, 0.5, 0.5],
            0.5,
            &mut out
        ));
        for e in out[0].ends {
            assert!(e == pts[1] || e == pts[2]);
        }
        // Collinear points: no segment.
        let flat = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(2.0, 2.0),
        ];
        assert!(!march_triangle(
            &[0, 1, 2],
            &flat,
            &[0.0, 1.0, 0.0],
            0.5,
            &mut out
        ));
    }
}
