//! [`plan_shares`]: how a run of the ranks' shares would be partitioned (the binning grid's
//! level and cells, the stencil ranges and their estimated costs), computed **without
//! gathering the points**: each rank holds its share and, after one exchange, the points of
//! a contiguous range of Morton cells; only per-cell counts and value ranges are reduced.
//!
//! It is the first piece of per-rank input (docs/DISTRIBUTED.md, "Not done"): the preprocessing
//! that every rank now repeats on the whole data, done on `1/P` of it, with the same answers
//! as one process. A test compares every number with [`extract_share_into`]'s own partition
//! at 1, 2 and 3 ranks (`tests/mpi.rs`, shares). How:
//!
//! 1. **Checks and the box.** Lengths and finite numbers on each rank (the first bad point
//!    by its index in the shares concatenated in rank order), the bounding box by one
//!    all-reduce; from it the normalization and every point's Morton code.
//! 2. **Redistribution.** The codes' cells at the split level ([`SPLIT_LEVEL`] = 5, 32,768
//!    cells, or coarser for fewer than 2 M points: 64 points a cell on average) are
//!    counted and all-reduced, cut into `P` contiguous ranges of equal counts, and each point
//!    goes to the rank of its cell's range with its global index (40 bytes a point). Equal
//!    positions have equal codes, so duplicates meet on one rank, in the order of their
//!    global indices: the merge there ([`merge_duplicates`]) keeps the same first occurrence
//!    and averages in the same order as one process does.
//! 3. **The median rule.** Above the split level the tree's nodes are unions of the split
//!    cells, whose counts every rank holds: the walk lists there what the whole octree's
//!    would. Below, each split cell's subtree lies on one rank, which walks its codes
//!    ([`listed_counts_in_cell`]); the counts are summed. The guards' crowded points come
//!    from the cells' counts above the split level and from each rank's codes below it.
//! 4. **The grid's cells.** Each rank counts its points per cell of the chosen level and
//!    takes their values' range; one all-reduce each (4 + 8 + 8 bytes a cell) gives
//!    [`CellSummary`], and the costs and ranges follow as in the run
//!    ([`window_costs`], [`balanced_ranges`]).
//!
//! Degenerate data (every point on one plane or line) are [`DataError::Degenerate`], as on
//! one process: each rank finds the points that span its own points' affine hull (at most
//! four, by the one-process check's exact predicates at the whole data's scale:
//! [`affine_span`]), and the union of the ranks' spans, gathered, spans the whole data's hull.
//!
//! [`extract_share_into`]: super::extract_share_into

use super::comm;
use super::partition::{balanced_ranges, window_costs, CellSummary};
use super::share::Share;
use super::{agree, hash, DistributedError};
use crate::Error;
use isoscatter_core::internals::morton;
use isoscatter_core::internals::{
    affine_span, cells_at, coordinate_key, crowded_points, degeneracy_at, guard_level,
    listed_counts_in_cell, max_abs, merge_duplicates, MAX_LEVELS,
};
use isoscatter_core::{Aabb, DataError, Normalization, Octree, Params, Point3};
use isoscatter_mesh::internals::axis_windows;
use mpi::collective::SystemOperation;
use mpi::topology::{Communicator, SimpleCommunicator};
use std::ops::Range;

/// The finest level of the Morton cells by which [`plan_shares`] redistributes the points
/// (8^5 = 32,768 cells: 256 KB to all-reduce, and fine enough to balance the ranks' points).
/// Fewer points split coarser: the finest level whose cells hold at least 64 points on average.
pub const SPLIT_LEVEL: u8 = 5;

/// The level of the split cells for `given` points: the finest up to [`SPLIT_LEVEL`] whose
/// cells hold at least 64 points on average, at least 1.
fn split_level(given: u64) -> u8 {
    let mut l = 1u8;
    while l < SPLIT_LEVEL && (64u64 << (3 * (l as u32 + 1))) <= given {
        l += 1;
    }
    l
}

