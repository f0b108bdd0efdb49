//! `isoscatter demo`: a built-in data set (the paper's buckyball, silicium and head analogs,
//! or Franke's function in 2D) to its surface, mesh, picture and report.

use isoscatter::ScalarField;
use std::path::PathBuf;

use clap::Args;

use isoscatter::core::{datasets, Params};
use isoscatter::interp::Kernel;
use isoscatter::io::SurfaceCloud;
use isoscatter::plane::ScatteredData2;

use crate::choices::DataSet;
use crate::error::CliError;
use crate::limits::{check_threads, with_threads};
use crate::out::Out;
use crate::paths::write_json;
use crate::plane::{csv_out, report_json, run_2d, summary, write_plots, FRANKE_ISOVALUES};
use crate::render::RenderOptions;
use crate::{pipeline, progress};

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

pub(crate) fn run(a: DemoArgs, o: &mut Out<'_>) -> Result<(), CliError> {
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
            return franke(a, o);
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

/// `demo --data franke`: Franke's function on 20,000 uniform scattered points in the unit
/// square; writes `franke-data.csv`, `franke.csv`, `franke.svg`, `franke.png` and
/// `report.json` into the output folder.
///
/// # Errors
/// The pipeline, or writing.
fn franke(a: DemoArgs, o: &mut Out<'_>) -> Result<(), CliError> {
    use isoscatter::core::plane::{analytic::Franke, datasets};
    std::fs::create_dir_all(&a.output).map_err(|e| CliError::write(&a.output, e))?;
    let pts = datasets::uniform_square(20_000, a.seed);
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let data_csv = a.output.join("franke-data.csv");
    csv_out::write_data_csv(&data_csv, &pts, &vals).map_err(|e| CliError::write(&data_csv, e))?;
    let data = ScatteredData2::new(pts, vals).map_err(|e| CliError::Data {
        path: data_csv.clone(),
        source: e,
    })?;
    let (lines, rep) = with_threads(a.threads, || {
        run_2d(
            &data,
            &FRANKE_ISOVALUES,
            &Params::default(),
            crate::progress::enabled(o.quiet),
        )
    })??;
    let csv = a.output.join("franke.csv");
    csv_out::write_isolines_csv(&csv, &lines).map_err(|e| CliError::write(&csv, e))?;
    let pics = vec![a.output.join("franke.svg"), a.output.join("franke.png")];
    write_plots(&pics, &data, &lines, 800)?;
    let report = a.output.join("report.json");
    write_json(&report, &report_json(&rep, &csv, &pics, "franke"))?;
    summary(o, &lines, &rep);
    o.say(&format!(
        "wrote {}, {}, {}, {} and {} ({:.2} s)",
        data_csv.display(),
        csv.display(),
        pics[0].display(),
        pics[1].display(),
        report.display(),
        rep.timings.total
    ));
    Ok(())
}
