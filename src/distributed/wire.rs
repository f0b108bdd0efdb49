//! The bytes one rank sends to the root: its blocks' outputs ([`BlockOutput`]: the
//! vertices keyed by lattice edge, the faces indexing them, the counters), each with the
//! weld's `forget` value, exact to the bit, in block order, cut into chunks of whole records
//! so that the root decodes them and welds them into its sink with bounded memory.
//!
//! # Records
//! Every record is a tag byte and a little-endian body:
//! - `B` opens a block ([`BLOCK_HEADER_BYTES`] in all): `id` (`u64`), the forget flag (`u8`,
//!   1 for `Some`) and value (`u32`), the numbers of vertices and faces to come (`u32`
//!   each), `cells_visited`, `cells_meshed`, `node_evaluations`, `vertex_evaluations`
//!   (`u64` each), `seconds` (`f64`) and the boundary edges of the faces not sent (`u64`);
//! - `V`, a `u32` count, then that many vertices of the open block: `edge` (`u64`), `x y z
//!   nx ny nz radius` (`f64`), `iso` (`u32`), `converged` (`u8`): [`VERTEX_BYTES`] each;
//! - `F`, a `u32` count, then that many faces: three vertex indices and `iso` (`u32` each)
//!   and `boundary_edges` (`u8`): [`FACE_BYTES`] each.
//!
//! - `E` in place of a chunk: the sender could not read it back from its [`Spool`]
//!   ([`DecodeError::SenderFailed`]).
//!
//! A block's vertices come first, then its faces, in records of at most 2^18 items, so that
//! a large block may span chunks; the block is complete once its announced counts have
//! come. When the run asks for no mesh, the faces are not sent (the sink gets none): the
//! header then announces none and carries their boundary-edge count, the one thing of
//! theirs the weld counts ([`BlockEncoder::new`]). A block with neither vertex nor face is not sent: welding it changes nothing, and
//! its forget value is implied by the next block's (the layers of a layered run only grow).

use super::spool::{Chunks, Spool};
use isoscatter_contour::SurfacePoint;
use isoscatter_contour::{BlockFace, BlockOutput, BlockVertex};
use isoscatter_core::{Point3, Vector3};

/// Bytes of a block's header record (its tag included).
pub const BLOCK_HEADER_BYTES: usize = 1 + 8 + 1 + 4 + 4 + 4 + 4 * 8 + 8 + 8;
/// Bytes of one encoded vertex.
pub const VERTEX_BYTES: usize = 8 + 7 * 8 + 4 + 1;
/// Bytes of one encoded face.
pub const FACE_BYTES: usize = 4 * 4 + 1;
/// A chunk's capacity: it is closed when the next record would not fit (one MPI message
/// each; the encoder holds one open chunk in memory, the closed ones in its [`Spool`]). A
/// mebibyte is far past the size where a message's cost is its bytes; 4 MiB chunks grown by
/// doubling held 5.5 MB on a sending rank of the head set.
pub const CHUNK_BYTES: usize = 1 << 20;
/// The one-byte record a sender sends in place of a chunk it could not read back from its
/// spool (the root then fails, and the sender reports why).
pub const SENDER_FAILED: u8 = b'E';
/// The most items in one `V` or `F` record (keeps a record, hence a chunk, far below MPI's
/// 2^31 limit).
const MAX_RECORD_ITEMS: usize = 1 << 18;

/// Encodes blocks into chunks (see the [module docs](self)): the open chunk in memory, the
/// closed ones in a [`Spool`] (a temporary file), so that its memory does not grow with the
/// output.
#[derive(Debug, Default)]
pub struct BlockEncoder {
    open: Vec<u8>,
    closed: Spool,
    blocks: u64,
    vertices: u64,
    faces: u64,
    send_faces: bool,
}

impl BlockEncoder {
    /// An empty encoder; `faces`: whether to send the blocks' faces (a run that asks for a
    /// mesh), or only their boundary-edge counts.
    pub fn new(faces: bool) -> Self {
        Self {
            send_faces: faces,
            ..Self::default()
        }
    }

