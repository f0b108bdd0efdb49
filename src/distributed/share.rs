//! [`extract_share_into`]: each rank passes only its own share of the points (in situ: the
//! points a simulation's rank holds), and the run is the one-process run of the shares
//! concatenated in rank order, **without any rank holding the whole data**.
//!
//! How a rank runs on its share: `shares_run.rs` (the plan, its windows' points, its part of
//! the interpolant, its stencils).

use super::{agree, extract_into_inner, Input};
use super::{DistributedError, DistributedOptions, DistributedReport};
use crate::pipeline::Options;
use crate::Error;
use isoscatter_contour::Sink;
use isoscatter_core::{DataError, DuplicatePolicy, Params, Point3};
use mpi::topology::{Communicator, SimpleCommunicator};

/// One rank's share of the data: its points' positions and values (index `i` of one is
/// index `i` of the other), and how duplicate positions are merged (the same on every rank).
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct Share<'a> {
    /// The positions of this rank's points.
    pub positions: &'a [Point3],
    /// Their values.
    pub values: &'a [f64],
    /// How points of equal positions (on one rank or on several) are merged.
    pub duplicates: DuplicatePolicy,
}

impl<'a> Share<'a> {
    /// A share merging duplicates by the default [`DuplicatePolicy::Average`].
    pub fn new(positions: &'a [Point3], values: &'a [f64]) -> Self {
        Self {
            positions,
            values,
            duplicates: DuplicatePolicy::default(),
        }
    }
}

/// As [`extract_into_with`](super::extract_into_with), where each rank of `comm` passes only
/// its own `share` of the points: the data are the shares concatenated in rank order (a
/// rank's share may be empty), validated and merged as
/// [`ScatteredData::with_policy`](isoscatter_core::ScatteredData::with_policy) does
/// on one machine, so that rank 0's sink receives what [`crate::extract_into`] would send it
/// for that data. The isovalues, parameters and options are the same on every rank.
///
/// No rank holds the whole data: a rank holds its share, the points of its Morton cells
/// (about `1/P` of the data), those of its stencil windows and of the balls of its region's
/// interpolation nodes, and its part of the interpolant; every rank holds the placement's
/// node list and the grid's per-cell arrays whole (the module `distributed` says what each
/// rank holds; docs/DISTRIBUTED.md measures it). `options.fit_progress` is not called on
/// this path (the fits are made during the placement, on every rank): it can neither
/// report nor cancel them.
///
/// # Errors
/// As [`extract_into`](super::extract_into); besides:
/// - a share whose positions and values differ in length is
///   [`DataError::LengthMismatch`] on its rank ([`DistributedError::Pipeline`]) and
///   [`DistributedError::OtherRank`] on the others, before anything is exchanged;
/// - invalid data (a non-finite coordinate or value, too few or degenerate points, duplicates
///   that conflict under [`DuplicatePolicy::Error`]) is the same [`DataError`] on every rank,
///   its index counted in the shares concatenated in rank order; shares of different
///   policies are [`DistributedError::InputMismatch`].
///
/// # Examples
/// ```no_run
/// use isoscatter::distributed::{self, Share};
/// use isoscatter::{Params, Point3, Surface};
/// # fn my_points() -> (Vec<Point3>, Vec<f64>) { (Vec::new(), Vec::new()) }
/// let universe = mpi::initialize().unwrap();
/// let world = universe.world();
/// let (positions, values) = my_points(); // this rank's part of the simulation
/// let mut surface = Surface::new();
/// let out = distributed::extract_share_into(&world, Share::new(&positions, &values), &[0.5],
///                                           &Params::default(), &mut surface,
///                                           Default::default(), Default::default())?;
/// // rank 0's `surface` holds the whole run's surface; every rank has `out.report`
/// # Ok::<(), isoscatter::distributed::DistributedError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn extract_share_into<C: Communicator, S: Sink + ?Sized>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    options: Options<'_>,
    distributed: DistributedOptions,
) -> Result<DistributedReport, DistributedError> {
    let _abort = super::launcher::AbortOnPanic::install();
    super::launcher::check_launcher_size()?;
    extract_into_inner(
        &comm.duplicate(),
        Input::Shares(share),
        isovalues,
        params,
        sink,
        options,
        distributed,
        (0, 0),
    )
}

/// Whether every rank's share has as many values as positions (agreed: a rank's
/// [`DataError::LengthMismatch`] is [`DistributedError::OtherRank`] on the others).
pub(super) fn check_lengths(
    comm: &SimpleCommunicator,
    share: Share<'_>,
) -> Result<(), DistributedError> {
    let lengths = if share.positions.len() == share.values.len() {
        Ok(())
    } else {
        Err(DistributedError::Pipeline {
            rank: comm.rank() as usize,
            source: Error::Data(DataError::LengthMismatch {
                positions: share.positions.len(),
                values: share.values.len(),
            }),
        })
    };
    agree(comm, "input", lengths)
}
