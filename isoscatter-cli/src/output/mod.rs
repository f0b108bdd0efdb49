//! Writing results: files written under a temporary name and renamed when complete, and the
//! streaming PLY writer of surface points.

mod atomic;
mod ply;

pub use atomic::AtomicFile;
pub use ply::{PlyPointWriter, SurfacePoint, PLY_PROPERTIES};
