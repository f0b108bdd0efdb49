//! [`Spool`]: the closed chunks of a rank's output, kept in an anonymous temporary file
//! until the root asks for them, so that a rank's memory does not grow with its share of
//! the surface.
//!
//! The root welds the blocks in block order: its own first, while it computes them, then
//! each other rank's in rank order. A rank `r > 0` therefore finishes its range long before
//! the root receives it; it writes each closed chunk ([`super::wire::CHUNK_BYTES`]) to the
//! spool and holds one open chunk in memory. The file is unnamed (`tempfile::tempfile`:
//! gone when closed, or when the process dies); where none can be made, or a write fails,
//! the chunks from then on stay in memory, as before the spool (the output is the same).

use std::fs::File;
use std::io::{self, Read, Seek, SeekFrom, Write};

/// Closed chunks, in order: those in the file first, then those kept in memory.
#[derive(Debug, Default)]
pub struct Spool {
    file: Option<File>,
    /// The lengths of the chunks in the file, in order.
    in_file: Vec<usize>,
    /// The chunks after them, kept in memory (the file could not take them).
    in_memory: Vec<Vec<u8>>,
    /// Whether the file failed: every later chunk stays in memory.
    failed: bool,
    bytes: usize,
}

impl Spool {
    /// Appends a closed chunk.
    pub fn push(&mut self, chunk: Vec<u8>) {
        self.bytes += chunk.len();
        if !self.failed {
            if self.file.is_none() {
                match tempfile::tempfile() {
                    Ok(f) => self.file = Some(f),
                    Err(_) => self.failed = true,
                }
            }
            if let Some(f) = &mut self.file {
                if f.write_all(&chunk).is_ok() {
                    self.in_file.push(chunk.len());
                    return;
                }
                // what was written of this chunk lies beyond the chunks counted: unread
                self.failed = true;
            }
        }
        self.in_memory.push(chunk);
    }

    /// Bytes of the chunks pushed.
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// Bytes of the chunks kept in memory.
    pub fn bytes_in_memory(&self) -> usize {
        self.in_memory.iter().map(Vec::len).sum()
    }

    /// The chunks, in order, for reading back.
    ///
    /// # Errors
    /// When the file cannot be rewound.
    pub fn into_chunks(mut self) -> io::Result<Chunks> {
        if let Some(f) = &mut self.file {
            f.flush()?;
            f.seek(SeekFrom::Start(0))?;
        }
        Ok(Chunks {
            file: self.file,
            in_file: self.in_file.into_iter(),
            in_memory: self.in_memory.into_iter(),
        })
    }
}

/// The chunks of a [`Spool`], read back in order (each read from the file allocates its
/// chunk, one at a time).
#[derive(Debug)]
pub struct Chunks {
    file: Option<File>,
    in_file: std::vec::IntoIter<usize>,
    in_memory: std::vec::IntoIter<Vec<u8>>,
}

impl Chunks {
    /// How many chunks are left.
    pub fn len(&self) -> usize {
        self.in_file.len() + self.in_memory.len()
    }

    /// Whether none is left.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Iterator for Chunks {
    type Item = io::Result<Vec<u8>>;

    fn next(&mut self) -> Option<Self::Item> {
        if let Some(n) = self.in_file.next() {
            let mut chunk = vec![0u8; n];
            let read = match &mut self.file {
                Some(f) => f.read_exact(&mut chunk),
                None => Err(io::Error::other("the spool's file is gone")),
            };
            return Some(read.map(|()| chunk));
        }
        self.in_memory.next().map(Ok)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.len(), Some(self.len()))
    }
}

impl ExactSizeIterator for Chunks {}

#[cfg(test)]
mod tests {
    use super::*;

    /// Chunks come back in order, bit for bit, from the file and from memory.
    #[test]
    fn chunks_come_back_in_order() {
        let chunks: Vec<Vec<u8>> = (0..7u8)
            .map(|k| (0..1000 * k as usize + 3).map(|i| (i as u8) ^ k).collect())
            .collect();
        let mut s = Spool::default();
        for c in &chunks[..4] {
            s.push(c.clone());
        }
        assert!(s.file.is_some(), "a temporary file");
        assert_eq!(s.bytes_in_memory(), 0);
        // from here on the file "fails": later chunks stay in memory, after the file's
        s.failed = true;
        for c in &chunks[4..] {
            s.push(c.clone());
        }
        assert_eq!(s.bytes(), chunks.iter().map(Vec::len).sum::<usize>());
        assert_eq!(
            s.bytes_in_memory(),
            chunks[4..].iter().map(Vec::len).sum::<usize>()
        );
        let back = s.into_chunks().unwrap();
        assert_eq!(back.len(), 7);
        let back: Vec<Vec<u8>> = back.map(Result::unwrap).collect();
        assert_eq!(back, chunks);
    }

    /// An empty spool has no chunk and makes no file.
    #[test]
    fn an_empty_spool_is_empty() {
        let s = Spool::default();
        assert!(s.file.is_none());
        assert!(s.into_chunks().unwrap().is_empty());
    }
}
