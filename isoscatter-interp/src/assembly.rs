//! A part of an [`MpuField`] assembled from its placement's nodes and their fits
//! ([`PartSkeleton`], [`MpuField::from_placed_fits`]), for a caller that never holds an
//! octree of all the points: a rank of a partitioned run, which places the nodes and fits
//! them together with the other ranks (`isoscatter::distributed`).
//!
//! # Why it is the part `from_octree_in_region` builds
//! 1. *The cells.* The placement's nodes, in its order (breadth first, each level's leaves
//!    in the order of its cells), decide its tree: replaying the placement from its roots, a
//!    cell is a leaf exactly when the next node not yet met is centred at its centre at its
//!    level (the nodes of a level come in the order of its cells, so a split cell's centre is
//!    never the next node's), and otherwise it is split into its children that meet the
//!    domain, in the placement's order. The replay makes, and leaves out, the cells that
//!    [`place`](crate::placement::place) makes and leaves out for the same region, by the
//!    same two tests ([`sphere_meets`], [`subtree_may_reach`]); the cells it leaves out are
//!    still walked, so that the nodes under them are met in order. Every cell's subtree holds
//!    a node, so a level with more cells than nodes left is an error (nodes that are not a
//!    placement by the steps would otherwise split every cell down to the deepest level). So the arena of cells,
//!    and the leaves kept, are `place`'s for that region.
//! 2. *The terms.* A node's terms are its ball's points in the placement's order, which the
//!    caller gives as rows of its own table (an octree of any superset of the ball's points
//!    lists them in that order: the octree orders points by Morton code, and ties keep
//!    their order), with the node's fit in [`MpuField::export_fits`]' words. The fit of a
//!    node depends only on its points and values, so a fit made by another process has the
//!    bits of the field's own.
//! 3. *The evaluation.* Hierarchy and locator are laid out from the same cells and leaves by
//!    the same code, so by the argument of [`crate::subset`] the part evaluates inside the
//!    region as the whole field does, bit for bit (with the whole field's kernel:
//!    [`MpuField::set_kernel`]).
//!
//! Tested here against the whole field, value and gradient bits, at random points of random
//! slabs (proptest), and in `tests/mpi.rs` with the nodes and fits of ranks.

use crate::error::InterpError;
use crate::held::{FitScratch, HeldPoints};
use crate::mpu::{stats, term_slots, MpuField};
use crate::placement::{overlaps, CellKind, CellRec, LeafSpec, Placement};
use crate::steps::{NodeSummary, PlacementSteps, FIT_RESCUED, FIT_RETRIED, FIT_SHEPARD};
use crate::subset::{sphere_meets, subtree_may_reach, OwnedCounts, Region};
use rayon::prelude::*;

/// The cells of a part of a placement, replayed from the placement's nodes
/// ([`PlacementSteps::skeleton`]): which nodes the part keeps, and the tree they hang from.
#[derive(Clone, Debug)]
pub struct PartSkeleton {
    placement: Placement,
    /// The index in the node list of each kept node, in the placement's order.
    kept: Vec<usize>,
    region: Option<Region>,
}

impl PartSkeleton {
    /// The nodes the part keeps (indices into the node list), ascending: those whose sphere
    /// may meet the region (all of them without one).
    pub fn kept(&self) -> &[usize] {
        &self.kept
    }

    /// The cells of the part's tree (internal and leaf).
    pub fn cells(&self) -> usize {
        self.placement.cells.len()
    }
}

