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
    /// The stencil ids whose blocks it meshed (it seeds from a few more around them: see
    /// [`isoscatter_contour::mesh_range`]).
    pub stencils: Range<usize>,
    /// Their estimated cost (see [`partition`](super::partition)).
    pub estimated_cost: u64,
    /// The local RBFs of its part of the interpolant: those it owns and its halo (all ranks'
    /// together over [`Report::local_rbfs`] is what the halo costs).
    pub local_rbfs: u64,
    /// Its own timings (wall-clock seconds): the replicated preprocessing (`octree`,
    /// `local_rbf`, `regularization`), its share of the contouring and the gather
    /// (`isosurface`), and `total`.
    pub timings: Timings,
    /// Seconds of the partition (the point costs from the grid, the ranges, the slabs).
    pub estimate_seconds: f64,
    /// Seconds of the gather: sending its output (ranks > 0), or receiving and writing
    /// everyone's (rank 0).
    pub gather_seconds: f64,
    /// CPU seconds of this process (all threads) in the replicated preprocessing (NaN where
    /// the platform does not say: see [`cpu`](super::cpu)).
    pub preprocess_cpu_seconds: f64,
    /// CPU seconds of this process in the cost estimate and the contouring of its range (on
    /// rank 0 with the welding of its own blocks).
    pub contour_cpu_seconds: f64,
    /// CPU seconds of this process in the gather (rank 0: receiving, decoding, welding,
    /// writing).
    pub gather_cpu_seconds: f64,
    /// Bytes this rank sent to other ranks (its output, the estimates, the report).
    pub bytes_sent: u64,
    /// Bytes this rank received from other ranks.
    pub bytes_received: u64,
    /// Its own contouring counts: its range's stencils, its seeding (`seeds` counts the
    /// distinct seed cells it tracked from: the whole run's, after the seeds' exchange),
    /// its blocks' cells, evaluations and faces; CPU seconds in
    /// `build_seconds`, `contour_seconds` and `track_seconds`, its own wall-clock seconds in
    /// `seed_seconds`, `mesh_seconds` and `wall_seconds` (on rank 0 with the welding of its
    /// own blocks). The weld's counts (`projected`, `points_per_isovalue`,
    /// `unconverged_vertices`, `boundary_edges`) are what its blocks added to the welded
    /// mesh on rank 0; `peak_weld_vertices` is the weld's, on rank 0 (0 elsewhere).
    pub contour: ContourReport,
}

/// The report of a distributed run, the same on every rank.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct DistributedReport {
    /// The run's report as [`extract_into`](crate::extract_into) gives it for one process:
    /// the counts of the preprocessing (identical on every rank), the contouring's counts
    /// summed over the ranks ([`ContourReport::merge_part`]), the weld's counts (points,
    /// unconverged vertices, boundary edges, the weld's peak) from the one weld on rank 0,
    /// and each timing the largest over the ranks (the critical path;
    /// `contour.build_seconds`, `contour.contour_seconds` and `contour.track_seconds` are
    /// CPU seconds summed over all ranks' workers; `contour.seeds`, which every rank counts
    /// whole after the seeds' exchange, is taken once). The counts equal a one-process
    /// run's (tested).
    pub report: Report,
    /// Each rank's share, in rank order.
    pub ranks: Vec<RankStats>,
    /// Whether the ranks built their parts of the interpolant twice: a seed of the first
    /// attempt ([`FirstMargin::Tracking`](super::FirstMargin::Tracking)) asked for a value beyond its
    /// rank's region, and the run started again with the safe margin (the surface is the
    /// same; the report's messages say so too).
    pub restarted: bool,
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

/// What the weld on rank 0 counted for the blocks of one rank (or of all): the points they
/// added to the welded mesh per isovalue, of those the vertices that did not meet the
/// tolerance, and the mesh's edges on the domain's boundary.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WeldShare {
    /// Points added, per isovalue.
    pub points_per_isovalue: Vec<u64>,
    /// Of those, vertices whose edge iteration did not meet the tolerance.
    pub unconverged_vertices: u64,
    /// Boundary edges of their faces.
    pub boundary_edges: u64,
}

impl WeldShare {
    /// The weld's counts of `report` (as [`isoscatter_contour::finish_report`] sets them).
    pub fn of(report: &ContourReport) -> Self {
        Self {
            points_per_isovalue: report.points_per_isovalue.clone(),
            unconverged_vertices: report.unconverged_vertices,
            boundary_edges: report.boundary_edges,
        }
    }

    /// Sets the weld's counts of `report` to these.
    pub fn apply(&self, report: &mut ContourReport) {
        report.points_per_isovalue = self.points_per_isovalue.clone();
        report.projected = self.points_per_isovalue.iter().sum();
        report.unconverged_vertices = self.unconverged_vertices;
        report.boundary_edges = self.boundary_edges;
    }

