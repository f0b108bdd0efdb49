//! [`AtomicFile`]: a file written under a temporary name beside its destination and renamed
//! onto it when complete, so that an interrupted run leaves no half-written file; and the
//! registry of live temporary files that [`install_signal_cleanup`] empties on SIGINT and
//! SIGTERM.
//!
//! What a destination path is decides how it is written:
//! - a regular file, or a path that does not exist yet: a temporary `.NAME.tmp-PID` in the same
//!   folder, renamed onto it by [`AtomicFile::commit`] (the old file's permissions kept);
//! - a symbolic link: the same, in the folder of the file it points to (resolved through every
//!   link), so that the link keeps pointing at its target;
//! - `-` (standard output), a device (`/dev/null`, `/dev/full`), a FIFO: never replaced. The
//!   writers need to seek (to patch counts in headers), so the bytes are spooled to a temporary
//!   file in the system's temporary folder and copied into the destination, opened for writing
//!   as it is, at commit.

use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The temporary files of this process that are not yet renamed or removed.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

fn unregister(list: &mut Vec<PathBuf>, p: &Path) {
    if let Some(i) = list.iter().position(|q| q == p) {
        list.swap_remove(i);
    }
}

/// Registers `p`, a temporary file of this process, for removal on SIGINT and SIGTERM.
pub(crate) fn register_temporary(p: &Path) {
    live().push(p.to_path_buf());
}

/// Forgets `p` (removed or renamed by its owner).
pub(crate) fn unregister_temporary(p: &Path) {
    unregister(&mut live(), p);
}

/// Removes every temporary file this process has open (called on SIGINT and SIGTERM).
/// Returns how many were removed.
pub fn remove_temporaries() -> usize {
    let mut list = live();
    let n = list
        .iter()
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count();
    list.clear();
    n
}

/// Installs handlers of SIGINT and SIGTERM that remove the live temporary files and exit with
/// 130 (SIGINT) or 143 (SIGTERM), the shells' convention. Call it once, from `main`.
///
/// # Errors
/// When the handlers cannot be registered.
pub fn install_signal_cleanup() -> io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new()
        .name("isoscatter-signals".into())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                // Keep the registry locked until the process is gone: no temporary file can
                // be created (or renamed) after this point.
                let _guard = {
                    let mut list = live();
                    for p in list.iter() {
                        let _ = std::fs::remove_file(p);
                    }
                    list.clear();
                    list
                };
                std::process::exit(128 + sig);
            }
        })?;
    Ok(())
}

/// Where the bytes of an [`AtomicFile`] end up.
#[derive(Debug)]
enum Target {
    /// Renamed onto this regular file (symbolic links resolved).
    Replace(PathBuf),
    /// Copied into the process's standard output.
    Stdout,
    /// Copied into this special file (device, FIFO), opened as it is.
    Special(PathBuf),
}

/// What a destination path is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Destination {
    /// `-`: standard output.
    Stdout,
    /// A regular file or a path that does not exist yet (symbolic links resolved): written
    /// through a temporary file and a rename.
    File(PathBuf),
    /// A device or a FIFO (symbolic links resolved): written to, never replaced.
    Special(PathBuf),
}

impl Destination {
    /// Classifies `dest`, following symbolic links to the file they point to.
    ///
    /// # Errors
    /// When `dest` is a folder, a socket, a loop of symbolic links, or has no file name.
    pub fn of(dest: &Path) -> io::Result<Self> {
        if dest.as_os_str() == "-" {
            return Ok(Destination::Stdout);
        }
        let target = resolve_links(dest)?;
        match std::fs::metadata(&target) {
            Ok(m) if m.is_dir() => Err(io::Error::new(
                io::ErrorKind::IsADirectory,
                "is a directory",
            )),
            Ok(m) if m.is_file() => Ok(Destination::File(target)),
            Ok(m) => {
                use std::os::unix::fs::FileTypeExt;
                if m.file_type().is_socket() {
                    Err(io::Error::new(
                        io::ErrorKind::InvalidInput,
                        "is a socket, not a file",
                    ))
                } else {
                    Ok(Destination::Special(target))
                }
            }
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                if target.file_name().is_none() {
                    return Err(io::Error::new(
                        io::ErrorKind::InvalidInput,
                        "not a file path",
                    ));
                }
                Ok(Destination::File(target))
            }
            Err(e) => Err(e),
        }
    }
}

