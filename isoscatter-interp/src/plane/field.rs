//! [`MpuField2`]: local 2D interpolants at quadtree interpolation nodes, blended by a
//! partition of unity; the plane's twin of [`MpuField`](crate::MpuField).

use super::block::{multiquadric, multiquadric_value, Soa2};
use super::locator::Locator;
use super::placement::{place, LeafSpec, PlaceParams, Tree};
use crate::blend::{for_each_candidate, nodes_meeting, walk, Blend, HNode, Leaf, NO_LEAF};
use crate::bspline::weight;
use crate::error::InterpError;
use crate::hardy::{fit_local_with_retry, hardy_c, HardyOptions};
use crate::input::{unit_tree, validate};
use crate::options::{LocalMethod, MpuOptions};
use crate::placement::dist2;
use crate::solve::SolveStatus;
use crate::stats::{MpuStats, Summary};
use isoscatter_core::plane::{
    Aabb2, BinningGrid2, Normalization2, Point2, Quadtree, ScatteredData2, Vector2,
};
use isoscatter_core::ScalarField;
use isoscatter_core::{DataError, Params};
use rayon::prelude::*;
use std::time::Instant;

/// One node's fit: coefficients (`λ`, or the values for Shepard nodes), offset and slope at
/// the node's centre, `c`, status (`None` for the Shepard method), whether it was retried.
struct NodeFit {
    coef: Vec<f64>,
    offset: f64,
    slope: [f64; 2],
    c: f64,
    status: Option<SolveStatus>,
    residual: f64,
    retried: bool,
}

/// The blended interpolant of the paper in the plane: Hardy multiquadrics
/// `H(x) = f̄ + Σ λ_i sqrt(|x - p_i|² + c²)` fitted at interpolation nodes placed with a
/// quadtree of cells, blended by the partition of unity
/// `F(x) = Σ w_i(x) H_i(x) / Σ w_i(x)`, `w_i(x) = b(3 |x - c_i| / (2 R_i))` with `b` the
/// quadratic B-spline; the gradient is exact (quotient rule).
///
/// A node is a square cell of the quadtree lattice with the disc of radius
/// `alpha × diagonal` around its centre (`Params::alpha`, 0.75); a cell whose disc holds more
/// than `Params::max_rbf_points` (100) points is subdivided, a node whose disc holds fewer
/// than `Params::min_rbf_points` (15) grows its radius to its 15th nearest data point. Hardy's
/// constant follows `Params::hardy_c` per node, as in the volume (default
/// `NearestNeighbour(4.0)`, 4 × the mean nearest-neighbour distance of the node's points).
/// [`MpuOptions`] chooses the local method, the polynomial term (default linear), the
/// factorization, the solve
/// tolerance and the deepest level; its `domain` (a 3D box) is not used: the covered box is
/// the binning grid's, or the one given to
/// [`from_quadtree_covering`](Self::from_quadtree_covering).
///
/// It works in **unit-square coordinates** ([`Normalization2`]): [`build`](Self::build)
/// normalizes the data and keeps the map ([`normalization`](Self::normalization)); wrap the
/// field in [`InWorld2`](isoscatter_core::plane::InWorld2) to evaluate it in the data's
/// coordinates.
///
/// # Guarantees
/// - **Interpolation**: at every data point `F` is the data value up to the solves' residual
///   (checked: [`MpuOptions::solve_tolerance`] times the local value spread): every local
///   interpolant whose weight is nonzero there was fitted with that point.
/// - **Coverage**: the nodes cover the domain box ([`domain`](Self::domain)): there the
///   weights sum to a positive number (for `alpha > 1/2`: every point lies in a leaf cell,
///   strictly inside that cell's disc) and `F` is C¹.
/// - **Fallback**: outside the box `F` is the first-order extension from the nearest point
///   `π(x)` of the box, `F(π(x)) + ∇F(π(x))·(x - π(x))`, with gradient `∇F(π(x))`. A point
///   of the box that no disc reaches (only with `alpha <= 1/2`) gets the local interpolant
///   of the node whose disc is nearest. Never NaN.
/// - **Solves**: checked as in the volume (residual, refinement, full-pivoting LU); a node
///   that still fails is refitted once with Hardy's rule `c = 0.815 ×` its mean
///   nearest-neighbour distance (counted in [`MpuStats::solved_rescued`]) before it falls
///   back to the modified Shepard interpolant of its points ([`MpuStats::fallbacks`]).
/// - **Determinism**: the parallel build gives the same field whatever the thread count.
///
/// # Examples
/// ```
/// use isoscatter_core::plane::{analytic::Franke, InWorld2, Point2, ScatteredData2};
/// use isoscatter_core::ScalarField;
/// use isoscatter_core::{datasets::Rng, Params};
/// use isoscatter_interp::plane::MpuField2;
///
/// let mut r = Rng::new(1);
/// let pts: Vec<Point2> = (0..2_000)
///     .map(|_| Point2::new(r.range(0.0, 10.0), r.range(0.0, 10.0))) // a 10-unit square
///     .collect();
/// let vals: Vec<f64> = pts.iter().map(|p| Franke.value(&(p / 10.0))).collect();
/// let data = ScatteredData2::new(pts.clone(), vals.clone())?;
/// let field = MpuField2::build(&data, &Params::default())?;
/// let world = InWorld2 { field: &field, map: *field.normalization() };
/// for (p, v) in pts.iter().zip(&vals).take(100) {
///     assert!((world.value(p) - v).abs() < 1e-6);
/// }
/// let (v, g) = world.value_and_gradient(&Point2::new(5.0, 5.0));
/// assert!((v - Franke.value(&Point2::new(0.5, 0.5))).abs() < 1e-2 && g.norm().is_finite());
/// # Ok::<(), isoscatter_interp::InterpError>(())
/// ```
///
/// # Performance
/// Building is parallel (rayon): disc queries by filtering the parent cell's point list,
/// then one dense O(n³) solve of at most `max_rbf_points` points per node, then the locator
/// (for each leaf cell, the nodes whose disc meets it). Evaluation in the domain descends
/// the placement tree to the leaf cell of `x` (O(depth)), tests that cell's short list,
/// allocates nothing, and costs O(k n) for the k nodes whose disc holds `x` (about 3.6 nodes
/// and 200–290 multiquadric terms on 10⁵–10⁶ points).
///
/// It is [`MpuField`](crate::MpuField) in two dimensions: this file holds what the plane
/// does its own way (the construction over a quadtree, its placement and locator, the
/// multiquadric blocks), `MpuField` the rest.
pub type MpuField2 = crate::MpuField<2>;

