//! Polylines across stencils: each piece's tail joined to the head of a piece of a
//! neighbouring stencil.
//!
//! # The rule
//! Neighbouring stencils triangulate their overlap differently, so their segment chains are
//! two different linear approximations of one isoline and meet the shared side of their owned
//! boxes at nearby, not identical, points. A piece's tail (where it leaves its owned box) is
//! joined to the nearest head (where a piece enters its box) of the same isovalue **in
//! another stencil** within the join distance. Candidate pairs are taken greedily in order of
//! distance (ties by piece index), each tail and head at most once; the pieces are in stencil
//! order, so the result does not depend on the number of threads. Then the ends still free
//! may join a head of **their own stencil**: where the isoline grazes a side of the owned box,
//! one stencil's approximation pokes across it and comes back while the neighbour's does not
//! (it has no piece there); the excursion, far below the sample spacing, is skipped. Because the segments are
//! oriented (higher values on the left), a tail always meets a head: the polylines are
//! oriented too and need no reversal.
//!
//! A tail without a head within the distance (two isolines closer than it can be
//! mismatched, and an isoline leaving exactly through a box corner can be missed) ends its
//! polyline; those are counted as `unmatched_ends` in the report. Free ends (on the boundary
//! of the covered box) end their polyline. A chain of pieces that comes back to its first
//! piece is a closed polyline.

use super::output::Polyline;
use super::pieces::Piece;
use isoscatter_core::plane::Point2;

/// A piece placed in the whole output: its stencil and its first point's global index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlacedPiece {
    /// The piece (with `start` a global point index).
    pub piece: Piece,
    /// The stencil it came from.
    pub stencil: u32,
}

/// The counts of a join.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct JoinCounts {
    /// Tails joined to heads.
    pub joins: u64,
    /// Heads and tails left unjoined.
    pub unmatched_ends: u64,
}

fn cell(p: &Point2, d: f64) -> (i64, i64) {
    ((p.x / d).floor() as i64, (p.y / d).floor() as i64)
}

/// Joins `pieces` (in stencil order) into polylines; see the module docs. `distance` is the
/// join distance (unit-square units, > 0).
pub fn join(pieces: &[PlacedPiece], distance: f64) -> (Vec<Polyline>, JoinCounts) {
    let n = pieces.len();
    // Heads in a hash grid of cell `distance`, as a sorted list.
    let mut heads: Vec<((u32, i64, i64), u32)> = pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            p.piece.head.map(|h| {
                let (cx, cy) = cell(&h, distance);
                ((p.piece.iso, cx, cy), i as u32)
            })
        })
        .collect();
    heads.sort_unstable();
    let mut cands: Vec<(bool, f64, u32, u32)> = Vec::new();
    for (i, p) in pieces.iter().enumerate() {
        let Some(t) = p.piece.tail else { continue };
        let (cx, cy) = cell(&t, distance);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let key = (p.piece.iso, cx + dx, cy + dy);
                let from = heads.partition_point(|e| e.0 < key);
                for e in heads[from..].iter().take_while(|e| e.0 == key) {
                    let q = &pieces[e.1 as usize];
                    let d = (q.piece.head.unwrap_or(t) - t).norm();
                    if d <= distance {
                        cands.push((q.stencil == p.stencil, d, i as u32, e.1));
                    }
                }
            }
        }
    }
    cands.sort_unstable_by(|a, b| {
        a.0.cmp(&b.0)
            .then(a.1.total_cmp(&b.1))
            .then(a.2.cmp(&b.2))
            .then(a.3.cmp(&b.3))
    });
    const NONE: u32 = u32::MAX;
    let mut next = vec![NONE; n];
    let mut has_pred = vec![false; n];
    let mut counts = JoinCounts::default();
    for &(_, _, p, q) in &cands {
        if next[p as usize] == NONE && !has_pred[q as usize] {
            next[p as usize] = q;
            has_pred[q as usize] = true;
            counts.joins += 1;
        }
    }
    for (i, p) in pieces.iter().enumerate() {
        if p.piece.tail.is_some() && next[i] == NONE {
            counts.unmatched_ends += 1;
        }
        if p.piece.head.is_some() && !has_pred[i] {
            counts.unmatched_ends += 1;
        }
    }
    let mut visited = vec![false; n];
    let mut lines = Vec::new();
    let push = |line: &mut Vec<u32>, p: &Piece| {
        line.extend(p.start..p.start + p.len);
    };
    // Open polylines from the pieces without predecessor, then the cycles.
    for pass in 0..2 {
        for i in 0..n {
            if visited[i] || (pass == 0 && has_pred[i]) {
                continue;
            }
            let mut pts = Vec::new();
            let mut k = i as u32;
            while k != NONE && !visited[k as usize] {
                visited[k as usize] = true;
                push(&mut pts, &pieces[k as usize].piece);
                k = next[k as usize];
            }
            let closed = pass == 1 || pieces[i].piece.closed;
            if !pts.is_empty() {
                lines.push(Polyline {
                    iso: pieces[i].piece.iso,
                    points: pts,
                    closed,
                });
            }
        }
    }
    (lines, counts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(start: u32, len: u32, head: Option<(f64, f64)>, tail: Option<(f64, f64)>) -> Piece {
        Piece {
            iso: 0,
            start,
            len,
            closed: false,
            head: head.map(|(x, y)| Point2::new(x, y)),
            tail: tail.map(|(x, y)| Point2::new(x, y)),
        }
    }

    #[test]
    fn a_ring_of_pieces_closes_and_a_near_miss_is_not_taken_twice() {
        // Four pieces around a square, each leaving where the next enters (to within 1e-6).
        let e = 1e-6;
        let ps = [
            piece(0, 3, Some((0.0, 0.5)), Some((0.5, 0.0))),
            piece(3, 2, Some((0.5 + e, 0.0)), Some((1.0, 0.5))),
            piece(5, 4, Some((1.0, 0.5 - e)), Some((0.5, 1.0))),
            piece(9, 1, Some((0.5, 1.0 + e)), Some((0.0, 0.5 + e))),
        ];
        let placed: Vec<PlacedPiece> = ps
            .iter()
            .enumerate()
            .map(|(i, &piece)| PlacedPiece {
                piece,
                stencil: i as u32,
            })
            .collect();
        let (lines, c) = join(&placed, 0.01);
        assert_eq!(
            c,
            JoinCounts {
                joins: 4,
                unmatched_ends: 0
            }
        );
        assert_eq!(lines.len(), 1);
        assert!(lines[0].closed);
        assert_eq!(lines[0].points, (0..10).collect::<Vec<_>>());
        // Another stencil's head is preferred to a nearer one of the tail's own stencil.
        let mut two = placed.clone();
        two.push(PlacedPiece {
            piece: piece(10, 1, Some((0.5 + e / 2.0, 0.0)), Some((0.2, 0.2))),
            stencil: 0,
        });
        let (_, c) = join(&two, 0.01);
        assert_eq!(c.joins, 4);
        assert_eq!(c.unmatched_ends, 2);
        let (lines, _) = join(&two, 0.01);
        assert!(lines.iter().any(|l| l.closed && l.points.len() == 10));
        // Beyond the join distance: no join.
        let (lines, _) = join(&placed, 1e-7);
        assert!(lines.iter().all(|l| !l.closed));
    }
}
