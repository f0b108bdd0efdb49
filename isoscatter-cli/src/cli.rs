//! The command line: argument definitions (clap) and [`run`].

use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, Parser, Subcommand};

use isoscatter::core::{
    datasets, DuplicatePolicy, HardyConstant, Normalization, Params, ScatteredData,
};

use crate::choices::{DataSet, DomainArg, DuplicatesArg, FormatArg, KernelArg, PrecisionArg};
use crate::error::CliError;
use crate::info::DataInfo;
use crate::paths::{check_outputs, is_special, Output};
use crate::render::{parse_size, parse_view, render, ColorMode, RenderOptions};
use crate::{pipeline, progress};
use isoscatter::interp::Kernel;
use isoscatter::io::OutputFormat;
use isoscatter::io::SurfaceCloud;
use isoscatter::io::{read_points_from, Format, ReadOptions, Source};

/// Isosurfaces from large 3D scattered data (Co, Hamann, Joy et al. 2005): local
/// tetrahedrizations that cover the domain, point-based contouring of MPU-blended Hardy RBFs.
#[derive(Debug, Parser)]
#[command(name = "isoscatter", version, about, long_about = None)]
pub struct Cli {
    /// Print nothing but errors.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// Print more: -v the timings (the paper's Table 1 row) and the counts of each stage;
    /// -vv also the parameters, the local fits, the contouring's drops by reason and the
    /// lattice.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once per process
pub enum Command {
    /// Extract the isosurface of each isovalue into a PLY or VTP file of points with normals,
    /// and the welded mesh (for 2D `x,y,value` data: the isolines into CSV, and contour maps).
    Extract(ExtractArgs),
    /// Generate the buckyball data set, extract its surface, render it, print the Table 1 row.
    Demo(DemoArgs),
    /// Render a point-based surface (PLY with normals) into a PNG picture.
    Render(RenderArgs),
    /// Describe a data file: points, extent, values, duplicates, binning grid.
    Info(InfoArgs),
}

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

/// `extract`.
#[derive(Debug, Args)]
pub struct ExtractArgs {
    /// Input.
    #[command(flatten)]
    pub input: InputArgs,
    /// An isovalue (repeat for several: one output file each, `OUT-iso<V>.ply`).
    #[arg(
        long = "iso",
        required = true,
        value_name = "V",
        allow_hyphen_values = true,
        help_heading = "Output"
    )]
    pub iso: Vec<f64>,
    /// The surface points: .ply (binary PLY) or .vtp (VTK XML PolyData, for ParaView); 2D
    /// data: the isolines' CSV, or an .svg/.png contour map with the CSV beside it.
    #[arg(short, long, value_name = "OUT.ply|OUT.vtp", help_heading = "Output")]
    pub output: PathBuf,
    /// 2D data: also draw the contour map here (.svg or .png; repeat for several).
    #[arg(long, value_name = "MAP.svg", help_heading = "Output")]
    pub plot: Vec<PathBuf>,
    /// Also write the welded triangle mesh here (.ply or .vtp).
    #[arg(long, value_name = "MESH.ply|MESH.vtp", help_heading = "Output")]
    pub mesh: Option<PathBuf>,
    /// Write the report (Table 1 timings, all counts) as JSON here.
    #[arg(long, value_name = "REPORT.json", help_heading = "Output")]
    pub report: Option<PathBuf>,
    /// Number type of the outputs: `double` (VTP: Float64) only when `float` would move the
    /// points by more than a tenth of the projection tolerance (data far from the origin
    /// relative to their extent), or always `float`, or always `double`.
    #[arg(
        long,
        value_name = "TYPE",
        default_value = "auto",
        help_heading = "Output"
    )]
    pub precision: PrecisionArg,
    /// Worker threads [default: all cores; at most 4 per core without --allow-large].
    #[arg(
        long,
        value_name = "N",
        allow_hyphen_values = true,
        help_heading = "Performance"
    )]
    pub threads: Option<usize>,
    /// Lift the limits that keep a run from exhausting the machine: threads (4 per core),
    /// estimated surface samples (10^8 per isovalue), alpha (4), points per local RBF (2000),
    /// stencil width (8).
    #[arg(long, help_heading = "Performance")]
    pub allow_large: bool,
    /// The instructions that evaluate the interpolant (auto: the fastest this CPU runs;
    /// portable: the same results on every machine; avx2, avx512: each falls back to the best
    /// one below it the CPU runs). The report says which one ran.
    #[arg(
        long,
        value_name = "KERNEL",
        default_value = "auto",
        help_heading = "Performance"
    )]
    pub kernel: KernelArg,
    /// Parameters.
    #[command(flatten)]
    pub params: ParamArgs,
}

