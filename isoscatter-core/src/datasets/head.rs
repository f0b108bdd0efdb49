//! The head analog: a smoothed 3D Shepp–Logan phantom, sampled more densely near its edges
//! (the paper's "HighResHead", 345,452 points from a meshless multiresolution hierarchy of a CT
//! head, dense around fine features).
//!
//! The phantom is the 3D extension of Shepp & Logan (1974) with the contrast of Toft's
//! "modified" phantom (as in the widely used `phantom3d`): ten ellipsoids in `[-1, 1]³`, each
//! adding its intensity inside it: a skull (1), the brain inside it (−0.8, so 0.2), two
//! ventricles (−0.2), and seven small features (+0.1). An indicator has no gradient and no
//! continuous isosurface, so each ellipsoid's indicator is replaced by a logistic step across
//! its boundary, of width [`EDGE_WIDTH`] in space: the field is C∞ and its gradient exact.
//!
//! Ellipsoid `i` with centre `c`, semi-axes `(a, b, c)`, rotation `R` about z (the 2D
//! phantom's ±18° tilt of the ventricles) has `q(x) = |D R (x - c)|` (1 on the boundary) and
//! contributes `A_i σ((1 - q) m / w)`, `σ` the logistic function, `m` the smallest semi-axis and
//! `w` the width.
//!
//! # Examples
//! ```
//! use isoscatter_core::datasets::head::{self, SheppLogan};
//! use isoscatter_core::{Point3, ScalarField};
//! let f = SheppLogan::new();
//! assert!((f.value(&Point3::new(0.0, 0.0, -0.3)) - 0.2).abs() < 1e-3); // brain
//! assert!((f.value(&Point3::new(0.0, 0.89, 0.0)) - 1.0).abs() < 0.02); // skull
//! assert!(f.value(&Point3::new(0.95, 0.0, 0.0)).abs() < 1e-3);         // air
//! let data = head::generate_n(2_000, 1);
//! assert_eq!(data.len(), 2_000);
//! ```

use crate::data::ScatteredData;
use crate::datasets::Rng;
use crate::field::ScalarField;
use crate::geometry::{Aabb, Point3, Vector3};

/// Number of samples of the paper's data set.
pub const POINTS: usize = 345_452;
/// The suggested isovalue: the skull's outer and inner surfaces (between air 0, bone 1 and
/// brain 0.2). At 0.1 the surface is the head's outline with the ventricles (0.0) inside; at
/// 0.25 the small features (0.3) appear inside the brain.
pub const ISOVALUE: f64 = 0.5;
/// Width of the smoothed edges, in the units of `[-1, 1]³` (across an ellipsoid's boundary,
/// along its shortest axis, the field goes from 12 % to 88 % of the ellipsoid's intensity over
/// four widths). The thinnest part of the skull is about six widths thick.
pub const EDGE_WIDTH: f64 = 0.005;

/// One ellipsoid of the phantom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipsoid {
    /// Intensity added inside.
    pub intensity: f64,
    /// Semi-axes.
    pub axes: [f64; 3],
    /// Centre.
    pub center: [f64; 3],
    /// Rotation about z, degrees.
    pub angle: f64,
}

/// The ten ellipsoids: intensity, semi-axes, centre, rotation about z (degrees).
const TABLE: [(f64, [f64; 3], [f64; 3], f64); 10] = [
    (1.0, [0.69, 0.92, 0.81], [0.0, 0.0, 0.0], 0.0),
    (-0.8, [0.6624, 0.874, 0.78], [0.0, -0.0184, 0.0], 0.0),
    (-0.2, [0.11, 0.31, 0.22], [0.22, 0.0, 0.0], -18.0),
    (-0.2, [0.16, 0.41, 0.28], [-0.22, 0.0, 0.0], 18.0),
    (0.1, [0.21, 0.25, 0.41], [0.0, 0.35, -0.15], 0.0),
    (0.1, [0.046, 0.046, 0.05], [0.0, 0.1, 0.25], 0.0),
    (0.1, [0.046, 0.046, 0.05], [0.0, -0.1, 0.25], 0.0),
    (0.1, [0.046, 0.023, 0.05], [-0.08, -0.605, 0.0], 0.0),
    (0.1, [0.023, 0.023, 0.02], [0.0, -0.606, 0.0], 0.0),
    (0.1, [0.023, 0.046, 0.02], [0.06, -0.605, 0.0], 0.0),
];

