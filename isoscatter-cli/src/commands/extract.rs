//! `isoscatter extract`: a data file to the isosurface of each isovalue (points with normals,
//! and the welded mesh, as PLY or VTP), or for 2D data to isolines (CSV) and contour maps.

use std::path::{Path, PathBuf};

use clap::Args;

use isoscatter::core::{Normalization, Params, Point3};
use isoscatter::io::{OutputFormat, Source};
use isoscatter::plane::Normalization2;

use crate::args::{load, params, InputArgs, ParamArgs};
use crate::choices::{KernelArg, PrecisionArg};
use crate::error::CliError;
use crate::limits::{
    check_param_ranges, check_resources, check_spacing_2d, check_threads, check_value_scale,
    with_threads,
};
use crate::out::Out;
use crate::paths::{check_outputs, is_special, write_json, Output};
use crate::plane::{csv_out, load2, outputs, report_json, run_2d, summary, write_plots};
use crate::{pipeline, progress};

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

pub(crate) fn run(a: ExtractArgs, o: &mut Out<'_>) -> Result<(), CliError> {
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
        return extract_2d(a, &mut src, o);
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

/// `extract` on 2D data: the isolines into CSV, and contour maps.
///
/// # Errors
/// Reading, the pipeline, or writing.
fn extract_2d(a: ExtractArgs, src: &mut Source<'_>, o: &mut Out<'_>) -> Result<(), CliError> {
    let (csv, pics) = outputs(&a.output, &a.plot)?;
    let mut planned = vec![Output::new("-o", &csv)];
    planned.extend(pics.iter().map(|p| Output::new("--plot", p)));
    if let Some(r) = &a.report {
        planned.push(Output::new("--report", r));
    }
    check_outputs(&[&a.input.input], &planned)?;
    if planned.iter().any(|p| p.path.as_os_str() == "-") {
        o.stdout_taken = true;
    }
    let data = load2(&a.input, src, o)?;
    let (lo, hi) = data.value_range();
    check_value_scale(src.name(), lo, hi)?;
    let norm = Normalization2::fit(&data.bounds());
    let n3 = Normalization {
        origin: Point3::origin(),
        scale: norm.scale,
    };
    let params = params(&a.params, &n3)?;
    check_spacing_2d(&a.params, &params, a.allow_large)?;
    if a.mesh.is_some() {
        o.warn("--mesh has no meaning for 2D data: ignored");
    }
    let (lines, rep) = with_threads(a.threads, || {
        run_2d(&data, &a.iso, &params, crate::progress::enabled(o.quiet))
    })??;
    for m in &rep.messages {
        o.warn(m);
    }
    let rows = csv_out::write_isolines_csv(&csv, &lines).map_err(|e| CliError::write(&csv, e))?;
    write_plots(&pics, &data, &lines, 800)?;
    if let Some(r) = &a.report {
        let name = a
            .input
            .input
            .file_stem()
            .map_or_else(|| "data".into(), |s| s.to_string_lossy().into_owned());
        write_json(r, &report_json(&rep, &csv, &pics, &name))?;
    }
    summary(o, &lines, &rep);
    let mut wrote = vec![format!("{} ({rows} points)", csv.display())];
    wrote.extend(pics.iter().map(|p| p.display().to_string()));
    o.say(&format!(
        "wrote {} in {:.2} s ({} data points)",
        wrote.join(", "),
        rep.timings.total,
        rep.data_points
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
}