impl PlacementSteps {
    /// The part of the placement whose nodes are `nodes` (all of them, in the placement's
    /// order, as [`whole_placement`](crate::internals::whole_placement) lists them) that
    /// `region` needs (the whole placement without one): the cells and nodes
    /// [`MpuField::from_octree_in_region`] makes for it.
    ///
    /// # Errors
    /// [`InterpError::Assembly`] when `nodes` is not a placement by these steps (a node out
    /// of order, a cell split at the deepest level, nodes left over);
    /// [`InterpError::BadRegion`] when a box of the region's reach misses the domain box on
    /// an axis.
    pub fn skeleton(
        &self,
        nodes: &[NodeSummary],
        region: Option<&Region>,
    ) -> Result<PartSkeleton, InterpError> {
        use crate::placement::{roots, Cell};
        let (p, domain) = (self.place_params(), self.domain());
        if region.is_some_and(|r| !r.meets_on_every_axis(&domain)) {
            return Err(InterpError::BadRegion);
        }
        let roots = roots(&domain);
        let root_count = roots.len();
        let mut cells: Vec<CellRec> = roots
            .iter()
            .map(|c| CellRec {
                center: c.center(),
                kind: CellKind::Leaf(u32::MAX),
            })
            .collect();
        let mut frontier: Vec<(Cell, Option<u32>)> = roots
            .into_iter()
            .zip(0u32..)
            .map(|(c, id)| (c, Some(id)))
            .collect();
        let (mut leaves, mut kept) = (Vec::new(), Vec::new());
        let mut next_node = 0usize;
        while !frontier.is_empty() {
            let mut next = Vec::new();
            for (cell, id) in frontier {
                let c = cell.center();
                let node = nodes
                    .get(next_node)
                    .filter(|n| n.level == cell.level && n.center == c);
                if let Some(n) = node {
                    if let Some(id) = id {
                        cells[id as usize].kind =
                            if region.is_none_or(|r| sphere_meets(r, &n.center, n.radius)) {
                                kept.push(next_node);
                                leaves.push(LeafSpec {
                                    center: n.center,
                                    radius: n.radius,
                                    positions: Vec::new(),
                                    level: n.level,
                                    grown: n.grown,
                                    oversized: n.points > p.max_points,
                                    interior: cell.interior(),
                                });
                                CellKind::Leaf(leaves.len() as u32 - 1)
                            } else {
                                CellKind::Internal { first: 0, count: 0 }
                            };
                    }
                    next_node += 1;
                    continue;
                }
                if cell.level >= p.max_level || next_node == nodes.len() {
                    return Err(InterpError::Assembly(
                        "the nodes are not a placement by these steps (a cell without its node)",
                    ));
                }
                let first = cells.len() as u32;
                for slot in 0..8i64 {
                    let child = cell.child(slot);
                    if !overlaps(&child.aabb(), &domain) {
                        continue;
                    }
                    let made = id.is_some()
                        && region.is_none_or(|r| {
                            subtree_may_reach(
                                r,
                                cell.side(),
                                p.alpha,
                                &child.center(),
                                child.side(),
                            )
                        });
                    let child_id = made.then(|| {
                        cells.push(CellRec {
                            center: child.center(),
                            kind: CellKind::Leaf(u32::MAX),
                        });
                        cells.len() as u32 - 1
                    });
                    next.push((child, child_id));
                }
                if let Some(id) = id {
                    let count = cells.len() as u32 - first;
                    cells[id as usize].kind = CellKind::Internal { first, count };
                }
            }
            // every cell of a level holds a node not yet met in its subtree: more cells than
            // nodes left means that the nodes are not this placement's (and stops the replay
            // from splitting down to the deepest level)
            if next.len() > nodes.len() - next_node {
                return Err(InterpError::Assembly(
                    "the nodes are not a placement by these steps (too few nodes for the cells)",
                ));
            }
            frontier = next;
        }
        if next_node != nodes.len() {
            return Err(InterpError::Assembly(
                "the nodes are not a placement by these steps (nodes left over)",
            ));
        }
        cells.shrink_to_fit();
        Ok(PartSkeleton {
            placement: Placement {
                cells,
                root_count,
                leaves,
            },
            kept,
            region: region.cloned(),
        })
    }
}