/// `demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Folder for bucky.ply, bucky.png and report.json.
    #[arg(short, long, default_value = "isoscatter-demo")]
    pub output: PathBuf,
    /// Worker threads [default: all cores; at most 4 per core without --allow-large].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<usize>,
    /// Allow more than 4 threads per core.
    #[arg(long)]
    pub allow_large: bool,
    /// Seed of the data set.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The built-in data set.
    #[arg(long, default_value = "buckyball", value_name = "NAME")]
    pub data: DataSet,
}

/// `render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The surface (PLY with x y z and, for shading, nx ny nz; radius if present; or a VTP
    /// file written by `extract`), or `-` for standard input (PLY).
    pub surface: PathBuf,
    /// The PNG file to write (`-`: standard output).
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    /// Image size (at most 16384 per side, and about 8 GiB of memory without --allow-large).
    #[arg(long, default_value = "800x600", value_name = "WxH")]
    pub size: String,
    /// Allow a picture that needs more than 8 GiB of memory.
    #[arg(long)]
    pub allow_large: bool,
    /// Direction toward the viewer: x, -y, iso, … or X,Y,Z.
    #[arg(
        long,
        default_value = "1,-1.6,0.9",
        value_name = "DIR",
        allow_hyphen_values = true
    )]
    pub view: String,
    /// Colouring.
    #[arg(long, default_value = "normal")]
    pub color: ColorMode,
    /// Multiply the splat radii by this (larger closes gaps between splats).
    #[arg(
        long,
        default_value_t = 1.4,
        value_name = "S",
        allow_hyphen_values = true
    )]
    pub splat_scale: f64,
    /// The vertex property used by --color value.
    #[arg(long, default_value = "value", value_name = "NAME")]
    pub value: String,
}

/// `info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Input.
    #[command(flatten)]
    pub input: InputArgs,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Where messages go, and how many.
pub(crate) struct Out<'a> {
    pub(crate) out: &'a mut dyn Write,
    pub(crate) err: &'a mut dyn Write,
    pub(crate) quiet: bool,
    pub(crate) verbose: u8,
    /// An output goes to standard output: messages go to `err` instead.
    pub(crate) stdout_taken: bool,
}

impl Out<'_> {
    pub(crate) fn say(&mut self, s: &str) {
        if !self.quiet {
            let w = if self.stdout_taken {
                &mut *self.err
            } else {
                &mut *self.out
            };
            let _ = writeln!(w, "{s}");
        }
    }
    pub(crate) fn note(&mut self, s: &str) {
        if !self.quiet && self.verbose > 0 {
            let _ = writeln!(self.err, "{s}");
        }
    }
    /// A message for `-vv`.
    pub(crate) fn detail(&mut self, s: &str) {
        if !self.quiet && self.verbose > 1 {
            let _ = writeln!(self.err, "{s}");
        }
    }
    pub(crate) fn warn(&mut self, s: &str) {
        if !self.quiet {
            let _ = writeln!(self.err, "isoscatter: warning: {s}");
        }
    }
}

/// Runs the command line `args` (the first item is the program name) with the process's
/// stdout and stderr; returns the exit code (0 done, 1 failure, 2 usage). Usage messages are
/// coloured only when the stream they go to is a terminal and `NO_COLOR` is not set.
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    use std::io::IsTerminal;
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    let color = [
        !no_color && std::io::stdout().is_terminal(),
        !no_color && std::io::stderr().is_terminal(),
    ];
    let (mut o, mut e) = (std::io::stdout(), std::io::stderr());
    run_colored(args, &mut o, &mut e, color)
}

