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
    /// The splat radius for point-based rendering: the lattice step, within which of a
    /// vertex every point of the mesh lies.
    pub radius: f64,
    /// Which isovalue (index into the list given to the driver).
    pub iso: u32,
}

impl SurfacePoint {
    /// The exact bits of the point (position, normal, radius, isovalue index), to compare
    /// two runs for identity: the output of a run is a deterministic function of its input,
    /// whatever the threads or ranks.
    ///
    /// ```
    /// use isoscatter_contour::SurfacePoint;
    /// use isoscatter_core::{Point3, Vector3};
    /// let p = SurfacePoint { position: Point3::new(0.5, 0.0, -0.0), normal: Vector3::x(),
    ///     radius: 0.1, iso: 2 };
    /// let b = p.to_bits();
    /// assert_eq!(b[0], 0.5f64.to_bits());
    /// assert_ne!(b[2], 0.0f64.to_bits()); // -0.0 is not +0.0
    /// assert_eq!(b[7], 2);
    /// ```
    pub fn to_bits(&self) -> [u64; 8] {
        let (p, n) = (&self.position, &self.normal);
        let b = [p.x, p.y, p.z, n.x, n.y, n.z, self.radius].map(f64::to_bits);
        [
            b[0],
            b[1],
            b[2],
            b[3],
            b[4],
            b[5],
            b[6],
            u64::from(self.iso),
        ]
    }
}

/// A triangle of the welded mesh of one isovalue: three indices into the points of that
/// isovalue, counted in the order the sink received them (the first point of isovalue `iso`
/// is index 0). Counterclockwise seen from the side of increasing value, so that its normal
/// `(v1 − v0) × (v2 − v0)` points toward increasing value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Face {
    /// The vertices: indices into this isovalue's points.
    pub vertices: [u32; 3],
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
    /// Whether faces will be sent.
    pub mesh: bool,
}

/// Receives the surface in a fixed order: [`begin`](Self::begin), then for each block in id
/// order its new points and then (when a mesh was asked for) its faces, whose indices refer
/// only to points already received, then [`finish`](Self::finish). The order and the values
/// never depend on the number of threads. A sink that writes to disk keeps memory bounded
/// however large the surface.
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
    /// Receives the next faces (only when a mesh was asked for).
    ///
    /// # Errors
    /// Whatever the sink cannot do; the driver stops and reports it.
    fn faces(&mut self, faces: &[Face]) -> Result<(), SinkError> {
        let _ = faces;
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
    fn faces(&mut self, faces: &[Face]) -> Result<(), SinkError> {
        (**self).faces(faces)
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
    /// The points (the mesh's vertices), in block order, all isovalues.
    pub points: Vec<SurfacePoint>,
    /// The faces (empty unless a mesh was asked for); their indices count the points of
    /// their own isovalue ([`Surface::mesh`] resolves them).
    pub faces: Vec<Face>,
}

/// One isovalue's indexed mesh, resolved from a [`Surface`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The vertices.
    pub vertices: Vec<SurfacePoint>,
    /// The triangles, indices into `vertices`.
    pub faces: Vec<[u32; 3]>,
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
    /// The bits of every point in order ([`SurfacePoint::to_bits`], 8 words a point): two
    /// surfaces are the same output exactly when these are equal (and, with a mesh, their
    /// faces).
    pub fn to_bits(&self) -> Vec<u64> {
        self.points.iter().flat_map(SurfacePoint::to_bits).collect()
    }
    /// The indexed mesh of isovalue number `iso`.
    pub fn mesh(&self, iso: u32) -> Mesh {
        Mesh {
            vertices: self.points_of(iso).copied().collect(),
            faces: self
                .faces
                .iter()
                .filter(|f| f.iso == iso)
                .map(|f| f.vertices)
                .collect(),
        }
    }
}

impl Sink for Surface {
    fn begin(&mut self, info: &SurfaceInfo) -> Result<(), SinkError> {
        self.isovalues = info.isovalues.clone();
        self.points.clear();
        self.faces.clear();
        Ok(())
    }
    fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError> {
        self.points.extend_from_slice(points);
        Ok(())
    }
    fn faces(&mut self, faces: &[Face]) -> Result<(), SinkError> {
        self.faces.extend_from_slice(faces);
        Ok(())
    }
}