    /// `self − earlier`, item by item (the weld's counters only grow).
    pub fn since(&self, earlier: &WeldShare) -> WeldShare {
        WeldShare {
            points_per_isovalue: self
                .points_per_isovalue
                .iter()
                .enumerate()
                .map(|(i, &n)| n - earlier.points_per_isovalue.get(i).copied().unwrap_or(0))
                .collect(),
            unconverged_vertices: self.unconverged_vertices - earlier.unconverged_vertices,
            boundary_edges: self.boundary_edges - earlier.boundary_edges,
        }
    }
}

/// The weld's counts, sent by rank 0 with its stats: the whole run's (from
/// [`isoscatter_contour::finish_report`]), the most vertices the weld held, and each rank's
/// share.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WeldCounts {
    /// The whole mesh's.
    pub total: WeldShare,
    /// `peak_weld_vertices`.
    pub peak: u64,
    /// Per rank, in rank order.
    pub ranks: Vec<WeldShare>,
}

/// The run's contouring counts from the ranks' own (in rank order) and the weld's: counts
/// summed ([`ContourReport::merge_part`]), the weld's counts those of the one weld, the lattice
/// that of every rank, and the wall-clock times the largest over the ranks.
pub fn merge_contour(ranks: &[RankStats], weld: &WeldCounts) -> ContourReport {
    let mut c = ContourReport::default();
    if let Some(r0) = ranks.first() {
        c.lattice_cells = r0.contour.lattice_cells;
        c.lattice_step = r0.contour.lattice_step;
    }
    weld.total.apply(&mut c);
    for s in ranks {
        let o = &s.contour;
        c.merge_part(o);
        c.seed_seconds = c.seed_seconds.max(o.seed_seconds);
        c.mesh_seconds = c.mesh_seconds.max(o.mesh_seconds);
        c.wall_seconds = c.wall_seconds.max(o.wall_seconds);
    }
    weld.total.apply(&mut c);
    c.peak_weld_vertices = weld.peak;
    // every rank tracked from the whole run's seeds (exchanged), and counted them all
    c.seeds = ranks.iter().map(|s| s.contour.seeds).max().unwrap_or(0);
    c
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

/// Appends `u64` words.
struct Words(Vec<u64>);

impl Words {
    fn u(&mut self, v: u64) -> &mut Self {
        self.0.push(v);
        self
    }
    fn f(&mut self, v: f64) -> &mut Self {
        self.u(v.to_bits())
    }
    fn list(&mut self, v: &[u64]) -> &mut Self {
        self.u(v.len() as u64);
        self.0.extend_from_slice(v);
        self
    }
    fn share(&mut self, s: &WeldShare) -> &mut Self {
        self.u(s.unconverged_vertices)
            .u(s.boundary_edges)
            .list(&s.points_per_isovalue)
    }
}

/// Reads `u64` words; `None` past the end.
struct Read<'a>(&'a [u64]);

impl Read<'_> {
    fn u(&mut self) -> Option<u64> {
        let (&v, rest) = self.0.split_first()?;
        self.0 = rest;
        Some(v)
    }
    fn z(&mut self) -> Option<usize> {
        usize::try_from(self.u()?).ok()
    }
    fn f(&mut self) -> Option<f64> {
        self.u().map(f64::from_bits)
    }
    fn list(&mut self) -> Option<Vec<u64>> {
        let n = self.z()?;
        if n > self.0.len() {
            return None;
        }
        let (v, rest) = self.0.split_at(n);
        self.0 = rest;
        Some(v.to_vec())
    }
    fn share(&mut self) -> Option<WeldShare> {
        Some(WeldShare {
            unconverged_vertices: self.u()?,
            boundary_edges: self.u()?,
            points_per_isovalue: self.list()?,
        })
    }
}

