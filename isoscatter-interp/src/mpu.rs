//! [`MpuField`]: local interpolants at octree interpolation nodes, blended by a partition of
//! unity (the paper's §5, after MPU implicits).

use crate::blend::{box_d2, for_each_candidate, nodes_meeting, walk, Blend, HNode, Leaf, NO_LEAF};
use crate::block::Soa;
use crate::bspline::weight;
use crate::error::InterpError;
use crate::hardy::{fit_local_with_retry, HardyOptions};
use crate::input::{unit_tree, validate};
use crate::kernel::Kernel;
use crate::locator::Locator;
use crate::octree_input::OctreeInput;
use crate::options::{LocalMethod, MpuOptions};
use crate::placement::{dist2, place, CellKind, PlaceParams, Placement};
use crate::progress::{self, fit_batch, FitProgressFn};
use crate::solve::SolveStatus;
use crate::space::FieldSpace;
use crate::stats::{MpuMemory, MpuStats, Summary};
use crate::subset::{OwnedCounts, Region};
use isoscatter_core::{
    Aabb, BinningGrid, Dim, Normalization, Octree, Params, Point, Point3, ScalarField,
    ScatteredData, Vector3, QUERY_LEAF_SIZE,
};
use rayon::prelude::*;
use std::time::Instant;

/// The blended interpolant of the paper: Hardy multiquadrics fitted at interpolation nodes
/// placed with the octree, blended by the partition of unity
/// `F(x) = Σ w_i(x) H_i(x) / Σ w_i(x)`, `w_i(x) = b(3 |x - c_i| / (2 R_i))` with `b` the
/// quadratic B-spline; the gradient is exact (quotient rule).
///
/// It works in **unit-cube coordinates** ([`Normalization`]): [`build`](Self::build)
/// normalizes the data and keeps the map ([`normalization`](Self::normalization)); wrap the
/// field in [`InWorld`](isoscatter_core::InWorld) to evaluate it in the data's coordinates.
///
/// # Guarantees
/// - **Interpolation**: at every data point, `F` is the data value up to the solves'
///   residual (checked: [`MpuOptions::solve_tolerance`] times the local value spread), since
///   every local interpolant whose weight is nonzero there was fitted with that point.
/// - **Coverage**: the nodes cover the domain box ([`MpuOptions::domain`], by default the
///   binning grid's box, one cell beyond the data on every side): there the weights sum to
///   a positive number and `F` is C¹. Outside that box `F` is the first-order extension from
///   the nearest point `π(x)` of the box, `F(π(x)) + ∇F(π(x))·(x - π(x))`, with gradient
///   `∇F(π(x))`: continuous everywhere, defined everywhere, never NaN.
/// - **Determinism**: the parallel build gives the same field whatever the thread count.
///
/// # Examples
/// ```
/// use isoscatter_core::{datasets, InWorld, Params, Point3, ScalarField, ScatteredData};
/// use isoscatter_interp::MpuField;
///
/// let pts: Vec<Point3> = datasets::uniform_cube(2_000, 7)
///     .into_iter()
///     .map(|p| Point3::from(p.coords * 10.0)) // world coordinates: a 10-unit cube
///     .collect();
/// let vals: Vec<f64> = pts.iter().map(|p| (p.x * 0.3).sin() + 0.1 * p.y).collect();
/// let data = ScatteredData::new(pts.clone(), vals.clone())?;
/// let field = MpuField::build(&data, &Params::default())?;
/// assert!(field.stats().local_count > 0);
/// let world = InWorld { field: &field, map: *field.normalization() };
/// for (p, v) in pts.iter().zip(&vals).take(100) {
///     assert!((world.value(p) - v).abs() < 1e-6);
/// }
/// # Ok::<(), isoscatter_interp::InterpError>(())
/// ```
///
/// # Performance
/// Building is parallel (rayon): sphere queries on the octree, then one dense O(n³) solve of
/// at most `max_rbf_points` points per node. Evaluation descends the node hierarchy, pruning
/// every subtree whose reach misses `x` (O(log m) nodes visited for m nodes), allocates
/// nothing, and costs O(k n) for the k nodes whose sphere holds `x`.
///
/// # In the plane
/// `MpuField<2>` ([`MpuField2`](crate::plane::MpuField2)) is the same field over a quadtree:
/// the same blend, hierarchy, extension beyond the box and statistics, with the plane's
/// placement, locator and multiquadric blocks ([`FieldSpace`]).
#[derive(Debug)]
pub struct MpuField<const D: usize = 3>
where
    Dim<D>: FieldSpace<D>,
{
    pub(crate) hier: Vec<HNode<D>>,
    pub(crate) locator: <Dim<D> as FieldSpace<D>>::Locator,
    pub(crate) leaves: Vec<Leaf<D>>,
    pub(crate) points: <Dim<D> as FieldSpace<D>>::Terms,
    /// The multiquadric kernel (space only; the plane sums in blocks of its own).
    pub(crate) kernel: Kernel,
    pub(crate) domain: Aabb<D>,
    pub(crate) normalization: Normalization<D>,
    pub(crate) stats: MpuStats,
    pub(crate) owned: OwnedCounts,
    /// Nodes whose fit another part computes ([`MpuField::import_fits`]).
    pub(crate) pending: usize,
    /// Per leaf, whether its fit is pending (empty when none ever was).
    pub(crate) pending_mask: Vec<bool>,
}

