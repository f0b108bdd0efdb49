//! Whitespace-separated `x y z value` text (`.xyz`).

use std::io::BufRead;

use isoscatter_core::Point3;

use super::{fix_line_error, parse_finite, InputError, Location, PointTable, Source};

/// Reads lines of four numbers separated by spaces or tabs. Blank lines and lines starting
/// with `#` are skipped; a first line that is not numeric (a header such as `x y z rho`) names
/// the value column.
pub(super) fn read(src: &mut Source<'_>) -> Result<PointTable, InputError> {
    let path = &src.name().to_path_buf();
    let r = src;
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
            _ => fix_line_error(InputError::io(path, e), path),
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
                format!(
                    "{} fields where 4 (x y z value) are expected{}",
                    fields.len(),
                    field_hint(t)
                ),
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

/// A hint for a line whose fields seem separated by something else than white space.
pub(crate) fn field_hint(line: &str) -> &'static str {
    if line.contains(',') {
        "; fields are separated by spaces or tabs (for commas: --format csv)"
    } else if line.contains(';') {
        "; fields are separated by spaces or tabs, not `;`"
    } else {
        ""
    }
}