#[derive(Clone, Copy, Debug, PartialEq)]
struct Prepared {
    intensity: f64,
    center: Point3,
    /// Rows of `D R`: `q = |M (x - c)|`.
    m: [Vector3; 3],
    /// `min semi-axis / width`.
    steep: f64,
    /// Bounding radius beyond which the term is below 1e-12 of its intensity.
    reach2: f64,
}

/// The smoothed 3D Shepp–Logan phantom on `[-1, 1]³`. Gradient exact.
#[derive(Clone, Debug, PartialEq)]
pub struct SheppLogan {
    ellipsoids: Vec<Ellipsoid>,
    prepared: Vec<Prepared>,
}

impl Default for SheppLogan {
    fn default() -> Self {
        Self::new()
    }
}

impl SheppLogan {
    /// The phantom with edge width [`EDGE_WIDTH`].
    pub fn new() -> Self {
        Self::with_edge_width(EDGE_WIDTH)
    }

    /// The phantom with smoothed edges of width `w` (space units; smaller is sharper).
    ///
    /// # Panics
    /// If `w` is not positive.
    pub fn with_edge_width(w: f64) -> Self {
        assert!(w > 0.0, "edge width must be positive");
        let ellipsoids: Vec<Ellipsoid> = TABLE
            .iter()
            .map(|&(intensity, axes, center, angle)| Ellipsoid {
                intensity,
                axes,
                center,
                angle,
            })
            .collect();
        let prepared = ellipsoids
            .iter()
            .map(|e| {
                let (s, c) = e.angle.to_radians().sin_cos();
                let rows = [
                    Vector3::new(c, s, 0.0),
                    Vector3::new(-s, c, 0.0),
                    Vector3::new(0.0, 0.0, 1.0),
                ];
                let m = [0, 1, 2].map(|i| rows[i] / e.axes[i]);
                let amin = e.axes.iter().copied().fold(f64::INFINITY, f64::min);
                let amax = e.axes.iter().copied().fold(0.0, f64::max);
                // logistic below 1e-12 when (1 - q) m / w < -28; q >= |x - c| / amax
                let qmax = 1.0 + 28.0 * w / amin;
                Prepared {
                    intensity: e.intensity,
                    center: Point3::from(e.center),
                    m,
                    steep: amin / w,
                    reach2: (qmax * amax).powi(2),
                }
            })
            .collect();
        Self {
            ellipsoids,
            prepared,
        }
    }

    /// The ellipsoids.
    pub fn ellipsoids(&self) -> &[Ellipsoid] {
        &self.ellipsoids
    }

    /// The sampling box `[-1, 1]³`.
    pub fn bounds() -> Aabb {
        Aabb::new(Point3::new(-1.0, -1.0, -1.0), Point3::new(1.0, 1.0, 1.0))
    }

    /// `n` samples, denser near the edges, by rejection: a uniform candidate in `[-1, 1]³` is
    /// kept with probability `0.04 + 0.96 min(1, |∇F| w / 0.05)`, so the samples gather in
    /// shells of a few edge widths around every boundary (where `|∇F|` is large) while the
    /// flat interiors keep a sparse background.
    pub fn sample(&self, n: usize, seed: u64) -> ScatteredData {
        let mut r = Rng::new(seed);
        let mut pts = Vec::with_capacity(n);
        let mut vals = Vec::with_capacity(n);
        while pts.len() < n {
            let p = Point3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0));
            let (v, g) = self.value_and_gradient(&p);
            let edge = (g.norm() * EDGE_WIDTH / 0.05).min(1.0);
            if r.uniform() < 0.04 + 0.96 * edge {
                pts.push(p);
                vals.push(v);
            }
        }
        ScatteredData::new(pts, vals).expect("random points in a box are valid data")
    }
}

