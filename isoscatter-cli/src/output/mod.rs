//! Writing results: files written under a temporary name and renamed when complete, and the
//! streaming PLY writers of surface points and triangle soups, and the pipeline's sink.

mod atomic;
mod mesh;
mod ply;
mod sink;

pub use atomic::{
    install_signal_cleanup, remove_temporaries, resolve_links, AtomicFile, Destination,
};
pub use mesh::PlyMeshWriter;
pub use ply::{PlyPointWriter, Precision, SurfacePoint, PLY_PROPERTIES};
pub use sink::PlySink;
