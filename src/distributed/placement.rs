//! [`place_shares`]: the placement of the interpolation nodes of the ranks' shares, computed
//! **without any rank holding more than about `1/P` of the points**: the second piece of
//! per-rank input (docs/DISTRIBUTED.md, "Not done"), after [`plan_shares`](super::plan_shares).
//!
//! After the plan's redistribution each rank holds the distinct points of a contiguous range
//! of Morton cells, and builds an octree of those alone. The ranks then walk the placement's
//! tree together, level by level, every rank the same cells in the same order:
//!
//! 1. each rank counts the points of its octree in every cell's ball (stopping above
//!    `max_points`), and one all-reduce sums the counts: a cell is split exactly when the
//!    whole data's ball holds more than `max_points` (a stopped count is above it, and so is
//!    any sum with it; a sum at most `max_points` has no stopped term);
//! 2. for the nodes whose ball holds fewer than `min_points`, each rank finds its own
//!    `min_points` nearest squared distances, and an all-gather merges them: the
//!    `min_points`-th smallest of the union is the whole data's `min_points`-th nearest,
//!    from which the grown radius follows by the placement's own formula;
//! 3. each node's points in its final ball are counted and summed (what its fit will hold).
//!
//! The decisions and radii are the placement's own functions
//! ([`PlacementSteps`]), so the nodes are the one-process placement's, bit for bit; a test
//! compares them at 1, 2 and 3 ranks (`tests/mpi.rs`, shares). Every rank ends with the whole
//! placement's nodes (centre, radius, level, growth, count: 48 bytes a node).
//!
//! Then the points for the fits: a node is fitted by the rank that holds its centre's Morton
//! cell (the layer's nodes by the nearest cell's), and every rank sends each other the points
//! of its own that lie in a ball of a node that rank fits, each point once (32 bytes). A rank
//! then holds its own points and those (the fits' halo): the points of the balls of the
//! nodes it fits, in the one-process placement's order in an octree of them (tested, node
//! for node). Each rank then fits its nodes from those points alone, bit for bit the
//! one-process fits (tested); [`build_share_part`](super::build_share_part) assembles a
//! rank's part of the interpolant from the nodes and fits.

use super::comm;
use super::plan::{plan_inner, Held};
use super::share::Share;
use super::{hash, DistributedError, SharePlan};
use isoscatter_core::{Octree, Params, QUERY_LEAF_SIZE};
use isoscatter_interp::internals::{
    check_domain, FitScratch, HeldPoints, NodeSummary, PlacementSteps, StepCell,
};
use isoscatter_interp::{MpuOptions, Region};
use mpi::collective::SystemOperation;
use mpi::topology::{Communicator, SimpleCommunicator};
use rayon::prelude::*;

/// The placement of the shares' interpolation nodes ([`place_shares`]).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SharePlacement {
    /// The plan of the same shares (the binning grid's box is the placement's domain, unless
    /// the options give one).
    pub plan: SharePlan,
    /// Every node of the placement, in its order (breadth first), the same on every rank.
    pub nodes: Vec<NodeSummary>,
    /// The levels of the placement's tree (one round of reductions each).
    pub levels: usize,
    /// The bytes this rank sent in the placement's reductions and gathers.
    pub bytes_sent: u64,
    /// The nodes this rank fits (indices into [`nodes`](Self::nodes), ascending): those whose
    /// centre lies in its Morton cells (the layer's in the nearest cell's).
    pub owned: Vec<usize>,
    /// The points this rank holds for its fits, unit-cube coordinates: its own Morton cells'
    /// and every other point in the ball of a node it fits, received from their holders, each
    /// once; its own first, then the received in rank order of their senders, each sender's
    /// in its order. A ball's points in
    /// an octree of these are the one-process placement's, in its order (the octree orders
    /// them by Morton code, and points of one code lie in one split cell, on one holder,
    /// which sends them in its order: the ascending global order).
    pub held: Vec<isoscatter_core::Point3>,
    /// The value of each held point.
    pub held_values: Vec<f64>,
    /// How many of the held points were received from other ranks (the halo of the fits).
    pub received: usize,
    /// The bytes this rank sent of points for other ranks' fits (32 a point).
    pub point_bytes_sent: u64,
    /// The fits of the nodes this rank fits, in the order of [`owned`](Self::owned), as
    /// [`PlacementSteps::fit_words`] writes them: per node the bits of its `c²`, offset,
    /// slope (3), a flag word (bit 0 Shepard, as
    /// [`MpuField::export_fits`](isoscatter_interp::MpuField::export_fits)' flag; bits 1 and
    /// 2 a rescued and a retried solve) and one coefficient a point of its ball.
    pub fits: Vec<u64>,
    /// The wall seconds of this rank's fits (the held points' octree included).
    pub fit_seconds: f64,
}

