//! [`Guarded`]: a rank's part of the interpolant, evaluated only inside its region.

use isoscatter_core::{Point3, ScalarField, Vector3};
use isoscatter_interp::{MpuField, Region};
use std::sync::atomic::{AtomicU64, Ordering};

/// A part of the interpolant ([`MpuField::from_octree_in_region`]) that evaluates inside its
/// region (the union of its reach's boxes) and, outside it, returns 0
/// without evaluating and counts the request. The regularization asks for every filler and
/// corner cell of the grid, of which a rank's stencils use only those of its region (the
/// others' values are never read); the contouring must ask for none outside.
#[derive(Debug)]
pub struct Guarded<'a> {
    field: &'a MpuField,
    region: &'a Region,
    outside: AtomicU64,
}

impl<'a> Guarded<'a> {
    /// `field` inside `region.reach`.
    pub fn new(field: &'a MpuField, region: &'a Region) -> Self {
        Self {
            field,
            region,
            outside: AtomicU64::new(0),
        }
    }

    /// The requests outside the region since the last call (and resets the count).
    pub fn take_outside(&self) -> u64 {
        self.outside.swap(0, Ordering::Relaxed)
    }

    #[inline]
    fn inside(&self, p: &Point3) -> bool {
        if self.region.contains(p) {
            true
        } else {
            self.outside.fetch_add(1, Ordering::Relaxed);
            false
        }
    }
}

impl ScalarField for Guarded<'_> {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        if self.inside(p) {
            self.field.value_and_gradient(p)
        } else {
            (0.0, Vector3::zeros())
        }
    }
    fn value(&self, p: &Point3) -> f64 {
        if self.inside(p) {
            self.field.value(p)
        } else {
            0.0
        }
    }
    fn gradient(&self, p: &Point3) -> Vector3 {
        self.value_and_gradient(p).1
    }
}