impl MpuField {
    /// The part of the field of `skeleton`'s region, assembled from the nodes' points and
    /// fits without an octree of all the points: `held` holds (at least) the points of the
    /// kept nodes' balls, unit-cube coordinates, and `fit(node)` is node `node`'s fit in
    /// [`export_fits`](Self::export_fits)' words ([`PlacementSteps::fit_words`]: a fit made
    /// by another process), or `None` for a node to fit here, from `held`. `nodes` is the
    /// node list `skeleton` was made from. The held points become the part's point table.
    ///
    /// The part evaluates inside the region as the whole field does, bit for bit, once given
    /// the whole field's kernel ([`set_kernel`](Self::set_kernel)); the argument is in the
    /// source, `isoscatter-interp/src/assembly.rs`. Its [`stats`](Self::stats) count its
    /// nodes, sizes, growths and terms, and, of the solves, only the Shepard nodes (as
    /// fallbacks): the words do not say how a solve went. [`owned`](Self::owned) counts
    /// likewise the nodes centred in the region's own boxes.
    ///
    /// # Errors
    /// [`InterpError::Assembly`] when the held points of a kept node's ball are not as many
    /// as its points (the ball is not all held), or a given fit is not of its size.
    pub fn from_placed_fits<'w>(
        steps: &PlacementSteps,
        nodes: &[NodeSummary],
        skeleton: PartSkeleton,
        held: HeldPoints,
        fit: impl Fn(usize) -> Option<&'w [u64]> + Sync,
    ) -> Result<Self, InterpError> {
        let PartSkeleton {
            mut placement,
            kept,
            region,
        } = skeleton;
        let count = |l: u32| nodes[kept[l as usize]].points;
        let (mut field, spec_of, terms) = MpuField::laid_out(&placement, steps.domain(), &count);
        // each node's rows and coefficients straight into its terms, its fit made here or
        // taken from the words (no list of rows per node)
        field.points.idx = vec![0u32; terms];
        field.points.l = vec![0.0f64; terms];
        let slots = term_slots(
            &mut field.points.idx,
            &mut field.points.l,
            field.leaves.iter().map(|l| (l.end - l.start) as usize),
        );
        // each leaf's flag word (how its solve went)
        let mut flags = vec![0u8; field.leaves.len()];
        let written: Result<(), &'static str> = field
            .leaves
            .par_iter_mut()
            .zip(slots)
            .zip(&spec_of)
            .zip(&mut flags)
            .try_for_each_init(
                || (FitScratch::default(), Vec::new()),
                |(scratch, words), (((leaf, (ix, lx)), &s), flag)| {
                    let i = kept[s as usize];
                    scratch.rows.clear();
                    held.rows(steps, &nodes[i], &mut scratch.rows);
                    if scratch.rows.len() != ix.len() {
                        return Err("a node's held points are not as many as its points");
                    }
                    ix.copy_from_slice(&scratch.rows);
                    let all = FIT_SHEPARD | FIT_RESCUED | FIT_RETRIED;
                    let w: &[u64] = match fit(i) {
                        Some(w) if w.len() == 6 + ix.len() && w[5] & !all == 0 => w,
                        Some(_) => return Err("a node's fit is not of its size"),
                        None => {
                            held.gather(scratch);
                            words.clear();
                            steps.fit_words(&leaf.center, &scratch.pts, &scratch.vals, words);
                            words
                        }
                    };
                    let f = |k: usize| f64::from_bits(w[k]);
                    leaf.c2 = f(0);
                    leaf.offset = f(1);
                    leaf.slope = [f(2), f(3), f(4)];
                    leaf.shepard = w[5] & FIT_SHEPARD != 0;
                    *flag = w[5] as u8;
                    for (l, &x) in lx.iter_mut().zip(&w[6..]) {
                        *l = f64::from_bits(x);
                    }
                    Ok(())
                },
            );
        written.map_err(InterpError::Assembly)?;
        field.points.pts = held.into_table();
        // the counts of the flag words (a Shepard node in a Hardy field is a fallback)
        let hardy = !matches!(steps.local(), crate::LocalMethod::ModifiedShepard);
        let count = |own: &dyn Fn(&crate::blend::Leaf<3>) -> bool| {
            let mut c = OwnedCounts::default();
            for (l, &f) in field.leaves.iter().zip(&flags).filter(|(l, _)| own(l)) {
                let has = |bit: u64| u64::from(f) & bit != 0;
                c.local += 1;
                c.fallbacks += usize::from(hardy && l.shepard);
                c.rescued += usize::from(has(FIT_RESCUED));
                c.retried += usize::from(has(FIT_RETRIED));
            }
            c
        };
        let all = count(&|_| true);
        let owned = count(&|l| region.as_ref().is_none_or(|r| r.owns(&l.center)));
        field.stats = stats(&placement, &field.leaves, &[], steps.points(), terms);
        field.stats.fallbacks = all.fallbacks;
        field.stats.solved_rescued = all.rescued;
        field.stats.retried = all.retried;
        field.owned = owned;
        placement.leaves = Vec::new();
        field.build_locator(&placement);
        field.set_kernel(steps.kernel(), field.smallest_c2());
        Ok(field)
    }
}

