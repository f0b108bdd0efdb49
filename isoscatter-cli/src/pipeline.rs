//! The bridge to the isosurface pipeline ([`isoscatter::extract_into`]): data and parameters
//! in; streamed PLY files, a machine-readable report and the paper's Table 1 row out.

use std::cell::RefCell;
use std::ops::ControlFlow;
use std::path::PathBuf;

use isoscatter::core::{Aabb, Params, ScatteredData};
use isoscatter::{FitProgress, Options, Progress, Report, Stage};

use crate::error::CliError;
use crate::progress;
use isoscatter::io::{FileSink, Precision};

/// One extraction: the data, the isovalues and where each surface goes.
#[derive(Debug)]
pub struct Job<'a> {
    /// The validated data.
    pub data: &'a ScatteredData,
    /// A name for the data in the Table 1 row (the file stem, say).
    pub name: String,
    /// The isovalues, one output file each.
    pub isovalues: Vec<f64>,
    /// One output path per isovalue.
    pub outputs: Vec<PathBuf>,
    /// One triangle-soup path per isovalue, when asked for.
    pub meshes: Option<Vec<PathBuf>>,
    /// The method's parameters.
    pub params: Params,
    /// Draw progress bars.
    pub progress: bool,
    /// The interpolant's evaluation kernel.
    pub kernel: isoscatter::interp::Kernel,
    /// The PLY property type; `None`: chosen from the data ([`Precision::for_bounds`] with
    /// the projection tolerance).
    pub precision: Option<Precision>,
}

impl Job<'_> {
    /// The PLY property type of this job's outputs: the one asked for, or `double` when
    /// `float` could move the points by more than a tenth of the projection tolerance.
    pub fn precision(&self) -> Precision {
        self.precision
            .unwrap_or_else(|| precision_for(&self.data.bounds(), &self.params))
    }
}

/// The PLY property type for data of bounding box `bounds` run with `params`: `double` when
/// `float` could move the points by more than a tenth of the projection tolerance.
pub fn precision_for(bounds: &Aabb, params: &Params) -> Precision {
    let norm = isoscatter::core::Normalization::fit(bounds);
    let tolerance = norm.length_to_world(params.newton_tol);
    Precision::for_bounds(
        bounds.min.coords.into(),
        bounds.max.coords.into(),
        tolerance,
    )
}

/// What an extraction produced.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Points written per isovalue.
    pub points: Vec<u64>,
    /// Triangles written per isovalue (empty without meshes).
    pub triangles: Vec<u64>,
    /// The pipeline's report.
    pub report: Report,
    /// The report with the outputs, machine readable.
    pub json: serde_json::Value,
    /// The paper's Table 1 columns for this run: a header line and a row.
    pub table1: String,
}

/// The PLY sink of `job`: its output paths, the header comments (data name, point count,
/// precision) and the property type ([`Job::precision`]).
pub fn sink(job: &Job<'_>) -> FileSink {
    file_sink(
        &job.name,
        job.data.len(),
        job.precision(),
        job.outputs.clone(),
        job.meshes.clone(),
    )
}

/// [`sink`] for data named `name` of `points` distinct points, written in `precision`: the
/// same header, for a caller that does not hold the data (each MPI rank its part).
pub fn file_sink(
    name: &str,
    points: usize,
    precision: Precision,
    outputs: Vec<PathBuf>,
    meshes: Option<Vec<PathBuf>>,
) -> FileSink {
    let comments = vec![
        format!("data {name}"),
        format!("points {points}"),
        format!("precision {}", precision.name()),
    ];
    FileSink::new(outputs, meshes, comments).with_precision(precision)
}