/// The placement of the interpolation nodes of a run of `share` (one per rank of `comm`)
/// with `isovalues`, `params` and `options` (alpha, the node sizes, the deepest level, the
/// domain: by default the binning grid's box), computed without gathering the
/// points: each rank holds its share and the points of its Morton cells (as in
/// [`plan_shares`](super::plan_shares)) and an octree of those.
///
/// # Errors
/// As [`plan_shares`](super::plan_shares); options that differ between ranks are
/// [`DistributedError::InputMismatch`], and an explicit domain that is not one
/// ([`InterpError::BadDomain`](isoscatter_interp::InterpError::BadDomain)) is
/// [`DistributedError::Pipeline`], on every rank.
pub fn place_shares<C: Communicator>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
    options: &MpuOptions,
) -> Result<SharePlacement, DistributedError> {
    let _abort = super::launcher::AbortOnPanic::install();
    super::launcher::check_launcher_size()?;
    let own = comm.duplicate();
    Ok(place_inner(&own, share, isovalues, params, options, Regions::None)?.placement)
}

/// The regions of a placement's parts ([`place_inner`]).
pub(super) enum Regions<'a> {
    /// No parts: the placement and fits alone.
    None,
    /// Every rank's region, given.
    Given(&'a [Region]),
    /// The regions of a run of the shares ([`share_regions`](super::region::share_regions)).
    Run {
        contour: Option<isoscatter_contour::ContourParams>,
        first: super::FirstMargin,
    },
}

/// What [`place_inner`] leaves for the assembly of a part
/// ([`build_share_part`](super::build_share_part)).
pub(super) struct Placed {
    pub placement: SharePlacement,
    pub steps: PlacementSteps,
    /// The rank that fits each node.
    pub owner: Vec<u32>,
    /// The held points, in an octree.
    pub points: HeldPoints,
    /// The nodes whose fits are in the placement's `fits`, ascending: the owned ones, or
    /// with regions those another rank's region needs or this rank's does not.
    pub exported: Vec<usize>,
    /// Every rank's region (none without).
    pub regions: Vec<Region>,
}

/// [`place_shares`] on a duplicated communicator; with `regions` (one per rank, the same on
/// every rank), every rank also receives the points of the balls of the nodes its region
/// needs ([`Region::holds_node`]), not only of those it fits.
pub(super) fn place_inner(
    own: &SimpleCommunicator,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
    options: &MpuOptions,
    regions: Regions<'_>,
) -> Result<Placed, DistributedError> {
    let (plan, held) = plan_inner(own, share, isovalues, params)?;
    place_held(own, plan, held, params, options, regions)
}

