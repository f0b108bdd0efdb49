//! The plane: the MPU blend of local 2D Hardy multiquadrics, a `ScalarField2`.
//!
//! [`MpuField2`] is the 2D twin of [`MpuField`](crate::MpuField) for scattered `(x, y, value)`
//! data: interpolation nodes at the cells of a quadtree over the unit square, each with a
//! disc of influence of radius `alpha ×` the cell diagonal (0.75) holding at most
//! `N = max_rbf_points` (100) data points (cells with more are subdivided) and at least
//! `min_rbf_points` (15) (discs with fewer grow to their 15th nearest point); a local Hardy
//! multiquadric per node, fitted with the same dense checked solve and the same per-node
//! Hardy constant as in 3D ([`HardyOptions`](crate::HardyOptions), `Params::hardy_c`); the
//! quadratic B-spline partition of unity `b(3 r / (2 R))`, exact gradient by the quotient
//! rule; the same [`MpuOptions`](crate::MpuOptions) and [`MpuStats`](crate::MpuStats).
//!
//! Entry points: [`MpuField2::build`] (the caller's coordinates, normalized into the unit
//! square with [`Normalization2`](isoscatter_core::plane::Normalization2)) and
//! [`MpuField2::from_unit_points`] (unit-square points and the box to cover, e.g. the binning
//! grid's). The field is a [`ScalarField2`](isoscatter_core::plane::ScalarField2) in
//! unit-square coordinates; wrap it in [`InWorld2`](isoscatter_core::plane::InWorld2) for
//! the data's coordinates.

mod block;
mod field;
mod placement;

pub use field::MpuField2;
