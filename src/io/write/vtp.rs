//! [`VtpWriter`]: a point-based surface or a triangle mesh as VTK XML PolyData (`.vtp`),
//! binary, streamed.
//!
//! The file ParaView and VTK read directly: points with `Normals`, `radius` and `value` point
//! data, and either one vertex cell per point (a point cloud: ParaView draws no points without
//! cells; use the Point Gaussian representation with the `radius` array as the scale) or the
//! mesh's triangles as polygons. The arrays are appended raw (`encoding="raw"`, `UInt64`
//! headers, little-endian), `Float32` or `Float64` as [`Precision`] says, indices `Int64`.
//!
//! Each array is streamed into its own temporary file beside the output's temporary file as
//! the points and faces come; [`finish`](VtpWriter::finish) writes the markup (whose offsets
//! depend on the counts) and copies the arrays after it, so no array is held in memory.

use std::io::{self, BufWriter, Write};
use std::path::Path;

use super::spool::Spool;
use super::{AtomicFile, Precision, Vertex};

/// What a VTP file holds besides its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtpCells {
    /// One vertex cell per point (a point-based surface).
    Vertices,
    /// Triangles ([`VtpWriter::push_face`]) as polygons (a mesh).
    Triangles,
}

/// Writes points (and triangles) to a binary VTK XML PolyData file: see the module docs.
///
/// # Examples
/// ```
/// use isoscatter::io::{Precision, VtpCells, VtpWriter, Vertex};
/// let path = std::env::temp_dir().join("isoscatter-doc-writer.vtp");
/// let mut w = VtpWriter::create(&path, &["isovalue 0.5".into()], Precision::Float, VtpCells::Vertices)?;
/// w.push_vertex(&Vertex { position: [1.0, 2.0, 3.0], normal: [0.0, 0.0, 1.0], radius: 0.1, value: 0.5 })?;
/// assert_eq!(w.finish()?, (1, 0));
/// let text = std::fs::read(&path)?;
/// assert!(text.starts_with(b"<?xml"));
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), std::io::Error>(())
/// ```
#[derive(Debug)]
pub struct VtpWriter {
    file: AtomicFile,
    comments: Vec<String>,
    precision: Precision,
    cells: VtpCells,
    points: Spool,
    normals: Spool,
    radius: Spool,
    value: Spool,
    connectivity: Spool,
    buf: [Vec<u8>; 4],
    vertices: u64,
    triangles: u64,
}

const BUFFER: usize = 1 << 16;

impl VtpWriter {
    /// Creates the (temporary) files for `path`; `comments` go into an XML comment.
    ///
    /// # Errors
    /// When the files cannot be created.
    pub fn create(
        path: &Path,
        comments: &[String],
        precision: Precision,
        cells: VtpCells,
    ) -> io::Result<Self> {
        let file = AtomicFile::create(path)?;
        let t = file.tmp_path().to_path_buf();
        Ok(Self {
            points: Spool::beside(&t, "points")?,
            normals: Spool::beside(&t, "normals")?,
            radius: Spool::beside(&t, "radius")?,
            value: Spool::beside(&t, "value")?,
            connectivity: Spool::beside(&t, "connectivity")?,
            file,
            comments: comments.to_vec(),
            precision,
            cells,
            buf: Default::default(),
            vertices: 0,
            triangles: 0,
        })
    }

    /// Appends one point (its index is the number of points before it).
    ///
    /// # Errors
    /// When writing fails.
    pub fn push_vertex(&mut self, p: &Vertex) -> io::Result<()> {
        let pr = self.precision;
        for v in p.position {
            pr.put(&mut self.buf[0], v);
        }
        for v in p.normal {
            pr.put(&mut self.buf[1], v);
        }
        pr.put(&mut self.buf[2], p.radius);
        pr.put(&mut self.buf[3], p.value);
        self.vertices += 1;
        if self.buf[0].len() >= BUFFER {
            self.flush_points()?;
        }
        Ok(())
    }

    fn flush_points(&mut self) -> io::Result<()> {
        let [a, b, c, d] = &mut self.buf;
        self.points.write_all(a)?;
        self.normals.write_all(b)?;
        self.radius.write_all(c)?;
        self.value.write_all(d)?;
        for b in &mut self.buf {
            b.clear();
        }
        Ok(())
    }