impl ScalarField for SheppLogan {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let mut v = 0.0;
        let mut g = Vector3::zeros();
        for e in &self.prepared {
            let d = p - e.center;
            if d.norm_squared() > e.reach2 {
                continue;
            }
            let u = Vector3::new(e.m[0].dot(&d), e.m[1].dot(&d), e.m[2].dot(&d));
            let q = u.norm();
            let t = (1.0 - q) * e.steep;
            // logistic and its derivative, stable for large |t|
            let s = if t >= 0.0 {
                1.0 / (1.0 + (-t).exp())
            } else {
                let x = t.exp();
                x / (1.0 + x)
            };
            v += e.intensity * s;
            if q > 0.0 {
                // dq/dx = M^T u / q
                let dq = (e.m[0] * u[0] + e.m[1] * u[1] + e.m[2] * u[2]) / q;
                g -= dq * (e.intensity * s * (1.0 - s) * e.steep);
            }
        }
        (v, g)
    }
}

/// The paper-sized data set: [`POINTS`] samples of [`SheppLogan::new`].
pub fn generate(seed: u64) -> ScatteredData {
    generate_n(POINTS, seed)
}

/// `n` samples of [`SheppLogan::new`] (for tests and quick runs).
pub fn generate_n(n: usize, seed: u64) -> ScatteredData {
    SheppLogan::new().sample(n, seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plateaus_have_the_phantom_intensities() {
        let f = SheppLogan::new();
        let at = |x, y, z| f.value(&Point3::new(x, y, z));
        assert!(at(0.0, 0.0, 0.95).abs() < 1e-6); // air above
        assert!((at(0.0, 0.0, -0.6) - 0.2).abs() < 1e-6); // brain
        assert!((at(0.0, 0.89, 0.0) - 1.0).abs() < 0.02); // skull, front
        assert!((at(0.22, 0.0, 0.0) - 0.0).abs() < 1e-6); // ventricle
        assert!((at(0.0, 0.35, -0.15) - 0.3).abs() < 1e-6); // feature
                                                            // continuous across the skull: the isovalue is crossed within a few widths
        let mut prev = at(0.0, 0.0, 0.85);
        let mut crossings = 0;
        let steps = 2000;
        for i in 1..=steps {
            let z = 0.85 - 1.7 * i as f64 / steps as f64;
            let v = at(0.0, 0.0, z);
            assert!((v - prev).abs() < 0.1, "jump at z = {z}");
            if (v - ISOVALUE) * (prev - ISOVALUE) < 0.0 {
                crossings += 1;
            }
            prev = v;
        }
        assert_eq!(
            crossings, 4,
            "outer and inner skull surfaces, top and bottom"
        );
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let f = SheppLogan::new();
        let mut r = Rng::new(11);
        let mut tested = 0;
        while tested < 30 {
            let p = Point3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0));
            let (_, g) = f.value_and_gradient(&p);
            if g.norm() < 1e-3 && tested % 3 != 0 {
                continue; // mostly test near edges, where the gradient is large
            }
            let h = 1e-7;
            for ax in 0..3 {
                let mut e = Vector3::zeros();
                e[ax] = h;
                let fd = (f.value(&(p + e)) - f.value(&(p - e))) / (2.0 * h);
                assert!(
                    (fd - g[ax]).abs() < 1e-5 * (1.0 + g.norm()),
                    "{fd} vs {}",
                    g[ax]
                );
            }
            tested += 1;
        }
    }

    #[test]
    fn samples_gather_near_edges() {
        let f = SheppLogan::new();
        let d = f.sample(5000, 3);
        assert_eq!(d.len(), 5000);
        let near = |p: &Point3| f.gradient(p).norm() * EDGE_WIDTH > 0.01;
        let frac = d.positions().iter().filter(|p| near(p)).count() as f64 / 5000.0;
        let mut r = Rng::new(4);
        let uni = (0..5000)
            .filter(|_| {
                near(&Point3::new(
                    r.range(-1.0, 1.0),
                    r.range(-1.0, 1.0),
                    r.range(-1.0, 1.0),
                ))
            })
            .count() as f64
            / 5000.0;
        assert!(frac > 3.0 * uni, "{frac} vs uniform {uni}");
    }
}