impl<const D: usize> MpuField<D>
where
    Dim<D>: FieldSpace<D>,
{
    /// The world-to-unit map of the data (the identity for a field built from unit points).
    pub fn normalization(&self) -> &Normalization<D> {
        &self.normalization
    }

    /// What the build did: node counts, sizes, growths, solves, fallbacks, times.
    pub fn stats(&self) -> &MpuStats {
        &self.stats
    }

    /// The box (unit coordinates) the nodes cover; outside it `F` is extended to first order.
    pub fn domain(&self) -> &Aabb<D> {
        &self.domain
    }
}

impl<const D: usize> MpuField<D>
where
    Dim<D>: FieldSpace<D>,
{
    /// Normalizes `data` into the unit cube (square), builds its octree (quadtree) and the
    /// field with the default [`MpuOptions`].
    ///
    /// # Errors
    /// [`InterpError::Data`] for parameters out of range.
    pub fn build(data: &ScatteredData<D>, params: &Params) -> Result<Self, InterpError> {
        Self::build_with(data, params, &MpuOptions::default())
    }

    /// As [`build`](Self::build), with `options`.
    ///
    /// # Errors
    /// [`InterpError::Data`] for parameters out of range, [`InterpError::BadDomain`].
    pub fn build_with(
        data: &ScatteredData<D>,
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        <Dim<D> as FieldSpace<D>>::build_with(data, params, options)
    }

    /// Builds the field over points already in unit coordinates (`[0, 1]^D`), values in
    /// the same order. [`normalization`](Self::normalization) is the identity.
    ///
    /// # Errors
    /// [`InterpError::LengthMismatch`], [`InterpError::Empty`], [`InterpError::NonFinite`],
    /// [`InterpError::Data`] for a point outside the unit cube (square) or parameters out of
    /// range.
    pub fn from_unit_points(
        points: &[Point<D>],
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        <Dim<D> as FieldSpace<D>>::from_unit_points(points, values, params, options)
    }
}

impl MpuField {
    /// [`build_with`](Self::build_with) in space.
    pub(crate) fn build_with_in_space(
        data: &ScatteredData,
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        let (norm, tree, octree_time) =
            unit_tree(data, |unit| Octree::with_leaf_size(unit, QUERY_LEAF_SIZE));
        let mut field = Self::from_octree(tree, data.values(), params, options)?;
        field.normalization = norm;
        field.stats.octree_time = octree_time;
        Ok(field)
    }

    /// [`from_unit_points`](Self::from_unit_points) in space.
    pub(crate) fn from_unit_points_in_space(
        points: &[Point3],
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        validate(points, values)?;
        for p in points {
            for a in 0..3 {
                if !(0.0..=1.0).contains(&p[a]) {
                    return Err(InterpError::Data(
                        isoscatter_core::DataError::InvalidParameter {
                            name: "unit-cube point coordinate",
                            value: p[a],
                            reason: "in [0, 1] (normalize the data first)",
                        },
                    ));
                }
            }
        }
        let tree = Octree::with_leaf_size(points, isoscatter_core::QUERY_LEAF_SIZE);
        Self::from_octree(tree, values, params, options)
    }

