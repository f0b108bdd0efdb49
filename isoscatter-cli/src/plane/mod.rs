//! 2D data: `x,y,value` files to isolines (CSV) and contour maps (SVG, PNG).
//!
//! `extract` routes here when the input is 2D ([`isoscatter::io::is_2d`]: a CSV/TSV header with `x`
//! and `y` and no `z`, an `.xyz` file of three numbers a line, or `--columns X,Y,VALUE`).
//! The output `-o OUT.csv` holds the isolines ([`csv_out`]); `-o OUT.svg` or `-o OUT.png`
//! writes that picture and the CSV beside it (`OUT.csv`); `--plot FILE` (repeatable) adds
//! pictures. `demo --data franke` makes Franke's function on 20,000 scattered points and
//! writes the data, the isolines, both pictures and the report.

pub mod csv_out;
pub mod plot;

use std::path::{Path, PathBuf};

use isoscatter::plane::{
    extract_isolines_with, Isolines, Normalization2, Options2, Params, Report2, ScatteredData2,
};

use crate::args::InputArgs;
use crate::error::CliError;
use crate::out::Out;
use isoscatter::io::{Format, Source};

/// Whether the input of `a`, opened as `src`, is 2D (see the module docs).
///
/// # Errors
/// An input error when the source cannot be read.
pub fn wants_2d(a: &InputArgs, src: &mut Source<'_>) -> Result<bool, CliError> {
    let columns = a.columns.as_ref().map(|c| c.split(',').count());
    let explicit = a.format.map(Format::from);
    let Ok(format) = Format::of(src, explicit) else {
        return Ok(false); // the 3D reader reports the unknown format
    };
    Ok(isoscatter::io::is_2d(src, format, columns)?)
}

/// Reads and validates 2D data.
pub(crate) fn load2(
    a: &InputArgs,
    src: &mut Source<'_>,
    o: &mut Out<'_>,
) -> Result<ScatteredData2, CliError> {
    let explicit = a.format.map(Format::from);
    let format = Format::of(src, explicit).ok();
    let columns = match (&a.columns, &a.value) {
        (Some(c), v) => {
            let list: Vec<String> = c.split(',').map(|s| s.trim().to_string()).collect();
            let cols = <[String; 3]>::try_from(list).map_err(|_| {
                CliError::Usage(format!("--columns {c}: expected X,Y,VALUE for 2D data"))
            })?;
            if let Some(v) = v.as_ref().filter(|v| !cols[2].eq_ignore_ascii_case(v)) {
                return Err(CliError::Usage(format!(
                    "--value {v} and --columns {c} name different value columns: give one"
                )));
            }
            Some(cols)
        }
        (None, Some(v)) => Some(["x".to_string(), "y".to_string(), v.clone()]),
        (None, None) => None,
    };
    let table = match format {
        Some(Format::Csv) => isoscatter::io::read_delimited_2d(src, b',', columns.as_ref())?,
        Some(Format::Tsv) => isoscatter::io::read_delimited_2d(src, b'\t', columns.as_ref())?,
        Some(Format::Xyz) => isoscatter::io::read_xyz_2d(src)?,
        _ => {
            return Err(CliError::Usage(format!(
                "{}: 2D data is read from CSV, TSV or XYZ files",
                a.input.display()
            )))
        }
    };
    o.note(&format!(
        "read {} 2D points (values: `{}`) from {}",
        table.positions.len(),
        table.value_name,
        a.input.display()
    ));
    let policy = isoscatter::core::DuplicatePolicy::from(a.duplicates);
    let data = ScatteredData2::with_policy(table.positions, table.values, policy).map_err(|e| {
        CliError::Data {
            path: src.name().to_path_buf(),
            source: e,
        }
    })?;
    let d = data.duplicates();
    if d.merged > 0 {
        o.warn(&format!(
            "{}: {} duplicate points merged ({} groups with differing values)",
            a.input.display(),
            d.merged,
            d.conflicting_groups
        ));
    }
    Ok(data)
}

/// The CSV and picture paths of `-o OUT` and `--plot`.
pub(crate) fn outputs(out: &Path, plots: &[PathBuf]) -> Result<(PathBuf, Vec<PathBuf>), CliError> {
    let ext = |p: &Path| {
        p.extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default()
    };
    let mut pics = Vec::new();
    let csv = match ext(out).as_str() {
        _ if crate::paths::is_special(out) => out.to_path_buf(),
        "csv" => out.to_path_buf(),
        "svg" | "png" => {
            pics.push(out.to_path_buf());
            out.with_extension("csv")
        }
        "" => out.with_extension("csv"),
        e => {
            return Err(CliError::Usage(format!(
                "-o {}: `.{e}`: 2D data give isolines as .csv, or a contour map as .svg or .png",
                out.display()
            )))
        }
    };
    for p in plots {
        match ext(p).as_str() {
            "svg" | "png" => pics.push(p.clone()),
            e => {
                return Err(CliError::Usage(format!(
                    "--plot {}: `.{e}`: expected an .svg or .png file",
                    p.display()
                )))
            }
        }
    }
    Ok((csv, pics))
}

