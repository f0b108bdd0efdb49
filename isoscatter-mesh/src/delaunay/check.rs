//! The invariant checker behind [`Delaunay3::sanity_check`].

use super::predicates::{coordinate_in_range, insphere, orient};
use super::{Delaunay3, DEAD, INF};
use isoscatter_core::Point3;

/// Above this many (finite tets × vertices) only the local Delaunay test is run.
const GLOBAL_LIMIT: usize = 20_000_000;

fn norm(p: &Point3) -> [f64; 3] {
    [p.x + 0.0, p.y + 0.0, p.z + 0.0]
}

/// The sign of the orientation the tetrahedron `v` induces on its face opposite slot `i`
/// (boundary operator), relative to the face's sorted vertex order.
fn face_sign(v: &[u32; 4], i: usize) -> (i32, [u32; 3]) {
    let f = [v[(i + 1) % 4], v[(i + 2) % 4], v[(i + 3) % 4]];
    // (i+1, i+2, i+3) mod 4 is the increasing order rotated: even for odd i, odd for even i.
    let mut sign = if i.is_multiple_of(2) { 1 } else { -1 };
    let mut rot = 0;
    // Count slots whose cyclic order differs from increasing order.
    let slots = [(i + 1) % 4, (i + 2) % 4, (i + 3) % 4];
    for a in 0..3 {
        for b in a + 1..3 {
            if slots[a] > slots[b] {
                rot += 1;
            }
        }
    }
    if rot % 2 == 1 {
        sign = -sign;
    }
    let mut inv = 0;
    for a in 0..3 {
        for b in a + 1..3 {
            if f[a] > f[b] {
                inv += 1;
            }
        }
    }
    if inv % 2 == 1 {
        sign = -sign;
    }
    let mut sorted = f;
    sorted.sort_unstable();
    (sign, sorted)
}

