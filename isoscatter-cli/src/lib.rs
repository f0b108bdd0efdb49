//! # isoscatter-cli
//!
//! The `isoscatter` command: scattered data files in, isosurfaces and pictures out. It is also
//! a library, so that tests (and other programs) run it in process with [`run`].
//!
//! ```text
//! isoscatter extract INPUT --iso V [--iso V2 ...] -o OUT.ply [options for every parameter]
//! isoscatter demo [-o DIR] [--data buckyball|silicium|head|franke]
//! isoscatter render SURFACE.ply -o OUT.png [--size WxH] [--view DIR] [--color normal|value|uniform]
//! isoscatter info INPUT
//! ```
//!
//! ## Files
//! The readers and writers are the library's ([`isoscatter::io`], feature `io`); this crate
//! keeps no I/O of its own.
//! - Input, by extension or `--format`: CSV/TSV with a header (`--columns`, `--value`),
//!   whitespace `.xyz`, PLY ascii and binary, legacy VTK, VTK XML `.vtp`/`.vtu`, NumPy `.npy`
//!   (`--value NAME` picks the property, array or field).
//! - Output, by extension: binary little-endian PLY (`x y z nx ny nz radius value`) or VTK
//!   XML PolyData `.vtp` (`Normals`, `radius`, `value`, vertex cells or polygons), streamed
//!   to a temporary file and renamed when complete; other extensions are refused. PNG
//!   pictures ([`render`]).
//!
//! 2D input (`x,y,value` columns in CSV/TSV, three numbers a line in `.xyz`) gives isolines
//! instead: `extract IN.csv --iso V -o OUT.csv [--plot MAP.svg] [--plot MAP.png]`.
//!
//! ## Exit codes
//! 0 done, 1 failure (unreadable or invalid input, failed write, failed extraction), 2 usage.
//!
//! ## Example
//! ```
//! let dir = std::env::temp_dir().join(format!("isoscatter-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! let csv = dir.join("pts.csv");
//! let mut text = String::from("x,y,z,value\n");
//! for i in 0..64 {
//!     let (x, y, z) = ((i % 4) as f64, ((i / 4) % 4) as f64, (i / 16) as f64);
//!     text.push_str(&format!("{x},{y},{z},{}\n", x + y + z));
//! }
//! std::fs::write(&csv, text)?;
//! let code = isoscatter_cli::run(["isoscatter", "-q", "info", csv.to_str().unwrap()]);
//! assert_eq!(code, 0);
//! assert_eq!(isoscatter_cli::run(["isoscatter", "info"]), 2); // missing INPUT: usage error
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), std::io::Error>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod args;
mod choices;
mod cli;
mod commands;
mod data_info;
mod error;
#[doc(hidden)]
pub mod fuzz;
mod limits;
mod out;
mod paths;
mod pipeline;
mod plane;
mod progress;
mod render;

pub use cli::{run, run_with};
pub use error::CliError;
pub use render::{render, ColorMode, Image, RenderOptions};

/// Pieces of the command for programs that build a command of their own on the same
/// arguments (the MPI example, `examples/mpi_extract.rs`): the subcommands' arguments, the
/// readers' options, the method's parameters, the output naming and the pipeline's job and
/// sink. Not a stable API: it follows the command's needs.
pub mod internals {
    pub use crate::args::{params, read_options, InputArgs, ParamArgs};
    pub use crate::choices::DataSet;
    pub use crate::commands::demo::DemoArgs;
    pub use crate::commands::extract::{output_path, ExtractArgs};
    pub use crate::paths::write_json;
    pub use crate::pipeline::{file_sink, precision_for, sink, table1, Job, Outcome};
}
