//! The silicium analog: the electron density of a silicon crystal (diamond lattice) in a box of
//! proportions 98:34:34, sampled more densely near the atoms (the paper's "silicium", 17,532
//! points from a meshless multiresolution hierarchy of the 98×34×34 volvis.org volume).
//!
//! The diamond lattice is the face-centred cubic lattice with a two-atom basis `(0, 0, 0)` and
//! `(¼, ¼, ¼)`; the lattice constant is a sixth of the box's long side, so the box holds
//! about 6 × 2 × 2 unit cells. The density is a sum of isotropic Gaussians, one per atom
//! (atoms up to one bond outside the box included, so the field has no seams at the faces).
//! At [`ISOVALUE`] the surface is a network of atoms joined by necks along the bonds.
//!
//! # Examples
//! ```
//! use isoscatter_core::datasets::silicium::{self, Silicium};
//! use isoscatter_core::ScalarField;
//! let data = silicium::generate(1);
//! assert_eq!(data.len(), silicium::POINTS);
//! let f = Silicium::new();
//! let a = f.atoms()[0];
//! assert!(f.value(&a) > silicium::ISOVALUE);
//! ```

use crate::data::ScatteredData;
use crate::datasets::Rng;
use crate::field::ScalarField;
use crate::geometry::{Aabb, Point3, Vector3};

/// The box side lengths (voxels of the volvis.org volume).
pub const BOX: [f64; 3] = [98.0, 34.0, 34.0];
/// Number of samples of the paper's data set.
pub const POINTS: usize = 17_532;
/// The suggested isovalue: atoms joined by necks along the bonds.
pub const ISOVALUE: f64 = 0.5;

/// Diamond-lattice density `Σ_atoms exp(-|x - a|² / (2σ²))` in voxel coordinates of the box
/// `[0, 98] × [0, 34] × [0, 34]`, with `σ = 0.14 a` (a the lattice constant). The gradient is
/// exact (atoms farther than 6σ are skipped: their terms are below 1.6e-8).
#[derive(Clone, Debug, PartialEq)]
pub struct Silicium {
    atoms: Vec<Point3>,
    inside: usize,
    lattice: f64,
    sigma: f64,
}

impl Default for Silicium {
    fn default() -> Self {
        Self::new()
    }
}

impl Silicium {
    /// The crystal of lattice constant `98 / 6` voxels, shifted by `a / 8` on each axis so
    /// that no atom sits on a face of the box.
    pub fn new() -> Self {
        let a = BOX[0] / 6.0;
        let basis = [
            [0.0, 0.0, 0.0],
            [0.0, 0.5, 0.5],
            [0.5, 0.0, 0.5],
            [0.5, 0.5, 0.0],
        ];
        let shift = a / 8.0;
        let bond = a * 3f64.sqrt() / 4.0;
        let bounds = Self::bounds();
        let (mut inside, mut outside) = (Vec::new(), Vec::new());
        let cells = BOX.map(|s| (s / a).ceil() as i64 + 1);
        for i in -1..=cells[0] {
            for j in -1..=cells[1] {
                for k in -1..=cells[2] {
                    for b in basis {
                        for q in [0.0, 0.25] {
                            let p = Point3::new(
                                (i as f64 + b[0] + q) * a + shift,
                                (j as f64 + b[1] + q) * a + shift,
                                (k as f64 + b[2] + q) * a + shift,
                            );
                            if bounds.contains(&p) {
                                inside.push(p);
                            } else if bounds.distance_squared(&p) <= bond * bond {
                                outside.push(p);
                            }
                        }
                    }
                }
            }
        }
        let n_in = inside.len();
        inside.extend(outside);
        Self {
            atoms: inside,
            inside: n_in,
            lattice: a,
            sigma: 0.14 * a,
        }
    }

    /// The atoms: first those inside the box, then those within one bond outside it.
    pub fn atoms(&self) -> &[Point3] {
        &self.atoms
    }

    /// The atoms inside the box.
    pub fn atoms_inside(&self) -> &[Point3] {
        &self.atoms[..self.inside]
    }

    /// The lattice constant `a` (voxels).
    pub fn lattice_constant(&self) -> f64 {
        self.lattice
    }

    /// The nearest-neighbour (bond) distance `a √3 / 4`.
    pub fn bond_length(&self) -> f64 {
        self.lattice * 3f64.sqrt() / 4.0
    }

    /// The Gaussian width σ (voxels).
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The sampling box `[0, 98] × [0, 34] × [0, 34]`.
    pub fn bounds() -> Aabb {
        Aabb::new(Point3::origin(), Point3::from(BOX))
    }

