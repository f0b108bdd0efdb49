//! Plane geometry: points, vectors and axis-aligned rectangles.

/// A point in the plane, `f64` coordinates (nalgebra).
pub type Point2 = nalgebra::Point2<f64>;
/// A vector in the plane, `f64` coordinates (nalgebra).
pub type Vector2 = nalgebra::Vector2<f64>;

/// An axis-aligned rectangle, closed: `min <= p <= max` on both axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb2 {
    /// The corner with the smallest coordinates.
    pub min: Point2,
    /// The corner with the largest coordinates.
    pub max: Point2,
}

impl Aabb2 {
    /// The rectangle with the given corners (`min <= max` on both axes is the caller's duty).
    pub fn new(min: Point2, max: Point2) -> Self {
        Self { min, max }
    }

    /// The smallest rectangle holding every point of `points`, or `None` when it is empty.
    ///
    /// ```
    /// use isoscatter_core::plane::{Aabb2, Point2};
    /// let b = Aabb2::from_points(&[Point2::new(1.0, 0.0), Point2::new(0.0, 2.0)]).unwrap();
    /// assert_eq!(b.max, Point2::new(1.0, 2.0));
    /// ```
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point2>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut b = Self::new(first, first);
        for p in it {
            b.grow(p);
        }
        Some(b)
    }

    /// Extends the rectangle to hold `p`.
    pub fn grow(&mut self, p: &Point2) {
        for a in 0..2 {
            self.min[a] = self.min[a].min(p[a]);
            self.max[a] = self.max[a].max(p[a]);
        }
    }

    /// The side lengths.
    pub fn extent(&self) -> Vector2 {
        self.max - self.min
    }

    /// The centre.
    pub fn center(&self) -> Point2 {
        nalgebra::center(&self.min, &self.max)
    }

    /// The length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.extent().norm()
    }

    /// Whether `p` lies in the closed rectangle.
    pub fn contains(&self, p: &Point2) -> bool {
        (0..2).all(|a| self.min[a] <= p[a] && p[a] <= self.max[a])
    }

    /// The squared distance from `p` to the rectangle (0 inside).
    pub fn distance_squared(&self, p: &Point2) -> f64 {
        let mut d2 = 0.0;
        for a in 0..2 {
            let d = (self.min[a] - p[a]).max(0.0).max(p[a] - self.max[a]);
            d2 += d * d;
        }
        d2
    }
}