impl MpuField2 {
    /// [`build_with`](Self::build_with) in the plane.
    pub(crate) fn build_with_in_plane(
        data: &ScatteredData2,
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        let (norm, tree, tree_time) = unit_tree(data, Quadtree::new);
        let mut field = Self::from_quadtree(&tree, data.values(), params, options)?;
        (field.normalization, field.stats.octree_time) = (norm, tree_time);
        Ok(field)
    }

    /// [`from_unit_points`](Self::from_unit_points) in the plane.
    pub(crate) fn from_unit_points_in_plane(
        points: &[Point2],
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        validate(points, values)?;
        for p in points {
            for a in 0..2 {
                if !(0.0..=1.0).contains(&p[a]) {
                    return Err(InterpError::Data(DataError::InvalidParameter {
                        name: "unit-square point coordinate",
                        value: p[a],
                        reason: "in [0, 1] (normalize the data first)",
                    }));
                }
            }
        }
        Self::from_quadtree(&Quadtree::new(points), values, params, options)
    }

    /// Builds the field over the points of an existing quadtree (unit-square coordinates),
    /// `values` in the caller's order (the order the quadtree was built from), covering the
    /// box of the binning grid (`Params::binning`; the data box grown by 1/8 when no grid can
    /// be built), so that a pipeline builds the quadtree once for the grid and the field.
    ///
    /// # Errors
    /// As [`from_unit_points`](Self::from_unit_points).
    pub fn from_quadtree(
        tree: &Quadtree,
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
    ) -> Result<Self, InterpError> {
        if tree.is_empty() {
            return Err(InterpError::Empty);
        }
        let domain = match BinningGrid2::new(tree, &params.binning) {
            Ok(g) => g.bounds(),
            Err(_) => {
                let b = Aabb2::from_points(tree.points()).ok_or(InterpError::Empty)?;
                let pad = Vector2::repeat(0.125);
                Aabb2::new(b.min - pad, b.max + pad)
            }
        };
        Self::from_quadtree_covering(tree, values, params, options, domain)
    }