/// [`run`] with the messages written to `out` and `err` (never coloured).
pub fn run_with<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    run_colored(args, out, err, [false, false])
}

/// [`run_with`], colouring the usage messages on `out` and `err` as `color` says.
fn run_colored<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write, color: [bool; 2]) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let styled = e.render();
            let text = if color[usize::from(code != 0)] {
                styled.ansi().to_string()
            } else {
                styled.to_string()
            };
            let _ = if code == 0 {
                write!(out, "{text}")
            } else {
                write!(err, "{text}")
            };
            return code;
        }
    };
    let mut o = Out {
        out,
        err,
        quiet: cli.quiet,
        verbose: cli.verbose,
        stdout_taken: false,
    };
    match dispatch(cli.command, &mut o) {
        Ok(()) => 0,
        Err(e) => {
            let _ = writeln!(o.err, "isoscatter: error: {e}");
            // the whole cause chain, skipping causes already spelled out by the line before
            let mut last = e.to_string();
            let mut src = std::error::Error::source(&e);
            while let Some(s) = src {
                let text = s.to_string();
                if !last.contains(&text) {
                    let _ = writeln!(o.err, "  caused by: {text}");
                }
                last = text;
                src = s.source();
            }
            e.exit_code()
        }
    }
}

fn dispatch(cmd: Command, o: &mut Out<'_>) -> Result<(), CliError> {
    match cmd {
        Command::Info(a) => info(a, o),
        Command::Render(a) => render_cmd(a, o),
        Command::Extract(a) => extract(a, o),
        Command::Demo(a) => demo(a, o),
    }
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
fn load(a: &InputArgs, src: &mut Source<'_>, o: &mut Out<'_>) -> Result<ScatteredData, CliError> {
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

/// Data thinner than this fraction of their extent (across their best plane) get a warning.
pub const NEARLY_PLANAR: f64 = 1e-3;

fn info(a: InfoArgs, o: &mut Out<'_>) -> Result<(), CliError> {
    let mut src = Source::open(&a.input.input)?;
    if crate::plane::wants_2d(&a.input, &mut src)? {
        return crate::plane::info(&a.input, &mut src, a.json, o);
    }
    let data = load(&a.input, &mut src, o)?;
    let i = DataInfo::new(&data, &Params::default()).map_err(CliError::Params)?;
    if a.json {
        let s = serde_json::to_string_pretty(&i).expect("plain data serializes");
        let _ = writeln!(o.out, "{s}");
    } else {
        let _ = write!(o.out, "{}", i.to_text());
    }
    Ok(())
}

/// Bytes of memory per output pixel of the renderer: 2×2 supersampling of a depth (8 bytes),
/// a facing flag (1), a blend accumulator (56) and the picture (3).
pub const RENDER_BYTES_PER_PIXEL: u64 = 4 * (8 + 1 + 56 + 3);

/// The memory a picture may take without `--allow-large` (8 GiB).
pub const RENDER_MAX_BYTES: u64 = 8 << 30;

fn render_cmd(a: RenderArgs, o: &mut Out<'_>) -> Result<(), CliError> {
    let (width, height) =
        parse_size(&a.size).map_err(|e| CliError::Usage(format!("--size {e}")))?;
    let bytes = width as u64 * height as u64 * RENDER_BYTES_PER_PIXEL;
    if bytes > RENDER_MAX_BYTES && !a.allow_large {
        return Err(CliError::Usage(format!(
            "--size {width}x{height}: the renderer needs about {:.1} GiB of memory (limit {} \
             GiB); choose a smaller size, or --allow-large to go on",
            bytes as f64 / (1u64 << 30) as f64,
            RENDER_MAX_BYTES >> 30
        )));
    }
    let view = parse_view(&a.view).map_err(|e| CliError::Usage(format!("--view {e}")))?;
    let color = a.color;
    if !(a.splat_scale.is_finite() && a.splat_scale > 0.0 && a.splat_scale <= 1000.0) {
        return Err(CliError::Usage(format!(
            "--splat-scale {}: a positive number up to 1000",
            a.splat_scale
        )));
    }
    check_outputs(&[&a.surface], &[Output::new("-o", &a.output)])?;
    check_png(&a.output)?;
    if a.output.as_os_str() == "-" {
        o.stdout_taken = true;
    }
    let mut src = Source::open(&a.surface)?;
    let vtp = Format::of(&mut src, None).ok() == Some(Format::Vtp);
    let cloud = SurfaceCloud::read_from(&mut src, &a.value)?;
    let name = src.name().display().to_string();
    // A mesh's faces (read again from the file; from standard input, points only).
    let faces = if a.surface.as_os_str() == "-" {
        None
    } else if vtp {
        isoscatter::io::read_vtp_faces(&a.surface)?
    } else {
        isoscatter::io::read_ply_faces(&a.surface)?
    };
    if cloud.normals.is_none() && faces.is_none() {
        o.warn(&format!("{name}: no nx ny nz: drawn without shading"));
    }
    if color == ColorMode::Value && cloud.values.is_none() {
        o.warn(&format!(
            "{name}: no vertex property `{}`: one colour for all",
            a.value
        ));
    }
    let ro = RenderOptions {
        width,
        height,
        view,
        color,
        splat_scale: a.splat_scale,
        ..Default::default()
    };
    let img = match &faces {
        Some(f) => crate::render::render_mesh(&cloud, f, &ro),
        None => render(&cloud, &ro),
    };
    img.write_png(&a.output)
        .map_err(|e| CliError::write(&a.output, e))?;
    let what = match &faces {
        Some(f) => format!("{} triangles", f.len()),
        None => format!("{} points", cloud.len()),
    };
    o.say(&format!(
        "{}: {what} rendered, {width}×{height}",
        a.output.display()
    ));
    Ok(())
}

/// Refuses a picture path whose extension is not `.png` (the only format `render` writes);
/// `-`, special files and paths without extension are written as PNG.
///
/// # Errors
/// [`CliError::Usage`] naming the extension.
pub fn check_png(path: &Path) -> Result<(), CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if !e.eq_ignore_ascii_case("png") && !is_special(path) => {
            Err(CliError::Usage(format!(
                "-o {}: render writes PNG pictures, not .{e}: name the file .png",
                path.display()
            )))
        }
        _ => Ok(()),
    }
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

/// The output path of isovalue number `k` of `n`: `out` itself for one isovalue, else
/// `STEM-iso<V>.EXT`, `V` in its shortest form that reads back to the same number (`1e300`,
/// `0.5`, `-1`).
pub fn output_path(out: &Path, iso: f64, n: usize) -> PathBuf {
    if n == 1 {
        return out.to_path_buf();
    }
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "surface".into());
    let ext = out
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "ply".into());
    out.with_file_name(format!("{stem}-iso{}.{ext}", short_number(iso)))
}

