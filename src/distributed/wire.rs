//! The bytes one rank sends to the root: its sink's input (points, triangles) as exact `f64`
//! bits, in order, cut into chunks of whole records so that the root replays them into its
//! own sink with bounded memory.
//!
//! A record is a tag byte (`P` points, `T` triangles), a little-endian `u32` count, then the
//! items: a point is `x y z nx ny nz radius` (`f64`) and `iso` (`u32`), 60 bytes; a triangle
//! is 9 `f64` and `iso`, 76 bytes.

use isoscatter_contour::{Sink, SinkError, SurfacePoint, Triangle};
use isoscatter_core::{Point3, Vector3};

/// Bytes of one encoded point.
pub const POINT_BYTES: usize = 7 * 8 + 4;
/// Bytes of one encoded triangle.
pub const TRIANGLE_BYTES: usize = 9 * 8 + 4;
/// A chunk is closed once it holds this many bytes (one MPI message each).
pub const CHUNK_BYTES: usize = 32 << 20;
/// The most items in one record (keeps a record, hence a chunk, far below MPI's 2^31 limit).
const MAX_RECORD_ITEMS: usize = 1 << 18;

/// A [`Sink`] that encodes what it receives into chunks (see the [module docs](self)).
#[derive(Debug, Default)]
pub struct EncodingSink {
    chunks: Vec<Vec<u8>>,
    points: u64,
    triangles: u64,
}

impl EncodingSink {
    /// An empty encoder.
    pub fn new() -> Self {
        Self::default()
    }

    /// The chunks, in order.
    pub fn into_chunks(self) -> Vec<Vec<u8>> {
        self.chunks
    }

    /// Points received.
    pub fn point_count(&self) -> u64 {
        self.points
    }

    /// Triangles received.
    pub fn triangle_count(&self) -> u64 {
        self.triangles
    }

    /// Bytes encoded so far.
    pub fn bytes(&self) -> usize {
        self.chunks.iter().map(Vec::len).sum()
    }

    fn chunk_for(&mut self, bytes: usize) -> &mut Vec<u8> {
        let full = self.chunks.last().is_none_or(|c| c.len() >= CHUNK_BYTES);
        if full {
            self.chunks
                .push(Vec::with_capacity(bytes.min(CHUNK_BYTES) + 64));
        }
        let c = self.chunks.last_mut().expect("a chunk was just pushed");
        c.reserve(bytes);
        c
    }
}

fn put_f64(buf: &mut Vec<u8>, v: f64) {
    buf.extend_from_slice(&v.to_le_bytes());
}

impl Sink for EncodingSink {
    fn points(&mut self, points: &[SurfacePoint]) -> Result<(), SinkError> {
        for part in points.chunks(MAX_RECORD_ITEMS) {
            let c = self.chunk_for(5 + part.len() * POINT_BYTES);
            c.push(b'P');
            c.extend_from_slice(&(part.len() as u32).to_le_bytes());
            for p in part {
                for v in [p.position.x, p.position.y, p.position.z] {
                    put_f64(c, v);
                }
                for v in [p.normal.x, p.normal.y, p.normal.z] {
                    put_f64(c, v);
                }
                put_f64(c, p.radius);
                c.extend_from_slice(&p.iso.to_le_bytes());
            }
        }
        self.points += points.len() as u64;
        Ok(())
    }

    fn triangles(&mut self, triangles: &[Triangle]) -> Result<(), SinkError> {
        for part in triangles.chunks(MAX_RECORD_ITEMS) {
            let c = self.chunk_for(5 + part.len() * TRIANGLE_BYTES);
            c.push(b'T');
            c.extend_from_slice(&(part.len() as u32).to_le_bytes());
            for t in part {
                for v in &t.vertices {
                    for a in 0..3 {
                        put_f64(c, v[a]);
                    }
                }
                c.extend_from_slice(&t.iso.to_le_bytes());
            }
        }
        self.triangles += triangles.len() as u64;
        Ok(())
    }
}

/// Why a chunk could not be decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// A record's tag is neither `P` nor `T`.
    UnknownTag,
    /// The chunk ends inside a record.
    Truncated,
}

impl DecodeError {
    /// A short description.
    pub fn reason(self) -> &'static str {
        match self {
            DecodeError::UnknownTag => "unknown record tag",
            DecodeError::Truncated => "chunk ends inside a record",
        }
    }
}

/// What went wrong while replaying a chunk.
#[derive(Debug)]
pub enum ReplayError {
    /// The chunk is malformed.
    Decode(DecodeError),
    /// The sink refused the data.
    Sink(SinkError),
}

struct Reader<'b> {
    buf: &'b [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        let b = self
            .buf
            .get(self.at..self.at + N)
            .ok_or(DecodeError::Truncated)?;
        self.at += N;
        Ok(b.try_into().expect("N bytes"))
    }
    fn f64(&mut self) -> Result<f64, DecodeError> {
        self.take::<8>().map(f64::from_le_bytes)
    }
    fn u32(&mut self) -> Result<u32, DecodeError> {
        self.take::<4>().map(u32::from_le_bytes)
    }
}

