//! [`DistributedReport`]: the run's [`Report`] reduced over the ranks, and each rank's share.

use crate::report::{Report, Timings};
use isoscatter_contour::{ContourReport, DropCounts};
use std::ops::Range;

/// What one rank did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct RankStats {
    /// The rank (in the caller's communicator).
    pub rank: usize,
    /// The stencil ids it contoured.
    pub stencils: Range<usize>,
    /// Their estimated cost (see [`partition`](super::partition)).
    pub estimated_cost: u64,
    /// Its own timings (wall-clock seconds): the replicated preprocessing (`octree`,
    /// `local_rbf`, `regularization`), its share of the contouring and the gather
    /// (`isosurface`), and `total`.
    pub timings: Timings,
    /// Seconds of the cost estimate (its share, then the exchange).
    pub estimate_seconds: f64,
    /// Seconds of the gather: sending its output (ranks > 0), or receiving and writing
    /// everyone's (rank 0).
    pub gather_seconds: f64,
    /// CPU seconds of this process (all threads) in the replicated preprocessing (NaN where
    /// the platform does not say: see [`cpu`](super::cpu)).
    pub preprocess_cpu_seconds: f64,
    /// CPU seconds of this process in the cost estimate and the contouring of its range.
    pub contour_cpu_seconds: f64,
    /// CPU seconds of this process in the gather (rank 0: receiving, decoding, writing).
    pub gather_cpu_seconds: f64,
    /// Bytes this rank sent to other ranks (its output, the estimates, the report).
    pub bytes_sent: u64,
    /// Bytes this rank received from other ranks.
    pub bytes_received: u64,
    /// Its own contouring counts (CPU seconds in `build_seconds` and `contour_seconds`).
    pub contour: ContourReport,
}

/// The report of a distributed run, the same on every rank.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct DistributedReport {
    /// The run's report as [`extract_into`](crate::extract_into) gives it for one process:
    /// the counts of the preprocessing (identical on every rank), the contouring's counts
    /// summed over the ranks, and each timing the largest over the ranks (the critical path;
    /// `contour.build_seconds` and `contour.contour_seconds` are CPU seconds summed over all
    /// ranks' workers).
    pub report: Report,
    /// Each rank's share, in rank order.
    pub ranks: Vec<RankStats>,
}

impl DistributedReport {
    /// The largest over the mean of the ranks' contouring wall times: 1 is a perfect balance.
    pub fn imbalance(&self) -> f64 {
        let t: Vec<f64> = self.ranks.iter().map(|r| r.contour.wall_seconds).collect();
        let mean = t.iter().sum::<f64>() / t.len().max(1) as f64;
        let max = t.iter().copied().fold(0.0, f64::max);
        if mean > 0.0 {
            max / mean
        } else {
            1.0
        }
    }
}

/// Merges `o` into `into`: counts summed, `max_stencil_points` and `wall_seconds` the largest.
pub fn merge_contour(into: &mut ContourReport, o: &ContourReport) {
    into.stencils += o.stencils;
    into.stencils_skipped += o.stencils_skipped;
    into.stencil_points += o.stencil_points;
    into.synthetic_points += o.synthetic_points;
    into.max_stencil_points = into.max_stencil_points.max(o.max_stencil_points);
    into.tets += o.tets;
    into.triangles += o.triangles;
    into.samples += o.samples;
    into.projected += o.projected;
    into.dropped.merge(&o.dropped);
    into.newton_iterations += o.newton_iterations;
    if into.points_per_isovalue.len() < o.points_per_isovalue.len() {
        into.points_per_isovalue
            .resize(o.points_per_isovalue.len(), 0);
    }
    for (a, b) in into
        .points_per_isovalue
        .iter_mut()
        .zip(&o.points_per_isovalue)
    {
        *a += b;
    }
    into.triangles_emitted += o.triangles_emitted;
    into.triangles_dropped += o.triangles_dropped;
    into.build_seconds += o.build_seconds;
    into.contour_seconds += o.contour_seconds;
    into.wall_seconds = into.wall_seconds.max(o.wall_seconds);
}

/// Each timing the largest of the two.
pub fn max_timings(into: &mut Timings, o: &Timings) {
    into.octree = into.octree.max(o.octree);
    into.local_rbf = into.local_rbf.max(o.local_rbf);
    into.regularization = into.regularization.max(o.regularization);
    into.preprocess = into.preprocess.max(o.preprocess);
    into.isosurface = into.isosurface.max(o.isosurface);
    into.total = into.total.max(o.total);
}

/// A status code sent with the stats: what happened to the root's writing.
pub type WriteStatus = u64;