    /// `n` samples, denser near the atoms: 30 % uniform in the box, 70 % normally distributed
    /// (standard deviation `0.12 a`) around an atom drawn uniformly from those inside the box
    /// (redrawn until inside the box).
    pub fn sample(&self, n: usize, seed: u64) -> ScatteredData {
        let mut r = Rng::new(seed);
        let b = Self::bounds();
        let s = 0.12 * self.lattice;
        let pts: Vec<Point3> = (0..n)
            .map(|_| {
                if r.uniform() < 0.3 {
                    return Point3::new(
                        r.range(0.0, BOX[0]),
                        r.range(0.0, BOX[1]),
                        r.range(0.0, BOX[2]),
                    );
                }
                let a = self.atoms[r.below(self.inside)];
                loop {
                    let p = a + Vector3::new(r.normal(), r.normal(), r.normal()) * s;
                    if b.contains(&p) {
                        return p;
                    }
                }
            })
            .collect();
        let vals = pts.iter().map(|p| self.value(p)).collect();
        ScatteredData::new(pts, vals).expect("random points in a box are valid data")
    }
}

impl ScalarField for Silicium {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let k = 1.0 / (2.0 * self.sigma * self.sigma);
        let cut = 36.0 * self.sigma * self.sigma;
        let mut v = 0.0;
        let mut g = Vector3::zeros();
        for a in &self.atoms {
            let d = p - a;
            let d2 = d.norm_squared();
            if d2 > cut {
                continue;
            }
            let e = (-k * d2).exp();
            v += e;
            g -= d * (2.0 * k * e);
        }
        (v, g)
    }
}

/// The paper-sized data set: [`POINTS`] samples of [`Silicium::new`].
pub fn generate(seed: u64) -> ScatteredData {
    Silicium::new().sample(POINTS, seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diamond_lattice_has_four_neighbours() {
        let f = Silicium::new();
        let l = f.bond_length();
        // an atom well inside the box: exactly 4 neighbours at the bond length, none closer
        let c = Point3::new(49.0, 17.0, 17.0);
        let a = *f
            .atoms_inside()
            .iter()
            .min_by(|x, y| (*x - c).norm().total_cmp(&(*y - c).norm()))
            .unwrap();
        let near: Vec<f64> = f
            .atoms()
            .iter()
            .map(|b| (b - a).norm())
            .filter(|&d| d > 0.0 && d < 1.5 * l)
            .collect();
        assert_eq!(near.len(), 4);
        assert!(near.iter().all(|d| (d - l).abs() < 1e-9));
        // 8 atoms per cubic cell: about 8 × 98 × 34 × 34 / a³ inside the box
        let expect = 8.0 * BOX.iter().product::<f64>() / f.lattice_constant().powi(3);
        let n = f.atoms_inside().len() as f64;
        assert!((n - expect).abs() < 0.15 * expect, "{n} vs {expect}");
    }

    #[test]
    fn bonds_are_necks_above_the_isovalue() {
        let f = Silicium::new();
        let l = f.bond_length();
        let ins = f.atoms_inside();
        let mut checked = 0;
        for (i, a) in ins.iter().enumerate() {
            for b in &ins[i + 1..] {
                if ((a - b).norm() - l).abs() < 1e-9 {
                    let m = nalgebra::center(a, b);
                    assert!(f.value(&m) > ISOVALUE && f.value(&m) < f.value(a));
                    checked += 1;
                }
            }
        }
        assert!(checked > 100);
        // the centre of an empty tetrahedral site is outside
        let a = ins[0];
        let hole = a + Vector3::repeat(f.lattice_constant() / 2.0);
        assert!(f.value(&hole) < ISOVALUE);
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let f = Silicium::new();
        let mut r = Rng::new(5);
        for _ in 0..20 {
            let p = Point3::new(r.range(0.0, 98.0), r.range(0.0, 34.0), r.range(0.0, 34.0));
            let (_, g) = f.value_and_gradient(&p);
            let h = 1e-5;
            for ax in 0..3 {
                let mut e = Vector3::zeros();
                e[ax] = h;
                let fd = (f.value(&(p + e)) - f.value(&(p - e))) / (2.0 * h);
                assert!((fd - g[ax]).abs() < 1e-6, "{fd} vs {}", g[ax]);
            }
        }
    }

    #[test]
    fn samples_are_denser_near_atoms() {
        let f = Silicium::new();
        let d = f.sample(4000, 2);
        assert!(d.positions().iter().all(|p| Silicium::bounds().contains(p)));
        let r0 = 0.12 * f.lattice_constant();
        let near = |p: &Point3| f.atoms().iter().any(|a| (p - a).norm() < r0);
        let frac = d.positions().iter().filter(|p| near(p)).count() as f64;
        let mut r = Rng::new(8);
        let uni = (0..4000)
            .filter(|_| {
                near(&Point3::new(
                    r.range(0.0, 98.0),
                    r.range(0.0, 34.0),
                    r.range(0.0, 34.0),
                ))
            })
            .count() as f64;
        assert!(frac > 2.0 * uni, "{frac} vs uniform {uni}");
    }
}