    /// Builds the field over the points of an existing octree (unit-cube coordinates), with
    /// `values` in the caller's order (the order the octree was built from), so that a
    /// pipeline builds the octree once for the binning grid and the interpolant. `tree` is
    /// lent (`&tree`) or given (`tree`: the build frees it as it goes, [`OctreeInput`]); the
    /// field is the same.
    ///
    /// # Errors
    /// As [`from_unit_points`](Self::from_unit_points).
    pub fn from_octree<'t>(
        tree: impl Into<OctreeInput<'t>>,
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        Self::from_octree_with_progress(tree, values, params, options, None)
    }

    /// As [`from_octree`](Self::from_octree), reporting the local fits to `progress`: once
    /// when they start (`done == 0`, after the node placement), then after each batch of
    /// about a hundredth of them. The callback runs on the calling thread; the field does not
    /// depend on it.
    ///
    /// # Errors
    /// As [`from_octree`](Self::from_octree), and [`InterpError::Cancelled`] when `progress`
    /// returns `ControlFlow::Break`.
    ///
    /// # Examples
    /// ```
    /// use std::ops::ControlFlow;
    /// use isoscatter_core::{datasets, Octree, Params};
    /// use isoscatter_interp::{FitProgress, InterpError, MpuField, MpuOptions};
    /// let pts = datasets::uniform_cube(5000, 1);
    /// let vals: Vec<f64> = pts.iter().map(|p| p.x).collect();
    /// let tree = Octree::new(&pts);
    /// let mut seen = Vec::new();
    /// let mut on_fits = |p: &FitProgress| { seen.push(p.done); ControlFlow::Continue(()) };
    /// let field = MpuField::from_octree_with_progress(&tree, &vals, &Params::default(),
    ///     &MpuOptions::default(), Some(&mut on_fits))?;
    /// assert_eq!(seen.first(), Some(&0));
    /// assert_eq!(seen.last(), Some(&field.stats().local_count));
    /// // cancel at the start
    /// let mut stop = |_: &FitProgress| ControlFlow::Break(());
    /// let r = MpuField::from_octree_with_progress(&tree, &vals, &Params::default(),
    ///     &MpuOptions::default(), Some(&mut stop));
    /// assert!(matches!(r, Err(InterpError::Cancelled { done: 0, .. })));
    /// # Ok::<(), InterpError>(())
    /// ```
    pub fn from_octree_with_progress<'t>(
        tree: impl Into<OctreeInput<'t>>,
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
        progress: Option<&mut FitProgressFn<'_>>,
    ) -> Result<Self, InterpError> {
        Self::build_placed(tree.into(), values, params, options, progress, None, None)
    }

    /// The part of the field [`from_octree_with_progress`](Self::from_octree_with_progress)
    /// builds that `region` needs: the nodes whose sphere of influence may meet
    /// `region.reach` (and their local fits), placed by the same queries on the same octree
    /// of all the points. Inside `region.reach` it evaluates as the whole field does, bit for
    /// bit, once given the whole field's kernel ([`set_kernel`](Self::set_kernel)): the
    /// argument is in the source, `isoscatter-interp/src/subset.rs`. Its [`stats`](Self::stats) are the part's;
    /// [`owned`](Self::owned) counts the nodes centred in `region.own`. Its point table holds
    /// only the points its fits use.
    ///
    /// # Errors
    /// As [`from_octree_with_progress`](Self::from_octree_with_progress), and
    /// [`InterpError::BadRegion`] when a box of `region.reach` misses the domain box on an
    /// axis.
    pub fn from_octree_in_region<'t>(
        tree: impl Into<OctreeInput<'t>>,
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
        progress: Option<&mut FitProgressFn<'_>>,
        region: &Region,
    ) -> Result<Self, InterpError> {
        Self::build_placed(
            tree.into(),
            values,
            params,
            options,
            progress,
            Some(region),
            None,
        )
    }

    /// [`from_octree_in_region`](Self::from_octree_in_region), fitting only the nodes whose
    /// centre `fit_here` selects (a partitioned run: the nodes this part owns). The others
    /// are *pending* ([`pending_fits`](Self::pending_fits)) until their fits come from the
    /// parts that computed them ([`export_fits`](Self::export_fits),
    /// [`import_fits`](Self::import_fits)); the part must not be evaluated before. A fit
    /// depends only on the node's points and values, so an imported fit has the bits of a
    /// local one. The part's [`stats`](Self::stats) count the pending nodes as Shepard nodes;
    /// [`owned`](Self::owned) is exact when `fit_here` selects at least the owned nodes.
    ///
    /// # Errors
    /// As [`from_octree_in_region`](Self::from_octree_in_region).
    pub fn from_octree_in_region_sharing<'t>(
        tree: impl Into<OctreeInput<'t>>,
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
        progress: Option<&mut FitProgressFn<'_>>,
        region: &Region,
        fit_here: &FitHere<'_>,
    ) -> Result<Self, InterpError> {
        Self::build_placed(
            tree.into(),
            values,
            params,
            options,
            progress,
            Some(region),
            Some(fit_here),
        )
    }

    /// Nodes whose fit has not come yet ([`from_octree_in_region_sharing`](Self::from_octree_in_region_sharing)).
    pub fn pending_fits(&self) -> usize {
        self.pending
    }

    /// The fits of the nodes `select` picks (by centre and radius; pending nodes are never
    /// picked), in the hierarchy's order, as the bits of `f64`s: per node its `c²`, offset,
    /// slope (3), a Shepard flag (0 or 1) and its coefficients, one per point of the node.
    pub fn export_fits(&self, select: impl Fn(&[f64; 3], f64) -> bool) -> Vec<u64> {
        let mut out = Vec::new();
        for (k, leaf) in self.leaves.iter().enumerate() {
            if self.is_pending(k) || !select(&leaf.center, leaf.radius) {
                continue;
            }
            out.push(leaf.c2.to_bits());
            out.push(leaf.offset.to_bits());
            out.extend(leaf.slope.iter().map(|x| x.to_bits()));
            out.push(u64::from(leaf.shepard));
            out.extend(
                self.points.l[leaf.start as usize..leaf.end as usize]
                    .iter()
                    .map(|x| x.to_bits()),
            );
        }
        out
    }

    /// Installs fits that another part exported ([`export_fits`](Self::export_fits)) for the
    /// pending nodes `select` picks, in the hierarchy's order: the words must be exactly
    /// theirs. Returns how many nodes it installed.
    ///
    /// # Errors
    /// A message when the words do not match the nodes (too few, too many, a bad flag); the
    /// part is then unchanged.
    pub fn import_fits(
        &mut self,
        select: impl Fn(&[f64; 3], f64) -> bool,
        words: &[u64],
    ) -> Result<usize, &'static str> {
        let picked: Vec<usize> = (0..self.leaves.len())
            .filter(|&k| {
                let leaf = &self.leaves[k];
                self.is_pending(k) && select(&leaf.center, leaf.radius)
            })
            .collect();
        // check the whole stream before installing any of it
        let mut at = 0usize;
        for &k in &picked {
            let n = (self.leaves[k].end - self.leaves[k].start) as usize;
            match words.get(at + 5) {
                None => return Err("fewer fits than nodes"),
                Some(0 | 1) => {}
                Some(_) => return Err("a Shepard flag that is neither 0 nor 1"),
            }
            at += 6 + n;
            if at > words.len() {
                return Err("fewer fits than nodes");
            }
        }
        if at != words.len() {
            return Err("more fits than nodes");
        }
        let mut at = 0usize;
        for &k in &picked {
            let leaf = &mut self.leaves[k];
            let (start, end) = (leaf.start as usize, leaf.end as usize);
            let w = &words[at..at + 6 + (end - start)];
            let f = |i: usize| f64::from_bits(w[i]);
            leaf.c2 = f(0);
            leaf.offset = f(1);
            leaf.slope = [f(2), f(3), f(4)];
            leaf.shepard = w[5] == 1;
            for (l, &x) in self.points.l[start..end].iter_mut().zip(&w[6..]) {
                *l = f64::from_bits(x);
            }
            self.pending_mask[k] = false;
            at += w.len();
        }
        self.pending -= picked.len();
        Ok(picked.len())
    }

    fn is_pending(&self, k: usize) -> bool {
        self.pending > 0 && self.pending_mask[k]
    }

    fn build_placed(
        input: OctreeInput<'_>,
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
        mut progress: Option<&mut FitProgressFn<'_>>,
        region: Option<&Region>,
        fit_here: Option<&FitHere<'_>>,
    ) -> Result<Self, InterpError> {
        params.validate()?;
        options.validate()?;
        let tree = input.tree();
        if tree.len() != values.len() {
            return Err(InterpError::LengthMismatch {
                points: tree.len(),
                values: values.len(),
            });
        }
        if tree.is_empty() {
            return Err(InterpError::Empty);
        }
        if let Some(index) = values.iter().position(|v| !v.is_finite()) {
            return Err(InterpError::NonFinite {
                index,
                what: "value",
            });
        }
        let domain = match options.domain {
            Some(d) => d,
            None => default_domain(tree, params),
        };
        check_domain(&domain)?;
        if region.is_some_and(|r| !r.meets_on_every_axis(&domain)) {
            return Err(InterpError::BadRegion);
        }
        let hardy = HardyOptions {
            c: params.hardy_c,
            polynomial: options.polynomial,
            factorization: options.factorization,
            tolerance: options.solve_tolerance,
        };
        // Validate the Hardy rule once, so that no fit fails later.
        crate::hardy::hardy_c(hardy.c, &[[0.0; 3], [1.0; 3]])?;

        let t1 = Instant::now();
        let pp = PlaceParams {
            alpha: params.alpha,
            max_points: params.max_rbf_points,
            min_points: params.min_rbf_points,
            max_level: options.max_level,
        };
        let mut placement = place(tree, &domain, &pp, region);
        let placement_time = t1.elapsed();

        // Lay out the hierarchy (depth-first) and every node's range of terms first, so that
        // each fit writes its terms straight into the field's arrays: no per-node copy of the
        // coefficients outlives its fit.
        let t3 = Instant::now();
        // spec_of[k]: the placement leaf (BFS order) of the field's leaf k (DFS order).
        let (mut field, spec_of, terms) = Self::laid_out(&placement, domain, &|l| {
            placement.leaves[l as usize].positions.len()
        });
        let n_points = tree.len();
        // A given octree is needed no more than its points and order from here on: free its
        // nodes and codes now, and its points once the table is made (below).
        let (given_pts, given_order, lent) = match input {
            OctreeInput::Borrowed(t) => (Vec::new(), Vec::new(), Some(t)),
            OctreeInput::Owned(t) => {
                let (p, o) = t.into_points_and_order();
                (p, o, None)
            }
        };
        let (pts, order): (&[Point3], &[u32]) = match lent {
            Some(t) => (t.points(), t.order()),
            None => (&given_pts, &given_order),
        };
        if region.is_none() {
            field.points.pts = pts.iter().map(|p| [p.x, p.y, p.z]).collect();
        }
        let mut layout_time = t3.elapsed();

        let t2 = Instant::now();
        let mut positions: Vec<Vec<u32>> = placement
            .leaves
            .iter_mut()
            .map(|s| std::mem::take(&mut s.positions))
            .collect();
        let work: Vec<(Vec<u32>, u32)> = spec_of
            .iter()
            .map(|&s| (std::mem::take(&mut positions[s as usize]), s))
            .collect();
        drop(positions);
        // A part's point table: the points its fits use, in order of first use; `remap` takes
        // an octree position to its row (the whole field's table is the octree's).
        let remap = region.map(|_| {
            let mut remap = vec![u32::MAX; pts.len()];
            for (pos, _) in &work {
                for &i in pos {
                    let row = &mut remap[i as usize];
                    if *row == u32::MAX {
                        *row = field.points.pts.len() as u32;
                        let p = &pts[i as usize];
                        field.points.pts.push([p.x, p.y, p.z]);
                    }
                }
            }
            field.points.pts.shrink_to_fit();
            remap
        });
        let remap = remap.as_deref();
        // The fits read the table: a given octree's points go before the terms are written.
        drop(given_pts);
        field.points.idx = vec![0u32; terms];
        field.points.l = vec![0.0f64; terms];
        let table = &field.points.pts;
        let slots = term_slots(
            &mut field.points.idx,
            &mut field.points.l,
            work.iter().map(|(pos, _)| pos.len()),
        );
        let specs = &placement.leaves;
        let mut jobs: Vec<_> = slots.into_iter().zip(work).collect();
        let total = jobs.len();
        let mut fits: Vec<NodeFit> = Vec::with_capacity(total);
        progress::report(&mut progress, 0, total)?;
        // In batches, each in parallel, so that the progress comes from the calling thread;
        // the fits are independent, so the batches do not change them.
        for batch in jobs.chunks_mut(fit_batch(total)) {
            fits.par_extend(batch.par_iter_mut().map_init(
                || (Vec::new(), Vec::new()),
                |(buf, vals): &mut (Vec<[f64; 3]>, Vec<f64>), ((ix, lx), (pos, s))| {
                    let spec = &specs[*s as usize];
                    match remap {
                        None => ix.copy_from_slice(pos),
                        Some(m) => {
                            for (row, &i) in ix.iter_mut().zip(pos.iter()) {
                                *row = m[i as usize];
                            }
                        }
                    }
                    buf.clear();
                    buf.extend(ix.iter().map(|&row| table[row as usize]));
                    vals.clear();
                    vals.extend(pos.iter().map(|&i| values[order[i as usize] as usize]));
                    // the positions are in the field's terms now: free them
                    drop(std::mem::take(pos));
                    if fit_here.is_some_and(|f| !f(&spec.center)) {
                        return PENDING;
                    }
                    let (fit, lambdas) = fit_node(&spec.center, buf, vals, options.local, &hardy);
                    lx.copy_from_slice(lambdas.as_deref().unwrap_or(vals));
                    fit
                },
            ));
            progress::report(&mut progress, fits.len(), total)?;
        }
        drop(jobs);
        let fit_time = t2.elapsed();

        let t4 = Instant::now();
        for (leaf, fit) in field.leaves.iter_mut().zip(&fits) {
            leaf.c2 = fit.c * fit.c;
            leaf.offset = fit.offset;
            leaf.slope = fit.slope;
            leaf.shepard = fit.status.is_none_or(|s| s == SolveStatus::Fallback);
        }
        let build_stats = stats(&placement, &field.leaves, &fits, n_points, terms);
        let owned = match region {
            None => OwnedCounts {
                local: build_stats.local_count,
                fallbacks: build_stats.fallbacks,
                rescued: build_stats.solved_rescued,
                retried: build_stats.retried,
            },
            Some(r) => {
                let mine = || {
                    field
                        .leaves
                        .iter()
                        .zip(&fits)
                        .filter(|(l, _)| r.owns(&l.center))
                        .map(|(_, f)| f)
                };
                OwnedCounts {
                    local: mine().count(),
                    fallbacks: mine()
                        .filter(|f| f.status == Some(SolveStatus::Fallback))
                        .count(),
                    rescued: mine()
                        .filter(|f| f.status == Some(SolveStatus::Rescued))
                        .count(),
                    retried: mine().filter(|f| f.retried).count(),
                }
            }
        };
        field.owned = owned;
        // Only the cells are needed from here on: free the node specs and the fits before the
        // locator's lists are built (the build's peak).
        drop(fits);
        placement.leaves = Vec::new();
        field.build_locator(&placement);
        layout_time += t4.elapsed();
        field.stats = build_stats;
        field.stats.placement_time = placement_time;
        field.stats.fit_time = fit_time;
        field.stats.layout_time = layout_time;
        field.set_kernel(options.kernel, field.smallest_c2());
        // Last, so that no allocation of the build's peak lands after it (a mask allocated
        // before the locator's lists moved the one-rank peak of the head set by 9 MiB).
        if let Some(f) = fit_here {
            field.pending = field.leaves.iter().filter(|l| !f(&l.center)).count();
            if field.pending > 0 {
                field.pending_mask = field.leaves.iter().map(|l| !f(&l.center)).collect();
            }
        }
        Ok(field)
    }

    /// The smallest `c²` of the nodes' multiquadrics (infinite without any), from which the
    /// build chooses the evaluation kernel.
    pub fn smallest_c2(&self) -> f64 {
        self.leaves
            .iter()
            .filter(|l| !l.shepard)
            .map(|l| l.c2)
            .fold(f64::INFINITY, f64::min)
    }

    /// Chooses the evaluation kernel as the build does from `kernel` (the options') and
    /// `smallest_c2`: a part of a field ([`from_octree_in_region`](Self::from_octree_in_region))
    /// takes the whole field's smallest `c²` (the minimum of the parts'
    /// [`smallest_c2`](Self::smallest_c2)), so that it evaluates with the whole field's
    /// kernel.
    pub fn set_kernel(&mut self, kernel: Kernel, smallest_c2: f64) {
        self.kernel = kernel.resolve_for(smallest_c2);
        self.stats.kernel = self.kernel;
    }

    /// The counts of this field's own nodes: all of them for a whole field, those centred in
    /// [`Region::own`] for a part.
    pub fn owned(&self) -> OwnedCounts {
        self.owned
    }

    /// A field over `domain` with the hierarchy of `pl` laid out (`terms_of(l)` terms for
    /// placement leaf `l`), nothing fitted yet; with, per field leaf (depth-first), its
    /// placement leaf (breadth first), and the terms in all.
    pub(crate) fn laid_out(
        pl: &Placement,
        domain: Aabb,
        terms_of: &dyn Fn(u32) -> usize,
    ) -> (Self, Vec<u32>, usize) {
        let mut field = Self {
            hier: Vec::with_capacity(pl.cells.len()),
            locator: Locator::default(),
            leaves: Vec::with_capacity(pl.leaves.len()),
            points: Soa::default(),
            kernel: Kernel::Portable,
            domain,
            normalization: Normalization::identity(),
            stats: MpuStats::default(),
            owned: OwnedCounts::default(),
            pending: 0,
            pending_mask: Vec::new(),
        };
        let mut spec_of: Vec<u32> = Vec::with_capacity(pl.leaves.len());
        let mut terms = 0usize;
        for root in 0..pl.root_count {
            field.lay_out(pl, root as u32, terms_of, &mut terms, &mut spec_of);
        }
        (field, spec_of, terms)
    }

    /// The locator over the cells of `pl` (whose leaves the field's hierarchy lays out).
    pub(crate) fn build_locator(&mut self, pl: &Placement) {
        self.locator = Locator::build(
            pl,
            |lo, hi, out| nodes_meeting(&self.hier, lo, hi, out),
            |l, lo, hi| {
                let leaf = &self.leaves[l as usize];
                box_d2(lo, hi, &leaf.center) <= leaf.r2 * (1.0 + 1e-9)
            },
        );
    }

    /// Appends cell `id`'s subtree in depth-first order, each leaf with its range of terms
    /// from `*terms` on (`terms_of(l)` terms for placement leaf `l`; the fit fills in the rest)
    /// and its placement leaf in `spec_of`; returns its reach.
    fn lay_out(
        &mut self,
        pl: &Placement,
        id: u32,
        terms_of: &dyn Fn(u32) -> usize,
        terms: &mut usize,
        spec_of: &mut Vec<u32>,
    ) -> f64 {
        let cell = &pl.cells[id as usize];
        let at = self.hier.len();
        self.hier.push(HNode {
            center: cell.center,
            r2: 0.0,
            skip: 0,
            leaf: NO_LEAF,
        });
        let reach = match cell.kind {
            CellKind::Leaf(l) => {
                let spec = &pl.leaves[l as usize];
                let start = *terms as u32;
                *terms += terms_of(l);
                self.hier[at].leaf = self.leaves.len() as u32;
                self.hier[at].center = spec.center;
                spec_of.push(l);
                self.leaves.push(Leaf {
                    center: spec.center,
                    r2: spec.radius * spec.radius,
                    radius: spec.radius,
                    c2: 0.0,
                    offset: 0.0,
                    slope: [0.0; 3],
                    start,
                    end: *terms as u32,
                    shepard: false,
                });
                self.hier[at].r2 = spec.radius * spec.radius;
                spec.radius
            }
            CellKind::Internal { first, count } => {
                let mut reach = 0.0f64;
                for child in first..first + count {
                    let r = self.lay_out(pl, child, terms_of, terms, spec_of);
                    let cc = pl.cells[child as usize].center;
                    reach = reach.max(dist2(&cc, &cell.center).sqrt() + r);
                }
                let reach = reach * (1.0 + 1e-9);
                self.hier[at].r2 = reach * reach;
                reach
            }
        };
        self.hier[at].skip = self.hier.len() as u32;
        reach
    }

    /// The bytes the field holds on the heap, by structure.
    pub fn memory(&self) -> MpuMemory {
        MpuMemory {
            points: self.points.pts.capacity() * 24,
            terms: self.points.idx.capacity() * 4 + self.points.l.capacity() * 8,
            nodes: self.leaves.capacity() * std::mem::size_of::<Leaf<3>>(),
            hierarchy: self.hier.capacity() * std::mem::size_of::<HNode<3>>(),
            locator: self.locator.heap_bytes(),
        }
    }

    /// The spheres of influence of the interpolation nodes, `(centre, radius)` in unit-cube
    /// coordinates, in the evaluation order.
    pub fn node_spheres(&self) -> impl Iterator<Item = (Point3, f64)> + '_ {
        self.hier
            .iter()
            .filter(|n| n.leaf != NO_LEAF)
            .map(|n| (Point3::from(n.center), self.leaves[n.leaf as usize].radius))
    }

    /// The cost of evaluating at `x` (unit-cube coordinates): the number of nodes whose
    /// sphere holds `x` and the number of multiquadric terms they sum. For diagnostics.
    pub fn evaluation_cost(&self, x: &Point3) -> (usize, usize) {
        let x = [x.x, x.y, x.z];
        let (mut nodes, mut terms) = (0, 0);
        self.for_each_node(&x, |leaf, _, _| {
            nodes += 1;
            terms += (leaf.end - leaf.start) as usize;
        });
        (nodes, terms)
    }

    /// The sum of the partition-of-unity weights at `x` (unit-cube coordinates); positive
    /// everywhere in [`domain`](Self::domain).
    pub fn weight_sum(&self, x: &Point3) -> f64 {
        let x = [x.x, x.y, x.z];
        let mut sw = 0.0;
        self.for_each_node(&x, |leaf, d, d2| sw += weight(d, d2, leaf.radius).0);
        sw
    }
}

