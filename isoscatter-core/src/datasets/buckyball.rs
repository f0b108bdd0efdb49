//! The buckyball analog: a C60 electron-density-like field, sampled at uniform random points
//! (the paper's "buckyball": a 128³ volume sampled at 20,000 uniform random points, Table 1).
//!
//! The 60 carbon atoms sit at the vertices of a truncated icosahedron centred in the box
//! `[0, 128]³`; the density is a sum of isotropic Gaussians, one per atom. With the default
//! width the Gaussians of bonded atoms merge into tubes along the 90 bonds, so the isosurface
//! at [`ISOVALUE`] is the familiar cage: 12 pentagonal and 20 hexagonal holes.
//!
//! # Examples
//! ```
//! use isoscatter_core::datasets::buckyball::{self, Buckyball};
//! use isoscatter_core::ScalarField;
//! let data = buckyball::generate(7);
//! assert_eq!(data.len(), buckyball::POINTS);
//! let f = Buckyball::new();
//! // on an atom the density is above the isovalue, at the cage's centre far below
//! assert!(f.value(&f.atoms()[0]) > buckyball::ISOVALUE);
//! assert!(f.value(&f.center()) < 0.01);
//! ```

use crate::data::ScatteredData;
use crate::datasets::Rng;
use crate::field::ScalarField;
use crate::geometry::{Aabb, Point3, Vector3};

/// Side of the cubic box the field is sampled in (the paper's 128³ volume, one unit a voxel).
pub const BOX_SIDE: f64 = 128.0;
/// Number of samples of the paper's data set.
pub const POINTS: usize = 20_000;
/// The suggested isovalue: the cage with open faces and solid bonds.
pub const ISOVALUE: f64 = 0.5;
/// Distance from the centre to every atom (voxels).
pub const CAGE_RADIUS: f64 = 46.0;

/// The golden ratio.
const PHI: f64 = 1.618_033_988_749_895;

/// The C60 density: `Σ_atoms exp(-|x - a|² / (2σ²))`, in voxel coordinates of the box
/// `[0, 128]³`. The gradient is exact.
#[derive(Clone, Debug, PartialEq)]
pub struct Buckyball {
    atoms: Vec<Point3>,
    sigma: f64,
    center: Point3,
}

impl Default for Buckyball {
    fn default() -> Self {
        Self::new()
    }
}

impl Buckyball {
    /// The paper-like molecule: cage radius [`CAGE_RADIUS`] centred in the box, Gaussian
    /// width `σ = 0.35 ×` the bond length (about 6.8 voxels).
    pub fn new() -> Self {
        let center = Point3::new(BOX_SIDE / 2.0, BOX_SIDE / 2.0, BOX_SIDE / 2.0);
        let unit = truncated_icosahedron();
        // Edge length 2 in `unit`; circumradius sqrt(9φ + 10).
        let scale = CAGE_RADIUS / (9.0 * PHI + 10.0).sqrt();
        let atoms = unit.iter().map(|v| center + v * scale).collect();
        Self {
            atoms,
            sigma: 0.35 * 2.0 * scale,
            center,
        }
    }

    /// The 60 atom positions.
    pub fn atoms(&self) -> &[Point3] {
        &self.atoms
    }

    /// The Gaussian width σ (voxels).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The bond (edge) length (voxels).
    pub fn bond_length(&self) -> f64 {
        2.0 * CAGE_RADIUS / (9.0 * PHI + 10.0).sqrt()
    }

    /// The centre of the cage (and of the box).
    pub fn center(&self) -> Point3 {
        self.center
    }

    /// The sampling box `[0, 128]³`.
    pub fn bounds() -> Aabb {
        Aabb::new(Point3::origin(), Point3::new(BOX_SIDE, BOX_SIDE, BOX_SIDE))
    }

    /// `n` samples at uniform random points of the box, valued by the field.
    pub fn sample(&self, n: usize, seed: u64) -> ScatteredData {
        let mut r = Rng::new(seed);
        let pts: Vec<Point3> = (0..n)
            .map(|_| {
                Point3::new(
                    r.range(0.0, BOX_SIDE),
                    r.range(0.0, BOX_SIDE),
                    r.range(0.0, BOX_SIDE),
                )
            })
            .collect();
        let vals = pts.iter().map(|p| self.value(p)).collect();
        ScatteredData::new(pts, vals).expect("random points in a box are valid data")
    }
}

impl ScalarField for Buckyball {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let k = 1.0 / (2.0 * self.sigma * self.sigma);
        let mut v = 0.0;
        let mut g = Vector3::zeros();
        for a in &self.atoms {
            let d = p - a;
            let e = (-k * d.norm_squared()).exp();
            v += e;
            g -= d * (2.0 * k * e);
        }
        (v, g)
    }

    fn value(&self, p: &Point3) -> f64 {
        let k = 1.0 / (2.0 * self.sigma * self.sigma);
        self.atoms
            .iter()
            .map(|a| (-k * (p - a).norm_squared()).exp())
            .sum()
    }
}