/// `p` with every symbolic link of its last component followed (relative links resolved
/// against the link's folder); `p` itself when it is no link or does not exist.
pub fn resolve_links(p: &Path) -> io::Result<PathBuf> {
    let mut p = p.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let t = std::fs::read_link(&p)?;
                p = if t.is_absolute() {
                    t
                } else {
                    p.parent().unwrap_or(Path::new("")).join(t)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// The temporary name `.NAME.tmp-PID` (then `.NAME.tmp-PID.K`) beside `target`.
fn tmp_name(target: &Path, k: u32) -> io::Result<PathBuf> {
    let name = target
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file path"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    if k > 0 {
        tmp_name.push(format!(".{k}"));
    }
    Ok(target.with_file_name(tmp_name))
}

/// Creates a new temporary file for `target` (a fresh name, never an existing file) and
/// registers it, both under the registry's lock, so that a signal never leaves it behind.
fn create_tmp(target: &Path) -> io::Result<(File, PathBuf)> {
    let mut list = live();
    for k in 0..1000 {
        let tmp = tmp_name(target, k)?;
        match File::options()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => {
                list.push(tmp.clone());
                return Ok((f, tmp));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        "no free temporary name",
    ))
}

/// A file being written to a temporary path (`.NAME.tmp-PID` in the destination's folder, or a
/// spool file in the temporary folder for special destinations: see the module docs).
/// [`commit`](Self::commit) moves it onto the destination; dropping it uncommitted removes
/// the temporary file.
#[derive(Debug)]
pub struct AtomicFile {
    file: File,
    tmp: PathBuf,
    dest: PathBuf,
    target: Target,
    done: bool,
}

static SPOOLS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);

impl AtomicFile {
    /// Creates the temporary file for `dest`.
    ///
    /// # Errors
    /// When the temporary file cannot be created (missing folder, permissions), or `dest` is a
    /// folder or a socket.
    pub fn create(dest: &Path) -> io::Result<Self> {
        let (target, (file, tmp)) = match Destination::of(dest)? {
            Destination::File(t) => {
                let ft = create_tmp(&t)?;
                (Target::Replace(t), ft)
            }
            d => {
                let k = SPOOLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let spool = std::env::temp_dir().join(format!("isoscatter-spool-{k}"));
                let ft = create_tmp(&spool)?;
                let t = match d {
                    Destination::Stdout => Target::Stdout,
                    Destination::Special(p) => Target::Special(p),
                    Destination::File(_) => unreachable!("matched above"),
                };
                (t, ft)
            }
        };
        Ok(Self {
            file,
            tmp,
            dest: dest.to_path_buf(),
            target,
            done: false,
        })
    }

    /// The open temporary file.
    pub fn file(&mut self) -> &mut File {
        &mut self.file
    }

    /// The destination path, as given.
    pub fn dest(&self) -> &Path {
        &self.dest
    }

    /// The temporary path.
    pub fn tmp_path(&self) -> &Path {
        &self.tmp
    }

    /// Flushes the file to disk and renames it onto the destination (or, for standard output
    /// and special files, copies it into the destination).
    ///
    /// # Errors
    /// When syncing, renaming or copying fails; the temporary file is then removed and the
    /// destination left as it was (a special file may have received part of the bytes).
    pub fn commit(mut self) -> io::Result<()> {
        // on failure, Drop removes the temporary file (it was not renamed)
        self.finish()
    }

