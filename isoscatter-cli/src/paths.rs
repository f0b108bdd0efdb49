//! Checks of the output paths, made before any work is done: every output's folder exists and
//! is writable, no output is a folder, and no output is the input or another output (compared
//! by canonical path and by device and inode, so that links and `./` spellings are caught).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::CliError;
use isoscatter::io::Destination;

/// One output of a command: the option that named it (`-o`, `--mesh`, …) and its path.
#[derive(Clone, Debug)]
pub struct Output {
    /// The option, for messages.
    pub flag: &'static str,
    /// The path as given (or as derived, `OUT-iso<V>.ply`).
    pub path: PathBuf,
}

impl Output {
    /// An output named by `flag`.
    pub fn new(flag: &'static str, path: impl Into<PathBuf>) -> Self {
        Self {
            flag,
            path: path.into(),
        }
    }
}

/// What identifies a file: its device and inode when it exists, else its canonical path (the
/// canonical folder joined with the name).
#[derive(Clone, Debug, PartialEq, Eq)]
enum Identity {
    Stdout,
    Inode(u64, u64),
    Path(PathBuf),
}

fn identity_of_existing(p: &Path) -> Option<(Identity, bool)> {
    use std::os::unix::fs::{FileTypeExt, MetadataExt};
    let m = std::fs::metadata(p).ok()?;
    Some((
        Identity::Inode(m.dev(), m.ino()),
        m.file_type().is_char_device(),
    ))
}

fn canonical_new(p: &Path) -> PathBuf {
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let dir = std::fs::canonicalize(parent).unwrap_or_else(|_| parent.to_path_buf());
    match p.file_name() {
        Some(n) => dir.join(n),
        None => dir,
    }
}