/// How a run of the shares would be partitioned ([`plan_shares`]); the same on every rank
/// but [`held`](Self::held).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct SharePlan {
    /// The points given, in all.
    pub given: usize,
    /// Points removed by merging duplicates (given minus distinct).
    pub duplicates_merged: usize,
    /// The binning grid's level (the run's [`Report::binning_level`](crate::Report)).
    pub binning_level: u8,
    /// The level the median rule gave, before the floor and the guards.
    pub median_level: u8,
    /// How many nodes the median rule listed at each level (index: the level; the grid's
    /// [`listed_levels`](isoscatter_core::BinningGrid::listed_levels), counted).
    pub listed: Vec<u64>,
    /// The binning grid's cells per axis (the layer included).
    pub dims: [usize; 3],
    /// The lattice coordinates (at the binning level) of the grid's cell `[0, 0, 0]`
    /// ([`BinningGrid::origin`](isoscatter_core::BinningGrid::origin)).
    pub origin: [i64; 3],
    /// The number of stencils.
    pub stencils: usize,
    /// Each rank's stencils (the run's [`RankStats::stencils`](super::RankStats)).
    pub ranges: Vec<Range<usize>>,
    /// Each rank's estimated cost (the run's
    /// [`RankStats::estimated_cost`](super::RankStats)).
    pub costs: Vec<u64>,
    /// The distinct points this rank held after the redistribution (its Morton cells').
    pub held: usize,
}

impl SharePlan {
    /// The distinct points, in all.
    pub fn points(&self) -> usize {
        self.given - self.duplicates_merged
    }
}

/// How the run of `share` (one per rank of `comm`) with `isovalues` and `params` would be
/// partitioned, without building the interpolant and without gathering the points: a
/// rank's memory is its share, the points of its Morton cells (about `1/P` of the data, 40
/// bytes a point while they travel), and three numbers a binning cell. Every field but
/// [`SharePlan::held`] is what [`extract_share_into`](super::extract_share_into) with the
/// same arguments uses (the binning level, each rank's stencils and estimated cost).
///
/// # Errors
/// - a share whose positions and values differ in length is [`DataError::LengthMismatch`]
///   on its rank ([`DistributedError::Pipeline`]) and [`DistributedError::OtherRank`] on the
///   others;
/// - invalid parameters, isovalues or parameters that differ between ranks
///   ([`DistributedError::InputMismatch`]);
/// - invalid data: a non-finite coordinate or value, duplicates that conflict under
///   [`DuplicatePolicy::Error`](isoscatter_core::DuplicatePolicy::Error), fewer than four
///   distinct points, degenerate data (every point on one plane, line or point), an extent
///   out of range, a fixed binning level above 21 or a grid of more than 2^31 cells: the
///   same [`DataError`] as one process's, on every rank (indices counted in the shares
///   concatenated in rank order).
pub fn plan_shares<C: Communicator>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
) -> Result<SharePlan, DistributedError> {
    let _abort = super::launcher::AbortOnPanic::install();
    super::launcher::check_launcher_size()?;
    let own = comm.duplicate();
    plan_inner(&own, share, isovalues, params).map(|(plan, _)| plan)
}

/// What a rank holds after [`plan_inner`]: the distinct points of its Morton cells, in
/// unit-cube coordinates, ascending by their first global index; and the binning grid's box
/// (the placement's domain).
pub(super) struct Held {
    pub unit: Vec<Point3>,
    pub values: Vec<f64>,
    pub domain: Aabb,
    /// The split level's Morton cells each rank holds.
    pub owners: Vec<Range<usize>>,
    /// The split level.
    pub split: u8,
    /// The normalization of the whole data (its bounding box's, as one process's).
    pub norm: Normalization,
    /// The whole data's bounding box, unit-cube coordinates (exact: the points' own).
    pub data_box: Aabb,
    /// The smallest and largest value of the whole (merged) data.
    pub value_range: (f64, f64),
    /// The whole grid's points per cell (the grid's linear order).
    pub cell_counts: Vec<u32>,
}

