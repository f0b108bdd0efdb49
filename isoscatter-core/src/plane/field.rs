//! The plane's names for the dimension-generic field adapters of [`crate::ScalarField`]
//! (a field in the plane is a [`ScalarField<2>`](crate::ScalarField)).

use crate::field::{InUnitCube, InWorld};

/// A field in world coordinates seen from the unit square (gradient per unit-square length).
pub type InUnitSquare<F> = InUnitCube<F, 2>;

/// A field in unit-square coordinates (an interpolant of normalized data) seen from the
/// caller's coordinates.
pub type InWorld2<F> = InWorld<F, 2>;
