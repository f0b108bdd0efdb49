//! The binary blocks of VTK XML data arrays: a header (the byte count, or for compressed data
//! the block table) then the bytes, read from raw appended data or from base64 text, and
//! inflated when the file names `vtkZLibDataCompressor`.
//!
//! Every count is checked against what the file can hold before anything is allocated, so a
//! header that declares more than the file has fails at once (a zlib stream cannot expand more
//! than 1032-fold: a block table that claims more is refused too).

use std::io::Read;

use super::base64::Base64;

/// The most a zlib stream can expand (deflate's limit, about 1032:1).
const MAX_INFLATE_RATIO: u64 = 1032;

/// Bytes read one after another: raw appended data or base64 text.
pub(super) enum Bytes<'a> {
    /// Raw bytes from an offset.
    Raw { buf: &'a [u8], pos: usize },
    /// Base64 text from an offset.
    Text(Base64<'a>),
}

impl Bytes<'_> {
    fn take(&mut self, n: usize) -> Result<Vec<u8>, String> {
        match self {
            Bytes::Raw { buf, pos } => {
                let left = buf.len() - *pos;
                if n > left {
                    return Err(format!("{n} bytes declared, but only {left} bytes follow"));
                }
                let v = buf[*pos..*pos + n].to_vec();
                *pos += n;
                Ok(v)
            }
            Bytes::Text(b) => b.take(n),
        }
    }

    fn uint(&mut self, size: usize, big_endian: bool) -> Result<u64, String> {
        let mut b = self.take(size)?;
        if big_endian {
            b.reverse();
        }
        let mut x = [0u8; 8];
        x[..size].copy_from_slice(&b);
        Ok(u64::from_le_bytes(x))
    }
}

/// How the blocks of a file are laid out.
#[derive(Clone, Copy, Debug)]
pub(super) struct Layout {
    /// Bytes of each header integer (`header_type` UInt32: 4, UInt64: 8).
    pub(super) header: usize,
    /// Big-endian numbers (`byte_order="BigEndian"`).
    pub(super) big_endian: bool,
    /// zlib-compressed blocks (`compressor="vtkZLibDataCompressor"`).
    pub(super) zlib: bool,
}

/// Reads one array's bytes; `expected` is its byte count when the caller knows it.
pub(super) fn read_block(
    src: &mut Bytes<'_>,
    layout: Layout,
    expected: Option<u64>,
) -> Result<Vec<u8>, String> {
    let h = layout.header;
    let be = layout.big_endian;
    let check = |n: u64| match expected {
        Some(e) if e != n => Err(format!(
            "the block holds {n} bytes where the array needs {e}"
        )),
        _ => Ok(()),
    };
    if !layout.zlib {
        let n = src.uint(h, be)?;
        check(n)?;
        let n = usize::try_from(n).map_err(|_| format!("{n} bytes: too many"))?;
        return src.take(n);
    }
    let blocks = src.uint(h, be)?;
    let block_size = src.uint(h, be)?;
    let last_size = src.uint(h, be)?;
    if blocks == 0 {
        check(0)?;
        return Ok(Vec::new());
    }
    let last = if last_size == 0 {
        block_size
    } else {
        last_size
    };
    if last > block_size {
        return Err(format!(
            "the last block holds {last} bytes, more than the block size {block_size}"
        ));
    }
    let total = (blocks - 1)
        .checked_mul(block_size)
        .and_then(|t| t.checked_add(last))
        .ok_or("the block table's sizes overflow")?;
    check(total)?;
    let table_bytes = usize::try_from(blocks)
        .ok()
        .and_then(|b| b.checked_mul(h))
        .ok_or_else(|| format!("{blocks} blocks: too many"))?;
    let table = src.take(table_bytes)?;
    let mut out = Vec::new();
    for (k, c) in table.chunks_exact(h).enumerate() {
        let mut c = c.to_vec();
        if be {
            c.reverse();
        }
        let mut x = [0u8; 8];
        x[..h].copy_from_slice(&c);
        let packed = u64::from_le_bytes(x);
        let size = if k as u64 + 1 == blocks {
            last
        } else {
            block_size
        };
        if size > packed.saturating_mul(MAX_INFLATE_RATIO).saturating_add(64) {
            return Err(format!(
                "block {k}: {packed} compressed bytes cannot hold {size} bytes"
            ));
        }
        let packed = usize::try_from(packed).map_err(|_| format!("block {k}: too large"))?;
        let z = src.take(packed)?;
        let before = out.len();
        flate2::read::ZlibDecoder::new(&z[..])
            .take(size)
            .read_to_end(&mut out)
            .map_err(|e| format!("block {k}: not a zlib stream ({e})"))?;
        if (out.len() - before) as u64 != size {
            return Err(format!(
                "block {k}: inflates to {} bytes where the table says {size}",
                out.len() - before
            ));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    const RAW: Layout = Layout {
        header: 8,
        big_endian: false,
        zlib: false,
    };

    #[test]
    fn raw_and_compressed_blocks_read_back() {
        let data: Vec<u8> = (0..100u8).collect();
        let mut buf = (data.len() as u64).to_le_bytes().to_vec();
        buf.extend_from_slice(&data);
        let mut src = Bytes::Raw { buf: &buf, pos: 0 };
        assert_eq!(read_block(&mut src, RAW, Some(100)).unwrap(), data);
        let mut src = Bytes::Raw { buf: &buf, pos: 0 };
        assert!(read_block(&mut src, RAW, Some(96)).is_err());

        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&data).unwrap();
        let z = z.finish().unwrap();
        let mut buf = Vec::new();
        for v in [1u32, 100, 100, z.len() as u32] {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        buf.extend_from_slice(&z);
        let zlib = Layout {
            header: 4,
            big_endian: false,
            zlib: true,
        };
        let mut src = Bytes::Raw { buf: &buf, pos: 0 };
        assert_eq!(read_block(&mut src, zlib, Some(100)).unwrap(), data);
    }

    #[test]
    fn counts_beyond_the_file_are_refused_before_allocating() {
        let mut buf = u64::MAX.to_le_bytes().to_vec();
        buf.extend_from_slice(&[0; 16]);
        let mut src = Bytes::Raw { buf: &buf, pos: 0 };
        assert!(read_block(&mut src, RAW, None).is_err());
        let mut buf = Vec::new();
        for v in [1u64 << 40, 1 << 40, 0] {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        let zlib = Layout { zlib: true, ..RAW };
        let mut src = Bytes::Raw { buf: &buf, pos: 0 };
        assert!(read_block(&mut src, zlib, None).is_err());
    }
}