#[cfg(test)]
mod tests {
    use crate::internals::{whole_placement, HeldPoints};
    use crate::{MpuField, MpuOptions, Region};
    use isoscatter_core::{
        datasets, BinningGrid, Octree, Params, Point3, ScalarField, QUERY_LEAF_SIZE,
    };
    use proptest::prelude::*;

    /// A whole field, its steps and nodes, and the table and fits a part is assembled from.
    struct Whole {
        field: MpuField,
        steps: crate::internals::PlacementSteps,
        nodes: Vec<crate::internals::NodeSummary>,
        tree: Octree,
        fits: Vec<Vec<u64>>,
        pts: Vec<Point3>,
        vals: Vec<f64>,
        /// The last points left out of the held points.
        missing: usize,
    }

    fn whole(seed: u64, n: usize, params: &Params) -> Whole {
        let pts = datasets::clustered_cube(n, seed);
        let vals: Vec<f64> = pts
            .iter()
            .map(|p| (p.x * 5.0).sin() + p.y * p.z - 0.3 * p.z)
            .collect();
        let options = MpuOptions::default();
        let field = MpuField::from_unit_points(&pts, &vals, params, &options).expect("a field");
        let tree = Octree::with_leaf_size(&pts, QUERY_LEAF_SIZE);
        let grid = BinningGrid::new(&tree, &params.binning).expect("a grid");
        let steps =
            crate::internals::PlacementSteps::new(params, &options, grid.bounds(), pts.len());
        let nodes = whole_placement(&tree, &steps);
        let (mut at, mut buf, mut v) = (Vec::new(), Vec::new(), Vec::new());
        let fits = nodes
            .iter()
            .map(|n| {
                at.clear();
                steps.ball_points(&tree, &n.center, n.radius, &mut at);
                buf.clear();
                buf.extend(at.iter().map(|&k| {
                    let p = tree.points()[k as usize];
                    [p.x, p.y, p.z]
                }));
                v.clear();
                v.extend(at.iter().map(|&k| vals[tree.order()[k as usize] as usize]));
                let mut out = Vec::new();
                steps.fit_words(&n.center, &buf, &v, &mut out);
                out
            })
            .collect();
        Whole {
            field,
            steps,
            nodes,
            tree,
            fits,
            pts,
            vals,
            missing: 0,
        }
    }

    fn assemble(w: &Whole, region: Option<&Region>) -> Result<MpuField, crate::InterpError> {
        let skeleton = w.steps.skeleton(&w.nodes, region)?;
        let held = HeldPoints::new(
            &w.pts[..w.pts.len() - w.missing],
            &w.vals[..w.pts.len() - w.missing],
        );
        // every third node fitted here, the others from their words
        MpuField::from_placed_fits(&w.steps, &w.nodes, skeleton, held, |i| {
            (i % 3 != 0)
                .then(|| w.fits.get(i).map(Vec::as_slice))
                .flatten()
        })
    }

