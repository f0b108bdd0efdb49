//! [`Params`]: every parameter of the method, with the paper's defaults and their units.

use crate::binning::BinningRule;
use crate::error::DataError;

/// How Hardy's multiquadric constant `c` is chosen for each local RBF.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum HardyConstant {
    /// One `c` for every node, unit-cube units (the paper: 0.025).
    Fixed(f64),
    /// Per node, `factor ×` the mean nearest-neighbour distance of the node's points
    /// (Hardy's rule: factor 0.815).
    NearestNeighbour(f64),
    /// Per node, the best of `steps` factors of the mean nearest-neighbour distance, in a
    /// geometric ladder from `min` to `max`, by leave-one-out cross-validation: Rippa's rule
    /// gives every leave-one-out residual as `λ_i / (A⁻¹)_ii` from the same factorization,
    /// and the factor with the smallest sum of squared residuals is kept. Costs `steps`
    /// factorizations and inverses per node.
    CrossValidated {
        /// The smallest factor tried.
        min: f64,
        /// The largest factor tried (at least `min`).
        max: f64,
        /// How many factors (1 to 16); 1 is `NearestNeighbour(min)`.
        steps: u8,
    },
}

impl HardyConstant {
    /// The factors of the mean nearest-neighbour distance this rule tries, smallest first
    /// (empty for [`Fixed`](Self::Fixed)).
    pub fn factors(&self) -> impl Iterator<Item = f64> {
        let (min, max, steps) = match *self {
            HardyConstant::Fixed(_) => (1.0, 1.0, 0),
            HardyConstant::NearestNeighbour(f) => (f, f, 1),
            HardyConstant::CrossValidated { min, max, steps } => (min, max, steps),
        };
        let ratio = if steps > 1 {
            (max / min).powf(1.0 / f64::from(steps - 1))
        } else {
            1.0
        };
        (0..steps).map(move |k| {
            if k + 1 == steps {
                max
            } else {
                min * ratio.powi(i32::from(k))
            }
        })
    }
}

/// The parameters of the method. Lengths are in unit-cube units (the data's longest side is
/// 1, see [`Normalization`](crate::Normalization)) unless a field says otherwise.
///
/// [`Params::paper`] gives the paper's values where the paper gives one; `Params::default()` the same
/// except a tighter Newton tolerance (`newton_tol` 1e-5: the paper's 0.01 is 1 % of the domain).
///
/// # Examples
/// ```
/// let mut p = isoscatter_core::Params::default();
/// p.max_rbf_points = 60;
/// p.validate()?;
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Params {
    /// Sphere-of-influence radius of an interpolation node, as a multiple of the node's cell
    /// diagonal (paper and MPU: 0.75).
    pub alpha: f64,
    /// Hardy's multiquadric constant (paper: fixed 0.025).
    pub hardy_c: HardyConstant,
    /// N: an interpolation node whose sphere holds more points is subdivided (paper: 100).
    pub max_rbf_points: usize,
    /// A node whose sphere holds fewer points grows its radius until it holds this many
    /// (MPU: 15).
    pub min_rbf_points: usize,
    /// Newton projection stops when the next step would move less than this: every emitted
    /// point `x` satisfies `|F(x) - iso| <= newton_tol * |grad F(x)|` (paper: 0.01, coarse;
    /// default 1e-5, see the contouring crate's `DEFAULT_TOLERANCE`).
    pub newton_tol: f64,
    /// Newton projection gives up (and drops the sample) after this many steps.
    pub newton_max_iterations: u32,
    /// The binning grid level rule (paper: the median rule).
    pub binning: BinningRule,
    /// Width of a stencil in cells (paper: 3, stencils at stride `width - 1`).
    pub stencil_width: usize,
    /// The step of the lattice the surface is meshed on, unit-cube units; `None` ties it to
    /// the binning cell size (see the contouring crate for the rule).
    pub spacing: Option<f64>,
    /// Where the surface is emitted: by default only inside the data's bounding box.
    pub domain: Domain,
    /// A tighter trust region inside the domain, or `None` (the default): with `Some(k)`
    /// the surface is emitted only where a data point lies within `k` local data spacings
    /// ([`TrustRegion`](crate::TrustRegion)); elsewhere (holes in the data, beyond a non-convex boundary) the
    /// interpolant is extrapolation. `k` in `(0, 4]`.
    pub trust: Option<f64>,
    /// How many times the surface lattice's step may be halved where the surface is thinner
    /// than it (a shell, a gap or a fold the lattice would miss in part): 0 to 4, default 2.
    /// See the contouring crate's `ContourParams::max_refinement`.
    pub max_refinement: u32,
}

/// Where the surface is emitted.
///
/// The stencils cover a box `T` half a cell to a cell larger than the data's bounding box on
/// every side (the paper's surrounding layer); there the interpolant is extrapolated, and its
/// error is about ten times its error inside (measured on the analogs), so by default the
/// surface stops at the data's box.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum Domain {
    /// The data's bounding box (the default): no surface beyond the data's extent.
    #[default]
    DataBox,
    /// The whole covered box `T` (the paper's extent, with the extrapolated layer).
    CoveredBox,
}

