//! The arguments that several subcommands share: how to read an input ([`InputArgs`]) and
//! the method's parameters ([`ParamArgs`]), and what they turn into (the reader's options,
//! the validated data, [`Params`]).

use std::path::PathBuf;

use clap::Args;

use isoscatter::core::{DuplicatePolicy, HardyConstant, Normalization, Params, ScatteredData};
use isoscatter::io::{read_points_from, Format, ReadOptions, Source};

use crate::choices::{DomainArg, DuplicatesArg, FormatArg};
use crate::error::CliError;
use crate::out::Out;
use crate::progress;

/// Data thinner than this fraction of their extent (across their best plane) get a warning.
pub const NEARLY_PLANAR: f64 = 1e-3;

/// How to read an input file.
#[derive(Debug, Args)]
#[command(next_help_heading = "Input")]
pub struct InputArgs {
    /// The data file (.csv, .tsv, .xyz, .ply, .vtk, .vtp, .vtu, .npy), or `-` for standard
    /// input (with --format for CSV, TSV and XYZ).
    pub input: PathBuf,
    /// The format, overriding the extension.
    #[arg(long, value_name = "FORMAT")]
    pub format: Option<FormatArg>,
    /// CSV/TSV: the x, y, z and value columns by header name [default: x,y,z,value].
    #[arg(long, value_name = "X,Y,Z,VALUE")]
    pub columns: Option<String>,
    /// The value's column (CSV/TSV), vertex property (PLY), point-data array (VTK, VTP,
    /// VTU) or field (NPY) [default: `value`, or the only candidate].
    #[arg(long, value_name = "NAME")]
    pub value: Option<String>,
    /// Points with equal coordinates and different values.
    #[arg(long, value_name = "POLICY", default_value = "average")]
    pub duplicates: DuplicatesArg,
}

/// The method's parameters. Every option left out keeps the value of `Params::default()`
/// (the paper's, except a Newton tolerance of 1e-5), or of `Params::paper()` with `--paper`.
#[derive(Debug, Args, Clone)]
#[command(next_help_heading = "Method")]
pub struct ParamArgs {
    /// Start from the paper's parameters exactly (Newton tolerance 0.01, the median rule
    /// without floor or guard).
    #[arg(long)]
    pub paper: bool,
    /// Sphere of influence radius, times the interpolation node's diagonal [default: 0.75].
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// A fixed Hardy multiquadric constant c for every node, unit-cube units (the paper:
    /// 0.025) [default: per node, see --hardy-nn].
    #[arg(
        long,
        value_name = "C",
        conflicts_with = "hardy_nn",
        allow_hyphen_values = true
    )]
    pub hardy_c: Option<f64>,
    /// Choose c per node as FACTOR × the mean nearest-neighbour distance of its points
    /// (Hardy: 0.815) [default: 3.0, measured more accurate and better conditioned].
    #[arg(long, value_name = "FACTOR", allow_hyphen_values = true)]
    pub hardy_nn: Option<f64>,
    /// N: subdivide an interpolation node until its sphere holds at most N points
    /// [default: 100].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub max_rbf_points: Option<usize>,
    /// Grow a node's sphere until it holds at least this many points [default: 15].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub min_rbf_points: Option<usize>,
    /// Projection tolerance: every point x satisfies |F(x) - iso| <= T |grad F(x)|, unit-cube
    /// units [default: 1e-5; the paper: 0.01].
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub newton_tol: Option<f64>,
    /// Newton projection gives up after this many steps (the sample is dropped and counted)
    /// [default: 20].
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub newton_max_iterations: Option<u32>,
    /// Binning grid level l_b [default: the median rule].
    #[arg(long, value_name = "LEVEL", allow_hyphen_values = true)]
    pub binning_level: Option<u8>,
    /// The lowest level the median rule may give [default: 2].
    #[arg(long, value_name = "LEVEL", allow_hyphen_values = true)]
    pub binning_min_level: Option<u8>,
    /// Collapse guard: raise l_b while more than half of the points lie in cells holding more
    /// than this many points [default: 64].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub max_points_per_cell: Option<usize>,
    /// Explosion guard: lower l_b while the grid has more cells than this (and never raise
    /// past it) [default: 4194304].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub max_cells: Option<usize>,
    /// Stencil width in cells [default: 3, the paper's].
    #[arg(long, value_name = "W", allow_hyphen_values = true)]
    pub stencil_width: Option<usize>,
    /// Step of the lattice the surface is meshed on, in the input's units (the mesh's
    /// vertices are about half a step apart) [default: 2/3 of the binning cell].
    #[arg(long, value_name = "H", allow_hyphen_values = true)]
    pub spacing: Option<f64>,
    /// Where the surface is emitted: the data's bounding box, or the paper's covered box
    /// (half a cell to a cell beyond the data, where the interpolant is extrapolated)
    /// [default: data].
    #[arg(long, value_name = "DOMAIN")]
    pub domain: Option<DomainArg>,
    /// Emit the surface only within K local data spacings of a data point (a trust region
    /// inside the domain: holes in the data and the outside of a non-convex data set, where
    /// the interpolant is extrapolation, get no surface; the report counts the cells cut)
    /// [default: off; K in (0, 4]].
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub trust: Option<f64>,
    /// How many times the lattice step may be halved where the surface is thinner than it
    /// (a shell, a gap or a fold the lattice would miss in part; each time quadruples the
    /// mesh); 0 keeps --spacing [default: 2, at most 4].
    #[arg(long, value_name = "R")]
    pub max_refinement: Option<u32>,
}

