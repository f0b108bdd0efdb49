//! [`AtomicFile`]: a file written under a temporary name beside its destination and renamed
//! onto it when complete, so that an interrupted run leaves no half-written file.

use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};

/// A file being written to a temporary path (`.NAME.tmp-PID` in the destination's folder).
/// [`commit`](Self::commit) renames it onto the destination; dropping it uncommitted removes
/// the temporary file.
#[derive(Debug)]
pub struct AtomicFile {
    file: Option<File>,
    tmp: PathBuf,
    dest: PathBuf,
}

impl AtomicFile {
    /// Creates the temporary file for `dest`.
    ///
    /// # Errors
    /// When the temporary file cannot be created (missing folder, permissions).
    pub fn create(dest: &Path) -> io::Result<Self> {
        let name = dest
            .file_name()
            .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file path"))?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(name);
        tmp_name.push(format!(".tmp-{}", std::process::id()));
        let tmp = dest.with_file_name(tmp_name);
        let file = File::create(&tmp)?;
        Ok(Self {
            file: Some(file),
            tmp,
            dest: dest.to_path_buf(),
        })
    }

    /// The open temporary file.
    pub fn file(&mut self) -> &mut File {
        self.file.as_mut().expect("open until committed")
    }

    /// The destination path.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// The temporary path.
    pub fn tmp_path(&self) -> &Path {
        &self.tmp
    }

    /// Flushes the file to disk and renames it onto the destination.
    ///
    /// # Errors
    /// When syncing or renaming fails (the temporary file is then removed).
    pub fn commit(mut self) -> io::Result<()> {
        let file = self.file.take().expect("open until committed");
        file.sync_all()?;
        drop(file);
        std::fs::rename(&self.tmp, &self.dest)
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    #[test]
    fn committed_file_appears_and_dropped_file_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("isoscatter-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let dest = dir.join("out.txt");
        let mut f = AtomicFile::create(&dest).unwrap();
        f.file().write_all(b"hello").unwrap();
        assert!(!dest.exists(), "nothing at the destination before commit");
        let tmp = f.tmp_path().to_path_buf();
        assert!(tmp.exists());
        f.commit().unwrap();
        assert_eq!(std::fs::read(&dest).unwrap(), b"hello");
        assert!(!tmp.exists());

        let other = dir.join("half.txt");
        let mut g = AtomicFile::create(&other).unwrap();
        g.file().write_all(b"half").unwrap();
        let tmp = g.tmp_path().to_path_buf();
        drop(g);
        assert!(
            !other.exists() && !tmp.exists(),
            "an abandoned write leaves no file"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
