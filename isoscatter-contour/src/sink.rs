//! Where the surface goes: the [`Sink`] trait and the in-memory [`Surface`].

use crate::error::SinkError;
use isoscatter_core::{Point3, Vector3};

/// One point of the point-based isosurface, in the caller's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The position on `F = iso` (within the projection tolerance).
    pub position: Point3,
    /// The unit normal: the gradient's direction, toward increasing value.
    pub normal: Vector3,
    /// The splat radius for point-based rendering (see [`crate::sampling`]).
    pub radius: f64,
    /// Which isovalue (index into the list given to the driver).
    pub iso: u32,
}

/// A triangle of the initial approximation with its vertices projected onto the surface,
/// in the caller's coordinates, oriented so that its normal points toward increasing value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// The projected vertices.
    pub vertices: [Point3; 3],
    /// Which isovalue.
    pub iso: u32,
}

/// What the driver knows before the first stencil.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceInfo {
    /// The isovalues, in the order their indices refer to.
    pub isovalues: Vec<f64>,
    /// Number of stencils to come.
    pub stencils: usize,
    /// Whether triangles will be sent.
    pub triangles: bool,
}

/// Receives the surface in a fixed order: [`begin`](Self::begin), then for each stencil in
/// id order its points (and triangles), then [`finish`](Self::finish). The order and the
/// values never depend on the number of threads. A sink that writes to disk keeps memory
/// bounded however large the surface.
pub trait Sink {
    /// Called once before any output.
    ///
    /// # Errors
    /// Whatever the sink cannot do; the driver stops and reports it.
    fn begin(&mut self, info: &SurfaceInfo) -> Result<(), SinkError> {
        let _ = info;
        Ok(())
    }
    /// Receives the next points.
    ///
    /// # Errors
    /// Whatever the sink cannot do; the driver stops and reports it.
    fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError>;
    /// Receives the next triangles (only when they were asked for).
    ///
    /// # Errors
    /// Whatever the sink cannot do; the driver stops and reports it.
    fn triangles(&mut self, triangles: &[Triangle]) -> Result<(), SinkError> {
        let _ = triangles;
        Ok(())
    }
    /// Called once after the last output (not after an error or a cancellation).
    ///
    /// # Errors
    /// Whatever the sink cannot do (flushing a file, say).
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

impl<S: Sink + ?Sized> Sink for &mut S {
    fn begin(&mut self, info: &SurfaceInfo) -> Result<(), SinkError> {
        (**self).begin(info)
    }
    fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError> {
        (**self).points(points)
    }
    fn triangles(&mut self, triangles: &[Triangle]) -> Result<(), SinkError> {
        (**self).triangles(triangles)
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        (**self).finish()
    }
}

/// The in-memory sink: the whole surface.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    /// The isovalues (indexed by [`SurfacePoint::iso`]).
    pub isovalues: Vec<f64>,
    /// The points, in stencil order.
    pub points: Vec<SurfacePoint>,
    /// The triangles with projected vertices (empty unless asked for).
    pub triangles: Vec<Triangle>,
}

impl Surface {
    /// An empty surface.
    pub fn new() -> Self {
        Self::default()
    }
    /// The points of isovalue number `iso`.
    pub fn points_of(&self, iso: u32) -> impl Iterator<Item = &SurfacePoint> + '_ {
        self.points.iter().filter(move |p| p.iso == iso)
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// Whether there is no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

impl Sink for Surface {
    fn begin(&mut self, info: &SurfaceInfo) -> Result<(), SinkError> {
        self.isovalues = info.isovalues.clone();
        self.points.clear();
        self.triangles.clear();
        Ok(())
    }
    fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError> {
        self.points.extend_from_slice(points);
        Ok(())
    }
    fn triangles(&mut self, triangles: &[Triangle]) -> Result<(), SinkError> {
        self.triangles.extend_from_slice(triangles);
        Ok(())
    }
}