/// `s` as `u64` words (floats by their bits), for the all-gather; with `status`.
pub fn encode(s: &RankStats, status: WriteStatus) -> Vec<u64> {
    let f = f64::to_bits;
    let t = &s.timings;
    let c = &s.contour;
    let d = &c.dropped;
    let mut v = vec![
        status,
        s.rank as u64,
        s.stencils.start as u64,
        s.stencils.end as u64,
        s.estimated_cost,
        f(t.octree),
        f(t.local_rbf),
        f(t.regularization),
        f(t.preprocess),
        f(t.isosurface),
        f(t.total),
        f(s.estimate_seconds),
        f(s.gather_seconds),
        f(s.preprocess_cpu_seconds),
        f(s.contour_cpu_seconds),
        f(s.gather_cpu_seconds),
        s.bytes_sent,
        s.bytes_received,
        c.stencils,
        c.stencils_skipped,
        c.stencil_points,
        c.synthetic_points,
        c.max_stencil_points,
        c.tets,
        c.triangles,
        c.samples,
        c.projected,
        d.vanishing_gradient,
        d.diverged,
        d.left_domain,
        d.not_converged,
        c.newton_iterations,
        c.triangles_emitted,
        c.triangles_dropped,
        f(c.build_seconds),
        f(c.contour_seconds),
        f(c.wall_seconds),
        c.points_per_isovalue.len() as u64,
    ];
    v.extend_from_slice(&c.points_per_isovalue);
    v
}

/// The inverse of [`encode`]: the stats and the status, or `None` for a malformed message.
pub fn decode(v: &[u64]) -> Option<(RankStats, WriteStatus)> {
    const FIXED: usize = 38;
    if v.len() < FIXED {
        return None;
    }
    let n = v[FIXED - 1] as usize;
    if v.len() != FIXED + n {
        return None;
    }
    let f = |i: usize| f64::from_bits(v[i]);
    let s = RankStats {
        rank: v[1] as usize,
        stencils: v[2] as usize..v[3] as usize,
        estimated_cost: v[4],
        timings: Timings {
            octree: f(5),
            local_rbf: f(6),
            regularization: f(7),
            preprocess: f(8),
            isosurface: f(9),
            total: f(10),
        },
        estimate_seconds: f(11),
        gather_seconds: f(12),
        preprocess_cpu_seconds: f(13),
        contour_cpu_seconds: f(14),
        gather_cpu_seconds: f(15),
        bytes_sent: v[16],
        bytes_received: v[17],
        contour: ContourReport {
            stencils: v[18],
            stencils_skipped: v[19],
            stencil_points: v[20],
            synthetic_points: v[21],
            max_stencil_points: v[22],
            tets: v[23],
            triangles: v[24],
            samples: v[25],
            projected: v[26],
            dropped: DropCounts {
                vanishing_gradient: v[27],
                diverged: v[28],
                left_domain: v[29],
                not_converged: v[30],
            },
            newton_iterations: v[31],
            triangles_emitted: v[32],
            triangles_dropped: v[33],
            build_seconds: f(34),
            contour_seconds: f(35),
            wall_seconds: f(36),
            points_per_isovalue: v[FIXED..].to_vec(),
        },
    };
    Some((s, v[0]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_survive_the_encoding() {
        let s = RankStats {
            rank: 3,
            stencils: 10..20,
            estimated_cost: 77,
            timings: Timings {
                octree: 0.5,
                local_rbf: 1.25,
                regularization: 0.125,
                preprocess: 1.875,
                isosurface: 3.0,
                total: 5.0,
            },
            estimate_seconds: 0.01,
            gather_seconds: 0.02,
            preprocess_cpu_seconds: 1.5,
            contour_cpu_seconds: 2.5,
            gather_cpu_seconds: 0.125,
            bytes_sent: 1 << 40,
            bytes_received: 9,
            contour: ContourReport {
                stencils: 10,
                stencils_skipped: 4,
                stencil_points: 1000,
                synthetic_points: 30,
                max_stencil_points: 200,
                tets: 5000,
                triangles: 60,
                samples: 700,
                projected: 690,
                dropped: DropCounts {
                    vanishing_gradient: 1,
                    diverged: 2,
                    left_domain: 3,
                    not_converged: 4,
                },
                newton_iterations: 1400,
                points_per_isovalue: vec![600, 90],
                triangles_emitted: 5,
                triangles_dropped: 6,
                build_seconds: 0.3,
                contour_seconds: 0.7,
                wall_seconds: 0.6,
            },
        };
        let v = encode(&s, 2);
        assert_eq!(decode(&v), Some((s, 2)));
        assert_eq!(decode(&v[..v.len() - 1]), None);
        assert_eq!(decode(&[]), None);
    }

    #[test]
    fn merging_sums_counts_and_keeps_the_longest_wall_time() {
        let a = ContourReport {
            stencils: 2,
            projected: 5,
            max_stencil_points: 9,
            points_per_isovalue: vec![5],
            wall_seconds: 1.0,
            build_seconds: 0.5,
            ..ContourReport::default()
        };
        let b = ContourReport {
            stencils: 3,
            projected: 7,
            max_stencil_points: 4,
            points_per_isovalue: vec![7],
            wall_seconds: 2.0,
            build_seconds: 0.25,
            ..ContourReport::default()
        };
        let mut m = ContourReport::default();
        merge_contour(&mut m, &a);
        merge_contour(&mut m, &b);
        assert_eq!((m.stencils, m.projected, m.max_stencil_points), (5, 12, 9));
        assert_eq!(m.points_per_isovalue, vec![12]);
        assert_eq!((m.wall_seconds, m.build_seconds), (2.0, 0.75));
    }
}