/// The folder a new file at `p` goes into.
fn folder_of(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Whether a file can be created in `dir`: by creating (and removing) a temporary file there,
/// as the outputs will (registered, so that a signal does not leave it behind).
fn probe_writable(dir: &Path) -> std::io::Result<()> {
    isoscatter::io::AtomicFile::create(&dir.join("isoscatter-probe")).map(drop)
}

fn display(p: &Path) -> String {
    if p.as_os_str() == "-" {
        "- (standard output)".into()
    } else {
        p.display().to_string()
    }
}

/// Checks `outputs` against each other and against `inputs` (files read by the command; `-`
/// for standard input is skipped).
///
/// # Errors
/// [`CliError::Usage`] when an output is an input or another output, or names a folder;
/// [`CliError::Write`] when its folder does not exist or is not writable.
pub fn check_outputs(inputs: &[&Path], outputs: &[Output]) -> Result<(), CliError> {
    let mut seen: Vec<(Identity, &Output, bool)> = Vec::new();
    let inputs: Vec<(Identity, &Path)> = inputs
        .iter()
        .filter(|p| p.as_os_str() != "-")
        .filter_map(|p| identity_of_existing(p).map(|(i, _)| (i, *p)))
        .collect();
    for o in outputs {
        let dest = Destination::of(&o.path).map_err(|e| match e.kind() {
            std::io::ErrorKind::IsADirectory | std::io::ErrorKind::InvalidInput => {
                CliError::Usage(format!("{} {}: {e}", o.flag, display(&o.path)))
            }
            _ => CliError::write(&o.path, e),
        })?;
        let (ids, device) = match &dest {
            Destination::Stdout => (vec![Identity::Stdout], false),
            Destination::Special(t) => {
                let (i, dev) = identity_of_existing(t).ok_or_else(|| {
                    CliError::write(&o.path, std::io::Error::other("cannot be opened"))
                })?;
                (vec![i], dev)
            }
            Destination::File(t) => {
                let mut ids = vec![Identity::Path(canonical_new(t))];
                if let Some((i, _)) = identity_of_existing(t) {
                    ids.push(i);
                } else {
                    let dir = folder_of(t);
                    match std::fs::metadata(&dir) {
                        Ok(m) if m.is_dir() => {}
                        Ok(_) => {
                            return Err(CliError::write(
                                &o.path,
                                std::io::Error::other(format!("{} is not a folder", dir.display())),
                            ))
                        }
                        Err(e) => {
                            return Err(CliError::write(
                                &o.path,
                                std::io::Error::new(
                                    e.kind(),
                                    format!("no such folder {}", dir.display()),
                                ),
                            ))
                        }
                    }
                }
                probe_writable(&folder_of(t)).map_err(|e| {
                    CliError::write(
                        &o.path,
                        std::io::Error::new(
                            e.kind(),
                            format!("folder {} is not writable: {e}", folder_of(t).display()),
                        ),
                    )
                })?;
                (ids, false)
            }
        };
        if matches!(dest, Destination::Stdout | Destination::Special(_)) {
            probe_writable(&std::env::temp_dir()).map_err(|e| {
                CliError::write(
                    &o.path,
                    std::io::Error::new(
                        e.kind(),
                        format!(
                            "the temporary folder {} (where output to a device, a pipe or \
                             standard output is spooled) is not writable: {e}",
                            std::env::temp_dir().display()
                        ),
                    ),
                )
            })?;
        }
        for id in &ids {
            if let Some((_, p)) = inputs.iter().find(|(i, _)| i == id) {
                return Err(CliError::Usage(format!(
                    "{} {}: is the input {}; choose another output",
                    o.flag,
                    display(&o.path),
                    p.display()
                )));
            }
            // the same device twice (`/dev/null`) loses nothing
            if let Some((_, other, _)) = seen.iter().find(|(i, _, d)| i == id && !(*d && device)) {
                return Err(CliError::Usage(format!(
                    "{} {} and {} {} are the same file; give each output its own path",
                    other.flag,
                    display(&other.path),
                    o.flag,
                    display(&o.path)
                )));
            }
        }
        for id in ids {
            seen.push((id, o, device));
        }
    }
    Ok(())
}

/// Whether `p` is written directly rather than through a temporary file and a rename: `-`, a
/// device or a FIFO (after symbolic links).
pub fn is_special(p: &Path) -> bool {
    matches!(
        Destination::of(p),
        Ok(Destination::Stdout | Destination::Special(_))
    )
}

/// Writes `v` as pretty JSON to `path` through a temporary name.
///
/// # Errors
/// [`CliError`] naming the path when it cannot be written.
pub fn write_json(path: &Path, v: &serde_json::Value) -> Result<(), CliError> {
    let mut f = isoscatter::io::AtomicFile::create(path).map_err(|e| CliError::write(path, e))?;
    let s = serde_json::to_string_pretty(v).expect("JSON values serialize");
    f.file()
        .write_all(s.as_bytes())
        .and_then(|_| f.file().write_all(b"\n"))
        .map_err(|e| CliError::write(path, e))?;
    f.commit().map_err(|e| CliError::write(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_must_differ_from_inputs_and_each_other() {
        let d = std::env::temp_dir().join(format!("isoscatter-paths-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let input = d.join("in.csv");
        std::fs::write(&input, "x").unwrap();
        let o = |f, p: &Path| Output::new(f, p);
        assert!(check_outputs(&[&input], &[o("-o", &d.join("a.ply"))]).is_ok());
        let e = check_outputs(&[&input], &[o("-o", &input)]).unwrap_err();
        assert!(e.to_string().contains("is the input"), "{e}");
        // the input spelled differently
        let e = check_outputs(&[&input], &[o("-o", &d.join(".").join("in.csv"))]).unwrap_err();
        assert!(e.to_string().contains("is the input"), "{e}");
        let e = check_outputs(
            &[&input],
            &[o("-o", &d.join("a.ply")), o("--mesh", &d.join("a.ply"))],
        )
        .unwrap_err();
        assert!(e.to_string().contains("same file"), "{e}");
        let e = check_outputs(
            &[],
            &[o("-o", Path::new("-")), o("--report", Path::new("-"))],
        )
        .unwrap_err();
        assert!(e.to_string().contains("same file"), "{e}");
        let e = check_outputs(&[], &[o("-o", &d.join("no/such/a.ply"))]).unwrap_err();
        assert_eq!(e.exit_code(), 1);
        assert!(e.to_string().contains("no such folder"), "{e}");
        let e = check_outputs(&[], &[o("-o", &d)]).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        if Path::new("/dev/null").exists() {
            let null = Path::new("/dev/null");
            assert!(check_outputs(&[], &[o("-o", null), o("--report", null)]).is_ok());
            assert!(is_special(null));
        }
        assert!(!is_special(&input));
        std::fs::remove_dir_all(&d).unwrap();
    }
}
