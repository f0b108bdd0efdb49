//! [`PlyPointWriter`]: a streaming writer of point-based surfaces as binary little-endian PLY.
//!
//! Points are written as they come; the header's vertex count is a fixed-width, zero-padded
//! field (`element vertex 000000001234`, which every PLY reader parses as a number) patched
//! when the writer finishes, so a surface larger than memory can be written in one pass. The
//! file is written under a temporary name and renamed when complete ([`AtomicFile`]).

use std::io::{self, Seek, SeekFrom, Write};
use std::path::Path;

use super::{AtomicFile, Precision, Vertex};

/// The vertex properties written, in order, each a little-endian `float` (or `double`,
/// [`Precision`]).
pub const PLY_PROPERTIES: [&str; 8] = ["x", "y", "z", "nx", "ny", "nz", "radius", "value"];

/// Digits of the patched vertex count (up to 10^12 - 1 points).
const COUNT_WIDTH: usize = 12;
/// Bytes buffered before a write to the file.
const BUFFER: usize = 1 << 20;

/// Writes [`Vertex`]s to a binary little-endian PLY file as they come.
///
/// # Examples
/// ```
/// use isoscatter::io::{PlyPointWriter, Vertex};
/// let path = std::env::temp_dir().join("isoscatter-doc-writer.ply");
/// let mut w = PlyPointWriter::create(&path, &["isovalue 0.5".to_string()])?;
/// w.push(&Vertex { position: [1.0, 2.0, 3.0], normal: [0.0, 0.0, 1.0], radius: 0.1, value: 0.5 })?;
/// assert_eq!(w.finish()?, 1);
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug)]
pub struct PlyPointWriter {
    file: AtomicFile,
    buf: Vec<u8>,
    count: u64,
    count_offset: u64,
    precision: Precision,
}

impl PlyPointWriter {
    /// Creates the (temporary) file for `path` and writes the header; `comments` become
    /// `comment` lines. Properties are `float`s.
    ///
    /// # Errors
    /// When the file cannot be created or written.
    pub fn create(path: &Path, comments: &[String]) -> io::Result<Self> {
        Self::create_with(path, comments, Precision::Float)
    }

    /// As [`create`](Self::create), with properties of type `precision`.
    ///
    /// # Errors
    /// When the file cannot be created or written.
    pub fn create_with(path: &Path, comments: &[String], precision: Precision) -> io::Result<Self> {
        let mut file = AtomicFile::create(path)?;
        let mut h = header_start(comments);
        h.push_str("element vertex ");
        let count_offset = h.len() as u64;
        h.push_str(&"0".repeat(COUNT_WIDTH));
        h.push('\n');
        for p in PLY_PROPERTIES {
            h.push_str("property ");
            h.push_str(precision.name());
            h.push(' ');
            h.push_str(p);
            h.push('\n');
        }
        h.push_str("end_header\n");
        file.file().write_all(h.as_bytes())?;
        Ok(Self {
            file,
            buf: Vec::with_capacity(BUFFER + 64),
            count: 0,
            count_offset,
            precision,
        })
    }

    /// Appends one point.
    ///
    /// # Errors
    /// When writing fails.
    pub fn push(&mut self, p: &Vertex) -> io::Result<()> {
        let vals = [
            p.position[0],
            p.position[1],
            p.position[2],
            p.normal[0],
            p.normal[1],
            p.normal[2],
            p.radius,
            p.value,
        ];
        for v in vals {
            self.precision.put(&mut self.buf, v);
        }
        self.count += 1;
        if self.buf.len() >= BUFFER {
            self.flush_buffer()?;
        }
        Ok(())
    }

    /// Number of points written so far.
    pub fn count(&self) -> u64 {
        self.count
    }

    fn flush_buffer(&mut self) -> io::Result<()> {
        self.file.file().write_all(&self.buf)?;
        self.buf.clear();
        Ok(())
    }

    /// Writes the remaining points, patches the vertex count, and renames the file onto its
    /// destination. Returns the number of points.
    ///
    /// # Errors
    /// When writing or renaming fails, or more than 10^12 - 1 points were pushed.
    pub fn finish(mut self) -> io::Result<u64> {
        self.flush_buffer()?;
        let digits = format!("{:0width$}", self.count, width = COUNT_WIDTH);
        if digits.len() > COUNT_WIDTH {
            return Err(io::Error::other("too many points for one PLY file"));
        }
        let f = self.file.file();
        f.seek(SeekFrom::Start(self.count_offset))?;
        f.write_all(digits.as_bytes())?;
        f.seek(SeekFrom::End(0))?;
        let n = self.count;
        self.file.commit()?;
        Ok(n)
    }
}

/// The start of a binary little-endian PLY header: the format line, our version and the
/// caller's `comments` (one line each: a newline inside a comment would break the header).
pub(crate) fn header_start(comments: &[String]) -> String {
    let mut h = String::from("ply\nformat binary_little_endian 1.0\n");
    h.push_str(&format!(
        "comment written by isoscatter {}\n",
        env!("CARGO_PKG_VERSION")
    ));
    for c in comments {
        h.push_str("comment ");
        h.push_str(&c.replace(['\n', '\r'], " "));
        h.push('\n');
    }
    h
}
