//! File I/O (feature `io`): scattered data files in, surface files out, so that a program
//! goes from file to file with this crate alone.
//!
//! - Reading ([`read_points`], [`Format`]): CSV/TSV with a header, whitespace `.xyz`, PLY
//!   (ascii and binary), legacy VTK, VTK XML (`.vtp`, `.vtu`; raw, base64 or zlib-compressed)
//!   and NumPy `.npy`. Errors ([`InputError`]) name the file and the [`Location`] (line,
//!   field, byte, point) where it broke. Inputs are bounded by what the file holds: a count
//!   declared in a header never allocates more than the bytes that follow can fill.
//! - Writing ([`FileSink`], [`PlyPointWriter`], [`PlyMeshWriter`], [`VtpWriter`]): streamed,
//!   in bounded memory, each file under a temporary name renamed when complete
//!   ([`AtomicFile`]); [`install_signal_cleanup`] removes the temporary files on SIGINT and
//!   SIGTERM. [`OutputFormat`] refuses an extension the writers do not make.
//!
//! # Examples
//! ```
//! use isoscatter::io::{read_points, FileSink, ReadOptions};
//! use isoscatter::{Options, Params, ScatteredData};
//!
//! let dir = std::env::temp_dir().join(format!("isoscatter-doc-io-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let csv = dir.join("data.csv");
//! let mut text = String::from("x,y,z,rho\n");
//! for i in 0..1000u32 {
//!     let [x, y, z] = [i % 10, (i / 10) % 10, i / 100].map(|k| k as f64 / 9.0);
//!     text += &format!("{x},{y},{z},{}\n", x + y + z);
//! }
//! std::fs::write(&csv, text)?;
//!
//! let opts = ReadOptions { value: Some("rho".into()), ..Default::default() };
//! let table = read_points(&csv, &opts)?;
//! let data = ScatteredData::new(table.positions, table.values)?;
//! let mut sink = FileSink::new(vec![dir.join("surface.vtp")], None, vec![]);
//! isoscatter::extract_into(&data, &[1.5], &Params::default(), &mut sink, Options::default())?;
//! assert!(sink.counts()[0] > 0);
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod read;
mod write;

pub use read::*;
pub use write::*;