/// The shortest text that reads back to `v` (`{:?}` of an `f64`, without a trailing `.0`):
/// `1e300` rather than 301 digits, `-1` rather than `-1.0`.
pub fn short_number(v: f64) -> String {
    let s = format!("{v:?}");
    match s.strip_suffix(".0") {
        Some(t) => t.to_string(),
        None => s,
    }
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

/// The most surface samples per isovalue that `--spacing` may ask for without
/// `--allow-large` (by the estimate of [`estimated_samples`]).
pub const MAX_SAMPLES: f64 = 1e8;

/// The number of surface samples a spacing `h` (unit-cube units) gives per isovalue, about:
/// the area of the data box's surface (unit-cube units, at most 6) over `h²`. A rough
/// estimate: a surface inside the box has an area of that order unless it folds a lot.
pub fn estimated_samples(unit_extent: [f64; 3], h: f64) -> f64 {
    let [a, b, c] = unit_extent;
    let area = (2.0 * (a * b + b * c + c * a)).max(1e-300);
    area / (h * h)
}

/// The number of isoline samples a spacing `h` gives per isovalue in 2D, about: the
/// perimeter of the data box (unit-square units, at most 4) over `h`.
pub fn estimated_samples_2d(unit_extent: [f64; 2], h: f64) -> f64 {
    2.0 * (unit_extent[0] + unit_extent[1]) / h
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
    let max_level = isoscatter::core::octree::MAX_DEPTH;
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
    if let (Some(h), Some(hu)) = (a.spacing, p.spacing) {
        let n = estimated_samples(unit_extent, hu);
        if n > MAX_SAMPLES && !allow_large {
            return Err(CliError::Usage(format!(
                "--spacing {h}: about {n:.1e} surface samples per isovalue (the data box's \
                 surface over the spacing squared), more than {MAX_SAMPLES:.0e}; choose a \
                 larger spacing, or --allow-large to go on"
            )));
        }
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
    if let (Some(h), Some(hu)) = (a.spacing, p.spacing) {
        let n = estimated_samples_2d([1.0, 1.0], hu);
        if n > MAX_SAMPLES && !allow_large {
            return Err(CliError::Usage(format!(
                "--spacing {h}: about {n:.1e} isoline samples per isovalue, more than \
                 {MAX_SAMPLES:.0e}; choose a larger spacing, or --allow-large to go on"
            )));
        }
    }
    Ok(())
}

fn extract(a: ExtractArgs, o: &mut Out<'_>) -> Result<(), CliError> {
    if let Some(v) = a.iso.iter().find(|v| !v.is_finite()) {
        return Err(CliError::Usage(format!("--iso {v}: not a finite number")));
    }
    let mut sorted = a.iso.clone();
    sorted.sort_by(f64::total_cmp);
    if sorted.windows(2).any(|w| w[0] == w[1]) {
        return Err(CliError::Usage("the same --iso is given twice".into()));
    }
    check_threads(a.threads, a.allow_large)?;
    check_param_ranges(&a.params, a.allow_large)?;
    let n = a.iso.len();
    for (flag, p) in [("-o", Some(&a.output)), ("--mesh", a.mesh.as_ref())] {
        if let Some(p) = p {
            if n > 1 && is_special(p) {
                return Err(CliError::Usage(format!(
                    "{flag} {}: several isovalues are written to one file each, named after \
                     it: give a file path",
                    p.display()
                )));
            }
        }
    }
    let mut src = Source::open(&a.input.input)?;
    if crate::plane::wants_2d(&a.input, &mut src)? {
        return crate::plane::extract(a, &mut src, o);
    }
    let outputs: Vec<PathBuf> = a
        .iso
        .iter()
        .map(|&v| output_path(&a.output, v, n))
        .collect();
    let meshes: Option<Vec<PathBuf>> = a
        .mesh
        .as_ref()
        .map(|m| a.iso.iter().map(|&v| output_path(m, v, n)).collect());
    let mut planned: Vec<Output> = outputs.iter().map(|p| Output::new("-o", p)).collect();
    if let Some(m) = &meshes {
        planned.extend(m.iter().map(|p| Output::new("--mesh", p)));
    }
    if let Some(r) = &a.report {
        planned.push(Output::new("--report", r));
    }
    check_outputs(&[&a.input.input], &planned)?;
    for (flag, p) in outputs
        .iter()
        .map(|p| ("-o", p))
        .chain(meshes.iter().flatten().map(|p| ("--mesh", p)))
    {
        OutputFormat::for_path(p).map_err(|e| CliError::Usage(format!("{flag} {e}")))?;
    }

    if planned.iter().any(|p| p.path.as_os_str() == "-") {
        o.stdout_taken = true;
    }
    if !a.plot.is_empty() {
        o.warn("--plot draws 2D contour maps: ignored for 3D data");
    }
    let data = load(&a.input, &mut src, o)?;
    let (lo, hi) = data.value_range();
    check_value_scale(src.name(), lo, hi)?;
    let norm = Normalization::fit(&data.bounds());
    let params = params(&a.params, &norm)?;
    let ext = data.bounds().extent() * norm.scale;
    check_resources(&a.params, &params, [ext.x, ext.y, ext.z], a.allow_large)?;
    let name = a
        .input
        .input
        .file_stem()
        .map_or_else(|| "data".into(), |s| s.to_string_lossy().into_owned());
    let job = pipeline::Job {
        data: &data,
        name,
        isovalues: a.iso.clone(),
        outputs,
        meshes,
        params,
        progress: progress::enabled(o.quiet),
        kernel: a.kernel.into(),
        precision: a.precision.fixed(),
    };
    let outcome = with_threads(a.threads, || pipeline::run(&job))??;
    for m in &outcome.report.messages {
        o.warn(m);
    }
    if let Some(r) = &a.report {
        write_json(r, &outcome.json)?;
    }
    o.note(&outcome.table1);
    let c = &outcome.report.contour;
    o.note(&format!(
        "binning level {} ({} × {} × {} cells), {} stencils (at most {} points), {} tetrahedra, \
         {} triangles, {} samples, {} dropped",
        outcome.report.binning_level,
        outcome.report.grid_dims[0],
        outcome.report.grid_dims[1],
        outcome.report.grid_dims[2],
        c.stencils,
        c.max_stencil_points,
        c.tets,
        c.triangles,
        c.samples,
        c.dropped.total()
    ));
    detail_report(&outcome.report, &job.params, o);
    for (i, path) in job.outputs.iter().enumerate() {
        let mut line = format!(
            "{}: {} points on the isosurface {}",
            if path.as_os_str() == "-" {
                "standard output".into()
            } else {
                path.display().to_string()
            },
            outcome.points[i],
            short_number(job.isovalues[i])
        );
        if let (Some(m), Some(t)) = (&job.meshes, outcome.triangles.get(i)) {
            line.push_str(&format!("; {}: {t} triangles", m[i].display()));
        }
        o.say(&line);
    }
    o.say(&format!(
        "done in {:.2} s ({} data points, {} dropped samples)",
        outcome.report.timings.total,
        outcome.report.data_points,
        c.dropped.total()
    ));
    Ok(())
}

/// The `-vv` lines of a run: the parameters, the local fits, the drops and the lattice.
fn detail_report(r: &isoscatter::Report, p: &Params, o: &mut Out<'_>) {
    o.detail(&format!("parameters: {p:?}"));
    o.detail(&format!(
        "interpolant: {} local fits ({} rescued, {} retried with Hardy's rule, {} Shepard          fallbacks), kernel {}",
        r.local_rbfs, r.local_rescued, r.local_retried, r.local_fallbacks, r.kernel
    ));
    let c = &r.contour;
    o.detail(&format!(
        "contouring: {} seeds ({} from nonlinear checks), lattice {} × {} × {} cells of step {:.3e},          {} visited, {} meshed, {} Newton iterations",
        c.seeds,
        c.nonlinear_seeds,
        c.lattice_cells[0],
        c.lattice_cells[1],
        c.lattice_cells[2],
        c.lattice_step,
        c.cells_visited,
        c.cells_meshed,
        c.newton_iterations
    ));
    o.detail(&format!("dropped samples by reason: {:?}", c.dropped));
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

fn demo(a: DemoArgs, o: &mut Out<'_>) -> Result<(), CliError> {
    let (name, stem, iso, view) = match a.data {
        DataSet::Buckyball => (
            "buckyball",
            "bucky",
            datasets::buckyball::ISOVALUE,
            [1.0, -1.6, 0.9],
        ),
        DataSet::Silicium => (
            "silicium",
            "silicium",
            datasets::silicium::ISOVALUE,
            [0.35, -1.0, 0.6],
        ),
        DataSet::Head => ("head", "head", datasets::head::ISOVALUE, [0.8, -1.0, 0.35]),
        DataSet::Franke => {
            check_threads(a.threads, a.allow_large)?;
            return crate::plane::demo(a, o);
        }
    };
    check_threads(a.threads, a.allow_large)?;
    std::fs::create_dir_all(&a.output).map_err(|e| CliError::write(&a.output, e))?;
    let t = std::time::Instant::now();
    let data = match name {
        "buckyball" => datasets::buckyball::generate(a.seed),
        "silicium" => datasets::silicium::generate(a.seed),
        _ => datasets::head::generate(a.seed),
    };
    o.note(&format!(
        "generated the {name} data set: {} samples ({:.2} s)",
        data.len(),
        t.elapsed().as_secs_f64()
    ));
    let ply = a.output.join(format!("{stem}.ply"));
    let mesh = a.output.join(format!("{stem}-mesh.ply"));
    let job = pipeline::Job {
        data: &data,
        name: name.into(),
        isovalues: vec![iso],
        outputs: vec![ply.clone()],
        meshes: Some(vec![mesh.clone()]),
        params: Params::default(),
        progress: progress::enabled(o.quiet),
        kernel: Kernel::Auto,
        precision: None,
    };
    let outcome = with_threads(a.threads, || pipeline::run(&job))??;
    let report = a.output.join("report.json");
    write_json(&report, &outcome.json)?;
    let cloud = SurfaceCloud::read_ply(&mesh, "value")?;
    let faces = isoscatter::io::read_ply_faces(&mesh)?.unwrap_or_default();
    let png = a.output.join(format!("{stem}.png"));
    crate::render::render_mesh(
        &cloud,
        &faces,
        &RenderOptions {
            view,
            ..Default::default()
        },
    )
    .write_png(&png)
    .map_err(|e| CliError::write(&png, e))?;
    o.say(&outcome.table1);
    o.say(&format!(
        "wrote {} ({} points at isovalue {iso}), {} ({} triangles), {} and {}",
        ply.display(),
        outcome.points[0],
        mesh.display(),
        faces.len(),
        png.display(),
        report.display()
    ));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn several_isovalues_get_predictable_names() {
        let p = Path::new("out/surf.ply");
        assert_eq!(output_path(p, 0.5, 1), PathBuf::from("out/surf.ply"));
        assert_eq!(output_path(p, 0.5, 2), PathBuf::from("out/surf-iso0.5.ply"));
        assert_eq!(output_path(p, -1.0, 2), PathBuf::from("out/surf-iso-1.ply"));
    }

    #[test]
    fn every_param_reaches_params() {
        let cli = Cli::try_parse_from([
            "isoscatter",
            "extract",
            "a.csv",
            "--iso",
            "-0.5",
            "-o",
            "o.ply",
            "--alpha",
            "0.8",
            "--hardy-nn",
            "0.815",
            "--max-rbf-points",
            "60",
            "--min-rbf-points",
            "10",
            "--newton-tol",
            "0.001",
            "--newton-max-iterations",
            "30",
            "--binning-level",
            "5",
            "--stencil-width",
            "4",
            "--spacing",
            "2",
        ])
        .unwrap();
        let Command::Extract(a) = cli.command else {
            panic!("extract expected")
        };
        assert_eq!(a.iso, vec![-0.5]);
        let norm = Normalization {
            origin: isoscatter::core::Point3::origin(),
            scale: 0.25,
        };
        let p = params(&a.params, &norm).unwrap();
        assert_eq!(p.alpha, 0.8);
        assert_eq!(p.hardy_c, HardyConstant::NearestNeighbour(0.815));
        assert_eq!(p.max_rbf_points, 60);
        assert_eq!(p.min_rbf_points, 10);
        assert_eq!(p.newton_tol, 0.001);
        assert_eq!(p.newton_max_iterations, 30);
        assert_eq!(p.binning.level, Some(5));
        assert_eq!(p.stencil_width, 4);
        assert_eq!(p.spacing, Some(0.5), "2 input units at scale 0.25");
        let d = Cli::try_parse_from([
            "isoscatter",
            "extract",
            "a.csv",
            "--iso",
            "1",
            "-o",
            "o.ply",
        ])
        .unwrap();
        let Command::Extract(d) = d.command else {
            panic!("extract expected")
        };
        assert_eq!(params(&d.params, &norm).unwrap(), Params::default());
        let d = Cli::try_parse_from([
            "isoscatter",
            "extract",
            "a.csv",
            "--iso",
            "1",
            "-o",
            "o.ply",
            "--paper",
        ])
        .unwrap();
        let Command::Extract(d) = d.command else {
            panic!("extract expected")
        };
        assert_eq!(params(&d.params, &norm).unwrap(), Params::paper());
    }
}