impl Held {
    /// The rank that holds the split cell of `c` (unit-cube coordinates, clamped into the
    /// cube: the layer's points are the nearest cell's).
    pub fn holder(&self, c: &[f64; 3]) -> usize {
        let q = Point3::from(c.map(|x| x.clamp(0.0, 1.0 - f64::EPSILON)));
        let shift = 3 * u32::from(Octree::MAX_DEPTH - self.split);
        let b = (morton::code_of(&q) >> shift) as usize;
        self.owners.partition_point(|r| r.end <= b)
    }
}

pub(super) fn plan_inner(
    comm: &SimpleCommunicator,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
) -> Result<(SharePlan, Held), DistributedError> {
    let rank = comm.rank() as usize;
    let size = comm.size() as usize;
    let data_error = |e: DataError| DistributedError::Pipeline {
        rank,
        source: Error::Data(e),
    };
    super::share::check_lengths(comm, share)?;
    let valid = params.validate().map_err(|e| DistributedError::Pipeline {
        rank,
        source: Error::from(e),
    });
    agree(comm, "plan", valid)?;
    let prints = [
        hash::f64s_fingerprint(isovalues),
        hash::text_fingerprint(&format!("{params:?} {:?}", share.duplicates)),
    ];
    let all = comm::all_gather_u64s(comm, &prints);
    for (r, p) in all.iter().enumerate().skip(1) {
        if let Some(k) = (0..2).find(|&k| p.get(k) != all[0].get(k)) {
            return Err(DistributedError::InputMismatch {
                rank: r,
                what: ["isovalues", "parameters"][k],
            });
        }
    }

    // 1. offsets, the first non-finite number, the box
    let counts = comm::all_gather_u64s(comm, &[share.positions.len() as u64]);
    let counts: Vec<u64> = counts.iter().map(|c| c[0]).collect();
    let offset: u64 = counts[..rank].iter().sum();
    let given: u64 = counts.iter().sum();
    first_non_finite(comm, share, offset).map_err(data_error)?;
    let (lo, hi) = extremes(comm, share.positions.iter().copied());
    let bounds = Aabb::new(lo, hi);
    let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0, f64::max);
    // data of an extent out of range fail below, after the merge (as on one process); until
    // then their points all go to rank 0
    let extent_ok = extent.is_finite() && (1.0 / extent).is_finite();
    let norm = Normalization::fit(&bounds);
    let code = |p: &Point3| {
        if extent_ok {
            morton::code_of(&norm.to_unit(p))
        } else {
            0
        }
    };

    // 2. the redistribution by Morton cells of the split level
    let split = split_level(given);
    let shift = 3 * u32::from(Octree::MAX_DEPTH - split);
    let buckets = 1usize << (3 * split);
    let mut hist = vec![0u64; buckets];
    for p in share.positions {
        hist[(code(p) >> shift) as usize] += 1;
    }
    let hist = comm::all_reduce(comm, &hist, SystemOperation::sum());
    let owners = balanced_ranges(&hist, size);
    let owner_of = |b: usize| owners.partition_point(|r| r.end <= b);
    let mut outgoing = vec![Vec::new(); size];
    for (i, (p, &v)) in share.positions.iter().zip(share.values).enumerate() {
        let q = owner_of((code(p) >> shift) as usize);
        outgoing[q].extend([
            offset + i as u64,
            p.x.to_bits(),
            p.y.to_bits(),
            p.z.to_bits(),
            v.to_bits(),
        ]);
    }
    let mut incoming = comm::exchange_u64s(comm, &outgoing);
    incoming[rank] = std::mem::take(&mut outgoing[rank]);
    drop(outgoing);
    // in rank order, each rank's in its order: ascending global indices
    let n_held: usize = incoming.iter().map(|w| w.len() / 5).sum();
    let mut index = Vec::with_capacity(n_held);
    let mut positions = Vec::with_capacity(n_held);
    let mut values = Vec::with_capacity(n_held);
    for words in incoming {
        for w in words.chunks_exact(5) {
            index.push(w[0]);
            positions.push(Point3::new(
                f64::from_bits(w[1]),
                f64::from_bits(w[2]),
                f64::from_bits(w[3]),
            ));
            values.push(f64::from_bits(w[4]));
        }
    }
    let merged = merge_held(comm, positions, values, &index, share)?;
    drop(index);
    let (positions, values, merged_here) = merged;
    let duplicates_merged =
        comm::all_reduce(comm, &[merged_here as u64], SystemOperation::sum())[0];
    let distinct = given - duplicates_merged;
    if distinct < 4 {
        return Err(data_error(DataError::TooFewPoints {
            given: given as usize,
            distinct: distinct as usize,
        }));
    }
    // degenerate data, as one process decides it: the union of every rank's span, at the
    // whole data's scale (exact predicates: the union spans the whole data's hull)
    let scale = comm::all_reduce(comm, &[max_abs(&positions)], SystemOperation::max())[0];
    let span: Vec<u64> = affine_span(&positions, scale)
        .iter()
        .flat_map(|p| [p.x, p.y, p.z].map(f64::to_bits))
        .collect();
    let spans = comm::all_gather_u64s(comm, &span);
    let union: Vec<Point3> = spans
        .iter()
        .flat_map(|w| w.chunks_exact(3))
        .map(|c| {
            Point3::new(
                f64::from_bits(c[0]),
                f64::from_bits(c[1]),
                f64::from_bits(c[2]),
            )
        })
        .collect();
    if let Some(d) = degeneracy_at(&union, scale) {
        return Err(data_error(DataError::Degenerate(d)));
    }
    if !extent_ok {
        return Err(data_error(DataError::ExtentOutOfRange { extent }));
    }

    // 3. the median rule and its guards
    let unit: Vec<Point3> = positions.iter().map(|p| norm.to_unit(p)).collect();
    drop(positions);
    let mut codes: Vec<u64> = unit.iter().map(morton::code_of).collect();
    codes.sort_unstable();
    let mut hist = vec![0u64; buckets];
    for &c in &codes {
        hist[(c >> shift) as usize] += 1;
    }
    let hist = comm::all_reduce(comm, &hist, SystemOperation::sum());
    let levels = level_counts(hist, split);
    let (mut listed, reached) = coarse_listed(&levels, split);
    let below = listed_below(&codes, split, &reached);
    let below = comm::all_reduce(comm, &below, SystemOperation::sum());
    listed.iter_mut().zip(below).for_each(|(l, b)| *l += b);
    let median_level = lower_median(&listed);
    let (ulo, uhi) = extremes(comm, unit.iter().copied());
    let rule = &params.binning;
    let level = match rule.level {
        Some(l) if l > Octree::MAX_DEPTH => {
            return Err(data_error(DataError::InvalidParameter {
                name: "binning level",
                value: l as f64,
                reason: "at most 21",
            }))
        }
        Some(l) => l,
        None => {
            let k = rule.max_points_per_cell;
            let crowded = |l: u8| -> usize {
                if l < split {
                    let counts = &levels[l as usize];
                    counts.iter().filter(|&&c| c as usize > k).sum::<u64>() as usize
                } else {
                    let mine = crowded_points(&codes, 3, Octree::MAX_DEPTH, l, k) as u64;
                    comm::all_reduce(comm, &[mine], SystemOperation::sum())[0] as usize
                }
            };
            guard_level(
                median_level,
                rule,
                distinct as usize,
                Octree::MAX_DEPTH,
                |l| cells_at(&ulo, &uhi, l),
                crowded,
            )
        }
    };
    drop(codes);

    // 4. the grid's cells, the costs, the ranges
    let lat = |p: &Point3| -> [i64; 3] {
        std::array::from_fn(|a| i64::from(morton::lattice(p[a], u32::from(level))))
    };
    let (cl, ch) = (lat(&ulo), lat(&uhi));
    let origin = cl.map(|l| l - 1);
    let dims: [usize; 3] = std::array::from_fn(|a| (ch[a] - cl[a] + 3) as usize);
    let ncells = match dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d)) {
        Some(n) if n < (1 << 31) => n,
        _ => {
            return Err(data_error(DataError::InvalidParameter {
                name: "binning level",
                value: level as f64,
                reason: "the grid would have more than 2^31 cells",
            }))
        }
    };
    let mut counts = vec![0u32; ncells];
    let mut vlo = vec![f64::INFINITY; ncells];
    let mut vhi = vec![f64::NEG_INFINITY; ncells];
    for (p, &v) in unit.iter().zip(&values) {
        let c = lat(p);
        let i = (c[0] - origin[0]) as usize
            + dims[0] * ((c[1] - origin[1]) as usize + dims[1] * (c[2] - origin[2]) as usize);
        counts[i] += 1;
        vlo[i] = vlo[i].min(v);
        vhi[i] = vhi[i].max(v);
    }
    let held = unit.len();
    let s = (-f64::from(level)).exp2();
    let domain = Aabb::new(
        Point3::from(origin.map(|o| o as f64 * s)),
        Point3::from(std::array::from_fn(|a| {
            (origin[a] + dims[a] as i64) as f64 * s
        })),
    );
    let summary = CellSummary {
        dims,
        counts: comm::all_reduce(comm, &counts, SystemOperation::sum()),
        lo: comm::all_reduce(comm, &vlo, SystemOperation::min()),
        hi: comm::all_reduce(comm, &vhi, SystemOperation::max()),
    };
    drop((counts, vlo, vhi));
    let windows = dims.map(|d| axis_windows(d, params.stencil_width));
    let costs = window_costs(&summary, [&windows[0], &windows[1], &windows[2]], isovalues);
    let ranges = balanced_ranges(&costs, size);
    let rank_costs = ranges
        .iter()
        .map(|r| costs[r.clone()].iter().sum())
        .collect();
    let plan = SharePlan {
        given: given as usize,
        duplicates_merged: duplicates_merged as usize,
        binning_level: level,
        median_level,
        listed: listed[..=listed.iter().rposition(|&c| c > 0).unwrap_or(0)].to_vec(),
        dims,
        origin,
        stencils: costs.len(),
        ranges,
        costs: rank_costs,
        held,
    };
    // the data's value range (the merged values'), from the cells' ranges
    let value_range = (
        summary.lo.iter().copied().fold(f64::INFINITY, f64::min),
        summary.hi.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    Ok((
        plan,
        Held {
            unit,
            values,
            domain,
            owners,
            split,
            norm,
            data_box: Aabb::new(ulo, uhi),
            value_range,
            cell_counts: summary.counts,
        },
    ))
}