/// `s` as `u64` words (floats by their bits), for the all-gather; with `status` and, from
/// rank 0, the weld's counts.
pub fn encode(s: &RankStats, status: WriteStatus, weld: Option<&WeldCounts>) -> Vec<u64> {
    let t = &s.timings;
    let c = &s.contour;
    let d = &c.dropped;
    let mut w = Words(Vec::with_capacity(80));
    w.u(status)
        .u(s.rank as u64)
        .u(s.stencils.start as u64)
        .u(s.stencils.end as u64)
        .u(s.estimated_cost)
        .u(s.local_rbfs);
    w.f(t.octree)
        .f(t.local_rbf)
        .f(t.regularization)
        .f(t.preprocess)
        .f(t.isosurface)
        .f(t.total);
    w.f(s.estimate_seconds)
        .f(s.gather_seconds)
        .f(s.preprocess_cpu_seconds)
        .f(s.contour_cpu_seconds)
        .f(s.gather_cpu_seconds)
        .u(s.bytes_sent)
        .u(s.bytes_received);
    w.u(c.stencils)
        .u(c.stencils_skipped)
        .u(c.stencil_points)
        .u(c.synthetic_points)
        .u(c.max_stencil_points)
        .u(c.tets)
        .u(c.triangles)
        .u(c.samples);
    w.u(d.vanishing_gradient)
        .u(d.diverged)
        .u(d.left_domain)
        .u(d.not_converged);
    w.u(c.newton_iterations)
        .u(c.nonlinear_checks)
        .u(c.nonlinear_seeds)
        .u(c.seeds);
    for &n in &c.lattice_cells {
        w.u(n as u64);
    }
    w.f(c.lattice_step)
        .u(c.cells_visited)
        .u(c.cells_meshed)
        .u(c.cells_cut)
        .list(&c.thin_samples)
        .u(c.projected_samples)
        .u(c.refinement as u64)
        .u(c.node_evaluations)
        .u(c.vertex_evaluations)
        .u(c.projected)
        .list(&c.points_per_isovalue)
        .u(c.faces)
        .list(&c.faces_per_isovalue)
        .u(c.boundary_edges)
        .u(c.unconverged_vertices)
        .u(c.peak_weld_vertices);
    w.f(c.build_seconds)
        .f(c.contour_seconds)
        .f(c.track_seconds)
        .f(c.seed_seconds)
        .f(c.mesh_seconds)
        .f(c.wall_seconds);
    match weld {
        None => {
            w.u(0);
        }
        Some(k) => {
            w.u(1).share(&k.total).u(k.peak).u(k.ranks.len() as u64);
            for r in &k.ranks {
                w.share(r);
            }
        }
    }
    w.0
}