impl Default for Params {
    /// The paper's parameters, except a tighter Newton tolerance (1e-5 instead of 0.01) and
    /// Hardy's c from the local point spacing (`NearestNeighbour(4.0)` instead of `Fixed(0.025)`).
    fn default() -> Self {
        Self {
            newton_tol: 1e-5,
            // Measured in isoscatter-interp (crate docs, example `measure between`): with the
            // interpolant's default linear term, lower error between the data points than 3.0
            // (the previous default) on the buckyball, silicium and head analogs and the
            // analytic fields, uniform and clustered; 5.0 is a few % better on the analogs but
            // worse on under-resolved Marschner–Lobb. NearestNeighbour(3.0) with
            // `Polynomial::None` keeps the previous field.
            hardy_c: HardyConstant::NearestNeighbour(4.0),
            ..Self::paper()
        }
    }
}

impl Params {
    /// The paper's parameters.
    pub fn paper() -> Self {
        Self {
            alpha: 0.75,
            hardy_c: HardyConstant::Fixed(0.025),
            max_rbf_points: 100,
            min_rbf_points: 15,
            newton_tol: 0.01,
            newton_max_iterations: 20,
            binning: BinningRule::default(),
            stencil_width: 3,
            spacing: None,
            domain: Domain::DataBox,
            trust: None,
            max_refinement: 2,
        }
    }

    /// Checks every parameter's range.
    ///
    /// # Errors
    /// [`DataError::InvalidParameter`] naming the first parameter out of range.
    pub fn validate(&self) -> Result<(), DataError> {
        let bad = |name, value, reason| {
            Err(DataError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        // At alpha <= 1/2 the spheres of a cell's children no longer cover the cell (the
        // sphere of radius alpha × diagonal around a cell's centre just reaches its corners at
        // 1/2): points lie in no sphere and the field jumps there.
        if !(self.alpha.is_finite() && self.alpha > 0.5) {
            return bad("alpha", self.alpha, "a number greater than 1/2");
        }
        let positive = |c: f64| c.is_finite() && c > 0.0;
        match self.hardy_c {
            HardyConstant::Fixed(c) | HardyConstant::NearestNeighbour(c) if !positive(c) => {
                return bad("hardy_c", c, "a positive number")
            }
            HardyConstant::CrossValidated { min, max, steps } => {
                if !positive(min) {
                    return bad("hardy_c", min, "a positive smallest factor");
                }
                if !(positive(max) && max >= min) {
                    return bad("hardy_c", max, "a largest factor at least the smallest");
                }
                if !(1..=16).contains(&steps) {
                    return bad("hardy_c", f64::from(steps), "1 to 16 steps");
                }
            }
            _ => {}
        }
        if self.max_rbf_points < 1 {
            return bad("max_rbf_points", self.max_rbf_points as f64, "at least 1");
        }
        if self.min_rbf_points > self.max_rbf_points {
            return bad(
                "min_rbf_points",
                self.min_rbf_points as f64,
                "at most max_rbf_points",
            );
        }
        if !(self.newton_tol.is_finite() && self.newton_tol > 0.0) {
            return bad("newton_tol", self.newton_tol, "a positive number");
        }
        if self.stencil_width < 2 {
            return bad("stencil_width", self.stencil_width as f64, "at least 2");
        }
        if self.max_refinement > 4 {
            return bad("max_refinement", self.max_refinement as f64, "at most 4");
        }
        if let Some(k) = self.trust {
            if !(k.is_finite() && k > 0.0 && k <= crate::trust::MAX_TRUST_FACTOR) {
                return bad("trust", k, "a factor in (0, 4] (local data spacings)");
            }
        }
        if let Some(h) = self.spacing {
            if !(h.is_finite() && h > 0.0) {
                return bad("spacing", h, "a positive number");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_must_exceed_one_half() {
        for (alpha, ok) in [
            (0.75, true),
            (0.500_001, true),
            (0.5, false),
            (0.45, false),
            (0.0, false),
            (f64::NAN, false),
        ] {
            let p = Params {
                alpha,
                ..Params::default()
            };
            assert_eq!(p.validate().is_ok(), ok, "alpha {alpha}");
        }
    }

    #[test]
    fn cross_validated_ladders_are_checked_and_geometric() {
        let cv = |min, max, steps| HardyConstant::CrossValidated { min, max, steps };
        for (rule, ok) in [
            (cv(1.0, 8.0, 4), true),
            (cv(2.0, 2.0, 1), true),
            (cv(0.0, 8.0, 4), false),
            (cv(4.0, 2.0, 3), false),
            (cv(1.0, 8.0, 0), false),
            (cv(1.0, 8.0, 17), false),
            (cv(1.0, f64::INFINITY, 3), false),
        ] {
            let p = Params {
                hardy_c: rule,
                ..Params::default()
            };
            assert_eq!(p.validate().is_ok(), ok, "{rule:?}");
        }
        let f: Vec<f64> = cv(1.0, 8.0, 4).factors().collect();
        assert_eq!(f.len(), 4);
        for (a, b) in f.iter().zip([1.0, 2.0, 4.0, 8.0]) {
            assert!((a - b).abs() < 1e-12, "{f:?}");
        }
        assert_eq!(f[3], 8.0);
        let one: Vec<f64> = HardyConstant::NearestNeighbour(3.0).factors().collect();
        assert_eq!(one, vec![3.0]);
        assert_eq!(HardyConstant::Fixed(0.025).factors().count(), 0);
    }
}