/// The first non-finite coordinate or value of the shares concatenated in rank order, as the
/// one-process check names it, on every rank.
fn first_non_finite(
    comm: &SimpleCommunicator,
    share: Share<'_>,
    offset: u64,
) -> Result<(), DataError> {
    let bad = share
        .positions
        .iter()
        .zip(share.values)
        .enumerate()
        .find_map(|(i, (p, &v))| {
            (0..3)
                .find(|&a| !p[a].is_finite())
                .map(|a| [offset + i as u64, a as u64, p[a].to_bits()])
                .or_else(|| (!v.is_finite()).then(|| [offset + i as u64, 3, v.to_bits()]))
        });
    let mine = bad.unwrap_or([u64::MAX, 0, 0]);
    let all = comm::all_gather_u64s(comm, &mine);
    let first = all.iter().min_by_key(|w| w[0]).expect("one rank at least");
    match first[..] {
        [u64::MAX, ..] => Ok(()),
        [index, 3, bits] => Err(DataError::NonFiniteValue {
            index: index as usize,
            value: f64::from_bits(bits),
        }),
        [index, axis, bits] => Err(DataError::NonFiniteCoordinate {
            index: index as usize,
            axis: ['x', 'y', 'z'][axis as usize],
            value: f64::from_bits(bits),
        }),
        _ => unreachable!("three words a rank"),
    }
}