    /// As [`from_quadtree`](Self::from_quadtree), covering `domain` (unit-square coordinates)
    /// instead of the binning grid's box.
    ///
    /// # Errors
    /// As [`from_unit_points`](Self::from_unit_points), and [`InterpError::BadDomain`] for a
    /// box without area, not finite, or wider than 64.
    pub fn from_quadtree_covering(
        tree: &Quadtree,
        values: &[f64],
        params: &Params,
        options: &MpuOptions,
        domain: Aabb2,
    ) -> Result<Self, InterpError> {
        params.validate()?;
        options.validate()?;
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
        let ok = (0..2).all(|a| {
            domain.min[a].is_finite()
                && domain.max[a].is_finite()
                && domain.min[a] < domain.max[a]
                && domain.max[a] - domain.min[a] <= 64.0
        });
        if !ok {
            return Err(InterpError::BadDomain);
        }
        let hardy = HardyOptions {
            c: params.hardy_c,
            polynomial: options.polynomial,
            factorization: options.factorization,
            tolerance: options.solve_tolerance,
        };
        // Validate the Hardy rule once, so that no fit fails later.
        hardy_c(hardy.c, &[[0.0; 2], [1.0; 2]])?;
        // The quadtree's (Morton) order: nearby points are nearby in memory.
        let pts: Vec<[f64; 2]> = tree.points().iter().map(|p| [p.x, p.y]).collect();
        let values: Vec<f64> = tree.order().iter().map(|&i| values[i as usize]).collect();

        let t1 = Instant::now();
        let pp = PlaceParams {
            alpha: params.alpha,
            max_points: params.max_rbf_points,
            min_points: params.min_rbf_points,
            max_level: options.max_level,
        };
        let roots = place(&pts, &domain, &pp);
        let mut specs = Vec::new();
        for r in &roots {
            r.leaves(&mut specs);
        }
        let placement_time = t1.elapsed();

        let t2 = Instant::now();
        let fits: Vec<NodeFit> = specs
            .par_iter()
            .map_init(Vec::new, |buf: &mut Vec<[f64; 2]>, spec| {
                fit_node(spec, &pts, &values, options.local, &hardy, buf)
            })
            .collect();
        let fit_time = t2.elapsed();

        let t3 = Instant::now();
        let terms: usize = specs.iter().map(|l| l.positions.len()).sum();
        let cells = count_cells(&roots);
        let mut field = Self {
            hier: Vec::with_capacity(cells),
            leaves: Vec::with_capacity(specs.len()),
            locator: Locator::default(),
            points: Soa2::default(),
            kernel: crate::Kernel::Portable,
            domain,
            normalization: Normalization2::identity(),
            stats: MpuStats::default(),
            owned: crate::subset::OwnedCounts::default(),
            pending: 0,
            pending_mask: Vec::new(),
        };
        field.points.reserve_exact(terms);
        let mut next = 0usize;
        for r in &roots {
            field.lay_out(r, &fits, &pts, &mut next);
        }
        field.locator = Locator::build(&roots, &domain, |lo, hi, out| {
            nodes_meeting(&field.hier, lo, hi, out)
        });
        let layout_time = t3.elapsed();
        field.stats = stats(&specs, &fits, pts.len(), cells, terms);
        field.stats.placement_time = placement_time;
        field.stats.fit_time = fit_time;
        field.stats.layout_time = layout_time;
        Ok(field)
    }

    /// Appends `tree` in depth-first order (leaves numbered by `next`); returns its reach.
    fn lay_out(
        &mut self,
        tree: &Tree,
        fits: &[NodeFit],
        pts: &[[f64; 2]],
        next: &mut usize,
    ) -> f64 {
        let at = self.hier.len();
        match tree {
            Tree::Leaf(spec) => {
                let fit = &fits[*next];
                *next += 1;
                let start = self.points.len() as u32;
                for (&i, &coef) in spec.positions.iter().zip(&fit.coef) {
                    self.points.push(&pts[i as usize], coef);
                }
                self.hier.push(HNode {
                    center: spec.center,
                    r2: spec.radius * spec.radius,
                    skip: at as u32 + 1,
                    leaf: self.leaves.len() as u32,
                });
                self.leaves.push(Leaf {
                    center: spec.center,
                    r2: spec.radius * spec.radius,
                    radius: spec.radius,
                    c2: fit.c * fit.c,
                    offset: fit.offset,
                    slope: fit.slope,
                    start,
                    end: self.points.len() as u32,
                    shepard: fit.status.is_none_or(|s| s == SolveStatus::Fallback),
                });
                spec.radius
            }
            Tree::Internal { center, children } => {
                self.hier.push(HNode {
                    center: *center,
                    r2: 0.0,
                    skip: 0,
                    leaf: NO_LEAF,
                });
                let mut reach = 0.0f64;
                for child in children {
                    let cc = match child {
                        Tree::Leaf(s) => s.center,
                        Tree::Internal { center, .. } => *center,
                    };
                    let r = self.lay_out(child, fits, pts, next);
                    reach = reach.max(dist2(&cc, center).sqrt() + r);
                }
                let reach = reach * (1.0 + 1e-9);
                self.hier[at].r2 = reach * reach;
                self.hier[at].skip = self.hier.len() as u32;
                reach
            }
        }
    }

