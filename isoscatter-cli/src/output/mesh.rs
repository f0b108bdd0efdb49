//! [`PlyMeshWriter`]: the projected triangle soup as a binary little-endian PLY, streamed.
//!
//! Vertices are written as triangles come (three per triangle, not shared: a soup); the faces
//! `(3i, 3i + 1, 3i + 2)` follow from the count alone and are appended at the end, and both
//! counts in the header are fixed-width fields patched then.

use std::io::{self, Seek, SeekFrom, Write};
use std::path::Path;

use super::{AtomicFile, Precision};

const COUNT_WIDTH: usize = 12;
const BUFFER: usize = 1 << 20;

/// Writes triangles (three vertices each) to a binary PLY with `vertex` and `face` elements.
#[derive(Debug)]
pub struct PlyMeshWriter {
    file: AtomicFile,
    buf: Vec<u8>,
    triangles: u64,
    vertex_count_at: u64,
    face_count_at: u64,
    precision: Precision,
}

impl PlyMeshWriter {
    /// Creates the (temporary) file for `path` and writes the header (`float` coordinates).
    ///
    /// # Errors
    /// When the file cannot be created or written.
    pub fn create(path: &Path, comments: &[String]) -> io::Result<Self> {
        Self::create_with(path, comments, Precision::Float)
    }

    /// As [`create`](Self::create), with coordinates of type `precision`.
    ///
    /// # Errors
    /// When the file cannot be created or written.
    pub fn create_with(path: &Path, comments: &[String], precision: Precision) -> io::Result<Self> {
        let mut file = AtomicFile::create(path)?;
        let mut h = super::ply::header_start(comments);
        h.push_str("element vertex ");
        let vertex_count_at = h.len() as u64;
        h.push_str(&"0".repeat(COUNT_WIDTH));
        h.push('\n');
        for c in ["x", "y", "z"] {
            h.push_str(&format!("property {} {c}\n", precision.name()));
        }
        h.push_str("element face ");
        let face_count_at = h.len() as u64;
        h.push_str(&"0".repeat(COUNT_WIDTH));
        h.push_str("\nproperty list uchar int vertex_indices\nend_header\n");
        file.file().write_all(h.as_bytes())?;
        Ok(Self {
            file,
            buf: Vec::with_capacity(BUFFER + 64),
            triangles: 0,
            vertex_count_at,
            face_count_at,
            precision,
        })
    }

    /// Appends one triangle.
    ///
    /// # Errors
    /// When writing fails.
    pub fn push(&mut self, t: &[[f64; 3]; 3]) -> io::Result<()> {
        for v in t {
            for c in v {
                self.precision.put(&mut self.buf, *c);
            }
        }
        self.triangles += 1;
        if self.buf.len() >= BUFFER {
            self.file.file().write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    /// Number of triangles so far.
    pub fn count(&self) -> u64 {
        self.triangles
    }

    /// Writes the faces, patches the counts and renames the file onto its destination.
    /// Returns the number of triangles.
    ///
    /// # Errors
    /// When writing fails, or the vertex indices would not fit a PLY `int`.
    pub fn finish(mut self) -> io::Result<u64> {
        let n = self.triangles;
        if 3 * n > i32::MAX as u64 {
            return Err(io::Error::other("too many triangles for one PLY file"));
        }
        for i in 0..n as i32 {
            self.buf.push(3);
            for k in 0..3 {
                self.buf.extend_from_slice(&(3 * i + k).to_le_bytes());
            }
            if self.buf.len() >= BUFFER {
                self.file.file().write_all(&self.buf)?;
                self.buf.clear();
            }
        }
        let f = self.file.file();
        f.write_all(&self.buf)?;
        f.seek(SeekFrom::Start(self.vertex_count_at))?;
        f.write_all(format!("{:0w$}", 3 * n, w = COUNT_WIDTH).as_bytes())?;
        f.seek(SeekFrom::Start(self.face_count_at))?;
        f.write_all(format!("{:0w$}", n, w = COUNT_WIDTH).as_bytes())?;
        f.seek(SeekFrom::End(0))?;
        self.file.commit()?;
        Ok(n)
    }
}