pub(crate) fn write_plots(
    pics: &[PathBuf],
    data: &ScatteredData2,
    lines: &Isolines,
    size: u32,
) -> Result<(), CliError> {
    let pi = plot::PlotInput {
        positions: data.positions(),
        values: data.values(),
        lines,
        size,
    };
    for p in pics {
        let r = if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("svg")) {
            plot::write_svg(p, &pi)
        } else {
            plot::write_png(p, &pi)
        };
        r.map_err(|e| CliError::write(p, e))?;
    }
    Ok(())
}

pub(crate) fn report_json(
    rep: &Report2,
    csv: &Path,
    pics: &[PathBuf],
    name: &str,
) -> serde_json::Value {
    let mut json = serde_json::to_value(rep).expect("the report serializes");
    json["data_set"] = name.into();
    json["isolines_csv"] = csv.display().to_string().into();
    json["plots"] = pics
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .into();
    json["threads"] = rayon::current_num_threads().into();
    json
}

pub(crate) fn run_2d(
    data: &ScatteredData2,
    isovalues: &[f64],
    params: &Params,
    progress: bool,
) -> Result<(Isolines, Report2), CliError> {
    let spin = crate::progress::spinner(progress, "quadtree, local RBFs, stencils");
    let r = extract_isolines_with(data, isovalues, params, Options2::default());
    spin.finish_and_clear();
    r.map_err(CliError::Plane)
}

pub(crate) fn summary(o: &mut Out<'_>, lines: &Isolines, rep: &Report2) {
    let c = &rep.contour;
    o.note(&format!(
        "binning level {} ({} × {} cells), {} stencils ({} skipped, at most {} points), \
         {} triangles, {} segments, {} samples, {} dropped, {} joins",
        rep.binning_level,
        rep.grid_dims[0],
        rep.grid_dims[1],
        c.stencils,
        c.stencils_skipped,
        c.max_stencil_points,
        c.triangles,
        c.segments,
        c.samples,
        c.dropped.total(),
        c.joins
    ));
    for (i, iso) in lines.isovalues.iter().enumerate() {
        let n = lines.polylines.iter().filter(|l| l.iso == i as u32);
        let (mut open, mut closed) = (0, 0);
        for l in n {
            if l.closed {
                closed += 1
            } else {
                open += 1
            }
        }
        o.say(&format!(
            "isovalue {iso}: {} points, {closed} closed and {open} open polylines",
            c.points_per_isovalue.get(i).copied().unwrap_or(0)
        ));
    }
}

/// The isovalues of the Franke demo.
pub const FRANKE_ISOVALUES: [f64; 6] = [0.1, 0.3, 0.5, 0.7, 0.9, 1.1];

/// `info` on 2D data: points, extent, values, binning grid.
///
/// # Errors
/// Reading or validating the data.
pub(crate) fn info(
    a: &InputArgs,
    src: &mut Source<'_>,
    json: bool,
    o: &mut Out<'_>,
) -> Result<(), CliError> {
    use isoscatter::plane::BinningGrid2;
    let data = load2(a, src, o)?;
    let b = data.bounds();
    let (lo, hi) = data.value_range();
    let norm = Normalization2::fit(&b);
    let unit: Vec<_> = data.positions().iter().map(|p| norm.to_unit(p)).collect();
    let tree = isoscatter::core::plane::Quadtree::new(&unit);
    let grid = BinningGrid2::new(&tree, &Params::default().binning).map_err(CliError::Params)?;
    let v = serde_json::json!({
        "dimension": 2,
        "points": data.len(),
        "duplicates_merged": data.duplicates().merged,
        "min": [b.min.x, b.min.y],
        "max": [b.max.x, b.max.y],
        "value_range": [lo, hi],
        "binning_level": grid.level(),
        "grid_dims": grid.dims(),
        "empty_cells": grid.interior_empty_count(),
    });
    if json {
        o.say(&serde_json::to_string_pretty(&v).expect("plain data serializes"));
    } else {
        o.say(&format!(
            "2D data: {} points\nextent: [{}, {}] × [{}, {}]\nvalues: [{lo}, {hi}]\n\
             binning level {} ({} × {} cells, {} empty inside the layer)",
            data.len(),
            b.min.x,
            b.max.x,
            b.min.y,
            b.max.y,
            grid.level(),
            grid.dims()[0],
            grid.dims()[1],
            grid.interior_empty_count()
        ));
    }
    Ok(())
}