/// The smallest and largest coordinates of the points of every rank (an empty rank adds
/// nothing).
fn extremes(comm: &SimpleCommunicator, points: impl Iterator<Item = Point3>) -> (Point3, Point3) {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let lo = comm::all_reduce(comm, &lo, SystemOperation::min());
    let hi = comm::all_reduce(comm, &hi, SystemOperation::max());
    (
        Point3::new(lo[0], lo[1], lo[2]),
        Point3::new(hi[0], hi[1], hi[2]),
    )
}

/// The held points merged by the share's policy: the kept positions and values and how many
/// were removed here. A conflict under the error policy is the one-process error on every
/// rank: the group of the smallest coordinates that conflicts, with global indices.
fn merge_held(
    comm: &SimpleCommunicator,
    positions: Vec<Point3>,
    values: Vec<f64>,
    index: &[u64],
    share: Share<'_>,
) -> Result<(Vec<Point3>, Vec<f64>, usize), DistributedError> {
    let rank = comm.rank() as usize;
    // the key of each held point, kept for naming a conflict
    let n = positions.len();
    let keys: Vec<[u64; 3]> = match share.duplicates {
        isoscatter_core::DuplicatePolicy::Error => positions.iter().map(coordinate_key).collect(),
        _ => Vec::new(),
    };
    let merged = merge_duplicates(positions, values, share.duplicates, coordinate_key::<3>);
    let conflict = match &merged {
        Err(DataError::ConflictingDuplicates {
            first,
            second,
            first_value,
            second_value,
        }) => {
            let k = keys[*first];
            [
                0,
                k[0],
                k[1],
                k[2],
                index[*first],
                index[*second],
                first_value.to_bits(),
                second_value.to_bits(),
            ]
        }
        _ => [1, 0, 0, 0, 0, 0, 0, 0],
    };
    let all = comm::all_gather_u64s(comm, &conflict);
    if let Some(w) = all
        .iter()
        .filter(|w| w[0] == 0)
        .min_by_key(|w| [w[1], w[2], w[3]])
    {
        return Err(DistributedError::Pipeline {
            rank,
            source: Error::Data(DataError::ConflictingDuplicates {
                first: w[4] as usize,
                second: w[5] as usize,
                first_value: f64::from_bits(w[6]),
                second_value: f64::from_bits(w[7]),
            }),
        });
    }
    let (positions, values, report) = match merged {
        Ok(m) => m,
        Err(e) => {
            return Err(DistributedError::Pipeline {
                rank,
                source: Error::Data(e),
            })
        }
    };
    debug_assert_eq!(report.given, n);
    Ok((positions, values, report.merged))
}

