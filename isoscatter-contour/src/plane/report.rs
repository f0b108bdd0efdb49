//! [`IsolineReport`]: what the 2D contouring did, counted.

use crate::report::DropCounts;

/// The counts and timings of one 2D contouring run. Counts do not depend on the number of
/// threads; timings do (the `*_seconds` sums are CPU time summed over the workers).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct IsolineReport {
    /// Stencils processed.
    pub stencils: u64,
    /// Of those, stencils skipped without a triangulation (no isovalue within their values).
    pub stencils_skipped: u64,
    /// Points of all triangulated stencils (data and synthetic, once per stencil).
    pub stencil_points: u64,
    /// Synthetic points (fillers and owned-box corners) of all stencils.
    pub synthetic_points: u64,
    /// The most points one stencil held.
    pub max_stencil_points: u64,
    /// Triangles of all local triangulations.
    pub triangles: u64,
    /// Marching-triangles segments (all isovalues) of the triangles that touch their
    /// stencil's owned box.
    pub segments: u64,
    /// Samples taken on the segments inside the owned boxes.
    pub samples: u64,
    /// Samples projected onto the isoline and emitted.
    pub projected: u64,
    /// Samples dropped by the projection, by reason.
    pub dropped: DropCounts,
    /// Newton steps taken by the emitted points.
    pub newton_iterations: u64,
    /// Emitted points per isovalue.
    pub points_per_isovalue: Vec<u64>,
    /// Pieces: the parts of the stencils' segment chains inside their owned boxes.
    pub pieces: u64,
    /// Piece ends joined to the next stencil's piece.
    pub joins: u64,
    /// Piece ends left unjoined where the isoline leaves one owned box for another (no
    /// matching end within the join distance; the polyline is split there).
    pub unmatched_ends: u64,
    /// Polylines output.
    pub polylines: u64,
    /// Of those, closed.
    pub closed_polylines: u64,
    /// Time building stencils (filler values and triangulations), summed over workers.
    pub build_seconds: f64,
    /// Time marching, sampling and projecting, summed over workers.
    pub contour_seconds: f64,
    /// Time joining the pieces into polylines.
    pub join_seconds: f64,
    /// Wall-clock time of the whole run.
    pub wall_seconds: f64,
}

impl IsolineReport {
    pub(crate) fn merge_stencil(&mut self, o: &IsolineReport) {
        self.stencils += o.stencils;
        self.stencils_skipped += o.stencils_skipped;
        self.stencil_points += o.stencil_points;
        self.synthetic_points += o.synthetic_points;
        self.max_stencil_points = self.max_stencil_points.max(o.max_stencil_points);
        self.triangles += o.triangles;
        self.segments += o.segments;
        self.samples += o.samples;
        self.projected += o.projected;
        self.dropped.merge(&o.dropped);
        self.newton_iterations += o.newton_iterations;
        if self.points_per_isovalue.len() < o.points_per_isovalue.len() {
            self.points_per_isovalue
                .resize(o.points_per_isovalue.len(), 0);
        }
        for (a, b) in self
            .points_per_isovalue
            .iter_mut()
            .zip(&o.points_per_isovalue)
        {
            *a += b;
        }
        self.pieces += o.pieces;
        self.build_seconds += o.build_seconds;
        self.contour_seconds += o.contour_seconds;
    }
}