    /// The discs of influence of the interpolation nodes, `(centre, radius)` in unit-square
    /// coordinates, in the evaluation order.
    pub fn node_discs(&self) -> impl Iterator<Item = (Point2, f64)> + '_ {
        self.hier
            .iter()
            .filter(|n| n.leaf != NO_LEAF)
            .map(|n| (Point2::from(n.center), self.leaves[n.leaf as usize].radius))
    }

    /// The cost of evaluating at `x` (unit-square coordinates): the number of nodes whose
    /// disc holds `x` and the number of multiquadric terms they sum. For diagnostics.
    pub fn evaluation_cost(&self, x: &Point2) -> (usize, usize) {
        let (mut nodes, mut terms) = (0, 0);
        self.for_each_node(&[x.x, x.y], |leaf, _, _| {
            nodes += 1;
            terms += (leaf.end - leaf.start) as usize;
        });
        (nodes, terms)
    }

    /// The sum of the partition-of-unity weights at `x` (unit-square coordinates); positive
    /// everywhere in [`domain`](Self::domain) (for `alpha > 1/2`).
    pub fn weight_sum(&self, x: &Point2) -> f64 {
        let mut sw = 0.0;
        self.for_each_node(&[x.x, x.y], |leaf, d, d2| {
            sw += weight(d, d2, leaf.radius).0
        });
        sw
    }
}

impl Blend<2> for MpuField2 {
    fn nodes(&self) -> (&[HNode<2>], &[Leaf<2>]) {
        (&self.hier, &self.leaves)
    }

    fn covered(&self) -> &Aabb2 {
        &self.domain
    }

    /// The locator's list for a point of the domain, the hierarchy walk elsewhere; both in
    /// increasing leaf order.
    #[inline]
    fn for_each_node(&self, x: &[f64; 2], f: impl FnMut(&Leaf<2>, &Vector2, f64)) {
        if self.domain.contains(&Point2::from(*x)) {
            for_each_candidate(&self.leaves, self.locator.candidates(x), x, f)
        } else {
            walk(&self.hier, &self.leaves, x, f)
        }
    }

    #[inline]
    fn local(&self, leaf: &Leaf<2>, x: &[f64; 2]) -> (f64, Vector2) {
        let pts = self.points.get(leaf.start as usize..leaf.end as usize);
        if leaf.shepard {
            pts.shepard(x, 2.0 * leaf.radius)
                .unwrap_or((leaf.offset, Vector2::zeros()))
        } else {
            let (v, g) = multiquadric(x, pts, leaf.c2);
            let s = Vector2::from(leaf.slope);
            (leaf.offset + leaf.linear(x) + v, Vector2::from(g) + s)
        }
    }

    #[inline]
    fn local_value(&self, leaf: &Leaf<2>, x: &[f64; 2]) -> f64 {
        if leaf.shepard {
            self.local(leaf, x).0
        } else {
            let pts = self.points.get(leaf.start as usize..leaf.end as usize);
            leaf.offset + leaf.linear(x) + multiquadric_value(x, pts, leaf.c2)
        }
    }
}