/// The inverse of [`encode`]: the stats, the status and the weld's counts if sent, or `None`
/// for a malformed message.
pub fn decode(v: &[u64]) -> Option<(RankStats, WriteStatus, Option<WeldCounts>)> {
    let mut r = Read(v);
    let status = r.u()?;
    let rank = r.z()?;
    let stencils = r.z()?..r.z()?;
    let estimated_cost = r.u()?;
    let local_rbfs = r.u()?;
    let timings = Timings {
        octree: r.f()?,
        local_rbf: r.f()?,
        regularization: r.f()?,
        preprocess: r.f()?,
        isosurface: r.f()?,
        total: r.f()?,
    };
    let mut s = RankStats {
        rank,
        stencils,
        estimated_cost,
        local_rbfs,
        timings,
        estimate_seconds: r.f()?,
        gather_seconds: r.f()?,
        preprocess_cpu_seconds: r.f()?,
        contour_cpu_seconds: r.f()?,
        gather_cpu_seconds: r.f()?,
        bytes_sent: r.u()?,
        bytes_received: r.u()?,
        contour: ContourReport::default(),
    };
    s.contour = ContourReport {
        stencils: r.u()?,
        stencils_skipped: r.u()?,
        stencil_points: r.u()?,
        synthetic_points: r.u()?,
        max_stencil_points: r.u()?,
        tets: r.u()?,
        triangles: r.u()?,
        samples: r.u()?,
        dropped: DropCounts {
            vanishing_gradient: r.u()?,
            diverged: r.u()?,
            left_domain: r.u()?,
            not_converged: r.u()?,
        },
        newton_iterations: r.u()?,
        nonlinear_checks: r.u()?,
        nonlinear_seeds: r.u()?,
        seeds: r.u()?,
        lattice_cells: [r.z()?, r.z()?, r.z()?],
        lattice_step: r.f()?,
        cells_visited: r.u()?,
        cells_meshed: r.u()?,
        cells_cut: r.u()?,
        thin_samples: r.list()?,
        projected_samples: r.u()?,
        refinement: u32::try_from(r.u()?).ok()?,
        node_evaluations: r.u()?,
        vertex_evaluations: r.u()?,
        projected: r.u()?,
        points_per_isovalue: r.list()?,
        faces: r.u()?,
        faces_per_isovalue: r.list()?,
        boundary_edges: r.u()?,
        unconverged_vertices: r.u()?,
        peak_weld_vertices: r.u()?,
        build_seconds: r.f()?,
        contour_seconds: r.f()?,
        track_seconds: r.f()?,
        seed_seconds: r.f()?,
        mesh_seconds: r.f()?,
        wall_seconds: r.f()?,
    };
    let weld = match r.u()? {
        0 => None,
        1 => {
            let total = r.share()?;
            let peak = r.u()?;
            let n = r.z()?;
            let ranks = (0..n.min(v.len()))
                .map(|_| r.share())
                .collect::<Option<Vec<_>>>()?;
            if ranks.len() != n {
                return None;
            }
            Some(WeldCounts { total, peak, ranks })
        }
        _ => return None,
    };
    r.0.is_empty().then_some((s, status, weld))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stats() -> RankStats {
        RankStats {
            rank: 3,
            stencils: 10..20,
            estimated_cost: 77,
            local_rbfs: 55,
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
            preprocess_cpu_seconds: f64::NAN,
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
                dropped: DropCounts {
                    vanishing_gradient: 1,
                    diverged: 2,
                    left_domain: 3,
                    not_converged: 4,
                },
                newton_iterations: 1400,
                nonlinear_checks: 11,
                nonlinear_seeds: 12,
                seeds: 13,
                lattice_cells: [14, 15, 16],
                lattice_step: 0.0625,
                cells_visited: 17,
                cells_meshed: 18,
                cells_cut: 25,
                thin_samples: vec![26, 3, 0],
                projected_samples: 27,
                refinement: 1,
                node_evaluations: 19,
                vertex_evaluations: 20,
                projected: 690,
                points_per_isovalue: vec![600, 90],
                faces: 21,
                faces_per_isovalue: vec![21],
                boundary_edges: 22,
                unconverged_vertices: 23,
                peak_weld_vertices: 24,
                build_seconds: 0.3,
                contour_seconds: 0.7,
                track_seconds: 0.8,
                seed_seconds: 0.9,
                mesh_seconds: 1.1,
                wall_seconds: 0.6,
            },
        }
    }

    /// Bit for bit (the CPU seconds may be NaN): compare the encodings.
    #[test]
    fn stats_survive_the_encoding() {
        let s = stats();
        let weld = WeldCounts {
            total: WeldShare {
                points_per_isovalue: vec![5, 6],
                unconverged_vertices: 1,
                boundary_edges: 2,
            },
            peak: 40,
            ranks: vec![WeldShare::default(), WeldShare::of(&s.contour)],
        };
        for w in [None, Some(&weld)] {
            let v = encode(&s, 2, w);
            let (d, st, k) = decode(&v).expect("decodes");
            assert_eq!(encode(&d, st, k.as_ref()), v);
            assert_eq!((st, k.as_ref()), (2, w));
            assert_eq!(d.contour, s.contour);
            assert_eq!(decode(&v[..v.len() - 1]), None);
            assert_eq!(decode(&[v.clone(), vec![0]].concat()), None);
        }
        assert_eq!(decode(&[]), None);
    }

    #[test]
    fn merging_sums_counts_keeps_the_longest_wall_time_and_the_welds_counts() {
        let part = |stencils, faces: Vec<u64>, max, wall, build| RankStats {
            contour: ContourReport {
                stencils,
                faces: faces.iter().sum(),
                faces_per_isovalue: faces,
                max_stencil_points: max,
                wall_seconds: wall,
                build_seconds: build,
                lattice_cells: [4, 5, 6],
                // a rank's own share of the weld: not summed again
                projected: 3,
                points_per_isovalue: vec![3],
                ..ContourReport::default()
            },
            ..RankStats::default()
        };
        let a = part(2, vec![4], 9, 1.0, 0.5);
        let b = part(3, vec![1, 2], 4, 2.0, 0.25);
        let weld = WeldCounts {
            total: WeldShare {
                points_per_isovalue: vec![5, 7],
                unconverged_vertices: 1,
                boundary_edges: 8,
            },
            peak: 6,
            ranks: Vec::new(),
        };
        let m = merge_contour(&[a, b], &weld);
        assert_eq!((m.stencils, m.max_stencil_points), (5, 9));
        assert_eq!((m.faces, m.faces_per_isovalue.clone()), (7, vec![5, 2]));
        assert_eq!(
            (m.projected, m.points_per_isovalue.clone()),
            (12, vec![5, 7])
        );
        assert_eq!(
            (
                m.unconverged_vertices,
                m.boundary_edges,
                m.peak_weld_vertices
            ),
            (1, 8, 6)
        );
        assert_eq!(m.lattice_cells, [4, 5, 6]);
        assert_eq!((m.wall_seconds, m.build_seconds), (2.0, 0.75));
    }

    #[test]
    fn shares_are_differences() {
        let a = WeldShare {
            points_per_isovalue: vec![5, 7],
            unconverged_vertices: 1,
            boundary_edges: 8,
        };
        let b = WeldShare {
            points_per_isovalue: vec![2],
            unconverged_vertices: 1,
            boundary_edges: 3,
        };
        let d = a.since(&b);
        assert_eq!(d.points_per_isovalue, vec![3, 7]);
        assert_eq!((d.unconverged_vertices, d.boundary_edges), (0, 5));
    }
}
