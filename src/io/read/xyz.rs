//! Whitespace-separated `x y z value` text (`.xyz`), and `x y value` in the plane.

use std::io::BufRead;

use isoscatter_core::Point;

use super::{fix_line_error, parse_finite, InputError, Location, PointTable, Source};

/// Reads lines of `D + 1` numbers (four in space, three in the plane) separated by spaces or
/// tabs. Blank lines and lines starting with `#` are skipped; a first line that is not numeric
/// (a header such as `x y z rho`) names the value column.
pub(super) fn read<const D: usize>(src: &mut Source<'_>) -> Result<PointTable<D>, InputError> {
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
        if !seen_data && fields.len() == D + 1 && fields.iter().all(|f| f.parse::<f64>().is_err()) {
            table.value_name = fields[D].to_string();
            seen_data = true;
            continue;
        }
        seen_data = true;
        if fields.len() != D + 1 {
            let names = if D == 2 { "x y value" } else { "x y z value" };
            return Err(InputError::malformed(
                path,
                Location::Line(n),
                format!(
                    "{} fields where {} ({names}) are expected{}",
                    fields.len(),
                    D + 1,
                    field_hint(t)
                ),
            ));
        }
        let mut p = Point::<D>::origin();
        for (k, f) in fields.iter().enumerate() {
            let v = parse_finite(f)
                .map_err(|what| InputError::malformed(path, Location::Field(n, k + 1), what))?;
            if k < D {
                p[k] = v;
            } else {
                table.values.push(v);
            }
        }
        table.positions.push(p);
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn table<const D: usize>(text: &'static str) -> Result<PointTable<D>, InputError> {
        let mut src = Source::from_reader(Path::new("t.xyz"), Box::new(text.as_bytes()), None)?;
        read::<D>(&mut src)
    }

    #[test]
    fn both_dimensions_read_headers_comments_and_rows() {
        let t = table::<3>("x y z rho\n# comment\n\n1 2 3 4\n5\t6 7 8\n").unwrap();
        assert_eq!(t.value_name, "rho");
        assert_eq!(
            t.positions,
            vec![Point::from([1.0, 2.0, 3.0]), Point::from([5.0, 6.0, 7.0])]
        );
        assert_eq!(t.values, vec![4.0, 8.0]);
        let t = table::<2>("x y h\n1 2 3\n# c\n4 5 6\n").unwrap();
        assert_eq!(t.value_name, "h");
        assert_eq!(
            t.positions,
            vec![Point::from([1.0, 2.0]), Point::from([4.0, 5.0])]
        );
        assert_eq!(t.values, vec![3.0, 6.0]);
    }

    #[test]
    fn errors_name_the_line_and_field_in_both_dimensions() {
        let e = table::<3>("1 2 3 4\n1 2 3\n").unwrap_err().to_string();
        assert!(
            e.contains("line 2") && e.contains("3 fields where 4 (x y z value)"),
            "{e}"
        );
        let e = table::<2>("1 2 3\n1 2 3 4\n").unwrap_err().to_string();
        assert!(
            e.contains("line 2") && e.contains("4 fields where 3 (x y value)"),
            "{e}"
        );
        let e = table::<2>("1 2 3\n1 nan 3\n").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("field 2"), "{e}");
    }
}
