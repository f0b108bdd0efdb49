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
    /// stencil's owned box: the linear sheets the seeds come from.
    pub triangles: u64,
    /// Seed samples taken on those triangles inside the owned boxes.
    pub samples: u64,
    /// Seed samples whose projection failed, by reason (they give no projected seed; the
    /// surface is still found from the others).
    pub dropped: DropCounts,
    /// Newton steps of the seed projections.
    pub newton_iterations: u64,
    /// Per refinement level `r` (`0..=max_refinement`), the projected seed samples where the
    /// surface is thinner than the step `h / 2^r`: `F` one such step along the normal on
    /// both sides lies on the same side of the isovalue (a shell or a gap thinner than the
    /// step, or a fold of radius below it). The lattice's sign changes miss such features
    /// in part. Two field values per sample and level.
    pub thin_samples: Vec<u64>,
    /// Projected seed samples (the samples whose projection converged).
    pub projected_samples: u64,
    /// How many times the lattice step was halved (see
    /// [`ContourParams::max_refinement`](crate::ContourParams::max_refinement)); the
    /// lattice's cells and step below are the refined ones.
    pub refinement: u32,
    /// Field values checked against the linear interpolation (edge midpoints and centroids
    /// of tetrahedra near the isovalue).
    pub nonlinear_checks: u64,
    /// Of those, where `F` lies on the other side of the isovalue (each gives seeds).
    pub nonlinear_seeds: u64,
    /// Distinct seed cells (all isovalues).
    pub seeds: u64,
    /// Lattice cells per axis.
    pub lattice_cells: [usize; 3],
    /// The lattice's largest cell side (unit-cube units).
    pub lattice_step: f64,
    /// Surface cells visited by the tracking (a cell near a block's side may be visited by
    /// both neighbours).
    pub cells_visited: u64,
    /// Surface cells meshed (each by its one owner).
    pub cells_meshed: u64,
    /// Surface cells not meshed because they lie outside the trust region
    /// ([`ContourParams::trust`](crate::ContourParams::trust)).
    pub cells_cut: u64,
    /// Field values computed at lattice nodes (each node once while the blocks share it:
    /// independent of the thread count).
    pub node_evaluations: u64,
    /// Field evaluations of the vertices' edge iterations (each vertex once while shared).
    pub vertex_evaluations: u64,
    /// Points emitted: the mesh's vertices, each once.
    pub projected: u64,
    /// Emitted points per isovalue.
    pub points_per_isovalue: Vec<u64>,
    /// Triangles of the mesh (all isovalues; counted whether or not they were sent).
    pub faces: u64,
    /// Triangles per isovalue.
    pub faces_per_isovalue: Vec<u64>,
    /// Mesh edges on the domain's boundary, where the domain cuts the surface (the mesh's
    /// only edges with one triangle).
    pub boundary_edges: u64,
    /// Vertices whose edge iteration did not meet the tolerance (emitted all the same, so
    /// that the mesh stays closed; 0 unless the gradient vanishes on the surface).
    pub unconverged_vertices: u64,
    /// The most vertices the weld held at once.
    pub peak_weld_vertices: u64,
    /// Time building stencils (filler values and tetrahedrizations), summed over workers.
    pub build_seconds: f64,
    /// Time marching and projecting the seeds, summed over workers.
    pub contour_seconds: f64,
    /// Time tracking and meshing the blocks, summed over workers.
    pub track_seconds: f64,
    /// Wall-clock time of the seeding pass.
    pub seed_seconds: f64,
    /// Wall-clock time of the meshing pass.
    pub mesh_seconds: f64,
    /// Wall-clock time of the whole run.
    pub wall_seconds: f64,
}

/// `a += b` elementwise, `a` grown to `b`'s length.
fn add_counts(a: &mut Vec<u64>, b: &[u64]) {
    if a.len() < b.len() {
        a.resize(b.len(), 0);
    }
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
}

impl ContourReport {
    /// The share of projected seed samples thin at the lattice step the run meshed at.
    pub fn thin_share(&self) -> f64 {
        let thin = self
            .thin_samples
            .get(self.refinement as usize)
            .copied()
            .unwrap_or(0);
        thin as f64 / self.projected_samples.max(1) as f64
    }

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
        self.dropped.merge(&o.dropped);
        self.newton_iterations += o.newton_iterations;
        add_counts(&mut self.thin_samples, &o.thin_samples);
        self.projected_samples += o.projected_samples;
        self.nonlinear_checks += o.nonlinear_checks;
        self.nonlinear_seeds += o.nonlinear_seeds;
        self.build_seconds += o.build_seconds;
        self.contour_seconds += o.contour_seconds;
    }

    pub(crate) fn merge_block(&mut self, o: &crate::track::BlockOutput) {
        self.cells_visited += o.cells_visited;
        self.cells_meshed += o.cells_meshed;
        self.cells_cut += o.cells_cut;
        self.node_evaluations += o.node_evaluations;
        self.vertex_evaluations += o.vertex_evaluations;
        self.faces += o.faces.len() as u64;
        for f in &o.faces {
            let i = f.iso as usize;
            if self.faces_per_isovalue.len() <= i {
                self.faces_per_isovalue.resize(i + 1, 0);
            }
            self.faces_per_isovalue[i] += 1;
        }
        self.track_seconds += o.seconds;
    }

    /// Adds the counts of another part of the same run (a distributed run's ranks), in
    /// part order; the weld's counts are set by the weld, not added.
    pub fn merge_part(&mut self, o: &ContourReport) {
        let weld = (
            std::mem::take(&mut self.points_per_isovalue),
            self.projected,
        );
        self.merge_stencil(o);
        self.points_per_isovalue = weld.0;
        self.projected = weld.1;
        self.seeds += o.seeds;
        self.refinement = self.refinement.max(o.refinement);
        self.cells_visited += o.cells_visited;
        self.cells_meshed += o.cells_meshed;
        self.cells_cut += o.cells_cut;
        self.node_evaluations += o.node_evaluations;
        self.vertex_evaluations += o.vertex_evaluations;
        self.faces += o.faces;
        add_counts(&mut self.faces_per_isovalue, &o.faces_per_isovalue);
        self.track_seconds += o.track_seconds;
    }
}
