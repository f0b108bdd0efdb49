//! The isolines: points with normals, and the polylines through them.

use isoscatter_core::plane::{Point2, Vector2};

/// One point of an isoline, in the caller's coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IsoPoint {
    /// The position on `F = iso` (within the projection tolerance).
    pub position: Point2,
    /// The unit normal: the gradient's direction, toward increasing value.
    pub normal: Vector2,
    /// Which isovalue (index into [`Isolines::isovalues`]).
    pub iso: u32,
}

/// A polyline through the points of one isovalue, oriented with the higher values on its
/// left.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Polyline {
    /// Which isovalue.
    pub iso: u32,
    /// The points in order, as indices into [`Isolines::points`].
    pub points: Vec<u32>,
    /// Whether the last point joins the first (a closed isoline).
    pub closed: bool,
}

/// The isolines of a run: every projected point (in stencil order) and the polylines through
/// them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Isolines {
    /// The isovalues, in the order their indices refer to.
    pub isovalues: Vec<f64>,
    /// The points, in stencil order; within a stencil, in the order of its polyline pieces.
    pub points: Vec<IsoPoint>,
    /// The polylines; every point is in exactly one of them.
    pub polylines: Vec<Polyline>,
}

impl Isolines {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// Whether there is no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
    /// The points of isovalue number `iso`.
    pub fn points_of(&self, iso: u32) -> impl Iterator<Item = &IsoPoint> + '_ {
        self.points.iter().filter(move |p| p.iso == iso)
    }
    /// The positions of a polyline, in order.
    pub fn positions<'a>(&'a self, line: &'a Polyline) -> impl Iterator<Item = Point2> + 'a {
        line.points
            .iter()
            .map(move |&i| self.points[i as usize].position)
    }
}
