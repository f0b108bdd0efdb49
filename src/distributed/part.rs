//! [`build_share_part`]: a rank's part of the interpolant of the shares, assembled from the
//! placed nodes and their fits **without any rank holding an octree of all the points**:
//! the third piece of per-rank input (docs/DISTRIBUTED.md, "Not done"), after
//! [`plan_shares`](super::plan_shares) and [`place_shares`](super::place_shares).
//!
//! Every rank gives the regions of all the ranks (the same list on every rank). Then:
//!
//! 1. the placement of [`place_shares`](super::place_shares), in which every rank receives,
//!    besides the points of the balls of the nodes it fits, those of the balls of the nodes
//!    its region needs (whose sphere may meet it: [`Region::holds_node`]);
//! 2. each rank fits the nodes it owns that another rank's region needs (and those no
//!    region needs, for the kernel's choice below), and sends each
//!    other rank the fits of those its region needs, in the placement's order (an
//!    all-to-all);
//! 3. each rank replays the placement's cells from the node list for its region
//!    ([`PlacementSteps::skeleton`]), takes each kept node's points from an octree of the
//!    points it holds (the one-process ball, in its order), and lays out the part
//!    ([`MpuField::from_placed_fits`]), each node's fit from the owner's words or, for its
//!    own other nodes, made there straight into the part's terms;
//! 4. one all-reduce of the smallest `c²` of the fits gives every part the whole field's
//!    kernel.
//!
//! The part then evaluates inside its region as the one-process field does, bit for bit
//! (tested at 1, 2 and 3 ranks, `tests/mpi.rs`, parts), and [`build_run_part`] builds it
//! for the regions of a run, from the plan's grid alone (the run's own parts: tested):
//! the part each rank of [`extract_share_into`](super::extract_share_into) contours with.

use super::comm;
use super::placement::{place_inner, Placed, Regions};
use super::share::Share;
use super::FirstMargin;
use super::{DistributedError, SharePlacement};
use isoscatter_contour::ContourParams;
use isoscatter_core::Params;
use isoscatter_interp::internals::FIT_SHEPARD;
use isoscatter_interp::{MpuField, MpuOptions, Region};
use mpi::collective::SystemOperation;
use mpi::topology::{Communicator, SimpleCommunicator};

/// A rank's part of the shares' interpolant ([`build_share_part`]).
#[derive(Debug)]
#[non_exhaustive]
pub struct SharePart {
    /// The placement it was assembled from: its node list and owned nodes. Its `fits` are
    /// those of the nodes [`exported`](Self::exported), in that order (the part fitted the
    /// other owned nodes itself); its held points and values are empty: the part's point table
    /// holds the points (in Morton order), and the fits their values.
    pub placement: SharePlacement,
    /// The owned nodes whose fits are in the placement's `fits` (indices into its node list,
    /// ascending): those another rank's region needs, and those this rank's does not.
    pub exported: Vec<usize>,
    /// This rank's region (unit-cube coordinates of the plan's normalization).
    pub region: Region,
    /// The part of the field for this rank's region, with the whole field's kernel.
    pub field: MpuField,
    /// The nodes of the part whose fits came from other ranks.
    pub imported: usize,
    /// The bytes of fits this rank sent to other ranks.
    pub fit_bytes_sent: u64,
    /// The bytes of fits this rank received from other ranks.
    pub fit_bytes_received: u64,
    /// The wall seconds of the fits' exchange and the part's assembly.
    pub assembly_seconds: f64,
}

/// This rank's part of the interpolant of a run of `share` (one per rank of `comm`) with
/// `isovalues`, `params` and `options`, for `regions[rank]` (`regions`: every rank's region,
/// unit-cube coordinates, the same list on every rank), built from the points of the balls
/// the region needs and the fits of their owners: see the module's steps.
///
/// # Errors
/// As [`place_shares`](super::place_shares); a `regions` list whose length is not the
/// number of ranks is [`DistributedError::Pipeline`], and lists that differ between ranks
/// [`DistributedError::InputMismatch`], on every rank.
pub fn build_share_part<C: Communicator>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
    options: &MpuOptions,
    regions: &[Region],
) -> Result<SharePart, DistributedError> {
    build(
        comm,
        share,
        isovalues,
        params,
        options,
        Regions::Given(regions),
    )
}

/// [`build_share_part`] for the regions a run of the shares gives its ranks
/// ([`share_regions`](super::region::share_regions): from the plan's grid, with `params`,
/// the contouring's parameters `contour` if given, and the first margin `first`), computed
/// on every rank from the plan: the part of the interpolant each rank of
/// [`extract_share_into`](super::extract_share_into) builds, without gathering the shares.
///
/// # Errors
/// As [`build_share_part`].
pub fn build_run_part<C: Communicator>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
    options: &MpuOptions,
    contour: Option<ContourParams>,
    first: FirstMargin,
) -> Result<SharePart, DistributedError> {
    build(
        comm,
        share,
        isovalues,
        params,
        options,
        Regions::Run { contour, first },
    )
}

