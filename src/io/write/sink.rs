//! [`FileSink`]: the pipeline's [`Sink`] that streams each isovalue's points (and, if asked,
//! its welded mesh: the same points as vertices, and the faces) into its own files as the
//! blocks are processed, PLY or VTP by each path's extension ([`OutputFormat`]).

use std::path::{Path, PathBuf};

use isoscatter_contour::{Face, Sink, SinkError, SurfaceInfo, SurfacePoint as Emitted};

use super::{OutputFormat, PlyMeshWriter, PlyPointWriter, Precision, Vertex, VtpCells, VtpWriter};

/// A writer of one output file.
#[derive(Debug)]
enum Writer {
    PlyPoints(PlyPointWriter),
    PlyMesh(PlyMeshWriter),
    Vtp(Box<VtpWriter>),
}

impl Writer {
    fn create(
        path: &Path,
        comments: &[String],
        precision: Precision,
        mesh: bool,
    ) -> Result<Self, SinkError> {
        let format = OutputFormat::for_path(path)?;
        let w = match (format, mesh) {
            (OutputFormat::Vtp, m) => {
                let cells = if m {
                    VtpCells::Triangles
                } else {
                    VtpCells::Vertices
                };
                VtpWriter::create(path, comments, precision, cells)
                    .map(|w| Writer::Vtp(Box::new(w)))
            }
            (_, false) => {
                PlyPointWriter::create_with(path, comments, precision).map(Writer::PlyPoints)
            }
            (_, true) => PlyMeshWriter::create_with(path, comments, precision).map(Writer::PlyMesh),
        };
        w.map_err(|e| io_err(e, path))
    }

    fn vertex(&mut self, v: &Vertex) -> std::io::Result<()> {
        match self {
            Writer::PlyPoints(w) => w.push(v),
            Writer::PlyMesh(w) => w.push_vertex(v),
            Writer::Vtp(w) => w.push_vertex(v),
        }
    }

    fn face(&mut self, f: [u32; 3]) -> std::io::Result<()> {
        match self {
            Writer::PlyPoints(_) => Ok(()),
            Writer::PlyMesh(w) => w.push_face(f),
            Writer::Vtp(w) => w.push_face(f),
        }
    }

    /// Finishes the file: (points, triangles).
    fn finish(self) -> std::io::Result<(u64, u64)> {
        match self {
            Writer::PlyPoints(w) => w.finish().map(|n| (n, 0)),
            Writer::PlyMesh(w) => w.finish(),
            Writer::Vtp(w) => w.finish(),
        }
    }
}

/// Streams a multi-isovalue surface into files, one per isovalue (and one mesh per isovalue
/// when asked for), PLY or VTP by extension.
///
/// # Examples
/// ```
/// use isoscatter::{core::datasets, io::FileSink, Options, Params, Point3, ScatteredData};
/// let dir = std::env::temp_dir().join(format!("isoscatter-doc-sink-{}", std::process::id()));
/// std::fs::create_dir_all(&dir)?;
/// let pts = datasets::uniform_cube(2000, 5);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let mut sink = FileSink::new(vec![dir.join("s.vtp")], Some(vec![dir.join("m.ply")]), vec![]);
/// let mut opts = Options::default();
/// opts.mesh = true;
/// isoscatter::extract_into(&data, &[0.3], &Params::default(), &mut sink, opts)?;
/// assert!(sink.counts()[0] > 100 && sink.triangle_counts()[0] > 100);
/// # std::fs::remove_dir_all(&dir)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct FileSink {
    points: Vec<PathBuf>,
    meshes: Option<Vec<PathBuf>>,
    comments: Vec<String>,
    isovalues: Vec<f64>,
    writers: Vec<Option<Writer>>,
    mesh_writers: Vec<Option<Writer>>,
    counts: Vec<u64>,
    triangle_counts: Vec<u64>,
    precision: Precision,
}