/// Six times the signed volume in floating point, and a bound on its rounding error.
fn volume6(w: &[[f64; 3]; 4]) -> (f64, f64) {
    let s = |p: [f64; 3], q: [f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    let (u, v, x) = (s(w[1], w[0]), s(w[2], w[0]), s(w[3], w[0]));
    let det = u[0] * (v[1] * x[2] - v[2] * x[1]) - u[1] * (v[0] * x[2] - v[2] * x[0])
        + u[2] * (v[0] * x[1] - v[1] * x[0]);
    let n1 = |a: [f64; 3]| a[0].abs() + a[1].abs() + a[2].abs();
    // The differences carry a relative error of eps each, the products and sums a few more.
    let bound = 16.0 * f64::EPSILON * n1(u) * n1(v) * n1(x);
    (det, bound)
}

/// Whether the finite tets' volumes (`vol`, the sum of their absolute values `vol_abs`)
/// fill the hull (`hull_vol`, both with the rounding bound `err`), for coordinates where
/// floating-point volumes mean something ([`coordinate_in_range`]): everything finite, the
/// total positive within the rounding (each tet is positively oriented, exactly), and the
/// two volumes equal within it. NaN never passes, nor a total of zero with no rounding to
/// explain it.
fn volumes_agree(vol: f64, hull_vol: f64, vol_abs: f64, err: f64) -> bool {
    let tol = 1e-9 * vol_abs + 4.0 * err;
    let finite = vol.is_finite() && hull_vol.is_finite() && tol.is_finite();
    finite && tol > 0.0 && vol > -tol && (vol - hull_vol).abs() <= tol
}

pub(super) fn check(dt: &Delaunay3, points: &[Point3]) -> Result<(), String> {
    if !dt.valid {
        return Err("no successful tetrahedrization to check".into());
    }
    if points.len() != dt.n_input {
        return Err(format!(
            "{} points given, {} were tetrahedrized",
            points.len(),
            dt.n_input
        ));
    }
    let nv = dt.verts.len();
    // Every input point is a vertex (or an exact duplicate of one), represented by its first
    // occurrence.
    for (i, p) in points.iter().enumerate() {
        let v = dt.input_vertex[i] as usize;
        if v >= nv {
            return Err(format!("input point {i} is not a vertex"));
        }
        if dt.verts[v] != norm(p) {
            return Err(format!("input point {i}: vertex {v} has other coordinates"));
        }
        let rep = dt.vert_input[v] as usize;
        if rep > i || norm(&points[rep]) != norm(p) {
            return Err(format!("input point {i}: bad representative {rep}"));
        }
    }
    let mut bits: Vec<[u64; 3]> = points.iter().map(|p| norm(p).map(f64::to_bits)).collect();
    bits.sort_unstable();
    bits.dedup();
    if bits.len() != nv {
        return Err(format!("{} distinct points but {nv} vertices", bits.len()));
    }
    let xy = |v: u32| dt.verts[v as usize];
    let mut used = vec![false; nv];
    let mut finite = 0usize;
    let (mut vol, mut hull_vol, mut vol_abs, mut err) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let g = {
        let mut s = [0.0; 3];
        for p in &dt.verts {
            for a in 0..3 {
                s[a] += p[a] / nv as f64;
            }
        }
        s
    };
    for (t, tet) in dt.tets.iter().enumerate() {
        if tet.v[0] == DEAD {
            continue;
        }
        let v = tet.v;
        let n_inf = v.iter().filter(|&&x| x == INF).count();
        if n_inf > 1 || v.iter().any(|&x| x != INF && x as usize >= nv) {
            return Err(format!("tet {t}: bad vertices {v:?}"));
        }
        for a in 0..4 {
            for b in a + 1..4 {
                if v[a] == v[b] {
                    return Err(format!("tet {t}: repeated vertex {v:?}"));
                }
            }
        }
        for i in 0..4 {
            let (u, j) = ((tet.n[i] >> 2) as usize, (tet.n[i] & 3) as usize);
            if u >= dt.tets.len() || dt.tets[u].v[0] == DEAD {
                return Err(format!(
                    "tet {t}: neighbour {u} across face {i} is not live"
                ));
            }
            let w = dt.tets[u];
            if w.n[j] != (t as u32) << 2 | i as u32 {
                return Err(format!(
                    "tet {t}: adjacency across face {i} is not symmetric"
                ));
            }
            let (s1, f1) = face_sign(&v, i);
            let (s2, f2) = face_sign(&w.v, j);
            if f1 != f2 {
                return Err(format!("tet {t} and {u} do not share face {f1:?} ({f2:?})"));
            }
            if s1 != -s2 {
                return Err(format!("tets {t} and {u} induce one orientation on {f1:?}"));
            }
        }
        match v.iter().position(|&x| x == INF) {
            None => {
                finite += 1;
                let q = v.map(xy);
                if orient(&q[0], &q[1], &q[2], &q[3]) <= 0.0 {
                    return Err(format!("tet {t} {v:?} is not positively oriented"));
                }
                v.iter().for_each(|&x| used[x as usize] = true);
                let (v6, e6) = volume6(&q);
                vol += v6;
                vol_abs += v6.abs();
                err += e6;
                // Local Delaunay against every finite neighbour's apex.
                for i in 0..4 {
                    let w = dt.tets[(tet.n[i] >> 2) as usize];
                    let apex = w.v[(tet.n[i] & 3) as usize];
                    if apex != INF && insphere(&q[0], &q[1], &q[2], &q[3], &xy(apex)) > 0.0 {
                        return Err(format!("tet {t} {v:?}: vertex {apex} inside its sphere"));
                    }
                }
            }
            Some(k) => {
                let mut q = v.map(|x| if x == INF { g } else { xy(x) });
                let behind = dt.tets[(tet.n[k] >> 2) as usize];
                if behind.v.contains(&INF) {
                    return Err(format!(
                        "infinite tet {t}: the tet behind its hull face is infinite"
                    ));
                }
                let apex = behind.v[(tet.n[k] & 3) as usize];
                q[k] = xy(apex);
                if orient(&q[0], &q[1], &q[2], &q[3]) >= 0.0 {
                    return Err(format!(
                        "infinite tet {t}: the hull face does not face outward"
                    ));
                }
                q[k] = g;
                let (v6, e6) = volume6(&q);
                hull_vol -= v6;
                err += e6;
                // Local convexity (and coplanar Delaunay) with the neighbouring hull faces.
                for i in 0..4 {
                    if i == k {
                        continue;
                    }
                    let w = dt.tets[(tet.n[i] >> 2) as usize];
                    let a = w.v[(tet.n[i] & 3) as usize];
                    q[k] = xy(a);
                    let o = orient(&q[0], &q[1], &q[2], &q[3]);
                    if o > 0.0 {
                        return Err(format!("hull not convex at infinite tet {t} (vertex {a})"));
                    }
                    if o == 0.0 {
                        let b = behind.v.map(xy);
                        if insphere(&b[0], &b[1], &b[2], &b[3], &xy(a)) > 0.0 {
                            return Err(format!(
                                "coplanar hull faces at infinite tet {t} are not Delaunay"
                            ));
                        }
                    }
                }
            }
        }
    }
    if let Some(v) = used.iter().position(|&u| !u) {
        return Err(format!("vertex {v} is in no finite tet"));
    }
    // Outside the filters' range the volumes' products underflow or overflow (a subnormal
    // height, 1e200 sides): the exact checks above and below still hold there.
    let in_range = dt.verts.iter().flatten().all(|&x| coordinate_in_range(x));
    if in_range && !volumes_agree(vol, hull_vol, vol_abs, err) {
        return Err(format!(
            "tet volumes sum to {vol}, the hull's is {hull_vol}"
        ));
    }
    if finite != dt.out.len() {
        return Err(format!("{finite} finite tets but {} output", dt.out.len()));
    }
    for t in &dt.out {
        let q = t.map(|i| norm(&points[i as usize]));
        if orient(&q[0], &q[1], &q[2], &q[3]) <= 0.0 {
            return Err(format!("output tet {t:?} is not positively oriented"));
        }
    }
    // Global checks on small sets: no vertex strictly inside any circumsphere, none beyond any
    // hull face.
    if finite.saturating_mul(nv) <= GLOBAL_LIMIT {
        for tet in dt.tets.iter().filter(|t| t.v[0] != DEAD) {
            match tet.v.iter().position(|&x| x == INF) {
                None => {
                    let q = tet.v.map(xy);
                    if let Some(p) = dt
                        .verts
                        .iter()
                        .position(|p| insphere(&q[0], &q[1], &q[2], &q[3], p) > 0.0)
                    {
                        return Err(format!(
                            "vertex {p} strictly inside the sphere of {:?}",
                            tet.v
                        ));
                    }
                }
                Some(k) => {
                    let mut q = tet.v.map(|x| if x == INF { g } else { xy(x) });
                    for p in &dt.verts {
                        q[k] = *p;
                        if orient(&q[0], &q[1], &q[2], &q[3]) > 0.0 {
                            return Err(format!("a vertex lies beyond hull face {:?}", tet.v));
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::volumes_agree;

    #[test]
    fn the_volume_test_refuses_nan_zero_and_mismatch() {
        assert!(volumes_agree(1.0, 1.0, 1.0, 1e-15));
        assert!(volumes_agree(1.0, 1.0 + 1e-12, 1.0, 1e-15));
        assert!(
            volumes_agree(0.0, 0.0, 0.0, 1e-15),
            "a sliver: all rounding"
        );
        assert!(!volumes_agree(1.0, 1.1, 1.0, 1e-15), "a gap in the cover");
        assert!(!volumes_agree(f64::NAN, 1.0, 1.0, 1e-15));
        assert!(!volumes_agree(1.0, f64::NAN, 1.0, 1e-15));
        assert!(!volumes_agree(f64::NAN, f64::NAN, f64::NAN, f64::NAN));
        assert!(!volumes_agree(1.0, 1.0, 1.0, f64::INFINITY));
        assert!(
            !volumes_agree(0.0, 0.0, 0.0, 0.0),
            "no volume and no rounding"
        );
        assert!(!volumes_agree(-1.0, -1.0, 1.0, 1e-15), "negative volume");
    }
}
