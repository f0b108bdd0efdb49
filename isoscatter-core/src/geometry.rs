//! Geometry types shared by every crate: points, vectors and axis-aligned boxes.

/// A point in 3D, `f64` coordinates (nalgebra).
pub type Point3 = nalgebra::Point3<f64>;
/// A vector in 3D, `f64` coordinates (nalgebra).
pub type Vector3 = nalgebra::Vector3<f64>;

/// An axis-aligned box, closed: `min <= p <= max` on every axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Point3,
    /// The corner with the largest coordinates.
    pub max: Point3,
}

impl Aabb {
    /// The box with the given corners (`min <= max` on every axis is the caller's duty).
    pub fn new(min: Point3, max: Point3) -> Self {
        Self { min, max }
    }

    /// The smallest box holding every point of `points`, or `None` when it is empty.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Point3>) -> Option<Self> {
        let mut it = points.into_iter();
        let first = *it.next()?;
        let mut b = Self::new(first, first);
        for p in it {
            b.grow(p);
        }
        Some(b)
    }

    /// Extends the box to hold `p`.
    pub fn grow(&mut self, p: &Point3) {
        for a in 0..3 {
            self.min[a] = self.min[a].min(p[a]);
            self.max[a] = self.max[a].max(p[a]);
        }
    }

    /// The side lengths.
    pub fn extent(&self) -> Vector3 {
        self.max - self.min
    }

    /// The centre of the box.
    pub fn center(&self) -> Point3 {
        nalgebra::center(&self.min, &self.max)
    }

    /// The length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.extent().norm()
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: &Point3) -> bool {
        (0..3).all(|a| self.min[a] <= p[a] && p[a] <= self.max[a])
    }

    /// The squared distance from `p` to the box (0 inside).
    pub fn distance_squared(&self, p: &Point3) -> f64 {
        let mut d2 = 0.0;
        for a in 0..3 {
            let d = (self.min[a] - p[a]).max(0.0).max(p[a] - self.max[a]);
            d2 += d * d;
        }
        d2
    }
}
