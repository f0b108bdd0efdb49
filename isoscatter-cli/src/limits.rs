//! The guards on the command line's numbers, checked before any work: value scales, thread
//! counts, parameter ranges, and the runaway limits that `--allow-large` lifts (grid cells,
//! surface samples).

use std::path::Path;

use isoscatter::budget;
use isoscatter::core::Params;

use crate::args::ParamArgs;
use crate::error::{CliError, VALUE_SCALE};

/// Refuses values at a scale the projection cannot work at ([`VALUE_SCALE`]).
///
/// # Errors
/// [`CliError::ValueScale`] naming the file and the range.
pub fn check_value_scale(path: &Path, lo: f64, hi: f64) -> Result<(), CliError> {
    let m = lo.abs().max(hi.abs());
    let span = hi - lo;
    if m > VALUE_SCALE.1 || (span > 0.0 && span < VALUE_SCALE.0) || !span.is_finite() {
        return Err(CliError::ValueScale {
            path: path.to_path_buf(),
            lo,
            hi,
        });
    }
    Ok(())
}

/// The most threads per available core without `--allow-large`.
pub const THREADS_PER_CORE: usize = 4;

/// The most threads even with `--allow-large`.
pub const MAX_THREADS: usize = 1 << 16;

/// Checks `--threads` against the machine: at most [`THREADS_PER_CORE`] per core unless
/// `allow_large`, and never more than [`MAX_THREADS`].
///
/// # Errors
/// [`CliError::Usage`] naming the number and the limit.
pub fn check_threads(threads: Option<usize>, allow_large: bool) -> Result<(), CliError> {
    let Some(n) = threads else { return Ok(()) };
    if n == 0 {
        return Err(CliError::Usage("--threads 0: at least 1".into()));
    }
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let soft = THREADS_PER_CORE * cores;
    if n > MAX_THREADS {
        return Err(CliError::Usage(format!(
            "--threads {n}: at most {MAX_THREADS}"
        )));
    }
    if n > soft && !allow_large {
        return Err(CliError::Usage(format!(
            "--threads {n}: more than {THREADS_PER_CORE} per core ({cores} cores: at most \
             {soft}); --allow-large to go on"
        )));
    }
    Ok(())
}

pub(crate) fn with_threads<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> Result<R, CliError> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(CliError::Usage("--threads 0: at least 1".into())),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| CliError::Threads(format!("{n} threads: {e}")))?;
            Ok(pool.install(f))
        }
    }
}