/// Fits one node: the multiquadric of its points, or their values for a Shepard node.
fn fit_node(
    spec: &LeafSpec,
    pts: &[[f64; 2]],
    values: &[f64],
    local: LocalMethod,
    hardy: &HardyOptions,
    buf: &mut Vec<[f64; 2]>,
) -> NodeFit {
    buf.clear();
    buf.extend(spec.positions.iter().map(|&i| pts[i as usize]));
    let vals: Vec<f64> = spec.positions.iter().map(|&i| values[i as usize]).collect();
    let shepard = |vals: Vec<f64>, c, residual, retried| NodeFit {
        coef: vals,
        offset: 0.0,
        slope: [0.0; 2],
        c,
        status: Some(SolveStatus::Fallback),
        residual,
        retried,
    };
    match local {
        LocalMethod::ModifiedShepard => NodeFit {
            status: None,
            ..shepard(vals, 0.0, 0.0, false)
        },
        // The rule was validated: fitting cannot fail, but a failure would still be defined.
        // A failed solve is retried with Hardy's own rule before the Shepard fallback.
        _ => match fit_local_with_retry(buf, &vals, hardy) {
            Ok(f) if f.status != SolveStatus::Fallback => {
                // Move the linear term's anchor to the node's centre.
                let d: f64 = (0..2)
                    .map(|a| f.slope[a] * (spec.center[a] - f.anchor[a]))
                    .sum();
                NodeFit {
                    coef: f.lambdas,
                    offset: f.offset + d,
                    slope: [f.slope[0], f.slope[1]],
                    c: f.c,
                    status: Some(f.status),
                    residual: f.residual,
                    retried: f.retried,
                }
            }
            Ok(f) => shepard(vals, f.c, f.residual, true),
            Err(_) => shepard(vals, 0.0, f64::INFINITY, false),
        },
    }
}

/// The linear term of a node's interpolant at `x`, `slope·(x - center)`.
#[inline]
fn count_cells(roots: &[Tree]) -> usize {
    fn count(t: &Tree) -> usize {
        match t {
            Tree::Leaf(_) => 1,
            Tree::Internal { children, .. } => 1 + children.iter().map(count).sum::<usize>(),
        }
    }
    roots.iter().map(count).sum()
}

fn stats(
    specs: &[&LeafSpec],
    fits: &[NodeFit],
    points: usize,
    cells: usize,
    terms: usize,
) -> MpuStats {
    let sizes: Vec<f64> = specs.iter().map(|l| l.positions.len() as f64).collect();
    let mut hist = vec![0usize; 12];
    for l in specs {
        hist[(l.positions.len() / 10).min(11)] += 1;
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
        local_count: specs.len(),
        interior_local_count: specs.iter().filter(|l| l.interior).count(),
        internal_count: cells - specs.len(),
        max_level: specs.iter().map(|l| l.level).max().unwrap_or(0),
        sizes: Summary::of(&sizes),
        size_histogram: hist,
        grown: specs.iter().filter(|l| l.grown).count(),
        oversized: specs.iter().filter(|l| l.oversized).count(),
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

impl ScalarField<2> for MpuField2 {
    fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2) {
        self.field_value_and_gradient(p)
    }

    fn value(&self, p: &Point2) -> f64 {
        self.field_value(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::datasets::Rng;
    use isoscatter_core::plane::datasets::clustered_square;

    /// The locator finds exactly the nodes of the hierarchy walk, in the same order, at
    /// random points, on cell edges and corners, and on the domain's boundary.
    #[test]
    fn locator_agrees_with_the_walk() {
        let pts = clustered_square(5000, 3);
        let vals: Vec<f64> = pts.iter().map(|p| p.x * p.y).collect();
        let m =
            MpuField2::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
                .unwrap();
        let d = m.domain;
        let mut r = Rng::new(4);
        let mut xs: Vec<[f64; 2]> = (0..20_000)
            .map(|_| [r.range(d.min.x, d.max.x), r.range(d.min.y, d.max.y)])
            .collect();
        for k in 0..=64 {
            let t = k as f64 / 64.0;
            for y in [d.min.y, d.max.y, 0.0, 0.5, 1.0, t] {
                xs.push([d.min.x + t * (d.max.x - d.min.x), y]);
                xs.push([y.clamp(d.min.x, d.max.x), d.min.y + t * (d.max.y - d.min.y)]);
            }
        }
        let mut found = 0usize;
        for x in &xs {
            if !d.contains(&Point2::from(*x)) {
                continue;
            }
            let (mut a, mut b) = (Vec::new(), Vec::new());
            m.for_each_node(x, |l, _, d2| a.push((l.start, d2.to_bits())));
            walk(&m.hier, &m.leaves, x, |l, _, d2| {
                b.push((l.start, d2.to_bits()))
            });
            assert_eq!(a, b, "at {x:?}");
            assert!(!a.is_empty(), "uncovered {x:?}");
            found += a.len();
        }
        assert!(found > xs.len());
    }
}
