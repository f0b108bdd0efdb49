//! The plane's name for [`ScatteredData`](crate::ScatteredData) in two dimensions.

/// Scattered data in the plane: `ScatteredData<2>` (at least 3 distinct points, not all
/// collinear).
pub type ScatteredData2 = crate::data::ScatteredData<2>;
