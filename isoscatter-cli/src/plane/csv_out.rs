//! The isolines as CSV: one row per point, in polyline order.
//!
//! ```text
//! line,closed,value,x,y,nx,ny
//! 0,true,0.5,0.2331,0.4127,-0.8843,0.4669
//! ```
//! `line` numbers the polylines from 0; the rows of one polyline are consecutive and in
//! order, running with the higher values on the left; `closed` says whether its last point
//! joins its first (the first point is not repeated). `value` is the isovalue, `nx ny` the
//! unit normal (toward increasing value). Coordinates are the input's.

use std::io::{self, BufWriter, Write};
use std::path::Path;

use isoscatter::plane::Isolines;

use isoscatter::io::AtomicFile;

/// Writes `lines` to `path` as CSV (to a temporary name, renamed when complete); returns the
/// number of rows.
///
/// # Errors
/// When the file cannot be written.
pub fn write_isolines_csv(path: &Path, lines: &Isolines) -> io::Result<usize> {
    let mut f = AtomicFile::create(path)?;
    let mut rows = 0;
    {
        let mut w = BufWriter::new(f.file());
        writeln!(w, "line,closed,value,x,y,nx,ny")?;
        for (k, l) in lines.polylines.iter().enumerate() {
            let iso = lines.isovalues[l.iso as usize];
            for &i in &l.points {
                let p = &lines.points[i as usize];
                writeln!(
                    w,
                    "{k},{},{iso},{},{},{},{}",
                    l.closed, p.position.x, p.position.y, p.normal.x, p.normal.y
                )?;
                rows += 1;
            }
        }
        w.flush()?;
    }
    f.commit()?;
    Ok(rows)
}

/// Writes scattered data as `x,y,value` CSV (the demo's input, to run `extract` on).
///
/// # Errors
/// When the file cannot be written.
pub fn write_data_csv(
    path: &Path,
    positions: &[isoscatter::plane::Point2],
    values: &[f64],
) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    {
        let mut w = BufWriter::new(f.file());
        writeln!(w, "x,y,value")?;
        for (p, v) in positions.iter().zip(values) {
            writeln!(w, "{},{},{v}", p.x, p.y)?;
        }
        w.flush()?;
    }
    f.commit()
}
