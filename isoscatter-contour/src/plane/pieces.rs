//! One stencil's isoline pieces: its marching-triangles segments chained head to tail, the
//! chains cut at the owned box, sampled and projected.
//!
//! A *piece* is a maximal part of a chain inside the stencil's owned box (closed box for the
//! cut; the samples still follow the half-open rule). It records where it enters the box
//! (its *head*) and where it leaves (its *tail*): the neighbouring stencil's piece of the same
//! isoline starts near that tail, which is how [`crate::plane::join`] links pieces into
//! polylines across stencils. A chain that lies wholly inside the box is a closed piece; a
//! chain that ends inside the box (at the hull of the stencil, which happens only on the
//! boundary of the covered box T) gives a free end (`None`); a chain that stops exactly on a
//! side shared with a neighbour (along a hull edge between two corner-cell centres) gives an
//! end to join there.

use super::marching::{march_triangle, Segment};
use super::output::IsoPoint;
use super::report::IsolineReport;
use super::sampling::{clip, sample_segment, OwnedBox2};
use crate::params::ContourParams;
use crate::projection::project;
use isoscatter_core::plane::{Aabb2, Normalization2, Point2};
use isoscatter_core::ScalarField;

/// A piece of an isoline in one stencil (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Which isovalue.
    pub iso: u32,
    /// Its first point, as an index into the points of its stencil's output.
    pub start: u32,
    /// Its number of points.
    pub len: u32,
    /// Whether it is a whole closed chain inside the owned box.
    pub closed: bool,
    /// Where it enters the owned box (unit-square coordinates), `None` for a free end.
    pub head: Option<Point2>,
    /// Where it leaves the owned box, `None` for a free end.
    pub tail: Option<Point2>,
}

/// Per-worker scratch of the piece builder (reused across stencils; it does not allocate
/// once warm).
#[derive(Debug, Default)]
pub struct PieceScratch {
    near: Vec<u32>,
    segments: Vec<Segment>,
    starts: Vec<((u32, u32), u32)>,
    next: Vec<u32>,
    has_pred: Vec<bool>,
    visited: Vec<bool>,
    chain: Vec<u32>,
}

/// What the piece builder needs of a stencil and the run.
pub struct PieceContext<'a, F: ?Sized> {
    /// The stencil's points, unit-square coordinates.
    pub points: &'a [Point2],
    /// Their values.
    pub values: &'a [f64],
    /// Its triangles.
    pub triangles: &'a [[u32; 3]],
    /// Its owned box, half-open.
    pub owned: OwnedBox2,
    /// The covered box T (the projection's domain).
    pub covered: Aabb2,
    /// The field the samples are projected onto (unit-square coordinates).
    pub field: &'a F,
    /// The sampling and projection parameters.
    pub params: &'a ContourParams,
    /// The map of the output points to the caller's coordinates.
    pub to_world: &'a Normalization2,
}

const NONE: u32 = u32::MAX;