    fn bits(f: &MpuField, x: &Point3) -> [u64; 4] {
        let (v, g) = f.value_and_gradient(x);
        [v, g.x, g.y, g.z].map(f64::to_bits)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        /// A part assembled from the nodes and their fits evaluates in its slab as the whole
        /// field does, bit for bit, and keeps the nodes `from_octree_in_region` keeps.
        #[test]
        fn a_part_from_placed_fits_is_the_whole_field_in_its_region(
            seed in 0u64..500, at in 0.0f64..1.0, width in 0.02f64..0.6,
            xs in prop::collection::vec(prop::array::uniform3(-0.4f64..1.4), 40),
        ) {
            let params = Params::default();
            let w = whole(seed, 3000, &params);
            // a slab of the domain box's z (the region's boxes must meet the box)
            let d = w.steps.domain();
            let width = width.min(d.max.z - d.min.z);
            let lo = d.min.z + at * (d.max.z - d.min.z - width);
            let region = Region::slab(lo, lo + width, [lo, lo + width]);
            let mut part = assemble(&w, Some(&region)).expect("a part");
            part.set_kernel(MpuOptions::default().kernel, w.field.smallest_c2());
            for x in &xs {
                let x = Point3::new(x[0], x[1], lo + width * (x[2] + 0.4) / 1.8);
                prop_assert_eq!(bits(&part, &x), bits(&w.field, &x), "at {:?}", x);
            }
            let direct = MpuField::from_octree_in_region(
                &w.tree, &w.vals, &params, &MpuOptions::default(), None, &region,
            ).expect("a part");
            let spheres = |f: &MpuField| f.node_spheres().collect::<Vec<_>>();
            prop_assert_eq!(spheres(&part), spheres(&direct));
            prop_assert_eq!(part.owned().local, direct.owned().local);
        }
    }

    /// Without a region the assembled field is the whole field: its nodes, its stats' node
    /// counts, and its value bits at the data points and between them.
    #[test]
    fn the_whole_placement_assembles_to_the_whole_field() {
        let params = Params::default();
        let w = whole(7, 4000, &params);
        let part = assemble(&w, None).expect("the whole");
        let (a, b) = (part.stats(), w.field.stats());
        assert_eq!(
            (a.local_count, a.internal_count, a.grown, a.stored_terms),
            (b.local_count, b.internal_count, b.grown, b.stored_terms)
        );
        assert_eq!(a.fallbacks, b.fallbacks);
        for p in w.tree.points().iter().step_by(7) {
            assert_eq!(bits(&part, p), bits(&w.field, p));
            let q = Point3::new(p.x + 0.013, p.y - 0.007, p.z + 0.011);
            assert_eq!(bits(&part, &q), bits(&w.field, &q));
        }
    }

    /// Nodes that are not a placement by the steps, a region beyond the domain box, a fit of
    /// the wrong size, and held points that miss a point of a ball are errors, not a wrong
    /// field.
    #[test]
    fn inconsistent_nodes_rows_and_fits_are_errors() {
        let params = Params::default();
        let mut w = whole(3, 1500, &params);
        let mut swapped = w.nodes.clone();
        swapped.swap(3, 40);
        assert!(w.steps.skeleton(&swapped, None).is_err());
        assert!(w
            .steps
            .skeleton(&w.nodes[..w.nodes.len() - 1], None)
            .is_err());
        let mut extra = w.nodes.clone();
        extra.push(w.nodes[0]);
        assert!(w.steps.skeleton(&extra, None).is_err());
        let beyond = w.steps.domain().max.z + 0.01;
        let outside = Region::slab(beyond, beyond + 0.1, [beyond, beyond + 0.1]);
        assert_eq!(
            w.steps.skeleton(&w.nodes, Some(&outside)).err(),
            Some(crate::InterpError::BadRegion)
        );
        let edge = w.steps.domain().max.z;
        let touching = Region::slab(edge, edge + 0.1, [edge, edge + 0.1]);
        assert!(w.steps.skeleton(&w.nodes, Some(&touching)).is_ok());
        assert!(assemble(&w, None).is_ok());
        w.fits[5].pop();
        assert!(matches!(
            assemble(&w, None),
            Err(crate::InterpError::Assembly(_))
        ));
        w.fits[5].push(0);
        assert!(assemble(&w, None).is_ok());
        w.missing = 1;
        assert!(matches!(
            assemble(&w, None),
            Err(crate::InterpError::Assembly(_))
        ));
    }
}