/// The points in each cell of each level up to `split` (level `l`: `8^l` cells in Morton
/// order), from those of the split level.
fn level_counts(hist: Vec<u64>, split: u8) -> Vec<Vec<u64>> {
    let mut levels = vec![hist];
    for _ in 0..split {
        let finer = levels.last().expect("the split level");
        let coarser: Vec<u64> = finer.chunks_exact(8).map(|c| c.iter().sum()).collect();
        levels.push(coarser);
    }
    levels.reverse();
    levels
}

/// The median rule's walk above the split level: the nodes listed there, per level, and
/// whether the walk reaches each cell of the split level (whose subtree its rank walks).
fn coarse_listed(levels: &[Vec<u64>], split: u8) -> ([u64; MAX_LEVELS], Vec<bool>) {
    let mut listed = [0u64; MAX_LEVELS];
    let mut reached = vec![false; levels[split as usize].len()];
    let mut stack = vec![(0u8, 0usize)];
    while let Some((l, p)) = stack.pop() {
        if l == split {
            reached[p] = true;
            continue;
        }
        let count = levels[l as usize][p];
        let children = &levels[l as usize + 1][8 * p..8 * p + 8];
        if count <= 1 || l >= Octree::MAX_DEPTH || children.contains(&0) {
            listed[l as usize] += 1;
        } else {
            stack.extend((0..8).map(|s| (l + 1, 8 * p + s)));
        }
    }
    (listed, reached)
}

