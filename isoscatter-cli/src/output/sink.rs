//! [`PlySink`]: the pipeline's [`Sink`] that streams each isovalue's points (and, if asked,
//! its welded mesh: the same points as vertices, and the faces) into its own PLY files as the
//! blocks are processed.

use std::path::PathBuf;

use isoscatter::{Face, Sink, SinkError, SurfaceInfo, SurfacePoint as Emitted};

use super::{PlyMeshWriter, PlyPointWriter, Precision, SurfacePoint};

/// Streams a multi-isovalue surface into one PLY file per isovalue.
#[derive(Debug)]
pub struct PlySink {
    points: Vec<PathBuf>,
    meshes: Option<Vec<PathBuf>>,
    comments: Vec<String>,
    isovalues: Vec<f64>,
    writers: Vec<Option<PlyPointWriter>>,
    mesh_writers: Vec<Option<PlyMeshWriter>>,
    counts: Vec<u64>,
    triangle_counts: Vec<u64>,
    precision: Precision,
}

impl PlySink {
    /// A sink writing the points of isovalue `i` to `points[i]` and, when `meshes` is given,
    /// its mesh (vertices and faces) to `meshes[i]`; `comments` go into every header (with the isovalue).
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

    /// The same sink writing its properties as `precision` (default `float`).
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
}

fn io_err(e: std::io::Error, path: &std::path::Path) -> SinkError {
    format!("{}: {e}", path.display()).into()
}

impl Sink for PlySink {
    fn begin(&mut self, info: &SurfaceInfo) -> Result<(), SinkError> {
        if info.isovalues.len() != self.points.len() {
            return Err(format!(
                "{} isovalues but {} output files",
                info.isovalues.len(),
                self.points.len()
            )
            .into());
        }
        self.isovalues = info.isovalues.clone();
        self.counts = vec![0; self.isovalues.len()];
        self.triangle_counts = vec![0; self.isovalues.len()];
        self.writers.clear();
        for (i, p) in self.points.iter().enumerate() {
            let w = PlyPointWriter::create_with(
                p,
                &self.comments_for(self.isovalues[i]),
                self.precision,
            )
            .map_err(|e| io_err(e, p))?;
            self.writers.push(Some(w));
        }
        self.mesh_writers.clear();
        if let Some(m) = &self.meshes {
            for (i, p) in m.iter().enumerate() {
                let w = PlyMeshWriter::create_with(
                    p,
                    &self.comments_for(self.isovalues[i]),
                    self.precision,
                )
                .map_err(|e| io_err(e, p))?;
                self.mesh_writers.push(Some(w));
            }
        }
        Ok(())
    }

    fn points(&mut self, points: &[Emitted]) -> Result<(), SinkError> {
        for p in points {
            let i = p.iso as usize;
            let w = self
                .writers
                .get_mut(i)
                .and_then(Option::as_mut)
                .ok_or("a point of an unknown isovalue")?;
            let q = SurfacePoint {
                position: [p.position.x, p.position.y, p.position.z],
                normal: [p.normal.x, p.normal.y, p.normal.z],
                radius: p.radius,
                value: self.isovalues[i],
            };
            w.push(&q).map_err(|e| io_err(e, &self.points[i]))?;
            if let Some(m) = self.mesh_writers.get_mut(i).and_then(Option::as_mut) {
                m.push_vertex(&q).map_err(|e| {
                    let path = self
                        .meshes
                        .as_ref()
                        .map(|m| m[i].clone())
                        .unwrap_or_default();
                    io_err(e, &path)
                })?;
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
            w.push_face(t.vertices).map_err(|e| {
                let path = self
                    .meshes
                    .as_ref()
                    .map(|m| m[i].clone())
                    .unwrap_or_default();
                io_err(e, &path)
            })?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        for (i, w) in self.writers.iter_mut().enumerate() {
            if let Some(w) = w.take() {
                self.counts[i] = w.finish().map_err(|e| io_err(e, &self.points[i]))?;
            }
        }
        for (i, w) in self.mesh_writers.iter_mut().enumerate() {
            if let Some(w) = w.take() {
                let path = self
                    .meshes
                    .as_ref()
                    .map(|m| m[i].clone())
                    .unwrap_or_default();
                self.triangle_counts[i] = w.finish().map_err(|e| io_err(e, &path))?.1;
            }
        }
        Ok(())
    }
}
