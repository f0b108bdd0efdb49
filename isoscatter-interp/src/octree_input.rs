//! The octree a field is built on: lent by the caller, or given to the build.
//!
//! A build reads the octree's nodes only while it places the interpolation nodes, and its
//! points until it has made the field's point table. Given the octree, it frees the nodes
//! and Morton codes after the placement and the points once the table is made, before the
//! local fits: the build's peak then holds one copy of the points instead of two, and no
//! octree (about 46 bytes a data point less; docs/PERFORMANCE.md).

use isoscatter_core::Octree;

/// An octree for [`MpuField`](crate::MpuField)'s constructors: `&tree` lends it (the
/// caller keeps it), `tree` gives it (the build frees it as soon as it can). The field is the
/// same, bit for bit.
#[derive(Debug)]
pub enum OctreeInput<'a> {
    /// Lent: the caller keeps the octree.
    Borrowed(&'a Octree),
    /// Given: the build frees it piece by piece.
    Owned(Octree),
}

impl OctreeInput<'_> {
    /// The octree.
    pub fn tree(&self) -> &Octree {
        match self {
            OctreeInput::Borrowed(t) => t,
            OctreeInput::Owned(t) => t,
        }
    }
}

impl<'a> From<&'a Octree> for OctreeInput<'a> {
    fn from(tree: &'a Octree) -> Self {
        OctreeInput::Borrowed(tree)
    }
}

impl From<Octree> for OctreeInput<'_> {
    fn from(tree: Octree) -> Self {
        OctreeInput::Owned(tree)
    }
}
