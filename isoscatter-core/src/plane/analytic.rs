//! Analytic 2D fields with exact gradients, for tests, examples and benchmarks:
//! [`CircleDistance`] (exact distance to its zero set) and [`Franke`], the classic
//! scattered-data test function (Franke 1979).

use crate::geometry::{Point2, Vector2};
use crate::ScalarField;

/// Signed distance to a circle: `|p - center| - radius` (negative inside).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleDistance {
    /// The circle's centre.
    pub center: Point2,
    /// The circle's radius.
    pub radius: f64,
}

impl ScalarField<2> for CircleDistance {
    fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2) {
        let d = p - self.center;
        let r = d.norm();
        let g = if r > 0.0 { d / r } else { Vector2::zeros() };
        (r - self.radius, g)
    }
}

/// Franke's function on the unit square (Franke 1979; values in about `[0, 1.22]`):
///
/// `0.75 e^{-((9x-2)² + (9y-2)²)/4} + 0.75 e^{-(9x+1)²/49 - (9y+1)/10}
///  + 0.5 e^{-((9x-7)² + (9y-3)²)/4} - 0.2 e^{-(9x-4)² - (9y-7)²}`.
///
/// ```
/// use isoscatter_core::plane::{analytic::Franke, Point2};
/// use isoscatter_core::ScalarField;
/// let v = Franke.value(&Point2::new(0.5, 0.5));
/// assert!((v - 0.3258).abs() < 1e-4); // 0.0330 + 0.2334 + 0.0597 - 0.0003
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Franke;

impl ScalarField<2> for Franke {
    fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2) {
        let (x, y) = (9.0 * p.x, 9.0 * p.y);
        let t1 = 0.75 * (-((x - 2.0).powi(2) + (y - 2.0).powi(2)) / 4.0).exp();
        let t2 = 0.75 * (-(x + 1.0).powi(2) / 49.0 - (y + 1.0) / 10.0).exp();
        let t3 = 0.5 * (-((x - 7.0).powi(2) + (y - 3.0).powi(2)) / 4.0).exp();
        let t4 = -0.2 * (-(x - 4.0).powi(2) - (y - 7.0).powi(2)).exp();
        // d/dx of each term (then times 9 for the inner scaling).
        let gx = t1 * (-(x - 2.0) / 2.0)
            + t2 * (-2.0 * (x + 1.0) / 49.0)
            + t3 * (-(x - 7.0) / 2.0)
            + t4 * (-2.0 * (x - 4.0));
        let gy = t1 * (-(y - 2.0) / 2.0)
            + t2 * (-1.0 / 10.0)
            + t3 * (-(y - 3.0) / 2.0)
            + t4 * (-2.0 * (y - 7.0));
        (t1 + t2 + t3 + t4, Vector2::new(9.0 * gx, 9.0 * gy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn check_gradient(f: &impl ScalarField<2>, p: Point2) {
        let h = 1e-6;
        let (_, g) = f.value_and_gradient(&p);
        for a in 0..2 {
            let mut e = Vector2::zeros();
            e[a] = h;
            let fd = (f.value(&(p + e)) - f.value(&(p - e))) / (2.0 * h);
            assert_relative_eq!(g[a], fd, epsilon = 1e-6, max_relative = 1e-6);
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let c = CircleDistance {
            center: Point2::new(0.5, 0.4),
            radius: 0.3,
        };
        for &(x, y) in &[(0.1, 0.2), (0.7, 0.9), (0.45, 0.33), (0.9, 0.1)] {
            check_gradient(&Franke, Point2::new(x, y));
            check_gradient(&c, Point2::new(x, y));
        }
    }

    #[test]
    fn franke_known_values() {
        // Franke's maximum sits near (0.2, 0.2) at about 1.22.
        let v = Franke.value(&Point2::new(2.0 / 9.0, 2.0 / 9.0));
        assert!(v > 1.1 && v < 1.3, "{v}");
        assert_relative_eq!(
            Franke.value(&Point2::new(0.5, 0.5)),
            0.325_76,
            epsilon = 1e-4
        );
    }
}