impl Blend<3> for MpuField {
    fn nodes(&self) -> (&[HNode<3>], &[Leaf<3>]) {
        (&self.hier, &self.leaves)
    }

    fn covered(&self) -> &Aabb {
        &self.domain
    }

    /// The locator's list for `x`, or the hierarchy walk for points outside every cell of
    /// the locator; both in the hierarchy's depth-first order.
    #[inline]
    fn for_each_node(&self, x: &[f64; 3], f: impl FnMut(&Leaf<3>, &Vector3, f64)) {
        match self.locator.candidates(x) {
            Some(list) => for_each_candidate(&self.leaves, list, x, f),
            None => walk(&self.hier, &self.leaves, x, f),
        }
    }

    #[inline]
    fn local(&self, leaf: &Leaf<3>, x: &[f64; 3]) -> (f64, Vector3) {
        let pts = self.points.get(leaf.start as usize..leaf.end as usize);
        if leaf.shepard {
            pts.shepard(x, 2.0 * leaf.radius)
                .unwrap_or((leaf.offset, Vector3::zeros()))
        } else {
            let (v, g) = self.kernel.multiquadric(x, pts, leaf.c2);
            let s = Vector3::from(leaf.slope);
            (leaf.offset + leaf.linear(x) + v, Vector3::from(g) + s)
        }
    }

