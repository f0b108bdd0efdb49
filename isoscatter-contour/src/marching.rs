//! Marching tetrahedra (paper §6): the initial triangle approximation of `F = iso` over one
//! stencil's tetrahedrization, from the vertex values.
//!
//! # The tie rule
//! A vertex is *inside* when its value is `>= iso` and outside when `< iso`. Every vertex
//! gets exactly one of the two labels, so neighbouring tetrahedra agree on every shared edge
//! and face: a vertex exactly at the isovalue makes neither a crack nor a duplicate. A crossed
//! edge has one inside and one outside end, so its values differ and the crossing parameter
//! `t = (iso - v_a) / (v_b - v_a)` is finite and lies in `[0, 1]` (the rounding of the two
//! subtractions is monotone). A vertex at the isovalue yields crossings at the vertex itself,
//! hence possibly triangles of zero area, which the sampler gives no sample.
//!
//! # Canonical crossings
//! The crossing on edge `{a, b}` is always computed from its lower-indexed end, so the
//! tetrahedra sharing the edge compute bit-identical points: the triangles of one stencil form
//! a closed (watertight) surface inside the stencil's hull.

use isoscatter_core::Point3;

/// One triangle of the initial approximation (unit-cube coordinates), oriented so that
/// `(v1 - v0) × (v2 - v0)` points toward increasing value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct McTriangle {
    /// The vertices: crossings of tetrahedron edges.
    pub vertices: [Point3; 3],
    /// The edge each vertex lies on, as `(lower index, higher index)` into the stencil's
    /// points: shared by every triangle that uses the same crossing.
    pub edges: [(u32, u32); 3],
}

/// The crossing of `F = iso` on the edge `{a, b}` (one end inside, one outside), computed from
/// the lower-indexed end so that it is the same for every tetrahedron sharing the edge.
#[inline]
pub fn crossing(a: u32, b: u32, points: &[Point3], values: &[f64], iso: f64) -> Point3 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let (pl, ph) = (points[lo as usize], points[hi as usize]);
    let (vl, vh) = (values[lo as usize], values[hi as usize]);
    let t = ((iso - vl) / (vh - vl)).clamp(0.0, 1.0);
    pl + (ph - pl) * t
}

/// Appends the triangles of `F = iso` in tetrahedron `tet` (indices into `points` and
/// `values`) to `out`: none, one (one vertex on one side) or two (a quadrilateral, two on each
/// side). Returns how many were appended.
///
/// # Examples
/// ```
/// use isoscatter_contour::internals::march_tet;
/// use isoscatter_core::Point3;
/// let pts = [Point3::origin(), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 1.0, 0.0),
///            Point3::new(0.0, 0.0, 1.0)];
/// let mut out = Vec::new();
/// assert_eq!(march_tet(&[0, 1, 2, 3], &pts, &[1.0, 0.0, 0.0, 0.0], 0.5, &mut out), 1);
/// assert_eq!(march_tet(&[0, 1, 2, 3], &pts, &[1.0, 1.0, 0.0, 0.0], 0.5, &mut out), 2);
/// assert_eq!(march_tet(&[0, 1, 2, 3], &pts, &[1.0, 1.0, 1.0, 0.5], 0.5, &mut out), 0);
/// ```
pub fn march_tet(
    tet: &[u32; 4],
    points: &[Point3],
    values: &[f64],
    iso: f64,
    out: &mut Vec<McTriangle>,
) -> usize {
    let mut inside = [0u32; 4];
    let mut outside = [0u32; 4];
    let (mut ni, mut no) = (0, 0);
    for &v in tet {
        if values[v as usize] >= iso {
            inside[ni] = v;
            ni += 1;
        } else {
            outside[no] = v;
            no += 1;
        }
    }
    let mut emit = |e: [(u32, u32); 3]| {
        let mut vertices = e.map(|(a, b)| crossing(a, b, points, values, iso));
        let mut edges = e.map(|(a, b)| if a < b { (a, b) } else { (b, a) });
        // Orient toward the inside (higher values).
        let centroid = |s: &[u32]| {
            s.iter().fold(Point3::origin().coords, |acc, &i| {
                acc + points[i as usize].coords
            }) / s.len() as f64
        };
        let d = centroid(&inside[..ni]) - centroid(&outside[..no]);
        let n = (vertices[1] - vertices[0]).cross(&(vertices[2] - vertices[0]));
        if n.dot(&d) < 0.0 {
            vertices.swap(1, 2);
            edges.swap(1, 2);
        }
        out.push(McTriangle { vertices, edges });
    };
    match ni {
        1 => {
            let i = inside[0];
            emit([(i, outside[0]), (i, outside[1]), (i, outside[2])]);
            1
        }
        3 => {
            let o = outside[0];
            emit([(inside[0], o), (inside[1], o), (inside[2], o)]);
            1
        }
        2 => {
            // The quadrilateral i0o0, i0o1, i1o1, i1o0 (in cyclic order), split along a diagonal.
            let (i0, i1, o0, o1) = (inside[0], inside[1], outside[0], outside[1]);
            emit([(i0, o0), (i0, o1), (i1, o1)]);
            emit([(i0, o0), (i1, o1), (i1, o0)]);
            2
        }
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_tet() -> [Point3; 4] {
        [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ]
    }

    #[test]
    fn triangles_lie_on_the_linear_isosurface_and_face_uphill() {
        // Linear field v = x + 2y + 3z: marching tets is exact for it.
        let pts = unit_tet();
        let vals: Vec<f64> = pts.iter().map(|p| p.x + 2.0 * p.y + 3.0 * p.z).collect();
        for iso in [0.3, 1.2, 1.7, 2.5] {
            let mut out = Vec::new();
            let n = march_tet(&[0, 1, 2, 3], &pts, &vals, iso, &mut out);
            assert!(n >= 1);
            for t in &out {
                for v in &t.vertices {
                    approx::assert_abs_diff_eq!(v.x + 2.0 * v.y + 3.0 * v.z, iso, epsilon = 1e-12);
                }
                let nrm = (t.vertices[1] - t.vertices[0]).cross(&(t.vertices[2] - t.vertices[0]));
                assert!(nrm.dot(&isoscatter_core::Vector3::new(1.0, 2.0, 3.0)) > 0.0);
            }
        }
    }

    #[test]
    fn shared_edges_give_identical_crossings() {
        let pts = unit_tet();
        let vals = [0.1, 0.9, 0.4, 0.7];
        let a = crossing(0, 1, &pts, &vals, 0.5);
        let b = crossing(1, 0, &pts, &vals, 0.5);
        assert_eq!(a, b);
    }

    #[test]
    fn ties_follow_the_inside_rule() {
        let pts = unit_tet();
        let mut out = Vec::new();
        // Every vertex at the isovalue: all inside, nothing.
        assert_eq!(march_tet(&[0, 1, 2, 3], &pts, &[0.5; 4], 0.5, &mut out), 0);
        // One vertex below: one (possibly degenerate) triangle through the tied vertices.
        assert_eq!(
            march_tet(&[0, 1, 2, 3], &pts, &[0.0, 0.5, 0.5, 0.5], 0.5, &mut out),
            1
        );
        for v in &out[0].vertices {
            assert!(pts[1..].contains(v));
        }
    }
}
