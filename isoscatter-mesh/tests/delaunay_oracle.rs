//! Differential and property tests for `Delaunay3`: a brute-force oracle (every 4-subset with
//! an empty circumsphere, exact predicates) on random sets in general position, and proptest
//! over perturbed and partial lattices.

use isoscatter_core::datasets::Rng;
use isoscatter_core::Point3;
use isoscatter_mesh::internals::predicates::{insphere, orient};
use isoscatter_mesh::Delaunay3;
use proptest::prelude::*;
use std::collections::BTreeSet;

mod support {
    pub mod dimension;
}
use support::dimension::check_outcome;

fn arr(p: &Point3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// Every 4-subset whose circumsphere holds no other point strictly inside, or `None` when
/// some five points are cospherical or four coplanar (the Delaunay tetrahedrization is then
/// not unique).
fn brute_force(pts: &[Point3]) -> Option<BTreeSet<[u32; 4]>> {
    let n = pts.len();
    let q: Vec<[f64; 3]> = pts.iter().map(arr).collect();
    let mut out = BTreeSet::new();
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                for d in c + 1..n {
                    let o = orient(&q[a], &q[b], &q[c], &q[d]);
                    if o == 0.0 {
                        return None;
                    }
                    let (a2, b2) = if o > 0.0 { (a, b) } else { (b, a) };
                    let mut empty = true;
                    for e in 0..n {
                        if e == a || e == b || e == c || e == d {
                            continue;
                        }
                        let s = insphere(&q[a2], &q[b2], &q[c], &q[d], &q[e]);
                        if s == 0.0 {
                            return None;
                        }
                        if s > 0.0 {
                            empty = false;
                            break;
                        }
                    }
                    if empty {
                        out.insert([a as u32, b as u32, c as u32, d as u32]);
                    }
                }
            }
        }
    }
    Some(out)
}

fn sorted(tets: &[[u32; 4]]) -> BTreeSet<[u32; 4]> {
    tets.iter()
        .map(|t| {
            let mut s = *t;
            s.sort_unstable();
            s
        })
        .collect()
}

#[test]
fn matches_brute_force_on_random_sets() {
    let mut rng = Rng::new(2024);
    let mut dt = Delaunay3::new();
    let mut compared = 0;
    for trial in 0..300 {
        let n = 5 + trial % 21;
        let pts: Vec<Point3> = (0..n)
            .map(|_| Point3::new(rng.uniform(), rng.uniform(), rng.uniform()))
            .collect();
        let Some(expected) = brute_force(&pts) else {
            continue;
        };
        dt.triangulate(&pts).unwrap();
        dt.sanity_check(&pts).unwrap();
        assert_eq!(sorted(dt.tets()), expected, "trial {trial}, {n} points");
        compared += 1;
    }
    assert!(compared > 290);
}

#[test]
fn matches_brute_force_on_clustered_and_flat_sets() {
    // General position but badly shaped: a thin needle and a flat pancake.
    let mut rng = Rng::new(99);
    let mut dt = Delaunay3::new();
    for trial in 0..100 {
        let n = 8 + trial % 17;
        let (sx, sy, sz) = if trial % 2 == 0 {
            (1.0, 1e-3, 1e-3)
        } else {
            (1.0, 1.0, 1e-6)
        };
        let pts: Vec<Point3> = (0..n)
            .map(|_| Point3::new(sx * rng.uniform(), sy * rng.uniform(), sz * rng.uniform()))
            .collect();
        let Some(expected) = brute_force(&pts) else {
            continue;
        };
        dt.triangulate(&pts).unwrap();
        dt.sanity_check(&pts).unwrap();
        assert_eq!(sorted(dt.tets()), expected, "trial {trial}");
    }
}