/// The reader's options from the input arguments (`--format`, `--columns`, `--value`).
///
/// # Errors
/// [`CliError::Usage`] for an unknown format or a malformed `--columns`.
pub fn read_options(a: &InputArgs) -> Result<ReadOptions, CliError> {
    let format = a.format.map(Format::from);
    let columns = match &a.columns {
        Some(c) => {
            let v: Vec<String> = c.split(',').map(|s| s.trim().to_string()).collect();
            let arr: [String; 4] = v.try_into().map_err(|_| {
                CliError::Usage(format!("--columns {c}: expected four names X,Y,Z,VALUE"))
            })?;
            Some(arr)
        }
        None => None,
    };
    Ok(ReadOptions {
        format,
        columns,
        value: a.value.clone(),
    })
}

/// Reads and validates the data of an opened input.
pub(crate) fn load(
    a: &InputArgs,
    src: &mut Source<'_>,
    o: &mut Out<'_>,
) -> Result<ScatteredData, CliError> {
    let opts = read_options(a)?;
    let policy = DuplicatePolicy::from(a.duplicates);
    let sp = progress::spinner(progress::enabled(o.quiet), "reading");
    let t = std::time::Instant::now();
    let table = read_points_from(src, &opts);
    sp.finish_and_clear();
    let table = table?;
    o.note(&format!(
        "read {} points (values: `{}`) from {} in {:.2} s",
        table.positions.len(),
        table.value_name,
        src.name().display(),
        t.elapsed().as_secs_f64()
    ));
    let data = ScatteredData::with_policy(table.positions, table.values, policy).map_err(|e| {
        CliError::Data {
            path: src.name().to_path_buf(),
            source: e,
        }
    })?;
    let d = data.duplicates();
    if d.merged > 0 {
        o.warn(&format!(
            "{}: {} duplicate points merged ({} groups with differing values, largest spread {})",
            src.name().display(),
            d.merged,
            d.conflicting_groups,
            d.max_value_spread
        ));
    }
    let thin = data.thickness();
    if thin < NEARLY_PLANAR {
        o.warn(&format!(
            "{}: the data are nearly planar (thickness {thin:.1e} of their extent): the \
             interpolant is extrapolated across the thin direction, and the surface may be \
             unreliable there",
            src.name().display()
        ));
    }
    Ok(data)
}

/// The method's parameters from the command line; `spacing` converted from the input's
/// units into unit-cube units with `norm`.
///
/// # Errors
/// [`CliError::Usage`] for a parameter out of range.
pub fn params(a: &ParamArgs, norm: &Normalization) -> Result<Params, CliError> {
    let mut p = if a.paper {
        Params::paper()
    } else {
        Params::default()
    };
    if let Some(v) = a.alpha {
        p.alpha = v;
    }
    if let Some(f) = a.hardy_nn {
        p.hardy_c = HardyConstant::NearestNeighbour(f);
    } else if let Some(c) = a.hardy_c {
        p.hardy_c = HardyConstant::Fixed(c);
    }
    if let Some(v) = a.max_rbf_points {
        p.max_rbf_points = v;
    }
    if let Some(v) = a.min_rbf_points {
        p.min_rbf_points = v;
    }
    if let Some(v) = a.newton_tol {
        p.newton_tol = v;
    }
    if let Some(v) = a.newton_max_iterations {
        p.newton_max_iterations = v;
    }
    if let Some(v) = a.binning_level {
        p.binning.level = Some(v);
    }
    if let Some(v) = a.binning_min_level {
        p.binning.min_level = v;
    }
    if let Some(v) = a.max_points_per_cell {
        p.binning.max_points_per_cell = v;
    }
    if let Some(v) = a.max_cells {
        p.binning.max_cells = v;
    }
    if let Some(v) = a.stencil_width {
        p.stencil_width = v;
    }
    if let Some(h) = a.spacing {
        if !(h.is_finite() && h > 0.0) {
            return Err(CliError::Usage(format!("--spacing {h}: a positive number")));
        }
        p.spacing = Some(norm.length_to_unit(h));
    }
    if let Some(d) = a.domain {
        p.domain = d.into();
    }
    if let Some(k) = a.trust {
        p.trust = Some(k);
    }
    if let Some(r) = a.max_refinement {
        p.max_refinement = r;
    }
    p.validate().map_err(|e| CliError::Usage(format!("{e}")))?;
    Ok(p)
}
