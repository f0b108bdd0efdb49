//! [`CliError`]: everything the command can fail with, and its exit code.

use std::path::PathBuf;

use isoscatter::core::DataError;

use isoscatter::io::InputError;

/// A failure of a command. [`exit_code`](Self::exit_code) is 2 for usage errors, 1 otherwise.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CliError {
    /// The command line is wrong (exit code 2).
    #[error("{0}")]
    Usage(String),
    /// An input file could not be read.
    #[error(transparent)]
    Input(#[from] InputError),
    /// The data in a file is not usable (too few points, coplanar, …).
    #[error("{}: {source}", path.display())]
    Data {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: DataError,
    },
    /// The values are at a scale the projection cannot work at (it squares gradients, which
    /// overflow above about 1e150 and underflow below 1e-150): values beyond 1e100 in
    /// magnitude, or spanning less than 1e-100.
    #[error(
        "{}: the values lie in [{lo:e}, {hi:e}]: the surface projection needs values of \
         magnitude at most {max:e} spanning at least {min:e} (it squares gradients); scale the \
         values and the isovalues alike (e.g. by {hint})",
        path.display(),
        min = VALUE_SCALE.0,
        max = VALUE_SCALE.1,
        hint = value_scale_hint(*lo, *hi)
    )]
    ValueScale {
        /// The file.
        path: PathBuf,
        /// The smallest value.
        lo: f64,
        /// The largest value.
        hi: f64,
    },
    /// A parameter is out of range.
    #[error("{0}")]
    Params(DataError),
    /// An output file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The isosurface pipeline failed.
    #[error("isosurface extraction failed")]
    Pipeline(#[source] isoscatter::Error),
    /// The 2D (isoline) pipeline failed.
    #[error("isoline extraction failed")]
    Plane(#[source] isoscatter::plane::PlaneError),
    /// Threads could not be started.
    #[error("cannot start the worker threads: {0}")]
    Threads(String),
    /// A feature this build does not have yet.
    #[error("{0}")]
    NotAvailable(String),
}

impl CliError {
    /// The process exit code: 2 for usage errors, 1 for every other failure.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_) => 2,
            _ => 1,
        }
    }

    pub(crate) fn write(path: &std::path::Path, source: std::io::Error) -> Self {
        CliError::Write {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The values' scale the surface projection works at: the span of the values (when not
/// constant) must be at least the first, their magnitude at most the second.
pub const VALUE_SCALE: (f64, f64) = (1e-100, 1e100);

/// A power of ten that brings values in `[lo, hi]` to about unit scale, as text (`1e-200`).
pub fn value_scale_hint(lo: f64, hi: f64) -> String {
    let m = lo.abs().max(hi.abs()).max(hi - lo);
    let k = if m > 0.0 && m.is_finite() {
        -(m.log10().round() as i32)
    } else {
        0
    };
    format!("1e{k}")
}