/// [`place_inner`] after the plan: from the plan and what this rank holds after it.
pub(super) fn place_held(
    own: &SimpleCommunicator,
    plan: SharePlan,
    held: Held,
    params: &Params,
    options: &MpuOptions,
    regions: Regions<'_>,
) -> Result<Placed, DistributedError> {
    let rank = own.rank() as usize;
    let data_error = |source| DistributedError::Pipeline {
        rank,
        source: crate::Error::Data(source),
    };
    // the same plan on every rank, so the same regions (or the same error)
    let regions: Option<Vec<Region>> = match regions {
        Regions::None => None,
        Regions::Given(r) => Some(r.to_vec()),
        Regions::Run { contour, first } => {
            Some(super::region::share_regions(&plan, params, contour, first).map_err(data_error)?)
        }
    };
    let regions = regions.as_deref();
    // the options (and regions) must be every rank's (else the ranks would walk different
    // trees, or wait for points nobody sends)
    let print = hash::text_fingerprint(&format!("{options:?} {regions:?}"));
    let all = comm::all_gather_u64s(own, &[print]);
    if let Some(rank) = all.iter().position(|p| p != &all[0]) {
        return Err(DistributedError::InputMismatch {
            rank,
            what: "interpolant options or regions",
        });
    }
    // after the ranks agree on the regions: a wrong length is then every rank's
    if regions.is_some_and(|r| r.len() != own.size() as usize) {
        return Err(data_error(isoscatter_core::DataError::InvalidParameter {
            name: "regions",
            value: regions.map_or(0, <[Region]>::len) as f64,
            reason: "one region per rank",
        }));
    }
    // the field's domain: the options' (the same on every rank), else the grid's box
    let domain = options.domain.unwrap_or(held.domain);
    check_domain(&domain).map_err(|e| DistributedError::Pipeline {
        rank,
        source: crate::Error::Interp(e),
    })?;
    let tree = Octree::with_leaf_size(&held.unit, QUERY_LEAF_SIZE);
    let steps = PlacementSteps::new(params, options, domain, plan.points());
    let (nodes, levels, bytes_sent) = walk(own, &tree, &steps);
    let owner: Vec<u32> = nodes
        .par_iter()
        .map(|n| held.holder(&n.center) as u32)
        .collect();
    let owned: Vec<usize> = (0..nodes.len())
        .filter(|&i| owner[i] as usize == rank)
        .collect();
    let wants = |q: usize, i: usize| {
        owner[i] as usize == q
            || regions.is_some_and(|r| r[q].holds_node(&nodes[i].center, nodes[i].radius))
    };
    let (incoming, point_bytes_sent) = ball_points(own, &tree, &held, &steps, &nodes, &wants);
    drop(tree);
    // this rank's points, then the received ones in rank order of their senders
    let Held {
        mut unit,
        mut values,
        ..
    } = held;
    let received: usize = incoming.iter().map(|w| w.len() / 4).sum();
    unit.reserve_exact(received);
    values.reserve_exact(received);
    for w in incoming.iter().flat_map(|words| words.chunks_exact(4)) {
        let [x, y, z, v] = [w[0], w[1], w[2], w[3]].map(f64::from_bits);
        unit.push(isoscatter_core::Point3::new(x, y, z));
        values.push(v);
    }
    drop(incoming);
    // the fits of this rank's nodes, from the held points alone: all of them, or, with
    // regions, those another rank's region needs (the part fits the others itself)
    let t = std::time::Instant::now();
    let points = HeldPoints::new(&unit, &values);
    if regions.is_some() {
        (unit, values) = (Vec::new(), Vec::new());
    }
    // with regions: the owned nodes another rank's region needs, and those this rank's
    // does not (no part fits them, but their c² counts in the choice of the kernel)
    let exported: Vec<usize> = match regions {
        None => owned.clone(),
        Some(r) => owned
            .iter()
            .copied()
            .filter(|&i| {
                let (c, radius) = (&nodes[i].center, nodes[i].radius);
                !r[rank].holds_node(c, radius)
                    || (0..r.len()).any(|q| q != rank && r[q].holds_node(c, radius))
            })
            .collect(),
    };
    let fits = fit_owned(&points, &steps, &nodes, &exported);
    let fit_seconds = t.elapsed().as_secs_f64();
    // every fitted ball held whole (else the fits' offsets would shift): every rank learns
    // whether any rank's were not
    let fits = fits.ok_or(DistributedError::Protocol {
        from: rank,
        to: rank,
        reason: "a fitted node's ball is not held whole",
    });
    let fits = super::agree(own, "preprocessing", fits)?;
    let placement = SharePlacement {
        plan,
        nodes,
        levels,
        bytes_sent,
        owned,
        held: unit,
        held_values: values,
        received,
        point_bytes_sent,
        fits,
        fit_seconds,
    };
    Ok(Placed {
        placement,
        steps,
        owner,
        points,
        exported,
        regions: regions.map(<[Region]>::to_vec).unwrap_or_default(),
    })
}