    /// Appends one triangle (vertex indices, counterclockwise seen from its normal's side).
    ///
    /// # Errors
    /// When writing fails, or the writer was created for [`VtpCells::Vertices`].
    pub fn push_face(&mut self, f: [u32; 3]) -> io::Result<()> {
        if self.cells != VtpCells::Triangles {
            return Err(io::Error::other("a face pushed to a VTP point writer"));
        }
        let mut b = [0u8; 24];
        for (k, i) in f.iter().enumerate() {
            b[8 * k..8 * k + 8].copy_from_slice(&i64::from(*i).to_le_bytes());
        }
        self.connectivity.write_all(&b)?;
        self.triangles += 1;
        Ok(())
    }

    /// Number of points so far.
    pub fn count(&self) -> u64 {
        self.vertices
    }

    /// Writes the markup and the arrays, and renames the file onto its destination. Returns
    /// the numbers of points and triangles.
    ///
    /// # Errors
    /// When writing fails.
    pub fn finish(mut self) -> io::Result<(u64, u64)> {
        self.flush_points()?;
        let n = self.vertices;
        let ty = match self.precision {
            Precision::Float => "Float32",
            Precision::Double => "Float64",
        };
        // the appended blocks, in order: (name, components, type, bytes)
        let cells = match self.cells {
            VtpCells::Vertices => n,
            VtpCells::Triangles => self.triangles,
        };
        let conn_bytes = match self.cells {
            VtpCells::Vertices => 8 * n,
            VtpCells::Triangles => self.connectivity.len(),
        };
        let blocks: [(&str, usize, &str, u64); 6] = [
            ("Points", 3, ty, self.points.len()),
            ("Normals", 3, ty, self.normals.len()),
            ("radius", 1, ty, self.radius.len()),
            ("value", 1, ty, self.value.len()),
            ("connectivity", 1, "Int64", conn_bytes),
            ("offsets", 1, "Int64", 8 * cells),
        ];
        let mut offsets = [0u64; 6];
        let mut at = 0u64;
        for (k, b) in blocks.iter().enumerate() {
            offsets[k] = at;
            at += 8 + b.3;
        }
        let array = |k: usize| {
            let (name, comps, ty, _) = blocks[k];
            format!(
                "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" \
                 format=\"appended\" offset=\"{}\"/>\n",
                offsets[k]
            )
        };
        let (nverts, npolys, cell_tag) = match self.cells {
            VtpCells::Vertices => (n, 0, "Verts"),
            VtpCells::Triangles => (0, self.triangles, "Polys"),
        };
        let mut x = String::from("<?xml version=\"1.0\"?>\n");
        x.push_str(&format!(
            "<!-- written by isoscatter {}",
            env!("CARGO_PKG_VERSION")
        ));
        for c in &self.comments {
            x.push_str("; ");
            // `--` may not appear inside an XML comment
            x.push_str(&c.replace(['\n', '\r'], " ").replace("--", "- -"));
        }
        x.push_str(" -->\n");
        x.push_str(
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">\n  <PolyData>\n",
        );
        x.push_str(&format!(
            "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{nverts}\" NumberOfLines=\"0\" \
             NumberOfStrips=\"0\" NumberOfPolys=\"{npolys}\">\n"
        ));
        x.push_str("      <PointData Normals=\"Normals\" Scalars=\"value\">\n");
        for k in 1..4 {
            x.push_str(&array(k));
        }
        x.push_str("      </PointData>\n      <Points>\n");
        x.push_str(&array(0));
        x.push_str(&format!("      </Points>\n      <{cell_tag}>\n"));
        x.push_str(&array(4));
        x.push_str(&array(5));
        x.push_str(&format!(
            "      </{cell_tag}>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _"
        ));
        let mut w = BufWriter::with_capacity(1 << 20, self.file.file());
        w.write_all(x.as_bytes())?;
        let spools = [
            &mut self.points,
            &mut self.normals,
            &mut self.radius,
            &mut self.value,
        ];
        for (k, s) in spools.into_iter().enumerate() {
            w.write_all(&blocks[k].3.to_le_bytes())?;
            s.copy_into(&mut w)?;
        }
        w.write_all(&conn_bytes.to_le_bytes())?;
        match self.cells {
            VtpCells::Vertices => {
                for i in 0..n {
                    w.write_all(&(i as i64).to_le_bytes())?;
                }
            }
            VtpCells::Triangles => {
                self.connectivity.copy_into(&mut w)?;
            }
        }
        w.write_all(&(8 * cells).to_le_bytes())?;
        let per = if self.cells == VtpCells::Vertices {
            1
        } else {
            3
        };
        for i in 1..=cells {
            w.write_all(&((i * per) as i64).to_le_bytes())?;
        }
        w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
        w.flush()?;
        drop(w);
        self.file.commit()?;
        Ok((self.vertices, self.triangles))
    }
}
