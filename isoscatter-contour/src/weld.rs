//! The weld: blocks' outputs, in block order, into one indexed mesh per isovalue.
//!
//! A vertex is identified by its lattice edge (and isovalue). The first block that uses an
//! edge emits its point; later blocks refer to it by the index it got. Each isovalue's points
//! are numbered from 0 in the order they are emitted, which is the order the [`Sink`]
//! receives them: a face only refers to points already sent.
//!
//! # Memory
//! Blocks come in order of their lowest cell's `z` (the plans' ids run `x` fastest, then `y`,
//! then `z`). A cell's edges start at its corners, whose `z` is at least the cell's, so once
//! the blocks reach cell layer `z0`, no later block can use an edge starting below `z0`:
//! [`Welder::forget_below`] drops them. The weld then holds the vertices of about one layer
//! of blocks (a slab of stencils), not the surface.

use crate::error::SinkError;
use crate::lattice;
use crate::sink::{Face, Sink, SurfacePoint};
use crate::track::BlockOutput;
use rustc_hash::FxHashMap;

/// The weld's state (see the module docs).
#[derive(Debug, Default)]
pub struct Welder {
    index: Vec<FxHashMap<u64, u32>>,
    next: Vec<u32>,
    local: Vec<u32>,
    points: Vec<SurfacePoint>,
    faces: Vec<Face>,
    mesh: bool,
    /// The layer below which everything is already forgotten.
    forgotten: u32,
    /// Vertices that did not meet the tolerance (emitted all the same: the mesh needs them).
    pub unconverged: u64,
    /// Mesh edges on the domain's boundary (each counted once: it has one face).
    pub boundary_edges: u64,
    /// The most vertices held at once.
    pub peak_held: usize,
}

/// The weld ran out of indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooManyVertices;

impl Welder {
    /// A weld for `isovalues` isovalues; `mesh`: whether faces go to the sink.
    pub fn new(isovalues: usize, mesh: bool) -> Self {
        Self {
            index: (0..isovalues).map(|_| FxHashMap::default()).collect(),
            next: vec![0; isovalues],
            mesh,
            ..Self::default()
        }
    }

    /// Points emitted per isovalue.
    pub fn counts(&self) -> &[u32] {
        &self.next
    }

    /// Drops every vertex whose edge starts below cell layer `z0`.
    /// Cheap when called again with the same layer: only a new, higher layer scans the index.
    pub fn forget_below(&mut self, z0: u32) {
        if z0 <= self.forgotten {
            return;
        }
        self.forgotten = z0;
        for m in &mut self.index {
            m.retain(|&e, _| lattice::unedge(e).0[2] >= z0);
        }
    }

    /// Welds `out` and sends its new points, then its faces, to `sink`.
    ///
    /// # Errors
    /// The sink's error, or a message when an isovalue's points outgrow `u32` indices.
    pub fn push<S: Sink + ?Sized>(
        &mut self,
        out: &BlockOutput,
        sink: &mut S,
    ) -> Result<(), SinkError> {
        self.local.clear();
        self.points.clear();
        self.faces.clear();
        for v in &out.vertices {
            let ii = v.point.iso as usize;
            let next = &mut self.next[ii];
            let id = *self.index[ii].entry(v.edge).or_insert_with(|| {
                let id = *next;
                *next = next.wrapping_add(1);
                self.points.push(v.point);
                self.unconverged += !v.converged as u64;
                id
            });
            if self.next[ii] == u32::MAX {
                return Err("more than 4,294,967,294 vertices in one isovalue's mesh".into());
            }
            self.local.push(id);
        }
        for f in &out.faces {
            self.boundary_edges += f.boundary_edges as u64;
            if self.mesh {
                self.faces.push(Face {
                    vertices: f.vertices.map(|i| self.local[i as usize]),
                    iso: f.iso,
                });
            }
        }
        let held: usize = self.index.iter().map(|m| m.len()).sum();
        self.peak_held = self.peak_held.max(held);
        if !self.points.is_empty() {
            sink.points(&self.points)?;
        }
        if self.mesh && !self.faces.is_empty() {
            sink.faces(&self.faces)?;
        }
        Ok(())
    }
}