impl<F: ScalarField<2> + ?Sized> PieceContext<'_, F> {
    /// Appends the pieces of every isovalue to `pieces` and their points to `points`
    /// (indices of `pieces` refer to `points` as given, appended to), counting in `rep`.
    pub fn build(
        &self,
        isovalues: &[f64],
        scratch: &mut PieceScratch,
        points: &mut Vec<IsoPoint>,
        pieces: &mut Vec<Piece>,
        rep: &mut IsolineReport,
    ) {
        let ob = &self.owned.aabb;
        scratch.near.clear();
        for (t, tri) in self.triangles.iter().enumerate() {
            let touches = (0..2).all(|a| {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for &v in tri {
                    let x = self.points[v as usize][a];
                    lo = lo.min(x);
                    hi = hi.max(x);
                }
                hi >= ob.min[a] && lo <= ob.max[a]
            });
            if touches {
                scratch.near.push(t as u32);
            }
        }
        for (ii, &iso) in isovalues.iter().enumerate() {
            scratch.segments.clear();
            for &t in &scratch.near {
                march_triangle(
                    &self.triangles[t as usize],
                    self.points,
                    self.values,
                    iso,
                    &mut scratch.segments,
                );
            }
            let n = scratch.segments.len();
            rep.segments += n as u64;
            if n == 0 {
                continue;
            }
            // Chain the segments: the end of one is the start of the next on the same edge.
            scratch.starts.clear();
            scratch.starts.extend(
                scratch
                    .segments
                    .iter()
                    .enumerate()
                    .map(|(i, s)| (s.edges[0], i as u32)),
            );
            scratch.starts.sort_unstable();
            scratch.next.clear();
            scratch.has_pred.clear();
            scratch.has_pred.resize(n, false);
            for s in &scratch.segments {
                let nx = match scratch.starts.binary_search_by(|e| e.0.cmp(&s.edges[1])) {
                    Ok(k) => scratch.starts[k].1,
                    Err(_) => NONE,
                };
                scratch.next.push(nx);
            }
            for &nx in &scratch.next {
                if nx != NONE {
                    scratch.has_pred[nx as usize] = true;
                }
            }
            scratch.visited.clear();
            scratch.visited.resize(n, false);
            // Open chains first (from a segment without predecessor), then cycles, each in
            // the order of its first segment: deterministic.
            for pass in 0..2 {
                for s0 in 0..n {
                    if scratch.visited[s0] || (pass == 0 && scratch.has_pred[s0]) {
                        continue;
                    }
                    scratch.chain.clear();
                    let mut s = s0 as u32;
                    while s != NONE && !scratch.visited[s as usize] {
                        scratch.visited[s as usize] = true;
                        scratch.chain.push(s);
                        s = scratch.next[s as usize];
                    }
                    let closed = pass == 1;
                    self.walk(
                        &scratch.segments,
                        &mut scratch.chain,
                        closed,
                        iso,
                        ii as u32,
                        points,
                        pieces,
                        rep,
                    );
                }
            }
        }
    }

    /// Cuts one chain at the owned box into pieces, sampling and projecting.
    fn walk(
        &self,
        segs: &[Segment],
        chain: &mut [u32],
        closed: bool,
        iso: f64,
        ii: u32,
        points: &mut Vec<IsoPoint>,
        pieces: &mut Vec<Piece>,
        rep: &mut IsolineReport,
    ) {
        let ob = &self.owned.aabb;
        if closed {
            // Start where the chain is outside the box, so no piece wraps around the start.
            match chain
                .iter()
                .position(|&s| !ob.contains(&segs[s as usize].ends[0]))
            {
                Some(k) => chain.rotate_left(k),
                None => {
                    let start = points.len() as u32;
                    for &s in chain.iter() {
                        let seg = &segs[s as usize];
                        self.samples(seg, iso, ii, points, rep);
                    }
                    self.close(pieces, rep, ii, start, points.len(), true, None, None);
                    return;
                }
            }
        }
        // The open piece: its first point and its head.
        let mut open: Option<(u32, Option<Point2>)> = None;
        for (k, &s) in chain.iter().enumerate() {
            let seg = &segs[s as usize];
            let [a, b] = seg.ends;
            let Some((t0, t1)) = clip(&a, &b, ob) else {
                if let Some((start, head)) = open.take() {
                    // Only by rounding: the previous segment ended inside.
                    self.close(pieces, rep, ii, start, points.len(), false, head, Some(a));
                }
                continue;
            };
            if open.is_none() {
                let head = if t0 == 0.0 && k == 0 && !closed {
                    self.free_or(a)
                } else {
                    Some(a + (b - a) * t0)
                };
                open = Some((points.len() as u32, head));
            }
            self.samples(seg, iso, ii, points, rep);
            if t1 < 1.0 {
                if let Some((start, head)) = open.take() {
                    let tail = Some(a + (b - a) * t1);
                    self.close(pieces, rep, ii, start, points.len(), false, head, tail);
                }
            }
        }
        if let Some((start, head)) = open.take() {
            let last = chain.last().map(|&s| segs[s as usize].ends[1]);
            let tail = last.and_then(|b| self.free_or(b));
            self.close(pieces, rep, ii, start, points.len(), false, head, tail);
        }
    }

    /// The end of a chain that stops inside the closed owned box: a free end (`None`) in the
    /// box's interior or on a side that lies on the boundary of T (where the isoline leaves
    /// the domain), else an end to join (`Some(p)`): the chain stops exactly on a side shared
    /// with a neighbour (its hull edge runs along the side, between two corner-cell centres).
    fn free_or(&self, p: Point2) -> Option<Point2> {
        let (ob, t) = (&self.owned.aabb, &self.covered);
        if (0..2).any(|a| p[a] == t.min[a] || p[a] == t.max[a]) {
            return None;
        }
        if (0..2).any(|a| p[a] == ob.min[a] || p[a] == ob.max[a]) {
            Some(p)
        } else {
            None
        }
    }

    fn samples(
        &self,
        seg: &Segment,
        iso: f64,
        ii: u32,
        points: &mut Vec<IsoPoint>,
        rep: &mut IsolineReport,
    ) {
        let [a, b] = seg.ends;
        sample_segment(&a, &b, self.params.spacing, &self.owned, |q| {
            rep.samples += 1;
            match project(self.field, iso, &q, &self.covered, self.params) {
                Ok(p) => {
                    rep.projected += 1;
                    rep.newton_iterations += p.iterations as u64;
                    rep.points_per_isovalue[ii as usize] += 1;
                    points.push(IsoPoint {
                        position: self.to_world.to_world(&p.position),
                        normal: p.normal,
                        iso: ii,
                    });
                }
                Err(r) => rep.dropped.add(r),
            }
        });
    }

    fn close(
        &self,
        pieces: &mut Vec<Piece>,
        rep: &mut IsolineReport,
        iso: u32,
        start: u32,
        end: usize,
        closed: bool,
        head: Option<Point2>,
        tail: Option<Point2>,
    ) {
        let len = end as u32 - start;
        if closed && len == 0 {
            return;
        }
        rep.pieces += 1;
        pieces.push(Piece {
            iso,
            start,
            len,
            closed,
            head,
            tail,
        });
    }
}
