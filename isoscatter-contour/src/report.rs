//! [`ContourReport`]: what the contouring did, counted (every dropped sample with its reason).

use crate::projection::DropReason;

/// Samples dropped by the projection, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct DropCounts {
    /// The gradient vanished (or the field was not finite).
    pub vanishing_gradient: u64,
    /// The iterate moved farther than `max_travel`.
    pub diverged: u64,
    /// The iterate left the covered box.
    pub left_domain: u64,
    /// No convergence within the iteration limit.
    pub not_converged: u64,
}

impl DropCounts {
    /// Counts one drop.
    pub fn add(&mut self, r: DropReason) {
        match r {
            DropReason::VanishingGradient => self.vanishing_gradient += 1,
            DropReason::Diverged => self.diverged += 1,
            DropReason::LeftDomain => self.left_domain += 1,
            DropReason::NotConverged => self.not_converged += 1,
        }
    }
    /// All drops.
    pub fn total(&self) -> u64 {
        self.vanishing_gradient + self.diverged + self.left_domain + self.not_converged
    }
    /// Adds another tally.
    pub fn merge(&mut self, o: &DropCounts) {
        self.vanishing_gradient += o.vanishing_gradient;
        self.diverged += o.diverged;
        self.left_domain += o.left_domain;
        self.not_converged += o.not_converged;
    }
}

/// The counts and timings of one contouring run. Counts do not depend on the number of
/// threads; timings do (the `*_seconds` sums are CPU time summed over the workers).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ContourReport {
    /// Stencils processed.
    pub stencils: u64,
    /// Of those, stencils skipped without a tetrahedrization: no isovalue lies within their
    /// values (none `>= iso` or none `< iso`), so no isosurface crosses them.
    pub stencils_skipped: u64,
    /// Points of all tetrahedrized stencils (data and synthetic, counted once per stencil).
    pub stencil_points: u64,
    /// Synthetic points (filler and owned-box corners) of all stencils.
    pub synthetic_points: u64,
    /// The most points one stencil held.
    pub max_stencil_points: u64,
    /// Tetrahedra of all local tetrahedrizations.
    pub tets: u64,
    /// Marching-tetrahedra triangles (all isovalues) of the tetrahedra that touch their
    /// stencil's owned box (the others cannot hold an owned sample and are skipped).
    pub triangles: u64,
    /// Samples taken on the triangles inside the owned boxes.
    pub samples: u64,
    /// Samples projected onto the surface and emitted.
    pub projected: u64,
    /// Samples dropped by the projection, by reason.
    pub dropped: DropCounts,
    /// Newton steps taken by the emitted points.
    pub newton_iterations: u64,
    /// Emitted points per isovalue.
    pub points_per_isovalue: Vec<u64>,
    /// Triangles emitted with projected vertices (when asked for).
    pub triangles_emitted: u64,
    /// Triangles not emitted because a vertex could not be projected.
    pub triangles_dropped: u64,
    /// Time building stencils (filler values and tetrahedrizations), summed over workers.
    pub build_seconds: f64,
    /// Time marching, sampling and projecting, summed over workers.
    pub contour_seconds: f64,
    /// Wall-clock time of the whole run.
    pub wall_seconds: f64,
}

impl ContourReport {
    /// The mean number of points per tetrahedrized stencil.
    pub fn mean_stencil_points(&self) -> f64 {
        let built = self.stencils - self.stencils_skipped;
        if built == 0 {
            0.0
        } else {
            self.stencil_points as f64 / built as f64
        }
    }

    pub(crate) fn merge_stencil(&mut self, o: &ContourReport) {
        self.stencils += o.stencils;
        self.stencils_skipped += o.stencils_skipped;
        self.stencil_points += o.stencil_points;
        self.synthetic_points += o.synthetic_points;
        self.max_stencil_points = self.max_stencil_points.max(o.max_stencil_points);
        self.tets += o.tets;
        self.triangles += o.triangles;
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
        self.triangles_emitted += o.triangles_emitted;
        self.triangles_dropped += o.triangles_dropped;
        self.build_seconds += o.build_seconds;
        self.contour_seconds += o.contour_seconds;
    }
}
