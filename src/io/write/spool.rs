//! [`Spool`]: a temporary file beside an output's temporary file, holding one section of the
//! output (a PLY file's faces, a VTP file's arrays) until the output is complete and the
//! section can be copied in after the ones before it. It is registered for removal on
//! SIGINT and SIGTERM, and removed when dropped, whatever happens.

use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::atomic::{register_temporary, unregister_temporary};

/// A section of an output written to its own temporary file: see the module docs.
#[derive(Debug)]
pub(crate) struct Spool {
    file: BufWriter<File>,
    path: PathBuf,
    len: u64,
}

impl Spool {
    /// Creates `<beside>.<tag>` (truncated if it exists) and registers it.
    pub(crate) fn beside(beside: &Path, tag: &str) -> io::Result<Self> {
        let mut p = beside.as_os_str().to_owned();
        p.push(".");
        p.push(tag);
        let path = PathBuf::from(p);
        let file = File::options()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&path)?;
        register_temporary(&path);
        Ok(Self {
            file: BufWriter::with_capacity(1 << 16, file),
            path,
            len: 0,
        })
    }

    /// Appends `bytes`.
    pub(crate) fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.len += bytes.len() as u64;
        self.file.write_all(bytes)
    }

    /// Bytes written so far.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }

    /// Copies everything written into `out` (at its current position).
    pub(crate) fn copy_into(&mut self, out: &mut impl Write) -> io::Result<u64> {
        self.file.flush()?;
        let f = self.file.get_mut();
        f.seek(SeekFrom::Start(0))?;
        let n = io::copy(f, out)?;
        f.seek(SeekFrom::End(0))?;
        Ok(n)
    }
}

impl Drop for Spool {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        unregister_temporary(&self.path);
    }
}
