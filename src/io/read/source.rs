//! [`Source`]: an input stream (a file, or standard input for `-`) opened once, with a UTF-8
//! byte order mark skipped, lines bounded in length, and a prefix that can be looked at (to
//! tell 2D from 3D data, or a format from its first bytes) without reading the stream twice.

use std::io::{self, BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

use super::{InputError, Location};

/// The longest line the text readers accept (1 MiB): a longer one is an error, so that a file
/// without line breaks (`/dev/zero`, a binary file read as text) cannot exhaust the memory.
pub const MAX_LINE: usize = 1 << 20;

const BOM: &[u8] = b"\xEF\xBB\xBF";

/// The error carried by an `io::Error` when a line is longer than [`MAX_LINE`].
#[derive(Debug)]
pub(crate) struct LineTooLong {
    pub(crate) line: u64,
}

impl std::fmt::Display for LineTooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {} is longer than {} bytes", self.line, MAX_LINE)
    }
}

impl std::error::Error for LineTooLong {}

/// A reader that fails once a line grows past its limit (when one is set).
struct LineLimit<R> {
    inner: R,
    run: usize,
    line: u64,
    limit: Option<usize>,
}

impl<R: Read> Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        if let Some(limit) = self.limit {
            let mut segments = buf[..n].split(|&b| b == b'\n');
            let mut first = true;
            let mut last = 0;
            // every segment but the last ends with a line break
            let count = buf[..n].iter().filter(|&&b| b == b'\n').count();
            for (k, s) in segments.by_ref().enumerate() {
                let len = if first { self.run + s.len() } else { s.len() };
                first = false;
                if len > limit {
                    return Err(io::Error::other(LineTooLong {
                        line: self.line + k as u64 + 1,
                    }));
                }
                last = len;
            }
            self.line += count as u64;
            self.run = last;
        }
        Ok(n)
    }
}

/// An input stream opened once: see the module docs.
pub struct Source<'a> {
    name: PathBuf,
    prefix: Vec<u8>,
    pos: usize,
    inner: BufReader<LineLimit<Box<dyn Read + 'a>>>,
    size: Option<u64>,
}

impl std::fmt::Debug for Source<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Source")
            .field("name", &self.name)
            .field("size", &self.size)
            .finish_non_exhaustive()
    }
}

impl<'a> Source<'a> {
    /// Opens `path`, or standard input for `-`.
    ///
    /// # Errors
    /// [`InputError::Io`] when the file cannot be opened or is a folder.
    pub fn open(path: &Path) -> Result<Source<'static>, InputError> {
        if path.as_os_str() == "-" {
            return Source::from_reader(Path::new("<stdin>"), Box::new(io::stdin()), None);
        }
        let f = std::fs::File::open(path).map_err(|e| InputError::io(path, e))?;
        let m = f.metadata().map_err(|e| InputError::io(path, e))?;
        if m.is_dir() {
            return Err(InputError::io(
                path,
                io::Error::new(io::ErrorKind::IsADirectory, "is a directory"),
            ));
        }
        let size = m.is_file().then_some(m.len());
        Source::from_reader(path, Box::new(f), size)
    }

    /// A source reading `r`, named `name` in messages; `size` is its length when known.
    ///
    /// # Errors
    /// When the first bytes cannot be read.
    pub fn from_reader(
        name: &Path,
        r: Box<dyn Read + 'a>,
        size: Option<u64>,
    ) -> Result<Self, InputError> {
        let mut s = Source {
            name: name.to_path_buf(),
            prefix: Vec::new(),
            pos: 0,
            inner: BufReader::new(LineLimit {
                inner: r,
                run: 0,
                line: 0,
                limit: Some(MAX_LINE),
            }),
            size,
        };
        // skip a byte order mark
        let mut head = Vec::with_capacity(3);
        (&mut s.inner)
            .take(3)
            .read_to_end(&mut head)
            .map_err(|e| s.error(e))?;
        if head == BOM {
            if let Some(n) = s.size.as_mut() {
                *n = n.saturating_sub(3);
            }
        } else {
            s.prefix = head;
        }
        Ok(s)
    }

    /// The name used in messages (`<stdin>` for standard input).
    pub fn name(&self) -> &Path {
        &self.name
    }

    /// The number of bytes of a regular file (after a byte order mark), if known.
    pub fn size(&self) -> Option<u64> {
        self.size
    }

    /// Lifts the line-length limit (for binary payloads, after a text header).
    pub fn unlimit_lines(&mut self) {
        self.inner.get_mut().limit = None;
    }

    /// Whether the stream holds no byte at all (after a byte order mark).
    ///
    /// # Errors
    /// When reading fails.
    pub fn is_empty(&mut self) -> Result<bool, InputError> {
        let e = self.fill_buf().map(|b| b.is_empty());
        e.map_err(|e| self.error(e))
    }

    /// The first line that is not blank and not a `#` comment, read into the prefix (so the
    /// readers still see it); `None` at the end of the stream or when the start is not text.
    ///
    /// # Errors
    /// When reading fails (a line longer than [`MAX_LINE`] among them).
    pub fn first_data_line(&mut self) -> Result<Option<String>, InputError> {
        let mut start = self.pos;
        loop {
            // complete lines already in the prefix
            while let Some(i) = self.prefix[start..].iter().position(|&b| b == b'\n') {
                let l = &self.prefix[start..start + i];
                start += i + 1;
                match std::str::from_utf8(l) {
                    Ok(t) => {
                        let t = t.trim();
                        if !t.is_empty() && !t.starts_with('#') {
                            return Ok(Some(t.to_string()));
                        }
                    }
                    Err(_) => return Ok(None),
                }
            }
            let mut more = Vec::new();
            let n = self
                .inner
                .read_until(b'\n', &mut more)
                .map_err(|e| self.error(e))?;
            if n == 0 {
                // the last line has no line break
                let l = &self.prefix[start..];
                return Ok(match std::str::from_utf8(l) {
                    Ok(t) if !t.trim().is_empty() && !t.trim().starts_with('#') => {
                        Some(t.trim().to_string())
                    }
                    _ => None,
                });
            }
            self.prefix.extend_from_slice(&more);
        }
    }

    /// The first bytes of the stream (at most `n`), read into the prefix.
    ///
    /// # Errors
    /// When reading fails.
    pub fn peek(&mut self, n: usize) -> Result<&[u8], InputError> {
        while self.prefix.len() - self.pos < n {
            let mut more = vec![0u8; n - (self.prefix.len() - self.pos)];
            let k = self.inner.read(&mut more).map_err(|e| self.error(e))?;
            if k == 0 {
                break;
            }
            self.prefix.extend_from_slice(&more[..k]);
        }
        let end = (self.pos + n).min(self.prefix.len());
        Ok(&self.prefix[self.pos..end])
    }

    /// Reads the rest of the stream into memory.
    ///
    /// # Errors
    /// When reading fails.
    pub fn read_all(&mut self) -> Result<Vec<u8>, InputError> {
        let mut v = Vec::with_capacity(self.size.unwrap_or(0).min(1 << 30) as usize);
        self.read_to_end(&mut v).map_err(|e| self.error(e))?;
        Ok(v)
    }

    /// The input error for an I/O error of this source (a line too long becomes a
    /// [`InputError::Malformed`] naming the line).
    pub(crate) fn error(&self, e: io::Error) -> InputError {
        fix_line_error(InputError::io(&self.name, e), &self.name)
    }
}

