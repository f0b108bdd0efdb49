//! Writing results: files written under a temporary name and renamed when complete
//! ([`AtomicFile`], with the cleanup of temporary files on SIGINT and SIGTERM), streaming
//! writers of point-based surfaces and meshes as PLY and VTP, and the pipeline's file sink.

mod atomic;
mod format;
mod ply_mesh;
mod ply_points;
mod precision;
mod sink;
mod spool;
mod vertex;
mod vtp;

pub use atomic::{
    install_signal_cleanup, remove_temporaries, resolve_links, AtomicFile, Destination,
};
pub use format::{OutputFormat, UnknownExtension, OUTPUT_EXTENSIONS};
pub use ply_mesh::PlyMeshWriter;
pub use ply_points::{PlyPointWriter, PLY_PROPERTIES};
pub use precision::Precision;
pub use sink::FileSink;
pub use vertex::Vertex;
pub use vtp::{VtpCells, VtpWriter};