/// Runs the pipeline, streaming each isovalue's points into its PLY file.
///
/// # Errors
/// [`CliError::Pipeline`] with the failing stage's error (a sink's write error names the file).
pub fn run(job: &Job<'_>) -> Result<Outcome, CliError> {
    let mut sink = sink(job);
    // the preprocessing reports its stages (a spinner names each, with its own elapsed
    // time); the fits' bar is made when the fits report first (after the node placement)
    // and the stencils' bar when the contouring does, so that each one's rate and ETA count
    // from the start of its own stage
    let spin = RefCell::new(progress::spinner(job.progress, "preprocessing: octree"));
    let fits_bar: RefCell<Option<indicatif::ProgressBar>> = RefCell::new(None);
    let mut on_stage = |s: Stage| {
        if let Some(b) = fits_bar.borrow_mut().take() {
            b.finish_and_clear();
        }
        spin.borrow().finish_and_clear();
        if s != Stage::Contouring {
            let msg = format!("preprocessing: {}", s.name());
            *spin.borrow_mut() = progress::spinner(job.progress, &msg);
        }
    };
    let mut on_fits = |p: &FitProgress| {
        let mut slot = fits_bar.borrow_mut();
        let b = slot.get_or_insert_with(|| {
            // the placement's spinner gives way to the fits' bar
            spin.borrow().finish_and_clear();
            progress::bar(job.progress, p.total as u64, "local fits")
        });
        b.set_position(p.done as u64);
        ControlFlow::Continue(())
    };
    let mut bar: Option<indicatif::ProgressBar> = None;
    let mut on_progress = |p: &Progress| {
        let b = bar.get_or_insert_with(|| {
            progress::bar(job.progress, p.stencils_total as u64, "stencils")
        });
        b.set_length(p.stencils_total as u64);
        b.set_position(p.stencils_done as u64);
        ControlFlow::Continue(())
    };
    let mut opts = Options::default();
    opts.mesh = job.meshes.is_some();
    opts.progress = Some(&mut on_progress);
    opts.fit_progress = Some(&mut on_fits);
    opts.stage = Some(&mut on_stage);
    opts.interpolant.kernel = job.kernel;
    let result = isoscatter::extract_into(job.data, &job.isovalues, &job.params, &mut sink, opts);
    spin.borrow().finish_and_clear();
    if let Some(b) = fits_bar.borrow_mut().take() {
        b.finish_and_clear();
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let report = result.map_err(CliError::Pipeline)?;
    let points = sink.counts().to_vec();
    let triangles = if job.meshes.is_some() {
        sink.triangle_counts().to_vec()
    } else {
        Vec::new()
    };
    let mut json = serde_json::to_value(&report).expect("the report serializes");
    let outputs: Vec<serde_json::Value> = job
        .outputs
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut o = serde_json::json!({
                "isovalue": job.isovalues[i],
                "path": p.display().to_string(),
                "points": points.get(i).copied().unwrap_or(0),
            });
            if let Some(m) = &job.meshes {
                o["mesh"] = m[i].display().to_string().into();
                o["triangles"] = triangles.get(i).copied().unwrap_or(0).into();
            }
            o
        })
        .collect();
    json["outputs"] = outputs.into();
    json["data_set"] = job.name.clone().into();
    json["threads"] = rayon::current_num_threads().into();
    let table1 = table1(&job.name, &report);
    Ok(Outcome {
        points,
        triangles,
        report,
        json,
        table1,
    })
}

/// The paper's Table 1 columns for one run: a header line and a row, aligned.
pub fn table1(name: &str, r: &Report) -> String {
    let t = &r.timings;
    let s = |x: f64| format!("{x:.2} s");
    let head = [
        "data set",
        "octree",
        "local RBFs",
        "regularization",
        "preprocess",
        "isosurface",
        "data points",
        "local RBFs",
        "empty cells",
        "surface points",
    ];
    let row = [
        name.to_string(),
        s(t.octree),
        s(t.local_rbf),
        s(t.regularization),
        s(t.preprocess),
        s(t.isosurface),
        r.data_points.to_string(),
        r.local_rbfs.to_string(),
        r.empty_cells.to_string(),
        r.contour.projected.to_string(),
    ];
    let w: Vec<usize> = head
        .iter()
        .zip(&row)
        .map(|(h, v)| h.len().max(v.len()))
        .collect();
    let line = |cells: Vec<&str>| {
        cells
            .iter()
            .zip(&w)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect::<Vec<_>>()
            .join("  ")
            .trim_end()
            .to_string()
    };
    format!(
        "{}\n{}",
        line(head.to_vec()),
        line(row.iter().map(String::as_str).collect())
    )
}