impl FileSink {
    /// A sink writing the points of isovalue `i` to `points[i]` and, when `meshes` is given,
    /// its mesh (vertices and faces) to `meshes[i]`; `comments` go into every header (with
    /// the isovalue). The files are created by [`Sink::begin`], which fails for an extension
    /// the writers do not make ([`OutputFormat::for_path`]).
    pub fn new(points: Vec<PathBuf>, meshes: Option<Vec<PathBuf>>, comments: Vec<String>) -> Self {
        Self {
            points,
            meshes,
            comments,
            isovalues: Vec::new(),
            writers: Vec::new(),
            mesh_writers: Vec::new(),
            counts: Vec::new(),
            triangle_counts: Vec::new(),
            precision: Precision::Float,
        }
    }

    /// The same sink writing its numbers as `precision` (default `float`).
    pub fn with_precision(mut self, precision: Precision) -> Self {
        self.precision = precision;
        self
    }

    /// Points written per isovalue (complete after [`Sink::finish`]).
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }

    /// Triangles written per isovalue (when meshes were asked for).
    pub fn triangle_counts(&self) -> &[u64] {
        &self.triangle_counts
    }

    fn comments_for(&self, iso: f64) -> Vec<String> {
        let mut c = self.comments.clone();
        c.push(format!("isovalue {iso}"));
        c
    }

    fn mesh_path(&self, i: usize) -> PathBuf {
        self.meshes
            .as_ref()
            .and_then(|m| m.get(i).cloned())
            .unwrap_or_default()
    }
}

fn io_err(e: std::io::Error, path: &Path) -> SinkError {
    format!("{}: {e}", path.display()).into()
}

impl Sink for FileSink {
    fn begin(&mut self, info: &SurfaceInfo) -> Result<(), SinkError> {
        let n = info.isovalues.len();
        if n != self.points.len() || self.meshes.as_ref().is_some_and(|m| m.len() != n) {
            return Err(format!("{n} isovalues but {} output files", self.points.len()).into());
        }
        self.isovalues = info.isovalues.clone();
        self.counts = vec![0; n];
        self.triangle_counts = vec![0; n];
        self.writers.clear();
        for (i, p) in self.points.iter().enumerate() {
            let c = self.comments_for(self.isovalues[i]);
            self.writers
                .push(Some(Writer::create(p, &c, self.precision, false)?));
        }
        self.mesh_writers.clear();
        if let Some(m) = &self.meshes {
            for (i, p) in m.iter().enumerate() {
                let c = self.comments_for(self.isovalues[i]);
                self.mesh_writers
                    .push(Some(Writer::create(p, &c, self.precision, true)?));
            }
        }
        Ok(())
    }

    fn points(&mut self, points: &[Emitted]) -> Result<(), SinkError> {
        for p in points {
            let i = p.iso as usize;
            let q = Vertex {
                position: [p.position.x, p.position.y, p.position.z],
                normal: [p.normal.x, p.normal.y, p.normal.z],
                radius: p.radius,
                value: *self
                    .isovalues
                    .get(i)
                    .ok_or("a point of an unknown isovalue")?,
            };
            let w = self
                .writers
                .get_mut(i)
                .and_then(Option::as_mut)
                .ok_or("a point of an unknown isovalue")?;
            w.vertex(&q).map_err(|e| io_err(e, &self.points[i]))?;
            if let Some(m) = self.mesh_writers.get_mut(i).and_then(Option::as_mut) {
                if let Err(e) = m.vertex(&q) {
                    return Err(io_err(e, &self.mesh_path(i)));
                }
            }
        }
        Ok(())
    }

    fn faces(&mut self, faces: &[Face]) -> Result<(), SinkError> {
        for t in faces {
            let i = t.iso as usize;
            let Some(w) = self.mesh_writers.get_mut(i).and_then(Option::as_mut) else {
                continue; // no mesh asked for
            };
            if let Err(e) = w.face(t.vertices) {
                return Err(io_err(e, &self.mesh_path(i)));
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        for i in 0..self.writers.len() {
            if let Some(w) = self.writers[i].take() {
                self.counts[i] = w.finish().map_err(|e| io_err(e, &self.points[i]))?.0;
            }
        }
        for i in 0..self.mesh_writers.len() {
            if let Some(w) = self.mesh_writers[i].take() {
                let path = self.mesh_path(i);
                self.triangle_counts[i] = w.finish().map_err(|e| io_err(e, &path))?.1;
            }
        }
        Ok(())
    }
}
