//! The paper's Table 1 for the analog data sets (buckyball, silicium, head), with the
//! accuracy of the surface against the generators' exact fields.
//!
//! `cargo run --release --example table1 -- [buckyball|silicium|head|all] [newton_tol] [spacing_per_cell]`
//! (environment `STENCIL_WIDTH=4` for wider stencils; `PLY_DIR=dir` writes each surface as an
//! ASCII PLY point cloud with normals and splat radii, for ParaView or MeshLab)
//!
//! Accuracy is the first-order distance `|F(x) − iso| / |∇F(x)|` of each emitted point to the
//! true isosurface of the generator's field `F`, in units of the data's longest side.

use isoscatter::core::datasets::{buckyball, head, silicium};
use isoscatter::{Params, ScalarField, ScatteredData};
use std::time::Instant;

fn run(
    name: &str,
    data: &ScatteredData,
    truth: &dyn ScalarField,
    iso: f64,
    tol: f64,
    per_cell: Option<f64>,
) {
    let mut params = Params::default();
    params.newton_tol = tol;
    if let Some(w) = std::env::var("STENCIL_WIDTH")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        params.stencil_width = w;
    }
    let t = Instant::now();
    let mut report;
    let surface;
    {
        // The spacing default is tied to the binning cell; an override is per cell as well.
        let (s, r) = if let Some(k) = per_cell {
            let norm = isoscatter::Normalization::fit(&data.bounds());
            let unit: Vec<_> = data.positions().iter().map(|p| norm.to_unit(p)).collect();
            let tree = isoscatter::Octree::new(&unit);
            let grid = isoscatter::BinningGrid::new(&tree, &params.binning).expect("grid");
            params.spacing = Some(k * grid.cell_size());
            isoscatter::extract(data, &[iso], &params).expect("extract")
        } else {
            isoscatter::extract(data, &[iso], &params).expect("extract")
        };
        surface = s;
        report = r;
    }
    let wall = t.elapsed().as_secs_f64();
    let scale = isoscatter::Normalization::fit(&data.bounds()).scale;
    let mut d: Vec<f64> = surface
        .points
        .iter()
        .map(|p| {
            let (f, g) = truth.value_and_gradient(&p.position);
            (f - iso).abs() / g.norm() * scale
        })
        .collect();
    d.sort_by(|a, b| a.total_cmp(b));
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    let p99 = d.get(d.len() * 99 / 100).copied().unwrap_or(0.0);
    let c = &report.contour;
    let t = &report.timings;
    println!(
        "== {name}: newton_tol {tol:e}, spacing {:.5} (cell {:.5})",
        report.spacing, report.cell_size
    );
    println!(
        "  Table 1: octree {:.3} s | local RBF {:.3} s | regularization {:.3} s | preprocess {:.3} s | isosurface {:.3} s | total {:.3} s (wall {wall:.3} s)",
        t.octree, t.local_rbf, t.regularization, t.preprocess, t.isosurface, t.total
    );
    println!(
        "  counts: {} points | {} local RBFs | {} empty cells | l_b {} (median {}) dims {:?}",
        report.data_points,
        report.local_rbfs,
        report.empty_cells,
        report.binning_level,
        report.median_level,
        report.grid_dims
    );
    println!(
        "  stencils {} ({} skipped; points mean {:.1}, max {}) | tets {} | triangles {} | samples {} | projected {} | dropped {:?} | Newton steps/point {:.2}",
        c.stencils, c.stencils_skipped, c.mean_stencil_points(), c.max_stencil_points, c.tets, c.triangles, c.samples, c.projected, c.dropped,
        c.newton_iterations as f64 / c.projected.max(1) as f64
    );
    println!(
        "  worker time: build {:.3} s, contour {:.3} s | distance to true surface (unit): rms {rms:.2e}, p99 {p99:.2e}, max {:.2e}",
        c.build_seconds, c.contour_seconds, d.last().copied().unwrap_or(0.0)
    );
    report.messages.clear();
    if let Ok(dir) = std::env::var("PLY_DIR") {
        let path = std::path::Path::new(&dir).join(format!("{name}.ply"));
        write_ply(&path, &surface).expect("write PLY");
        println!("  wrote {}", path.display());
    }
}

fn write_ply(path: &std::path::Path, s: &isoscatter::Surface) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = path.with_extension("ply.part");
    let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
    writeln!(w, "ply\nformat ascii 1.0\nelement vertex {}", s.len())?;
    for p in ["x", "y", "z", "nx", "ny", "nz", "radius"] {
        writeln!(w, "property double {p}")?;
    }
    writeln!(w, "end_header")?;
    for p in &s.points {
        let (x, n) = (p.position, p.normal);
        writeln!(
            w,
            "{} {} {} {} {} {} {}",
            x.x, x.y, x.z, n.x, n.y, n.z, p.radius
        )?;
    }
    w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    std::fs::rename(tmp, path)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("all");
    let tol: f64 = args
        .get(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(Params::default().newton_tol);
    let per_cell: Option<f64> = args.get(3).and_then(|s| s.parse().ok());
    if which == "buckyball" || which == "all" {
        let data = buckyball::generate(1);
        run(
            "buckyball",
            &data,
            &buckyball::Buckyball::new(),
            buckyball::ISOVALUE,
            tol,
            per_cell,
        );
    }
    if which == "silicium" || which == "all" {
        let data = silicium::generate(1);
        run(
            "silicium",
            &data,
            &silicium::Silicium::new(),
            silicium::ISOVALUE,
            tol,
            per_cell,
        );
    }
    if which == "head" || which == "all" {
        let data = head::generate(1);
        run(
            "head",
            &data,
            &head::SheppLogan::new(),
            head::ISOVALUE,
            tol,
            per_cell,
        );
    }
}