/// Nodes fitted by one task of [`fit_owned`].
const FIT_CHUNK: usize = 256;

/// The fits of the nodes `which` from the held points, in that order; `None` when the held
/// points of a ball are not as many as the node's points (the ball is not held whole).
fn fit_owned(
    points: &HeldPoints,
    steps: &PlacementSteps,
    nodes: &[NodeSummary],
    which: &[usize],
) -> Option<Vec<u64>> {
    let chunks: Option<Vec<Vec<u64>>> = which
        .par_chunks(FIT_CHUNK)
        .map(|chunk| {
            let (mut scratch, mut out) = (FitScratch::default(), Vec::new());
            for &i in chunk {
                let from = out.len();
                points.fit_words(steps, &nodes[i], &mut scratch, &mut out);
                if out.len() - from != 6 + nodes[i].points {
                    return None;
                }
            }
            Some(out)
        })
        .collect();
    chunks.map(|c| c.concat())
}

/// The points of the balls of the nodes each rank wants (`wants(rank, node)`: those it fits,
/// and those its region needs), sent by their holders: each rank sends every other the
/// points of its own (`held`, whose octree is `tree`) that lie in a ball of a node that rank
/// wants, each point once, in its own order
/// (four words a point: the unit-cube coordinates and the value). Returns what this rank
/// received from each rank (nothing from itself) and the bytes it sent.
fn ball_points(
    comm: &SimpleCommunicator,
    tree: &Octree,
    held: &Held,
    steps: &PlacementSteps,
    nodes: &[NodeSummary],
    wants: &(impl Fn(usize, usize) -> bool + Sync),
) -> (Vec<Vec<u64>>, u64) {
    let (rank, size) = (comm.rank() as usize, comm.size() as usize);
    let order = tree.order();
    let mut outgoing = vec![Vec::new(); size];
    for (q, out) in outgoing.iter_mut().enumerate().filter(|&(q, _)| q != rank) {
        let mut mine: Vec<u32> = (0..nodes.len())
            .into_par_iter()
            .filter(|&i| wants(q, i))
            .fold(Vec::new, |mut acc, i| {
                let n = &nodes[i];
                let from = acc.len();
                steps.ball_points(tree, &n.center, n.radius, &mut acc);
                for k in &mut acc[from..] {
                    *k = order[*k as usize];
                }
                acc
            })
            .flatten()
            .collect();
        mine.par_sort_unstable();
        mine.dedup();
        out.reserve_exact(4 * mine.len());
        for &i in &mine {
            let p = &held.unit[i as usize];
            out.extend([p.x, p.y, p.z, held.values[i as usize]].map(f64::to_bits));
        }
    }
    let sent: u64 = 8 * outgoing.iter().map(|w| w.len() as u64).sum::<u64>();
    let mut incoming = comm::exchange_u64s(comm, &outgoing);
    incoming[rank].clear();
    (incoming, sent)
}