/// The paper-sized data set: [`POINTS`] uniform samples of [`Buckyball::new`].
pub fn generate(seed: u64) -> ScatteredData {
    Buckyball::new().sample(POINTS, seed)
}

/// The 60 vertices of the truncated icosahedron of edge length 2 centred at the origin: the
/// even permutations of `(0, ±1, ±3φ)`, `(±1, ±(2 + φ), ±2φ)` and `(±φ, ±2, ±φ³)`.
fn truncated_icosahedron() -> Vec<Vector3> {
    let bases = [
        [0.0, 1.0, 3.0 * PHI],
        [1.0, 2.0 + PHI, 2.0 * PHI],
        [PHI, 2.0, PHI * PHI * PHI],
    ];
    let mut out = Vec::with_capacity(60);
    for b in bases {
        for signs in 0..8u32 {
            let s = [0, 1, 2].map(|i| if signs >> i & 1 == 1 { -1.0 } else { 1.0 });
            let v = [b[0] * s[0], b[1] * s[1], b[2] * s[2]];
            if (0..3).any(|i| v[i] == 0.0 && s[i] < 0.0) {
                continue; // -0 is +0: no duplicate
            }
            for shift in 0..3 {
                out.push(Vector3::new(
                    v[shift % 3],
                    v[(shift + 1) % 3],
                    v[(shift + 2) % 3],
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sixty_atoms_ninety_bonds() {
        let f = Buckyball::new();
        assert_eq!(f.atoms().len(), 60);
        let l = f.bond_length();
        let mut bonds = 0;
        let mut min = f64::INFINITY;
        for (i, a) in f.atoms().iter().enumerate() {
            assert!(((a - f.center()).norm() - CAGE_RADIUS).abs() < 1e-9);
            for b in &f.atoms()[i + 1..] {
                let d = (a - b).norm();
                min = min.min(d);
                if (d - l).abs() < 1e-9 {
                    bonds += 1;
                }
            }
        }
        assert_eq!(bonds, 90);
        assert!((min - l).abs() < 1e-9, "shortest distance is the bond");
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let f = Buckyball::new();
        let mut r = Rng::new(3);
        for _ in 0..20 {
            let a = f.atoms()[r.below(60)];
            let p = a + Vector3::new(r.normal(), r.normal(), r.normal()) * 4.0;
            let (v, g) = f.value_and_gradient(&p);
            assert!((v - f.value(&p)).abs() < 1e-12);
            let h = 1e-5;
            for ax in 0..3 {
                let mut e = Vector3::zeros();
                e[ax] = h;
                let fd = (f.value(&(p + e)) - f.value(&(p - e))) / (2.0 * h);
                assert!((fd - g[ax]).abs() < 1e-7, "{fd} vs {}", g[ax]);
            }
        }
    }

    #[test]
    fn cage_has_solid_bonds_and_open_faces() {
        let f = Buckyball::new();
        let atoms = f.atoms();
        let l = f.bond_length();
        // every bond midpoint is inside the surface
        let mut bonds = 0;
        for (i, a) in atoms.iter().enumerate() {
            for b in &atoms[i + 1..] {
                if ((a - b).norm() - l).abs() < 1e-9 {
                    assert!(f.value(&nalgebra::center(a, b)) > ISOVALUE);
                    bonds += 1;
                }
            }
        }
        assert_eq!(bonds, 90);
        // the centre of every face is outside: a hole. Pentagons face the 12 icosahedron
        // vertices (0, ±1, ±φ), hexagons the 20 dodecahedron vertices.
        let face_center = |u: Vector3, k: usize| {
            let u = u.normalize();
            let mut by_dot: Vec<_> = atoms
                .iter()
                .map(|a| ((a - f.center()).dot(&u), *a))
                .collect();
            by_dot.sort_by(|x, y| y.0.total_cmp(&x.0));
            let c = by_dot[..k]
                .iter()
                .fold(Vector3::zeros(), |s, (_, a)| s + a.coords)
                / k as f64;
            Point3::from(c)
        };
        for (u, k) in [
            (Vector3::new(0.0, 1.0, PHI), 5),
            (Vector3::new(PHI, 0.0, 1.0), 5),
            (Vector3::new(1.0, 1.0, 1.0), 6),
            (Vector3::new(0.0, 1.0 / PHI, -PHI), 6),
        ] {
            let c = face_center(u, k);
            assert!(f.value(&c) < ISOVALUE, "face {u:?}: {}", f.value(&c));
        }
        assert!(f.value(&f.center()) < 1e-3);
    }

    #[test]
    fn sample_is_deterministic_and_in_box() {
        let f = Buckyball::new();
        let a = f.sample(500, 9);
        let b = f.sample(500, 9);
        assert_eq!(a.positions(), b.positions());
        assert_eq!(a.values(), b.values());
        let bx = Buckyball::bounds();
        assert!(a.positions().iter().all(|p| bx.contains(p)));
        let (lo, hi) = a.value_range();
        assert!((0.0..ISOVALUE).contains(&lo) && hi > ISOVALUE);
    }
}