/// The lower median of the listed levels (`counts[l]` at level `l`).
/// The median rule's listed counts below the split level, level by level, from sorted
/// `codes`: each split cell that the walk above reached (`reached`) walked on its own codes.
fn listed_below(codes: &[u64], split: u8, reached: &[bool]) -> [u64; MAX_LEVELS] {
    let shift = 3 * u32::from(Octree::MAX_DEPTH - split);
    let mut below = [0u64; MAX_LEVELS];
    let mut start = 0;
    while start < codes.len() {
        let b = codes[start] >> shift;
        let end = start + codes[start..].partition_point(|&c| c >> shift == b);
        if reached[b as usize] {
            let c = listed_counts_in_cell::<3>(&codes[start..end], split);
            below.iter_mut().zip(c).for_each(|(s, c)| *s += c as u64);
        }
        start = end;
    }
    below
}

fn lower_median(counts: &[u64; MAX_LEVELS]) -> u8 {
    let total: u64 = counts.iter().sum();
    let target = (total - 1) / 2;
    let mut seen = 0;
    for (l, &c) in counts.iter().enumerate() {
        seen += c;
        if seen > target {
            return l as u8;
        }
    }
    unreachable!("at least one level is listed")
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::internals::median_level;
    use isoscatter_core::{datasets, BinningGrid};

    /// The walk above the split level and the walks of each split cell below it list what
    /// the whole octree's median rule lists, on uniform and clustered points.
    #[test]
    fn split_cells_hold_64_points_on_average() {
        assert_eq!(split_level(10), 1);
        assert_eq!(split_level(4095), 1);
        assert_eq!(split_level(4096), 2);
        assert_eq!(split_level(2_097_151), 4);
        assert_eq!(split_level(2_097_152), 5);
        assert_eq!(split_level(u64::MAX / 2), SPLIT_LEVEL);
    }

    #[test]
    fn split_median_rule_is_the_whole_rule() {
        let mut clustered = datasets::uniform_cube(2000, 3);
        clustered.extend(
            datasets::uniform_cube(3000, 4)
                .iter()
                .map(|p| Point3::new(0.3 + 0.01 * p.x, 0.6 + 0.01 * p.y, 0.2 + 0.02 * p.z)),
        );
        for pts in [datasets::uniform_cube(5000, 1), clustered] {
            let tree = Octree::new(&pts);
            let (whole, list) = median_level(&tree);
            for split in [1u8, 2, 3, 5] {
                let shift = 3 * u32::from(Octree::MAX_DEPTH - split);
                let mut hist = vec![0u64; 1 << (3 * split)];
                for &c in tree.codes() {
                    hist[(c >> shift) as usize] += 1;
                }
                let levels = level_counts(hist, split);
                let (mut listed, reached) = coarse_listed(&levels, split);
                let below = listed_below(tree.codes(), split, &reached);
                listed.iter_mut().zip(below).for_each(|(l, b)| *l += b);
                assert_eq!(lower_median(&listed), whole, "split {split}");
                assert_eq!(listed.iter().sum::<u64>() as usize, list.len());
                let grid = BinningGrid::new(&tree, &Params::default().binning).unwrap();
                assert_eq!(grid.median_level(), whole);
            }
        }
    }
}
