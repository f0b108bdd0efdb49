//! The top-level error: every stage's error, chained.

/// An error of the pipeline, from any stage; [`std::error::Error::source`] gives the stage's
/// own error with the place where it broke.
///
/// # Examples
/// ```
/// use isoscatter::{core::datasets, Error, Params, ScatteredData};
/// let pts = datasets::uniform_cube(500, 1);
/// let vals = vec![1.0; pts.len()];
/// let data = ScatteredData::new(pts, vals)?;
/// let mut params = Params::default();
/// params.alpha = -1.0; // out of range
/// match isoscatter::extract(&data, &[0.5], &params) {
///     Err(e @ Error::Data(_)) => {
///         // the whole chain, as a command line prints it
///         let mut text = e.to_string();
///         let mut cause = std::error::Error::source(&e);
///         while let Some(c) = cause {
///             text += &format!(": {c}");
///             cause = c.source();
///         }
///         assert!(text.contains("alpha"), "{text}");
///     }
///     other => panic!("{other:?}"),
/// }
/// # Ok::<(), isoscatter::Error>(())
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The data or the parameters (validation, normalization, octree, binning grid).
    #[error("data: {0}")]
    Data(#[from] isoscatter_core::DataError),
    /// Building the interpolant.
    #[error("interpolant: {0}")]
    Interp(#[from] isoscatter_interp::InterpError),
    /// Building the stencils (regularization, tetrahedrization).
    #[error("domain cover: {0}")]
    Mesh(#[from] isoscatter_mesh::MeshError),
    /// Contouring (parameters, the sink, cancellation).
    #[error("contouring: {0}")]
    Contour(#[from] isoscatter_contour::ContourError),
}
