//! [`MpuOptions`]: the choices of the blended field that `isoscatter_core::Params` does not
//! hold (the paper's constants alpha, c, N and the minimum of 15 points are in `Params`).

use crate::kernel::Kernel;
use crate::solve::Factorization;
use isoscatter_core::Aabb;

/// The local interpolant placed at each interpolation node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum LocalMethod {
    /// Hardy's multiquadric RBF (the paper).
    #[default]
    Hardy,
    /// The local modified Shepard method (Franke & Nielson 1980) of the node's points with
    /// support radius twice the node's radius: no solve, interpolating, C¹ away from the
    /// data, flat at the data points.
    ModifiedShepard,
}

/// Options of [`MpuField`](crate::MpuField) beyond [`Params`](isoscatter_core::Params).
#[derive(Clone, Debug, PartialEq)]
pub struct MpuOptions {
    /// The local interpolant.
    pub local: LocalMethod,
    /// Fit each multiquadric with a constant term and `Σ λ = 0`. Default: no (the node's
    /// mean value is the offset instead, which also reproduces constants exactly); the two
    /// differ by 1–4 % in RMS error, in favour of no constant term on 6 of 8 measured cases
    /// (crate docs).
    pub constant_term: bool,
    /// The dense factorization of the local systems.
    pub factorization: Factorization,
    /// A local solve is accepted when its residual is at most this times the value spread of
    /// its points; otherwise refined, rescued, or replaced by the Shepard fallback.
    pub solve_tolerance: f64,
    /// The box (unit-cube coordinates) the interpolation nodes must cover. `None`: the box of
    /// the binning grid (`Params::binning`), which extends one cell beyond the data's bounding
    /// box on every side.
    pub domain: Option<Aabb>,
    /// The deepest level of an interpolation node's cell. A node still holding more than
    /// `max_rbf_points` at this level is fitted with all its points (and counted as
    /// oversized): only points closer than about `2^-max_level` get there.
    pub max_level: u8,
    /// The instructions that sum the multiquadric terms at evaluation. Default
    /// [`Kernel::Auto`]: the fastest this CPU runs; [`Kernel::Portable`] gives the same
    /// results on every machine running the same binary.
    pub kernel: Kernel,
}

impl Default for MpuOptions {
    fn default() -> Self {
        Self {
            local: LocalMethod::Hardy,
            constant_term: false,
            factorization: Factorization::PartialPivLu,
            solve_tolerance: 1e-9,
            domain: None,
            max_level: 40,
            kernel: Kernel::Auto,
        }
    }
}
