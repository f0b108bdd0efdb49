//! [`FieldSpace`]: what a blended field stores differently in each dimension, so that one
//! [`MpuField<D>`](crate::MpuField) serves space (`D = 3`) and the plane (`D = 2`).

use crate::{InterpError, MpuField, MpuOptions};
use isoscatter_core::{Dim, Params, Point, ScatteredData};

/// The per-dimension storage of a [`MpuField`](crate::MpuField), implemented by `Dim<3>` and
/// `Dim<2>` only (sealed): the point location of the nodes and the layout of their terms.
///
/// | | `Dim<3>` | `Dim<2>` |
/// |---|---|---|
/// | locator | a dense grid of root cells over the placement's octree cells, each leaf cell listing the nodes whose sphere meets it | the same over the placement's quadtree cells, for the points of the domain box |
/// | terms | a point table and `(point, coefficient)` terms for the run-time-chosen SIMD kernels ([`Kernel`](crate::Kernel)) | `x`, `y`, coefficient arrays summed in blocks of four |
///
/// The rest of the field (the node hierarchy, the blend and its gradient, the extension beyond
/// the covered box, the statistics) is one code for both.
pub trait FieldSpace<const D: usize>: sealed::Sealed {
    /// The point location of the nodes.
    type Locator: std::fmt::Debug + Send + Sync;
    /// The nodes' points and coefficients.
    type Terms: std::fmt::Debug + Send + Sync;

    /// [`MpuField::build_with`] in this dimension.
    #[doc(hidden)]
    fn build_with(
        data: &ScatteredData<D>,
        params: &Params,
        options: &MpuOptions,
    ) -> Result<MpuField<D>, InterpError>
    where
        Dim<D>: FieldSpace<D>;

    /// [`MpuField::from_unit_points`] in this dimension.
    #[doc(hidden)]
    fn from_unit_points(
        points: &[Point<D>],
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<MpuField<D>, InterpError>
    where
        Dim<D>: FieldSpace<D>;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for isoscatter_core::Dim<3> {}
    impl Sealed for isoscatter_core::Dim<2> {}
}

impl FieldSpace<3> for Dim<3> {
    type Locator = crate::locator::Locator;
    type Terms = crate::block::Soa;

    fn build_with(
        data: &ScatteredData<3>,
        params: &Params,
        options: &MpuOptions,
    ) -> Result<MpuField<3>, InterpError> {
        MpuField::<3>::build_with_in_space(data, params, options)
    }

    fn from_unit_points(
        points: &[Point<3>],
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<MpuField<3>, InterpError> {
        MpuField::<3>::from_unit_points_in_space(points, values, params, options)
    }
}

impl FieldSpace<2> for Dim<2> {
    type Locator = crate::plane::locator::Locator;
    type Terms = crate::plane::block::Soa2;

    fn build_with(
        data: &ScatteredData<2>,
        params: &Params,
        options: &MpuOptions,
    ) -> Result<MpuField<2>, InterpError> {
        MpuField::<2>::build_with_in_plane(data, params, options)
    }

    fn from_unit_points(
        points: &[Point<2>],
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<MpuField<2>, InterpError> {
        MpuField::<2>::from_unit_points_in_plane(points, values, params, options)
    }
}