/// A lattice of `n³` points with spacing 1, each kept with probability `keep`, moved by
/// `jitter` times a random offset, plus a few duplicates.
fn perturbed_lattice(n: usize, keep: f64, jitter: f64, dups: usize, seed: u64) -> Vec<Point3> {
    let mut rng = Rng::new(seed);
    let mut pts = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                if rng.uniform() < keep {
                    let mut off = || jitter * (rng.uniform() - 0.5);
                    pts.push(Point3::new(
                        i as f64 + off(),
                        j as f64 + off(),
                        k as f64 + off(),
                    ));
                }
            }
        }
    }
    for d in 0..dups.min(pts.len()) {
        pts.push(pts[(d * 7) % pts.len()]);
    }
    pts
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn perturbed_lattices_are_valid(
        n in 2usize..7,
        keep in 0.3f64..1.0,
        jitter in prop_oneof![Just(0.0), Just(1e-15), Just(1e-9), Just(0.3)],
        dups in 0usize..5,
        seed in 0u64..1_000_000,
    ) {
        let pts = perturbed_lattice(n, keep, jitter, dups, seed);
        let mut dt = Delaunay3::new();
        // A tetrahedrization exactly when the set spans 3D (an exact oracle), else the
        // refusal naming its degeneracy (few points kept, no jitter).
        let outcome = dt.triangulate(&pts);
        let verdict = check_outcome(&pts, outcome, || dt.sanity_check(&pts));
        prop_assert!(verdict.is_ok(), "{:?}", verdict);
    }

    #[test]
    fn dyadic_lattice_with_random_points_is_valid(
        level in 1u32..4,
        extra in 0usize..30,
        seed in 0u64..1_000_000,
    ) {
        // Cell centres of a binning grid (exact dyadic coordinates), as the stencils make.
        let m = 1usize << level;
        let h = 1.0 / m as f64;
        let mut pts = Vec::new();
        for k in 0..m { for j in 0..m { for i in 0..m {
            pts.push(Point3::new((i as f64 + 0.5) * h, (j as f64 + 0.5) * h, (k as f64 + 0.5) * h));
        }}}
        let mut rng = Rng::new(seed);
        for _ in 0..extra {
            pts.push(Point3::new(rng.uniform(), rng.uniform(), rng.uniform()));
        }
        let mut dt = Delaunay3::new();
        dt.triangulate(&pts).unwrap();
        prop_assert!(dt.sanity_check(&pts).is_ok(), "{:?}", dt.sanity_check(&pts));
    }
}

/// Found by proptest: a flat sliver whose floating-point volume is all rounding error (the
/// checker's volume tolerance was too tight).
#[test]
fn regression_sliver_volume_tolerance() {
    let pts = perturbed_lattice(2, 0.46934850918146437, 1e-15, 0, 107862);
    assert_eq!(pts.len(), 4, "the case is one tetrahedron");
    assert_eq!(
        support::dimension::degeneracy(&pts),
        None,
        "it spans 3D (barely)"
    );
    let mut dt = Delaunay3::new();
    dt.triangulate(&pts).unwrap();
    dt.sanity_check(&pts).unwrap();
    assert_eq!(dt.tets().len(), 1);
}

#[test]
fn the_oracle_names_each_degeneracy() {
    use isoscatter_core::Degeneracy as D;
    use support::dimension::degeneracy;
    let p = |x: f64, y: f64, z: f64| Point3::new(x, y, z);
    assert_eq!(degeneracy(&[]), Some(D::Coincident));
    assert_eq!(degeneracy(&[p(1.0, 2.0, 3.0); 3]), Some(D::Coincident));
    assert_eq!(
        degeneracy(&[p(0.0, 0.0, 0.0), p(1.0, 1.0, 1.0), p(3.0, 3.0, 3.0)]),
        Some(D::Collinear)
    );
    let flat = [
        p(0.0, 0.0, 1.0),
        p(1.0, 0.0, 1.0),
        p(0.0, 1.0, 1.0),
        p(5.0, 7.0, 1.0),
    ];
    assert_eq!(degeneracy(&flat), Some(D::Coplanar));
    // one ulp off the plane is 3D
    let mut off = flat;
    off[3].z = f64::from_bits(1.0f64.to_bits() + 1);
    assert_eq!(degeneracy(&off), None);
}