/// Decodes `chunk` and hands its records to `sink` in order, reusing `points` and
/// `triangles` as buffers.
///
/// # Errors
/// [`ReplayError::Decode`] for a malformed chunk (nothing of the bad record reaches the
/// sink), [`ReplayError::Sink`] when the sink fails.
pub fn replay<S: Sink + ?Sized>(
    chunk: &[u8],
    sink: &mut S,
    points: &mut Vec<SurfacePoint>,
    triangles: &mut Vec<Triangle>,
) -> Result<(), ReplayError> {
    let mut r = Reader { buf: chunk, at: 0 };
    while r.at < chunk.len() {
        let [tag] = r.take::<1>().map_err(ReplayError::Decode)?;
        let n = r.u32().map_err(ReplayError::Decode)? as usize;
        let item = match tag {
            b'P' => POINT_BYTES,
            b'T' => TRIANGLE_BYTES,
            _ => return Err(ReplayError::Decode(DecodeError::UnknownTag)),
        };
        if chunk.len() - r.at < n * item {
            return Err(ReplayError::Decode(DecodeError::Truncated));
        }
        if tag == b'P' {
            points.clear();
            for _ in 0..n {
                let mut v = [0.0; 7];
                for x in &mut v {
                    *x = r.f64().map_err(ReplayError::Decode)?;
                }
                points.push(SurfacePoint {
                    position: Point3::new(v[0], v[1], v[2]),
                    normal: Vector3::new(v[3], v[4], v[5]),
                    radius: v[6],
                    iso: r.u32().map_err(ReplayError::Decode)?,
                });
            }
            sink.points(points).map_err(ReplayError::Sink)?;
        } else {
            triangles.clear();
            for _ in 0..n {
                let mut v = [Point3::origin(); 3];
                for p in &mut v {
                    for a in 0..3 {
                        p[a] = r.f64().map_err(ReplayError::Decode)?;
                    }
                }
                triangles.push(Triangle {
                    vertices: v,
                    iso: r.u32().map_err(ReplayError::Decode)?,
                });
            }
            sink.triangles(triangles).map_err(ReplayError::Sink)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_contour::Surface;
    use proptest::prelude::*;

    fn point(i: u32, x: f64) -> SurfacePoint {
        SurfacePoint {
            position: Point3::new(x, -x, x * 1e-300),
            normal: Vector3::new(0.0, -0.0, 1.0),
            radius: f64::MIN_POSITIVE * x,
            iso: i,
        }
    }

    proptest! {
        #[test]
        fn replay_gives_back_the_same_calls(
            batches in prop::collection::vec((prop::collection::vec(any::<f64>(), 0..20), 0usize..4), 0..20),
        ) {
            let mut enc = EncodingSink::new();
            let mut direct = Surface::new();
            for (k, (xs, nt)) in batches.iter().enumerate() {
                let pts: Vec<SurfacePoint> = xs.iter().map(|&x| point(k as u32, x)).collect();
                let tris: Vec<Triangle> = (0..*nt).map(|t| Triangle {
                    vertices: [Point3::new(t as f64, 1.0, 2.0), Point3::origin(), Point3::new(0.5, 0.25, -3.0)],
                    iso: t as u32,
                }).collect();
                enc.points(&pts).unwrap();
                direct.points(&pts).unwrap();
                enc.triangles(&tris).unwrap();
                direct.triangles(&tris).unwrap();
            }
            let mut replayed = Surface::new();
            let (mut pb, mut tb) = (Vec::new(), Vec::new());
            for c in enc.into_chunks() {
                replay(&c, &mut replayed, &mut pb, &mut tb).unwrap();
            }
            // bit for bit (NaN included): compare the encodings
            let bits = |s: &Surface| -> Vec<u64> {
                s.points.iter().flat_map(|p| [p.position.x, p.position.y, p.position.z, p.normal.x, p.normal.y, p.normal.z, p.radius]
                    .map(f64::to_bits).into_iter().chain([p.iso as u64])).collect()
            };
            prop_assert_eq!(bits(&replayed), bits(&direct));
            prop_assert_eq!(replayed.triangles, direct.triangles);
        }
    }

    #[test]
    fn truncated_and_unknown_chunks_are_refused() {
        let mut enc = EncodingSink::new();
        enc.points(&[point(0, 1.0), point(0, 2.0)]).unwrap();
        let chunk = enc.into_chunks().remove(0);
        let mut s = Surface::new();
        let (mut pb, mut tb) = (Vec::new(), Vec::new());
        let cut = &chunk[..chunk.len() - 1];
        assert!(matches!(
            replay(cut, &mut s, &mut pb, &mut tb),
            Err(ReplayError::Decode(DecodeError::Truncated))
        ));
        assert!(
            s.points.is_empty(),
            "nothing of a bad record reaches the sink"
        );
        let mut bad = chunk.clone();
        bad[0] = b'X';
        assert!(matches!(
            replay(&bad, &mut s, &mut pb, &mut tb),
            Err(ReplayError::Decode(DecodeError::UnknownTag))
        ));
        replay(&chunk, &mut s, &mut pb, &mut tb).unwrap();
        assert_eq!(s.points.len(), 2);
    }
}