/// Turns an I/O error that carries [`LineTooLong`] into a malformed-file error at that line.
pub(crate) fn fix_line_error(e: InputError, path: &Path) -> InputError {
    if let InputError::Io { source, .. } = &e {
        if let Some(l) = source
            .get_ref()
            .and_then(|r| r.downcast_ref::<LineTooLong>())
        {
            return InputError::malformed(
                path,
                Location::Line(l.line),
                format!(
                    "a line longer than {MAX_LINE} bytes (1 MiB): not a text file of this \
                     format?"
                ),
            );
        }
    }
    e
}

impl Read for Source<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.pos < self.prefix.len() {
            let n = buf.len().min(self.prefix.len() - self.pos);
            buf[..n].copy_from_slice(&self.prefix[self.pos..self.pos + n]);
            self.pos += n;
            return Ok(n);
        }
        self.inner.read(buf)
    }
}

impl BufRead for Source<'_> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.pos < self.prefix.len() {
            return Ok(&self.prefix[self.pos..]);
        }
        self.inner.fill_buf()
    }
    fn consume(&mut self, amt: usize) {
        if self.pos < self.prefix.len() {
            self.pos = (self.pos + amt).min(self.prefix.len());
        } else {
            self.inner.consume(amt)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn src(b: &[u8]) -> Source<'_> {
        Source::from_reader(Path::new("t"), Box::new(b), None).unwrap()
    }

    #[test]
    fn bom_is_skipped_and_the_prefix_replayed() {
        let mut s = src(b"\xEF\xBB\xBF# c\n\nx,y,v\n1,2,3\n");
        assert_eq!(s.first_data_line().unwrap().as_deref(), Some("x,y,v"));
        let mut all = String::new();
        s.read_to_string(&mut all).unwrap();
        assert_eq!(all, "# c\n\nx,y,v\n1,2,3\n");
        let mut s = src(b"ab");
        assert_eq!(s.peek(5).unwrap(), b"ab");
        assert_eq!(s.first_data_line().unwrap().as_deref(), Some("ab"));
        assert!(src(b"").is_empty().unwrap());
        assert!(src(b"\xEF\xBB\xBF").is_empty().unwrap());
    }

    #[test]
    fn long_lines_are_refused() {
        let long = vec![b'1'; MAX_LINE + 10];
        let mut s = src(&long);
        let e = s.first_data_line().unwrap_err();
        assert_eq!(e.location(), Some(Location::Line(1)), "{e}");
        let mut ok = vec![b'1'; MAX_LINE];
        ok.push(b'\n');
        ok.extend_from_slice(&long);
        let mut s = src(&ok);
        let mut v = Vec::new();
        let e = s.read_to_end(&mut v).unwrap_err();
        let e = fix_line_error(InputError::io(Path::new("t"), e), Path::new("t"));
        assert_eq!(e.location(), Some(Location::Line(2)), "{e}");
        let mut s = src(&long);
        s.unlimit_lines();
        let mut v = Vec::new();
        s.read_to_end(&mut v).unwrap();
    }
}