    fn finish(&mut self) -> io::Result<()> {
        match &self.target {
            Target::Replace(t) => {
                self.file.sync_all()?;
                if let Ok(m) = std::fs::metadata(t) {
                    if m.is_file() {
                        let _ = std::fs::set_permissions(&self.tmp, m.permissions());
                    }
                }
                let mut list = live();
                std::fs::rename(&self.tmp, t)?;
                unregister(&mut list, &self.tmp);
                self.done = true;
                Ok(())
            }
            Target::Stdout => {
                self.file.seek(SeekFrom::Start(0))?;
                let mut out = io::stdout().lock();
                io::copy(&mut self.file, &mut out)?;
                out.flush()
            }
            Target::Special(p) => {
                self.file.seek(SeekFrom::Start(0))?;
                let mut out = File::options().write(true).open(p)?;
                io::copy(&mut self.file, &mut out)?;
                out.flush()
            }
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if !self.done {
            let mut list = live();
            let _ = std::fs::remove_file(&self.tmp);
            unregister(&mut list, &self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("isoscatter-atomic-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn committed_file_appears_and_dropped_file_leaves_nothing() {
        let dir = dir("basic");
        let dest = dir.join("out.txt");
        let mut f = AtomicFile::create(&dest).unwrap();
        f.file().write_all(b"hello").unwrap();
        assert!(!dest.exists(), "nothing at the destination before commit");
        let tmp = f.tmp_path().to_path_buf();
        assert!(tmp.exists());
        assert!(live().contains(&tmp), "registered while live");
        f.commit().unwrap();
        assert_eq!(std::fs::read(&dest).unwrap(), b"hello");
        assert!(!tmp.exists());
        assert!(!live().contains(&tmp));

        let other = dir.join("half.txt");
        let mut g = AtomicFile::create(&other).unwrap();
        g.file().write_all(b"half").unwrap();
        let tmp = g.tmp_path().to_path_buf();
        drop(g);
        assert!(
            !other.exists() && !tmp.exists(),
            "an abandoned write leaves no file"
        );
        assert!(!live().contains(&tmp));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_rename_removes_the_temporary_file() {
        let dir = dir("rename");
        let dest = dir.join("out.txt");
        let mut f = AtomicFile::create(&dest).unwrap();
        f.file().write_all(b"x").unwrap();
        let tmp = f.tmp_path().to_path_buf();
        // a folder appears at the destination while the file is written
        std::fs::create_dir(&dest).unwrap();
        std::fs::write(dest.join("keep"), b"k").unwrap();
        assert!(f.commit().is_err());
        assert!(!tmp.exists(), "the temporary file is gone");
        assert!(dest.join("keep").exists(), "the folder is untouched");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_symlink_keeps_pointing_at_its_target() {
        let dir = dir("link");
        let sub = dir.join("sub");
        std::fs::create_dir_all(&sub).unwrap();
        let target = sub.join("real.txt");
        std::fs::write(&target, b"old").unwrap();
        let link = dir.join("link.txt");
        std::os::unix::fs::symlink("sub/real.txt", &link).unwrap();
        let mut f = AtomicFile::create(&link).unwrap();
        assert_eq!(
            f.tmp_path().parent(),
            Some(sub.as_path()),
            "temp beside the target"
        );
        f.file().write_all(b"new").unwrap();
        f.commit().unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn devices_are_written_not_replaced() {
        let null = Path::new("/dev/null");
        if !null.exists() {
            return;
        }
        let mut f = AtomicFile::create(null).unwrap();
        f.file().write_all(b"gone").unwrap();
        let tmp = f.tmp_path().to_path_buf();
        f.commit().unwrap();
        assert!(!tmp.exists());
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(null)
            .unwrap()
            .file_type()
            .is_char_device());
        assert_eq!(
            Destination::of(Path::new("-")).unwrap(),
            Destination::Stdout
        );
        assert!(Destination::of(Path::new("/")).is_err(), "a folder");
    }
}
