//! Geometry types shared by every crate: points, vectors and axis-aligned boxes, in any
//! dimension `D` (3 in space, 2 in the plane).

/// A point in 3D, `f64` coordinates (nalgebra).
pub type Point3 = nalgebra::Point3<f64>;
/// A vector in 3D, `f64` coordinates (nalgebra).
pub type Vector3 = nalgebra::Vector3<f64>;
/// A point in the plane, `f64` coordinates (nalgebra).
pub type Point2 = nalgebra::Point2<f64>;
/// A vector in the plane, `f64` coordinates (nalgebra).
pub type Vector2 = nalgebra::Vector2<f64>;
/// A point in `D` dimensions, `f64` coordinates (nalgebra).
pub type Point<const D: usize> = nalgebra::Point<f64, D>;
/// A vector in `D` dimensions, `f64` coordinates (nalgebra).
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;

/// The dimension `D` as a type. What really differs between the plane and space is a trait
/// that the crates above implement for `Dim<2>` and `Dim<3>` (the mesh crate's
/// `Meshing`: the simplex, the local Delaunay mesher, the lattice template), so that one
/// generic type such as `Stencils<'_, F, D>` serves both.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Dim<const D: usize>;

/// An axis-aligned box in `D` dimensions (a rectangle in the plane), closed:
/// `min <= p <= max` on every axis. `Aabb` alone is the 3D box; [`Aabb2`](crate::plane::Aabb2) the plane's.
///
/// ```
/// use isoscatter_core::plane::{Aabb2, Point2};
/// let b = Aabb2::from_points(&[Point2::new(1.0, 0.0), Point2::new(0.0, 2.0)]).unwrap();
/// assert_eq!(b.max, Point2::new(1.0, 2.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb<const D: usize = 3> {
    /// The corner with the smallest coordinates.
    pub min: Point<D>,
    /// The corner with the largest coordinates.
    pub max: Point<D>,
}

/// The plane's axis-aligned rectangle.
pub type Aabb2 = Aabb<2>;

impl<const D: usize> Aabb<D> {
    /// The box with the given corners (`min <= max` on every axis is the caller's duty).
    pub fn new(min: Point<D>, max: Point<D>) -> Self {
        Self { min, max }
    }

    /// The smallest box holding every point of `points`, or `None` when it is empty.
    ///
    /// # Runtime
    /// `O(n)`.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point<D>>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut b = Self::new(first, first);
        for p in it {
            b.grow(p);
        }
        Some(b)
    }

    /// Extends the box to hold `p`.
    pub fn grow(&mut self, p: &Point<D>) {
        for a in 0..D {
            self.min[a] = self.min[a].min(p[a]);
            self.max[a] = self.max[a].max(p[a]);
        }
    }

    /// The side lengths.
    pub fn extent(&self) -> Vector<D> {
        self.max - self.min
    }

    /// The centre of the box.
    pub fn center(&self) -> Point<D> {
        nalgebra::center(&self.min, &self.max)
    }

    /// The length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.extent().norm()
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Point<D>) -> bool {
        (0..D).all(|a| self.min[a] <= p[a] && p[a] <= self.max[a])
    }

    /// The squared distance from `p` to the box (0 inside).
    pub fn distance_squared(&self, p: &Point<D>) -> f64 {
        let mut d2 = 0.0;
        for a in 0..D {
            let d = (self.min[a] - p[a]).max(0.0).max(p[a] - self.max[a]);
            d2 += d * d;
        }
        d2
    }
}