    #[inline]
    fn local_value(&self, leaf: &Leaf<3>, x: &[f64; 3]) -> f64 {
        if leaf.shepard {
            self.local(leaf, x).0
        } else {
            let pts = self.points.get(leaf.start as usize..leaf.end as usize);
            leaf.offset + leaf.linear(x) + self.kernel.multiquadric_value(x, pts, leaf.c2)
        }
    }
}

/// Whether `domain` (unit-cube coordinates) is a field's domain: finite, not flat on any
/// axis, at most 64 units a side.
///
/// # Errors
/// [`InterpError::BadDomain`] otherwise.
pub fn check_domain(domain: &Aabb) -> Result<(), InterpError> {
    let ok = (0..3).all(|a| {
        domain.min[a].is_finite()
            && domain.max[a].is_finite()
            && domain.min[a] < domain.max[a]
            && domain.max[a] - domain.min[a] <= 64.0
    });
    if ok {
        Ok(())
    } else {
        Err(InterpError::BadDomain)
    }
}

/// The binning grid's box (falling back to the data box padded by 1/8 when no grid can be
/// built with these parameters).
fn default_domain(tree: &Octree, params: &Params) -> Aabb {
    match BinningGrid::new(tree, &params.binning) {
        Ok(g) => g.bounds(),
        Err(_) => {
            let b = Aabb::from_points(tree.points()).expect("non-empty");
            let pad = nalgebra::Vector3::repeat(0.125);
            Aabb::new(b.min - pad, b.max + pad)
        }
    }
}