    /// The chunks, in order.
    ///
    /// # Errors
    /// When the spool's file cannot be rewound.
    pub fn into_chunks(mut self) -> std::io::Result<Chunks> {
        if !self.open.is_empty() {
            self.closed.push(std::mem::take(&mut self.open));
        }
        self.closed.into_chunks()
    }

    /// Blocks encoded (those with a vertex or a face).
    pub fn block_count(&self) -> u64 {
        self.blocks
    }

    /// Vertices encoded.
    pub fn vertex_count(&self) -> u64 {
        self.vertices
    }

    /// Faces encoded (none unless faces are sent).
    pub fn face_count(&self) -> u64 {
        self.faces
    }

    /// Bytes encoded so far.
    pub fn bytes(&self) -> usize {
        self.closed.bytes() + self.open.len()
    }

    /// Bytes it holds in memory: the open chunk's, and the closed chunks' that its spool
    /// could not write to a file.
    pub fn bytes_in_memory(&self) -> usize {
        self.closed.bytes_in_memory() + self.open.capacity()
    }

    /// The open chunk, with room for a record of `bytes`: a chunk is closed when the record
    /// would not fit in it, so that it never grows past [`CHUNK_BYTES`] (or one larger
    /// record) by doubling.
    fn chunk_for(&mut self, bytes: usize) -> &mut Vec<u8> {
        if !self.open.is_empty() && self.open.len() + bytes > self.open.capacity() {
            self.closed.push(std::mem::take(&mut self.open));
        }
        if self.open.capacity() == 0 {
            self.open.reserve_exact(bytes.max(CHUNK_BYTES));
        }
        &mut self.open
    }

    /// Encodes `out` with its forget value (nothing when it has neither vertex nor face).
    ///
    /// # Panics
    /// If the block has `u32::MAX` vertices or faces or more (the weld's indices are `u32`).
    pub fn block(&mut self, out: &BlockOutput, forget: Option<u32>) {
        if out.vertices.is_empty() && out.faces.is_empty() {
            return;
        }
        let nv = u32::try_from(out.vertices.len()).expect("fewer than 2^32 vertices a block");
        let faces: &[BlockFace] = if self.send_faces { &out.faces } else { &[] };
        let omitted: u64 = if self.send_faces {
            0
        } else {
            out.faces.iter().map(|f| f.boundary_edges as u64).sum()
        };
        let nf = u32::try_from(faces.len()).expect("fewer than 2^32 faces a block");
        let c = self.chunk_for(BLOCK_HEADER_BYTES);
        c.push(b'B');
        c.extend_from_slice(&(out.id as u64).to_le_bytes());
        c.push(forget.is_some() as u8);
        c.extend_from_slice(&forget.unwrap_or(0).to_le_bytes());
        c.extend_from_slice(&nv.to_le_bytes());
        c.extend_from_slice(&nf.to_le_bytes());
        for v in [
            out.cells_visited,
            out.cells_meshed,
            out.node_evaluations,
            out.vertex_evaluations,
            out.seconds.to_bits(),
            omitted,
        ] {
            c.extend_from_slice(&v.to_le_bytes());
        }
        for part in out.vertices.chunks(MAX_RECORD_ITEMS) {
            let c = self.chunk_for(5 + part.len() * VERTEX_BYTES);
            c.push(b'V');
            c.extend_from_slice(&(part.len() as u32).to_le_bytes());
            for v in part {
                let p = &v.point;
                c.extend_from_slice(&v.edge.to_le_bytes());
                for x in [
                    p.position.x,
                    p.position.y,
                    p.position.z,
                    p.normal.x,
                    p.normal.y,
                    p.normal.z,
                    p.radius,
                ] {
                    c.extend_from_slice(&x.to_le_bytes());
                }
                c.extend_from_slice(&p.iso.to_le_bytes());
                c.push(v.converged as u8);
            }
        }
        for part in faces.chunks(MAX_RECORD_ITEMS) {
            let c = self.chunk_for(5 + part.len() * FACE_BYTES);
            c.push(b'F');
            c.extend_from_slice(&(part.len() as u32).to_le_bytes());
            for f in part {
                for i in f.vertices {
                    c.extend_from_slice(&i.to_le_bytes());
                }
                c.extend_from_slice(&f.iso.to_le_bytes());
                c.push(f.boundary_edges);
            }
        }
        self.blocks += 1;
        self.vertices += out.vertices.len() as u64;
        self.faces += faces.len() as u64;
    }
}

