//! Whitespace-separated `x y z value` text (`.xyz`).

use std::io::BufRead;
use std::path::Path;

use isoscatter::core::Point3;

use super::{parse_finite, InputError, Location, PointTable};

/// Reads lines of four numbers separated by spaces or tabs. Blank lines and lines starting
/// with `#` are skipped; a first line that is not numeric (a header such as `x y z rho`) names
/// the value column.
pub(super) fn read(path: &Path) -> Result<PointTable, InputError> {
    let file = std::fs::File::open(path).map_err(|e| InputError::io(path, e))?;
    let mut r = std::io::BufReader::new(file);
    let mut table = PointTable {
        value_name: "value".into(),
        ..Default::default()
    };
    let mut line = String::new();
    let mut n = 0u64;
    let mut seen_data = false;
    loop {
        line.clear();
        let got = r.read_line(&mut line).map_err(|e| match e.kind() {
            std::io::ErrorKind::InvalidData => {
                InputError::malformed(path, Location::Line(n + 1), "not UTF-8 text")
            }
            _ => InputError::io(path, e),
        })?;
        if got == 0 {
            break;
        }
        n += 1;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = t.split_whitespace().collect();
        if !seen_data && fields.len() == 4 && fields.iter().all(|f| f.parse::<f64>().is_err()) {
            table.value_name = fields[3].to_string();
            seen_data = true;
            continue;
        }
        seen_data = true;
        if fields.len() != 4 {
            return Err(InputError::malformed(
                path,
                Location::Line(n),
                format!("{} fields where 4 (x y z value) are expected", fields.len()),
            ));
        }
        let mut v = [0.0; 4];
        for k in 0..4 {
            v[k] = parse_finite(fields[k])
                .map_err(|what| InputError::malformed(path, Location::Field(n, k + 1), what))?;
        }
        table.positions.push(Point3::new(v[0], v[1], v[2]));
        table.values.push(v[3]);
    }
    Ok(table)
}