/// The placement's tree walked by every rank together over its own `tree`: the nodes, the
/// levels, the bytes this rank sent.
fn walk(
    comm: &SimpleCommunicator,
    tree: &Octree,
    steps: &PlacementSteps,
) -> (Vec<NodeSummary>, usize, u64) {
    let size = comm.size() as u64;
    let want = steps.wanted();
    let mut nodes = Vec::new();
    let mut frontier = steps.roots();
    let (mut levels, mut sent) = (0usize, 0u64);
    while !frontier.is_empty() {
        levels += 1;
        // 1. the balls' counts, stopped above the cap, summed (4 bytes a cell)
        let local: Vec<u32> = frontier
            .par_iter()
            .map_init(Vec::new, |buf, &cell| {
                let (c, r0) = steps.ball(cell);
                steps.count_capped(tree, &c, r0, buf).min(u32::MAX as usize) as u32
            })
            .collect();
        let counts = comm::all_reduce(comm, &local, SystemOperation::sum());
        sent += 4 * local.len() as u64 * (size - 1);
        drop(local);
        let leaf = |i: usize| !steps.splits(frontier[i], counts[i] as usize);
        // 2. the nodes that grow: every rank's `want` nearest, merged
        let grow: Vec<usize> = (0..frontier.len())
            .filter(|&i| leaf(i) && (counts[i] as usize) < want)
            .collect();
        let mine: Vec<u64> = grow
            .par_iter()
            .flat_map_iter(|&i| {
                let (c, _) = steps.ball(frontier[i]);
                let mut best = Vec::with_capacity(want);
                steps.nearest_d2(tree, &c, &mut best);
                best.resize(want, f64::INFINITY);
                best.into_iter().map(f64::to_bits)
            })
            .collect();
        let all = comm::all_gather_u64s(comm, &mine);
        sent += 8 * mine.len() as u64 * (size - 1);
        drop(mine);
        let mut union = Vec::with_capacity(want * size as usize);
        let kth: Vec<f64> = (0..grow.len())
            .map(|g| {
                union.clear();
                for words in &all {
                    union.extend(
                        words[g * want..(g + 1) * want]
                            .iter()
                            .map(|&w| f64::from_bits(w)),
                    );
                }
                *union.select_nth_unstable_by(want - 1, f64::total_cmp).1
            })
            .collect();
        drop(all);
        // 3. the nodes' radii and their points: a sum at most the cap had no stopped term and
        //    is the ball's count; the grown balls and those above the cap (at the deepest
        //    level) are counted again, in full, and summed
        let radius = |i: usize| {
            let (_, r0) = steps.ball(frontier[i]);
            match grow.binary_search(&i) {
                Ok(g) => steps.grown_radius(kth[g], r0),
                Err(_) => r0,
            }
        };
        let recount: Vec<usize> = (0..frontier.len())
            .filter(|&i| {
                leaf(i) && (counts[i] as usize > steps.cap() || grow.binary_search(&i).is_ok())
            })
            .collect();
        let local: Vec<u64> = recount
            .par_iter()
            .map_init(Vec::new, |buf, &i| {
                let (c, _) = steps.ball(frontier[i]);
                steps.count(tree, &c, radius(i), buf) as u64
            })
            .collect();
        let recounted = comm::all_reduce(comm, &local, SystemOperation::sum());
        sent += 8 * local.len() as u64 * (size - 1);
        nodes.reserve_exact((0..frontier.len()).filter(|&i| leaf(i)).count());
        for i in (0..frontier.len()).filter(|&i| leaf(i)) {
            let cell = frontier[i];
            let points = match recount.binary_search(&i) {
                Ok(k) => recounted[k] as usize,
                Err(_) => counts[i] as usize,
            };
            nodes.push(NodeSummary {
                center: steps.ball(cell).0,
                radius: radius(i),
                level: cell.level,
                grown: grow.binary_search(&i).is_ok(),
                points,
            });
        }
        let next: Vec<StepCell> = (0..frontier.len())
            .filter(|&i| !leaf(i))
            .flat_map(|i| steps.children(frontier[i]))
            .collect();
        frontier = next;
    }
    (nodes, levels, sent)
}