/// Why a chunk could not be decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DecodeError {
    /// A record's tag is not `B`, `V` or `F`.
    UnknownTag,
    /// The sender could not read back its spooled output ([`SENDER_FAILED`]).
    SenderFailed,
    /// The chunk ends inside a record.
    Truncated,
    /// A `V` or `F` record outside a block, more items than the block announced, or a block
    /// opened before the last one was complete.
    Framing,
    /// The stream ended inside a block.
    Unfinished,
    /// An isovalue index beyond the run's isovalues, a face index beyond its block's
    /// vertices, or a flag byte other than 0 or 1.
    BadValue,
}

impl DecodeError {
    /// A short description.
    pub fn reason(self) -> &'static str {
        match self {
            DecodeError::UnknownTag => "unknown record tag",
            DecodeError::SenderFailed => "the sender could not read back its spooled output",
            DecodeError::Truncated => "chunk ends inside a record",
            DecodeError::Framing => "record out of place in its block",
            DecodeError::Unfinished => "the stream ends inside a block",
            DecodeError::BadValue => "value out of range",
        }
    }
}

/// What went wrong while decoding.
#[derive(Debug)]
pub enum DecodeFailure<E> {
    /// The bytes are malformed.
    Decode(DecodeError),
    /// The callback (the weld, its sink) failed on a complete block.
    Emit(E),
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
    fn u8(&mut self) -> Result<u8, DecodeError> {
        self.take::<1>().map(|[b]| b)
    }
    fn f64(&mut self) -> Result<f64, DecodeError> {
        self.take::<8>().map(f64::from_le_bytes)
    }
    fn u64(&mut self) -> Result<u64, DecodeError> {
        self.take::<8>().map(u64::from_le_bytes)
    }
    fn u32(&mut self) -> Result<u32, DecodeError> {
        self.take::<4>().map(u32::from_le_bytes)
    }
    fn flag(&mut self) -> Result<bool, DecodeError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(DecodeError::BadValue),
        }
    }
}

/// A complete block, as decoded.
#[derive(Clone, Copy, Debug)]
pub struct Received<'b> {
    /// The block (without faces when they were not sent).
    pub block: &'b BlockOutput,
    /// Its forget value.
    pub forget: Option<u32>,
    /// The boundary edges of the faces that were not sent (0 when they were).
    pub omitted_boundary_edges: u64,
}

/// The callback of [`BlockDecoder::chunk`].
pub type BlockFn<'a, E> = dyn FnMut(Received<'_>) -> Result<(), E> + 'a;

/// Decodes one rank's chunks, in order, into complete blocks (see the [module docs](self)),
/// holding at most one block. Every value that the weld would index with is checked, so
/// that malformed bytes are an error, never a panic.
#[derive(Debug)]
pub struct BlockDecoder {
    isovalues: usize,
    block: BlockOutput,
    forget: Option<u32>,
    omitted: u64,
    /// The vertices and faces the open block still expects; `None`: no block open.
    expect: Option<(usize, usize)>,
}

impl BlockDecoder {
    /// A decoder for a run of `isovalues` isovalues.
    pub fn new(isovalues: usize) -> Self {
        Self {
            isovalues,
            block: BlockOutput::default(),
            forget: None,
            omitted: 0,
            expect: None,
        }
    }

    /// Decodes `chunk`, calling `emit` with each block once it is complete. A record that is malformed reaches `emit` in no part.
    ///
    /// # Errors
    /// [`DecodeFailure::Decode`] for malformed bytes, [`DecodeFailure::Emit`] when `emit`
    /// fails.
    pub fn chunk<E>(
        &mut self,
        chunk: &[u8],
        emit: &mut BlockFn<'_, E>,
    ) -> Result<(), DecodeFailure<E>> {
        let mut r = Reader { buf: chunk, at: 0 };
        while r.at < chunk.len() {
            self.record(&mut r).map_err(DecodeFailure::Decode)?;
            if self.expect == Some((0, 0)) {
                self.expect = None;
                emit(Received {
                    block: &self.block,
                    forget: self.forget,
                    omitted_boundary_edges: self.omitted,
                })
                .map_err(DecodeFailure::Emit)?;
            }
        }
        Ok(())
    }

