//! From a data file to surface files with the library alone (feature `io`), the README's
//! library example:
//!
//! ```sh
//! cargo run --release --features io --example file_to_file -- data.csv 0.5 surface.vtp
//! ```
//!
//! Reads `data.csv` (or any format `isoscatter::io` reads), extracts the isosurface, and
//! streams its points (and the welded mesh beside them, `surface-mesh.vtp`) into `.vtp` or
//! `.ply` files by extension. Without arguments, it writes a small sample `data.csv` into
//! the temporary folder first and uses that.

use std::path::PathBuf;

use isoscatter::io::{read_points, FileSink, ReadOptions};
use isoscatter::{Options, Params, ScatteredData};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (input, iso, output) = match args.as_slice() {
        [i, v, o] => (PathBuf::from(i), v.parse::<f64>()?, PathBuf::from(o)),
        [] => {
            let dir = std::env::temp_dir().join("isoscatter-file-to-file");
            std::fs::create_dir_all(&dir)?;
            let csv = dir.join("data.csv");
            std::fs::write(&csv, sample_csv())?;
            (csv, 0.5, dir.join("surface.vtp"))
        }
        _ => return Err("usage: file_to_file DATA ISOVALUE OUT.vtp|OUT.ply".into()),
    };

    // any format by extension: .csv .tsv .xyz .ply .vtk .vtp .vtu .npy
    let table = read_points(&input, &ReadOptions::default())?;
    let data = ScatteredData::new(table.positions, table.values)?; // validated, duplicates merged

    let stem = output.file_stem().unwrap_or_default().to_string_lossy();
    let ext = output.extension().unwrap_or_default().to_string_lossy();
    let mesh = output.with_file_name(format!("{stem}-mesh.{ext}"));
    let mut sink = FileSink::new(vec![output.clone()], Some(vec![mesh.clone()]), vec![]);
    let mut options = Options::default();
    options.mesh = true; // the welded, watertight triangle mesh too
    let report = isoscatter::extract_into(&data, &[iso], &Params::default(), &mut sink, options)?;

    println!(
        "{}: {} points, {}: {} triangles, in {:.2} s (l_b = {})",
        output.display(),
        sink.counts()[0],
        mesh.display(),
        sink.triangle_counts()[0],
        report.timings.total,
        report.binning_level
    );
    Ok(())
}

/// 4,096 points on a jittered grid in the unit cube, valued by the distance to its centre
/// over 0.6 (so the isosurface 0.5 is a sphere of radius 0.3).
fn sample_csv() -> String {
    let mut s = String::from("x,y,z,value\n");
    for i in 0..4096u32 {
        let j =
            |k: u32| (k as f64 + 0.5 + 0.3 * ((i * 7919 + k * 104729) % 97) as f64 / 97.0) / 16.0;
        let (x, y, z) = (j(i % 16), j((i / 16) % 16), j(i / 256));
        let r = ((x - 0.5f64).powi(2) + (y - 0.5f64).powi(2) + (z - 0.5f64).powi(2)).sqrt();
        s.push_str(&format!("{x},{y},{z},{}\n", r / 0.6));
    }
    s
}
