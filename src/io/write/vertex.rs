//! [`Vertex`]: one point of a written surface, in the caller's coordinates.

/// One point of a point-based surface, in the caller's coordinates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertex {
    /// Position.
    pub position: [f64; 3],
    /// Unit normal (toward increasing value).
    pub normal: [f64; 3],
    /// Splat radius (same units as the position).
    pub radius: f64,
    /// The isovalue the point lies on.
    pub value: f64,
}