    /// Checks that the stream did not end inside a block.
    ///
    /// # Errors
    /// [`DecodeError::Unfinished`] when it did.
    pub fn finish(&self) -> Result<(), DecodeError> {
        match self.expect {
            None => Ok(()),
            Some(_) => Err(DecodeError::Unfinished),
        }
    }

    fn record(&mut self, r: &mut Reader<'_>) -> Result<(), DecodeError> {
        let tag = r.u8()?;
        match tag {
            b'B' => {
                if self.expect.is_some() {
                    return Err(DecodeError::Framing);
                }
                let id = usize::try_from(r.u64()?).map_err(|_| DecodeError::BadValue)?;
                let has_forget = r.flag()?;
                let forget = r.u32()?;
                let nv = r.u32()? as usize;
                let nf = r.u32()? as usize;
                let (cells_visited, cells_meshed) = (r.u64()?, r.u64()?);
                let (node_evaluations, vertex_evaluations) = (r.u64()?, r.u64()?);
                let seconds = r.f64()?;
                self.omitted = r.u64()?;
                let b = &mut self.block;
                b.clear(id);
                b.cells_visited = cells_visited;
                b.cells_meshed = cells_meshed;
                b.node_evaluations = node_evaluations;
                b.vertex_evaluations = vertex_evaluations;
                b.seconds = seconds;
                self.forget = has_forget.then_some(forget);
                self.expect = Some((nv, nf));
            }
            b'V' | b'F' => {
                let n = r.u32()? as usize;
                let item = if tag == b'V' {
                    VERTEX_BYTES
                } else {
                    FACE_BYTES
                };
                if r.buf.len() - r.at < n * item {
                    return Err(DecodeError::Truncated);
                }
                let Some((nv, nf)) = self.expect else {
                    return Err(DecodeError::Framing);
                };
                if tag == b'V' {
                    if n > nv {
                        return Err(DecodeError::Framing);
                    }
                    let start = self.block.vertices.len();
                    for _ in 0..n {
                        match self.vertex(r) {
                            Ok(v) => self.block.vertices.push(v),
                            Err(e) => {
                                self.block.vertices.truncate(start);
                                return Err(e);
                            }
                        }
                    }
                    self.expect = Some((nv - n, nf));
                } else {
                    // the faces come after all the vertices they index
                    if nv > 0 || n > nf {
                        return Err(DecodeError::Framing);
                    }
                    let start = self.block.faces.len();
                    for _ in 0..n {
                        match self.face(r) {
                            Ok(f) => self.block.faces.push(f),
                            Err(e) => {
                                self.block.faces.truncate(start);
                                return Err(e);
                            }
                        }
                    }
                    self.expect = Some((0, nf - n));
                }
            }
            SENDER_FAILED => return Err(DecodeError::SenderFailed),
            _ => return Err(DecodeError::UnknownTag),
        }
        Ok(())
    }

    fn vertex(&self, r: &mut Reader<'_>) -> Result<BlockVertex, DecodeError> {
        let edge = r.u64()?;
        let mut x = [0.0; 7];
        for v in &mut x {
            *v = r.f64()?;
        }
        let iso = r.u32()?;
        if iso as usize >= self.isovalues {
            return Err(DecodeError::BadValue);
        }
        let converged = r.flag()?;
        Ok(BlockVertex {
            edge,
            point: SurfacePoint {
                position: Point3::new(x[0], x[1], x[2]),
                normal: Vector3::new(x[3], x[4], x[5]),
                radius: x[6],
                iso,
            },
            converged,
        })
    }