fn build<C: Communicator>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
    options: &MpuOptions,
    regions: Regions<'_>,
) -> Result<SharePart, DistributedError> {
    let _abort = super::launcher::AbortOnPanic::install();
    super::launcher::check_launcher_size()?;
    let own = comm.duplicate();
    let placed = place_inner(&own, share, isovalues, params, options, regions)?;
    assemble(&own, placed, options)
}

/// Steps 2-4 of [`build_share_part`]: this rank's part from its placement (with regions).
pub(super) fn assemble(
    own: &SimpleCommunicator,
    placed: Placed,
    options: &MpuOptions,
) -> Result<SharePart, DistributedError> {
    let (rank, size) = (own.rank() as usize, own.size() as usize);
    let Placed {
        placement,
        steps,
        owner,
        points,
        exported,
        regions,
    } = placed;
    let t = std::time::Instant::now();
    let nodes = &placement.nodes;
    let words = |i: usize| 6 + nodes[i].points;
    // 2. the fits of this rank's nodes that each other rank's region needs, in order
    let mut at = Vec::with_capacity(exported.len());
    let mut next = 0usize;
    for &i in &exported {
        at.push(next);
        next += words(i);
    }
    let outgoing: Vec<Vec<u64>> = (0..size)
        .map(|q| {
            if q == rank {
                return Vec::new();
            }
            let mut out = Vec::new();
            for (k, &i) in exported.iter().enumerate() {
                if regions[q].holds_node(&nodes[i].center, nodes[i].radius) {
                    out.extend_from_slice(&placement.fits[at[k]..at[k] + words(i)]);
                }
            }
            out
        })
        .collect();
    let fit_bytes_sent = 8 * outgoing.iter().map(|w| w.len() as u64).sum::<u64>();
    let incoming = comm::exchange_u64s(own, &outgoing);
    drop(outgoing);
    let fit_bytes_received = 8 * incoming.iter().map(|w| w.len() as u64).sum::<u64>();
    // where each needed node's fit lies: (node, stream, offset), ascending by node (this
    // rank's other nodes are fitted into the part)
    let mine = &regions[rank];
    let mut offset = vec![0usize; size];
    let mut own_k = 0usize;
    let mut located: Vec<(usize, u32, usize)> = Vec::new();
    for (i, n) in nodes.iter().enumerate() {
        let q = owner[i] as usize;
        if q == rank {
            if exported.get(own_k) == Some(&i) {
                located.push((i, q as u32, at[own_k]));
                own_k += 1;
            }
        } else if mine.holds_node(&n.center, n.radius) {
            located.push((i, q as u32, offset[q]));
            offset[q] += words(i);
        }
    }
    let short = (0..size).find(|&q| q != rank && offset[q] != incoming[q].len());
    // a node of this rank that no stream holds is fitted here; another rank's must be in
    // its stream (an empty slice, a size error, if not)
    let fit = |i: usize| match located.binary_search_by_key(&i, |e| e.0) {
        Ok(k) => {
            let (_, q, off) = located[k];
            let stream = if q as usize == rank {
                &placement.fits
            } else {
                &incoming[q as usize]
            };
            Some(stream.get(off..off + words(i)).unwrap_or(&[]))
        }
        Err(_) if owner[i] as usize == rank => None,
        Err(_) => Some(&[][..]),
    };
    // 3. the part, from the held points' octree and the fits
    let skeleton = match short {
        Some(q) => Err(DistributedError::Protocol {
            from: q,
            to: rank,
            reason: "the fits of the nodes of this rank's region",
        }),
        None => steps
            .skeleton(nodes, Some(mine))
            .map_err(|e| DistributedError::Pipeline {
                rank,
                source: crate::Error::Interp(e),
            }),
    };
    let field = skeleton.and_then(|skeleton| {
        MpuField::from_placed_fits(&steps, nodes, skeleton, points, fit).map_err(|e| {
            DistributedError::Pipeline {
                rank,
                source: crate::Error::Interp(e),
            }
        })
    });
    let imported = located.iter().filter(|e| e.1 as usize != rank).count();
    drop((incoming, located));
    // every rank learns whether any failed, before the kernel's reduction
    let mut field = super::agree(own, "preprocessing", field)?;
    // 4. the whole field's kernel: the smallest c² of the Hardy fits. Every node is fitted
    //    by one rank, into its part or into the words of another's, so the minimum over
    //    the ranks of the part's and the exported words' is the whole field's (the bits of
    //    non-negative floats order as the floats)
    let smallest = at
        .iter()
        .filter(|&&a| placement.fits[a + 5] & FIT_SHEPARD == 0)
        .map(|&a| f64::from_bits(placement.fits[a]))
        .fold(field.smallest_c2(), f64::min);
    let all = comm::all_reduce(own, &[smallest.to_bits()], SystemOperation::min());
    field.set_kernel(options.kernel, f64::from_bits(all[0]));
    let region = regions[rank].clone();
    Ok(SharePart {
        placement,
        exported,
        region,
        field,
        imported,
        fit_bytes_sent,
        fit_bytes_received,
        assembly_seconds: t.elapsed().as_secs_f64(),
    })
}
