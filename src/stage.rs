//! [`Stage`]: the stages of a run, in order, as reported to [`Options::stage`](crate::Options).

/// A stage of [`extract_into`](crate::extract_into), announced when it starts.
///
/// # Examples
/// ```
/// use isoscatter::{core::datasets, Options, Params, Point3, ScatteredData, Stage, Surface};
/// let pts = datasets::uniform_cube(2000, 2);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let mut seen = Vec::new();
/// let mut on_stage = |s: Stage| seen.push(s);
/// let mut opts = Options::default();
/// opts.stage = Some(&mut on_stage);
/// isoscatter::extract_into(&data, &[0.3], &Params::default(), &mut Surface::new(), opts)?;
/// assert_eq!(seen, [Stage::Octree, Stage::LocalFits, Stage::Regularization, Stage::Contouring]);
/// # Ok::<(), isoscatter::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Stage {
    /// Normalization, the octree and the binning grid.
    Octree,
    /// The interpolant: node placement and the local fits (skipped for a caller's field).
    LocalFits,
    /// The stencils' plan and the values of their filler and corner points.
    Regularization,
    /// Contouring the stencils (reported further by [`Options::progress`](crate::Options)).
    Contouring,
}

impl Stage {
    /// A short name for messages (`local fits`).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Octree => "octree",
            Stage::LocalFits => "local fits",
            Stage::Regularization => "regularization",
            Stage::Contouring => "contouring",
        }
    }
}