    fn face(&self, r: &mut Reader<'_>) -> Result<BlockFace, DecodeError> {
        let vertices = [r.u32()?, r.u32()?, r.u32()?];
        let iso = r.u32()?;
        let boundary_edges = r.u8()?;
        let n = self.block.vertices.len();
        if iso as usize >= self.isovalues || vertices.iter().any(|&i| i as usize >= n) {
            return Err(DecodeError::BadValue);
        }
        Ok(BlockFace {
            vertices,
            iso,
            boundary_edges,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn block(id: usize, xs: &[f64], nf: usize, n_iso: u32) -> BlockOutput {
        let vertices: Vec<BlockVertex> = xs
            .iter()
            .enumerate()
            .map(|(i, &x)| BlockVertex {
                edge: (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ x.to_bits(),
                point: SurfacePoint {
                    position: Point3::new(x, -x, x * 1e-300),
                    normal: Vector3::new(0.0, -0.0, 1.0),
                    radius: f64::MIN_POSITIVE * x,
                    iso: i as u32 % n_iso,
                },
                converged: i % 3 != 0,
            })
            .collect();
        let n = vertices.len() as u32;
        let faces = if n == 0 {
            Vec::new()
        } else {
            (0..nf as u32)
                .map(|t| BlockFace {
                    vertices: [t % n, (t + 1) % n, (t * 7) % n],
                    iso: t % n_iso,
                    boundary_edges: (t % 4) as u8,
                })
                .collect()
        };
        BlockOutput {
            id,
            vertices,
            faces,
            cells_visited: 3 * id as u64 + 1,
            cells_meshed: id as u64,
            node_evaluations: 1 << 40,
            vertex_evaluations: 7,
            seconds: 0.25 * id as f64,
            ..BlockOutput::default()
        }
    }

    /// Bit for bit, NaN included.
    fn bits(b: &BlockOutput) -> Vec<u64> {
        let mut v = vec![
            b.id as u64,
            b.cells_visited,
            b.cells_meshed,
            b.node_evaluations,
            b.vertex_evaluations,
            b.seconds.to_bits(),
        ];
        for x in &b.vertices {
            let p = &x.point;
            v.push(x.edge);
            v.extend(p.to_bits());
            v.push(x.converged as u64);
        }
        for f in &b.faces {
            v.extend(f.vertices.map(u64::from));
            v.extend([f.iso as u64, f.boundary_edges as u64]);
        }
        v
    }

    type Got = (Vec<u64>, Option<u32>, u64);

    fn decode_all(chunks: &[Vec<u8>], n_iso: usize) -> Vec<Got> {
        let mut dec = BlockDecoder::new(n_iso);
        let mut got = Vec::new();
        for c in chunks {
            dec.chunk::<()>(c, &mut |r| {
                got.push((bits(r.block), r.forget, r.omitted_boundary_edges));
                Ok(())
            })
            .unwrap();
        }
        dec.finish().unwrap();
        got
    }

    /// The encoder's chunks, read back.
    fn chunks(enc: BlockEncoder) -> Vec<Vec<u8>> {
        enc.into_chunks().unwrap().map(Result::unwrap).collect()
    }

    /// An output of many chunks is spooled: the encoder holds at most one chunk in memory
    /// (never grown past its capacity), and the chunks read back decode bit for bit.
    #[test]
    fn a_large_output_is_spooled_and_comes_back() {
        let xs: Vec<f64> = (0..10_000).map(|i| i as f64 * 0.5).collect();
        let mut enc = BlockEncoder::new(true);
        let mut sent = Vec::new();
        for k in 0..40 {
            let b = block(k, &xs, 3, 2);
            enc.block(&b, Some(k as u32));
            sent.push((bits(&b), Some(k as u32), 0));
            assert!(
                enc.bytes_in_memory() <= CHUNK_BYTES,
                "{}",
                enc.bytes_in_memory()
            );
        }
        assert!(enc.bytes() > 8 * CHUNK_BYTES);
        let back = chunks(enc);
        assert!(back.len() > 8);
        assert_eq!(decode_all(&back, 2), sent);
    }

    proptest! {
        #[test]
        fn blocks_come_back_bit_for_bit(
            blocks in prop::collection::vec(
                (prop::collection::vec(any::<f64>(), 0..20), 0usize..6, any::<Option<u32>>()),
                0..20),
            faces in any::<bool>(),
        ) {
            let mut enc = BlockEncoder::new(faces);
            let mut sent = Vec::new();
            for (k, (xs, nf, forget)) in blocks.iter().enumerate() {
                let mut b = block(k, xs, *nf, 2);
                enc.block(&b, *forget);
                if !(b.vertices.is_empty() && b.faces.is_empty()) {
                    let mut omitted = 0;
                    if !faces {
                        omitted = b.faces.iter().map(|f| f.boundary_edges as u64).sum();
                        b.faces.clear();
                    }
                    sent.push((bits(&b), *forget, omitted));
                }
            }
            let bytes = enc.bytes();
            let (nv, nf) = (enc.vertex_count() as usize, enc.face_count() as usize);
            let nb = enc.block_count() as usize;
            let records: usize = blocks
                .iter()
                .map(|(xs, nf, _)| {
                    usize::from(!xs.is_empty()) * (1 + usize::from(faces && *nf > 0))
                })
                .sum();
            prop_assert_eq!(bytes, nb * BLOCK_HEADER_BYTES + nv * VERTEX_BYTES
                + nf * FACE_BYTES + 5 * records);
            prop_assert_eq!(decode_all(&chunks(enc), 2), sent);
        }
    }

    #[test]
    fn a_block_larger_than_a_record_spans_records() {
        let xs: Vec<f64> = (0..MAX_RECORD_ITEMS + 3).map(|i| i as f64).collect();
        let b = block(5, &xs, MAX_RECORD_ITEMS + 1, 3);
        let mut enc = BlockEncoder::new(true);
        enc.block(&b, Some(9));
        let chunks = chunks(enc);
        assert_eq!(decode_all(&chunks, 3), vec![(bits(&b), Some(9), 0)]);
        // split the stream anywhere between records: the decoder keeps the open block
        let all = chunks.concat();
        let cut = BLOCK_HEADER_BYTES + 5 + MAX_RECORD_ITEMS * VERTEX_BYTES;
        let parts = vec![all[..cut].to_vec(), all[cut..].to_vec()];
        assert_eq!(decode_all(&parts, 3), vec![(bits(&b), Some(9), 0)]);
    }

    #[test]
    fn malformed_streams_are_refused() {
        let b = block(2, &[1.0, 2.0, 3.0], 2, 2);
        let mut enc = BlockEncoder::new(true);
        enc.block(&b, None);
        let chunk = chunks(enc).remove(0);
        let run = |c: &[u8], n_iso: usize| -> Result<usize, DecodeError> {
            let mut dec = BlockDecoder::new(n_iso);
            let mut n = 0;
            dec.chunk::<()>(c, &mut |_| {
                n += 1;
                Ok(())
            })
            .map_err(|e| match e {
                DecodeFailure::Decode(d) => d,
                DecodeFailure::Emit(()) => unreachable!(),
            })?;
            dec.finish()?;
            Ok(n)
        };
        assert_eq!(run(&chunk, 2), Ok(1));
        assert_eq!(
            run(&chunk[..chunk.len() - 1], 2),
            Err(DecodeError::Truncated)
        );
        let faces_at = chunk.len() - 5 - 2 * FACE_BYTES;
        assert_eq!(run(&chunk[..faces_at], 2), Err(DecodeError::Unfinished));
        let mut bad = chunk.clone();
        bad[0] = b'X';
        assert_eq!(run(&bad, 2), Err(DecodeError::UnknownTag));
        // an isovalue the run does not have (the weld would index out of bounds)
        assert_eq!(run(&chunk, 1), Err(DecodeError::BadValue));
        // a face index beyond the block's vertices
        let mut bad = chunk.clone();
        bad[faces_at + 5..faces_at + 9].copy_from_slice(&3u32.to_le_bytes());
        assert_eq!(run(&bad, 2), Err(DecodeError::BadValue));
        // two blocks' headers in a row, and vertices without a block
        let header = &chunk[..BLOCK_HEADER_BYTES];
        assert_eq!(
            run(&[header, header].concat(), 2),
            Err(DecodeError::Framing)
        );
        assert_eq!(
            run(&chunk[BLOCK_HEADER_BYTES..], 2),
            Err(DecodeError::Framing)
        );
        // faces before the last vertex
        let mut bad = chunk[..BLOCK_HEADER_BYTES].to_vec();
        bad.extend_from_slice(&chunk[faces_at..]);
        assert_eq!(run(&bad, 2), Err(DecodeError::Framing));
    }
}