/// The linear term of a node's interpolant at `x`, `slope·(x - center)`.
/// One node's fit: coefficients (`λ`, or the values for Shepard nodes), offset and slope at
/// the node's centre, `c`, status (`None` for the Shepard method), and whether it needed the
/// Hardy retry (passed: rescued; failed: a fallback).
/// One node's fit, beyond its coefficients (written into the field's terms).
pub(crate) struct NodeFit {
    pub(crate) offset: f64,
    pub(crate) slope: [f64; 3],
    pub(crate) c: f64,
    pub(crate) status: Option<SolveStatus>,
    residual: f64,
    pub(crate) retried: bool,
}

/// Which nodes a part fits itself, by centre ([`MpuField::from_octree_in_region_sharing`]).
pub type FitHere<'a> = dyn Fn(&[f64; 3]) -> bool + Sync + 'a;

/// The stand-in of a fit another part computes: a Shepard node with no coefficients yet.
const PENDING: NodeFit = NodeFit {
    offset: 0.0,
    slope: [0.0; 3],
    c: 0.0,
    status: None,
    residual: 0.0,
    retried: false,
};

/// Fits the local interpolant of the node centred at `center` at the points `buf` with values `vals`: the
/// fit and its coefficients, or `None` for a Shepard node, whose coefficients are `vals`.
pub(crate) fn fit_node(
    center: &[f64; 3],
    buf: &[[f64; 3]],
    vals: &[f64],
    local: LocalMethod,
    hardy: &HardyOptions,
) -> (NodeFit, Option<Vec<f64>>) {
    let shepard = |c: f64, residual: f64, retried: bool| NodeFit {
        offset: 0.0,
        slope: [0.0; 3],
        c,
        status: Some(SolveStatus::Fallback),
        residual,
        retried,
    };
    if let LocalMethod::ModifiedShepard = local {
        let fit = NodeFit {
            status: None,
            ..shepard(0.0, 0.0, false)
        };
        return (fit, None);
    }
    // The rule was validated before: fitting cannot fail.
    match fit_local_with_retry(buf, vals, hardy) {
        Ok(f) if f.status != SolveStatus::Fallback => {
            // Move the linear term's anchor to the node's centre.
            let d: f64 = (0..3).map(|a| f.slope[a] * (center[a] - f.anchor[a])).sum();
            let fit = NodeFit {
                offset: f.offset + d,
                slope: f.slope,
                c: f.c,
                status: Some(f.status),
                residual: f.residual,
                retried: f.retried,
            };
            (fit, Some(f.lambdas))
        }
        Ok(f) => (shepard(f.c, f.residual, true), None),
        Err(_) => (shepard(0.0, f64::INFINITY, false), None),
    }
}