/// The limits on the method's parameters that do not depend on the data (range checks and
/// the runaway limits that `allow_large` lifts).
///
/// # Errors
/// [`CliError::Usage`] naming the option and the number.
pub fn check_param_ranges(a: &ParamArgs, allow_large: bool) -> Result<(), CliError> {
    let u = |m: String| Err(CliError::Usage(m));
    let large = "; --allow-large to go on";
    if let Some(v) = a.alpha {
        if !(v.is_finite() && v > 0.0) {
            return u(format!("--alpha {v}: a positive number"));
        }
        if v > 4.0 && !allow_large {
            return u(format!(
                "--alpha {v}: spheres of more than 4 node diagonals hold most of the data at \
                 every level, and the local fits grow without bound{large}"
            ));
        }
    }
    for (flag, v) in [("--hardy-c", a.hardy_c), ("--hardy-nn", a.hardy_nn)] {
        if let Some(v) = v {
            if !(v.is_finite() && v > 0.0) {
                return u(format!("{flag} {v}: a positive number"));
            }
        }
    }
    if let Some(v) = a.newton_tol {
        if !(v.is_finite() && v > 0.0) {
            return u(format!("--newton-tol {v}: a positive number"));
        }
    }
    if let Some(v) = a.spacing {
        if !(v.is_finite() && v > 0.0) {
            return u(format!("--spacing {v}: a positive number"));
        }
    }
    if let Some(k) = a.newton_max_iterations {
        if !(1..=10_000).contains(&k) {
            return u(format!("--newton-max-iterations {k}: from 1 to 10000"));
        }
    }
    if let Some(n) = a.max_rbf_points {
        if n == 0 {
            return u("--max-rbf-points 0: at least 1".into());
        }
        if n > 2000 && !allow_large {
            return u(format!(
                "--max-rbf-points {n}: a dense local solve of more than 2000 points (O(N³) \
                 each){large}"
            ));
        }
    }
    if let (Some(lo), Some(hi)) = (a.min_rbf_points, a.max_rbf_points) {
        if lo > hi {
            return u(format!(
                "--min-rbf-points {lo}: at most --max-rbf-points {hi}"
            ));
        }
    }
    if let Some(n) = a.min_rbf_points {
        if n > 2000 && !allow_large {
            return u(format!("--min-rbf-points {n}: more than 2000{large}"));
        }
    }
    let max_level = isoscatter::core::MAX_DEPTH;
    for (flag, l) in [
        ("--binning-level", a.binning_level),
        ("--binning-min-level", a.binning_min_level),
    ] {
        if let Some(l) = l {
            if l > max_level {
                return u(format!("{flag} {l}: at most {max_level}"));
            }
        }
    }
    if let Some(n) = a.max_cells {
        if n == 0 || n > MAX_GRID_CELLS {
            return u(format!(
                "--max-cells {n}: from 1 to {MAX_GRID_CELLS} (2^31)"
            ));
        }
    }
    if let Some(n) = a.max_points_per_cell {
        if n == 0 {
            return u("--max-points-per-cell 0: at least 1".into());
        }
    }
    if let Some(w) = a.stencil_width {
        if w < 2 {
            return u(format!("--stencil-width {w}: at least 2"));
        }
        if w > 8 && !allow_large {
            return u(format!(
                "--stencil-width {w}: stencils of more than 8³ cells are no longer local{large}"
            ));
        }
    }
    Ok(())
}

/// The most cells a binning grid may have (the core's hard limit, 2^31).
pub const MAX_GRID_CELLS: usize = 1 << 31;

/// The checks of the parameters that depend on the data (3D): the binning grid of a fixed
/// level (or floor) against `max_cells`, and the estimated samples of `--spacing`.
///
/// # Errors
/// [`CliError::Usage`] naming the option, the estimate and the limit.
pub fn check_resources(
    a: &ParamArgs,
    p: &Params,
    unit_extent: [f64; 3],
    allow_large: bool,
) -> Result<(), CliError> {
    let cells = |l: u8| -> f64 {
        unit_extent
            .iter()
            .map(|e| (e * (1u64 << l) as f64).floor() + 3.0)
            .product()
    };
    let limit = p.binning.max_cells as f64;
    for (flag, l) in [
        ("--binning-level", a.binning_level),
        ("--binning-min-level", a.binning_min_level),
    ] {
        if let Some(l) = l {
            let c = cells(l);
            if c > limit {
                return Err(CliError::Usage(format!(
                    "{flag} {l}: a binning grid of about {c:.3e} cells, more than --max-cells \
                     {} (at most {MAX_GRID_CELLS})",
                    p.binning.max_cells
                )));
            }
        }
    }
    if let (Some(h), Some(hu), false) = (a.spacing, p.spacing, allow_large) {
        let r = p.max_refinement;
        budget::check_spacing(unit_extent, hu, r).map_err(|e| {
            CliError::Usage(e.message(
                &format!("--spacing {h}"),
                &format!("--max-refinement {r}"),
                "--allow-large",
            ))
        })?;
    }
    Ok(())
}

/// [`check_resources`]' spacing estimate for 2D data (the isolines' samples).
///
/// # Errors
/// [`CliError::Usage`] naming the spacing, the estimate and the limit.
pub(crate) fn check_spacing_2d(
    a: &ParamArgs,
    p: &Params,
    allow_large: bool,
) -> Result<(), CliError> {
    if let (Some(h), Some(hu), false) = (a.spacing, p.spacing, allow_large) {
        budget::check_spacing_2d([1.0, 1.0], hu).map_err(|e| {
            CliError::Usage(e.message(&format!("--spacing {h}"), "", "--allow-large"))
        })?;
    }
    Ok(())
}
