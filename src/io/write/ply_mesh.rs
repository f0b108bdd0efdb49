//! [`PlyMeshWriter`]: an indexed triangle mesh as a binary little-endian PLY, streamed.
//!
//! Vertices (with normal, splat radius and value, as the point files) are written to the
//! file as they come; faces are written to a second temporary file beside it and appended
//! when the mesh is complete (a PLY file holds all vertices before all faces), so neither is
//! held in memory. Both counts in the header are fixed-width fields patched at the end.

use std::io::{self, Seek, SeekFrom, Write};
use std::path::Path;

use super::ply_points::{header_start, PLY_PROPERTIES};
use super::spool::Spool;
use super::{AtomicFile, Precision, Vertex};

const COUNT_WIDTH: usize = 12;
const BUFFER: usize = 1 << 20;

/// Writes an indexed triangle mesh to a binary PLY with `vertex` and `face` elements.
///
/// # Examples
/// ```
/// use isoscatter::io::{PlyMeshWriter, Vertex};
/// let path = std::env::temp_dir().join("isoscatter-doc-mesh.ply");
/// let mut w = PlyMeshWriter::create(&path, &[])?;
/// for x in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
///     w.push_vertex(&Vertex { position: x, normal: [0.0, 0.0, 1.0], radius: 0.1, value: 0.5 })?;
/// }
/// w.push_face([0, 1, 2])?;
/// assert_eq!(w.finish()?, (3, 1));
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug)]
pub struct PlyMeshWriter {
    file: AtomicFile,
    faces: Spool,
    buf: Vec<u8>,
    face_buf: Vec<u8>,
    vertices: u64,
    triangles: u64,
    vertex_count_at: u64,
    face_count_at: u64,
    precision: Precision,
}

impl PlyMeshWriter {
    /// Creates the (temporary) files for `path` and writes the header (`float` properties).
    ///
    /// # Errors
    /// When the files cannot be created or written.
    pub fn create(path: &Path, comments: &[String]) -> io::Result<Self> {
        Self::create_with(path, comments, Precision::Float)
    }

    /// As [`create`](Self::create), with properties of type `precision`.
    ///
    /// # Errors
    /// When the files cannot be created or written.
    pub fn create_with(path: &Path, comments: &[String], precision: Precision) -> io::Result<Self> {
        let mut file = AtomicFile::create(path)?;
        let faces = Spool::beside(file.tmp_path(), "faces")?;
        let mut h = header_start(comments);
        h.push_str("element vertex ");
        let vertex_count_at = h.len() as u64;
        h.push_str(&"0".repeat(COUNT_WIDTH));
        h.push('\n');
        for c in PLY_PROPERTIES {
            h.push_str(&format!("property {} {c}\n", precision.name()));
        }
        h.push_str("element face ");
        let face_count_at = h.len() as u64;
        h.push_str(&"0".repeat(COUNT_WIDTH));
        h.push_str("\nproperty list uchar int vertex_indices\nend_header\n");
        file.file().write_all(h.as_bytes())?;
        Ok(Self {
            file,
            faces,
            buf: Vec::with_capacity(BUFFER + 64),
            face_buf: Vec::with_capacity(BUFFER + 16),
            vertices: 0,
            triangles: 0,
            vertex_count_at,
            face_count_at,
            precision,
        })
    }

    /// Appends one vertex (its index is the number of vertices before it).
    ///
    /// # Errors
    /// When writing fails.
    pub fn push_vertex(&mut self, p: &Vertex) -> io::Result<()> {
        for v in p
            .position
            .iter()
            .chain(&p.normal)
            .chain([&p.radius, &p.value])
        {
            self.precision.put(&mut self.buf, *v);
        }
        self.vertices += 1;
        if self.buf.len() >= BUFFER {
            self.file.file().write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }

    /// Appends one triangle (vertex indices, counterclockwise seen from its normal's side).
    ///
    /// # Errors
    /// When writing fails, or an index does not fit a PLY `int`.
    pub fn push_face(&mut self, f: [u32; 3]) -> io::Result<()> {
        self.face_buf.push(3);
        for i in f {
            let i = i32::try_from(i)
                .map_err(|_| io::Error::other("a vertex index does not fit a PLY int"))?;
            self.face_buf.extend_from_slice(&i.to_le_bytes());
        }
        self.triangles += 1;
        if self.face_buf.len() >= BUFFER {
            self.faces.write_all(&self.face_buf)?;
            self.face_buf.clear();
        }
        Ok(())
    }

    /// Number of triangles so far.
    pub fn count(&self) -> u64 {
        self.triangles
    }

    /// Appends the faces, patches the counts and renames the file onto its destination.
    /// Returns the numbers of vertices and triangles.
    ///
    /// # Errors
    /// When writing fails.
    pub fn finish(mut self) -> io::Result<(u64, u64)> {
        let f = self.file.file();
        f.write_all(&self.buf)?;
        self.faces.write_all(&self.face_buf)?;
        let f = self.file.file();
        self.faces.copy_into(f)?;
        f.seek(SeekFrom::Start(self.vertex_count_at))?;
        f.write_all(format!("{:0w$}", self.vertices, w = COUNT_WIDTH).as_bytes())?;
        f.seek(SeekFrom::Start(self.face_count_at))?;
        f.write_all(format!("{:0w$}", self.triangles, w = COUNT_WIDTH).as_bytes())?;
        f.seek(SeekFrom::End(0))?;
        self.file.commit()?;
        Ok((self.vertices, self.triangles))
    }
}