/// The terms `idx` and `l` cut into consecutive slots of `lens` terms each (a node's rows
/// and coefficients, written by one task of a parallel fill).
pub(crate) fn term_slots<'a>(
    idx: &'a mut [u32],
    l: &'a mut [f64],
    lens: impl ExactSizeIterator<Item = usize>,
) -> Vec<(&'a mut [u32], &'a mut [f64])> {
    let mut slots = Vec::with_capacity(lens.len());
    let (mut ri, mut rl) = (idx, l);
    for n in lens {
        let (a, b) = std::mem::take(&mut ri).split_at_mut(n);
        let (c, d) = std::mem::take(&mut rl).split_at_mut(n);
        slots.push((a, c));
        ri = b;
        rl = d;
    }
    slots
}

/// The statistics of a build: its placement (its leaves still there), the field's leaves,
/// the fits (empty when the fits' outcomes are unknown: the solve counts are then zero).
pub(crate) fn stats(
    pl: &Placement,
    leaves: &[Leaf<3>],
    fits: &[NodeFit],
    points: usize,
    terms: usize,
) -> MpuStats {
    let sizes: Vec<f64> = leaves.iter().map(|l| (l.end - l.start) as f64).collect();
    let mut hist = vec![0usize; 12];
    for l in leaves {
        hist[((l.end - l.start) as usize / 10).min(11)] += 1;
    }
    let count = |s: SolveStatus| fits.iter().filter(|f| f.status == Some(s)).count();
    let cs: Vec<f64> = fits
        .iter()
        .filter(|f| f.status.is_some())
        .map(|f| f.c)
        .collect();
    let res: Vec<f64> = fits
        .iter()
        .filter(|f| matches!(f.status, Some(s) if s != SolveStatus::Fallback))
        .map(|f| f.residual)
        .collect();
    MpuStats {
        points,
        local_count: pl.leaves.len(),
        interior_local_count: pl.leaves.iter().filter(|l| l.interior).count(),
        internal_count: pl.cells.len() - pl.leaves.len(),
        max_level: pl.leaves.iter().map(|l| l.level).max().unwrap_or(0),
        sizes: Summary::of(&sizes),
        size_histogram: hist,
        grown: pl.leaves.iter().filter(|l| l.grown).count(),
        oversized: pl.leaves.iter().filter(|l| l.oversized).count(),
        solved_direct: count(SolveStatus::Direct),
        solved_refined: count(SolveStatus::Refined),
        solved_rescued: count(SolveStatus::Rescued),
        fallbacks: count(SolveStatus::Fallback),
        retried: fits.iter().filter(|f| f.retried).count(),
        hardy_c: Summary::of(&cs),
        residual: Summary::of(&res),
        stored_terms: terms,
        ..MpuStats::default()
    }
}

