//! Analytic scalar fields with exact gradients, for tests, examples and benchmarks.
//!
//! Each implements [`ScalarField`]; the distance fields ([`SphereDistance`], [`TorusDistance`])
//! give the exact Euclidean distance to their zero set, so that the error of an extracted
//! isosurface can be measured exactly.

use crate::field::ScalarField;
use crate::geometry::{Point3, Vector3};
use std::f64::consts::PI;

/// Signed distance to a sphere: `|p - center| - radius` (negative inside).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereDistance {
    /// The sphere's centre.
    pub center: Point3,
    /// The sphere's radius.
    pub radius: f64,
}

impl ScalarField for SphereDistance {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let d = p - self.center;
        let r = d.norm();
        let g = if r > 0.0 { d / r } else { Vector3::zeros() };
        (r - self.radius, g)
    }
}

/// Signed distance to a torus around the z axis through `center`:
/// `sqrt((sqrt(x² + y²) - major)² + z²) - minor`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorusDistance {
    /// The torus's centre.
    pub center: Point3,
    /// Distance from the axis to the tube's centre line.
    pub major: f64,
    /// The tube's radius.
    pub minor: f64,
}

impl ScalarField for TorusDistance {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let d = p - self.center;
        let rho = (d.x * d.x + d.y * d.y).sqrt();
        let qx = rho - self.major;
        let q = (qx * qx + d.z * d.z).sqrt();
        let mut g = Vector3::zeros();
        if q > 0.0 {
            if rho > 0.0 {
                g.x = qx / q * d.x / rho;
                g.y = qx / q * d.y / rho;
            }
            g.z = d.z / q;
        }
        (q - self.minor, g)
    }
}

/// The gyroid `sin(kx) cos(ky) + sin(ky) cos(kz) + sin(kz) cos(kx)`, `k = 2π / period`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gyroid {
    /// The spatial period.
    pub period: f64,
}

impl ScalarField for Gyroid {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let k = 2.0 * PI / self.period;
        let (sx, cx) = (k * p.x).sin_cos();
        let (sy, cy) = (k * p.y).sin_cos();
        let (sz, cz) = (k * p.z).sin_cos();
        let v = sx * cy + sy * cz + sz * cx;
        let g = Vector3::new(cx * cy - sz * sx, -sx * sy + cy * cz, -sy * sz + cz * cx) * k;
        (v, g)
    }
}

/// The Marschner–Lobb test function on `[-1, 1]^3` (Marschner & Lobb 1994):
/// `ρ = (1 - sin(πz/2) + α (1 + cos(2π f_M cos(πr/2)))) / (2 (1 + α))`, `r = sqrt(x² + y²)`.
/// The classic isovalue is 0.5.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarschnerLobb {
    /// The frequency `f_M` (classically 6).
    pub fm: f64,
    /// The amplitude `α` (classically 0.25).
    pub alpha: f64,
}

impl Default for MarschnerLobb {
    fn default() -> Self {
        Self {
            fm: 6.0,
            alpha: 0.25,
        }
    }
}

impl ScalarField for MarschnerLobb {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let (a, fm) = (self.alpha, self.fm);
        let r = (p.x * p.x + p.y * p.y).sqrt();
        let (sz, cz) = (PI * p.z / 2.0).sin_cos();
        let (sr, cr) = (PI * r / 2.0).sin_cos();
        let arg = 2.0 * PI * fm * cr;
        let (sa, ca) = arg.sin_cos();
        let den = 2.0 * (1.0 + a);
        let v = (1.0 - sz + a * (1.0 + ca)) / den;
        // d/dr cos(2π fm cos(πr/2)) = sin(arg) · 2π fm · sin(πr/2) · π/2
        let dr = a * sa * 2.0 * PI * fm * sr * PI / 2.0 / den;
        let dz = -(PI / 2.0) * cz / den;
        let (gx, gy) = if r > 0.0 {
            (dr * p.x / r, dr * p.y / r)
        } else {
            (0.0, 0.0)
        };
        (v, Vector3::new(gx, gy, dz))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_gradient(f: &dyn ScalarField, p: Point3) {
        let h = 1e-6;
        let (_, g) = f.value_and_gradient(&p);
        for a in 0..3 {
            let mut e = Vector3::zeros();
            e[a] = h;
            let fd = (f.value(&(p + e)) - f.value(&(p - e))) / (2.0 * h);
            assert!(
                (fd - g[a]).abs() < 1e-5 * (1.0 + g.norm()),
                "axis {a}: {fd} vs {}",
                g[a]
            );
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let pts = [
            Point3::new(0.3, -0.2, 0.1),
            Point3::new(-0.7, 0.4, 0.55),
            Point3::new(0.11, 0.5, -0.9),
        ];
        let sphere = SphereDistance {
            center: Point3::new(0.1, 0.0, 0.0),
            radius: 0.5,
        };
        let torus = TorusDistance {
            center: Point3::origin(),
            major: 0.5,
            minor: 0.2,
        };
        let gyroid = Gyroid { period: 0.7 };
        let ml = MarschnerLobb::default();
        for p in pts {
            check_gradient(&sphere, p);
            check_gradient(&torus, p);
            check_gradient(&gyroid, p);
            check_gradient(&ml, p);
        }
    }

    #[test]
    fn distance_fields_are_distances() {
        let torus = TorusDistance {
            center: Point3::origin(),
            major: 0.5,
            minor: 0.2,
        };
        assert!((torus.value(&Point3::new(0.7, 0.0, 0.0))).abs() < 1e-15);
        assert!((torus.value(&Point3::new(0.0, 0.5, 0.5)) - 0.3).abs() < 1e-15);
        let s = SphereDistance {
            center: Point3::origin(),
            radius: 1.0,
        };
        assert_eq!(s.value(&Point3::new(0.0, 3.0, 0.0)), 2.0);
    }
}
