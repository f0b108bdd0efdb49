//! [`extract_share_into`]: each rank passes only its own share of the points (in situ: the
//! points a simulation's rank holds), and the run is the one-process run of the shares
//! concatenated in rank order.
//!
//! The shares are all-gathered first (the positions as three `f64` a point, then the values):
//! every rank then holds the whole data, as with [`extract_into`](super::extract_into), and
//! the run goes on as there. What this spares the caller is the gather and the duplicate
//! merge of its own; what it does not spare yet is the whole data on every rank
//! (docs/DISTRIBUTED.md, "Per-rank input").

use super::comm;
use super::{agree, extract_into_inner, DistributedError, DistributedOptions, DistributedReport};
use crate::pipeline::Options;
use crate::Error;
use isoscatter_contour::Sink;
use isoscatter_core::{DataError, DuplicatePolicy, Params, Point3, ScatteredData};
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
/// rank's share may be empty), validated and merged as [`ScatteredData::with_policy`] does
/// on one machine, so that rank 0's sink receives what [`crate::extract_into`] would send it
/// for that data. The isovalues, parameters and options are the same on every rank.
///
/// Every rank holds the whole data during the run (the shares are all-gathered: 48 bytes a
/// point at the gather's peak, 32 after it).
///
/// # Errors
/// As [`extract_into`](super::extract_into); besides:
/// - a share whose positions and values differ in length is
///   [`DataError::LengthMismatch`] on its rank ([`DistributedError::Pipeline`]) and
///   [`DistributedError::OtherRank`] on the others, before anything is gathered;
/// - more than 2^31 − 1 coordinates in all (715,827,882 points) is
///   [`DataError::InvalidParameter`] on every rank, before anything is gathered;
/// - invalid data (a non-finite coordinate or value, too few or degenerate points, duplicates
///   that conflict under [`DuplicatePolicy::Error`]) is the same [`DataError`] on every rank,
///   its index counted in the shares concatenated in rank order (ranks that pass different
///   policies may disagree: those whose merge succeeded get [`DistributedError::OtherRank`],
///   and a difference that merges on every rank is [`DistributedError::InputMismatch`]).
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
    let own = comm.duplicate();
    let data = gather(&own, share)?;
    let n = share.positions.len() as u64;
    let size = own.size() as u64;
    // the lengths' agreement and the merge's (4 bytes each), the two counts (8 bytes each),
    // the coordinates and values (32 bytes a point)
    let peers = size - 1;
    let moved = (
        (24 + 32 * n) * peers,
        24 * peers + 32 * (data.given as u64 - n),
    );
    extract_into_inner(
        &own,
        &data.data,
        isovalues,
        params,
        sink,
        options,
        distributed,
        moved,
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

/// The whole data, from every rank's share.
struct Gathered {
    data: ScatteredData,
    /// The points given, before merging.
    given: usize,
}

fn gather(comm: &SimpleCommunicator, share: Share<'_>) -> Result<Gathered, DistributedError> {
    let rank = comm.rank() as usize;
    let pipeline = |e: DataError| DistributedError::Pipeline {
        rank,
        source: Error::Data(e),
    };
    check_lengths(comm, share)?;
    let too_many = |coordinates: u64| {
        pipeline(DataError::InvalidParameter {
            name: "points",
            value: (coordinates / 3) as f64,
            reason: "more than 2^31 - 1 coordinates (715,827,882 points) to gather",
        })
    };
    let coords: Vec<f64> = share
        .positions
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .collect();
    let (coords, _) = comm::all_gather_concat(comm, &coords).map_err(too_many)?;
    let positions: Vec<Point3> = coords
        .chunks_exact(3)
        .map(|c| Point3::new(c[0], c[1], c[2]))
        .collect();
    drop(coords);
    let (values, _) = comm::all_gather_concat(comm, share.values).map_err(|n| too_many(3 * n))?;
    let given = positions.len();
    // the same on every rank when the ranks pass the same policy; agreed, so that ranks that
    // do not still fail together
    let data = ScatteredData::with_policy(positions, values, share.duplicates).map_err(pipeline);
    let data = agree(comm, "input", data)?;
    Ok(Gathered { data, given })
}