impl ScalarField for MpuField {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        self.field_value_and_gradient(p)
    }

    fn value(&self, p: &Point3) -> f64 {
        self.field_value(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::datasets::{clustered_cube, Rng};

    fn nodes(m: &MpuField, x: &[f64; 3], by_walk: bool) -> Vec<*const Leaf<3>> {
        let mut out = Vec::new();
        let f = |leaf: &Leaf<3>, _: &Vector3, _: f64| out.push(leaf as *const Leaf<3>);
        if by_walk {
            walk(&m.hier, &m.leaves, x, f);
        } else {
            m.for_each_node(x, f);
        }
        out
    }

    /// The locator finds exactly the nodes of the pruned walk, in the same order, at random
    /// points, at points on cell faces (dyadic coordinates) and on the domain's boundary.
    #[test]
    fn locator_finds_the_nodes_of_the_walk() {
        let pts = clustered_cube(6_000, 3);
        let vals: Vec<f64> = pts.iter().map(|p| p.x - 0.3 * p.y + p.z * p.z).collect();
        let m =
            MpuField::build(&ScatteredData::new(pts, vals).unwrap(), &Params::default()).unwrap();
        let d = m.domain;
        let mut r = Rng::new(11);
        let mut queries: Vec<[f64; 3]> = (0..20_000)
            .map(|_| [0, 1, 2].map(|a| r.range(d.min[a], d.max[a])))
            .collect();
        for _ in 0..5_000 {
            let lvl = (r.range(0.0, 7.0) as i32).max(1);
            let s = (-(lvl as f64)).exp2();
            queries.push([0, 1, 2].map(|a| (r.range(d.min[a], d.max[a]) / s).round() * s));
        }
        for _ in 0..1_000 {
            let mut q = [0, 1, 2].map(|a| r.range(d.min[a], d.max[a]));
            let a = (r.range(0.0, 3.0) as usize).min(2);
            q[a] = if r.range(0.0, 1.0) < 0.5 {
                d.min[a]
            } else {
                d.max[a]
            };
            queries.push(q);
        }
        let mut located = 0;
        for q in &queries {
            let inside = (0..3).all(|a| d.min[a] <= q[a] && q[a] <= d.max[a]);
            if !inside {
                continue;
            }
            located += usize::from(m.locator.candidates(q).is_some());
            assert_eq!(nodes(&m, q, false), nodes(&m, q, true), "at {q:?}");
        }
        assert!(located > 25_000, "{located}");
    }
}
