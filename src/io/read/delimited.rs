//! CSV and TSV with a header line, read with the `csv` crate.

use std::path::Path;

use isoscatter_core::Point3;

use super::{fix_line_error, parse_finite, InputError, Location, PointTable, Source};

const DEFAULT_COLUMNS: [&str; 4] = ["x", "y", "z", "value"];

/// Reads a delimited file whose header names the columns; `columns` picks x, y, z and the
/// value by name (case-insensitive), default `x,y,z,value`. Lines starting with `#` are
/// comments; fields are trimmed.
pub(super) fn read(
    src: &mut Source<'_>,
    delimiter: u8,
    columns: Option<&[String; 4]>,
) -> Result<PointTable, InputError> {
    let path = &src.name().to_path_buf();
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(src);
    let header = rdr.headers().map_err(|e| csv_error(path, e))?.clone();
    if header.iter().all(str::is_empty) {
        return Err(InputError::malformed(
            path,
            Location::Line(1),
            "no header line (only comments or blank lines)",
        ));
    }
    let wanted: Vec<String> = match columns {
        Some(c) => c.to_vec(),
        None => DEFAULT_COLUMNS.iter().map(|s| s.to_string()).collect(),
    };
    let mut idx = [0usize; 4];
    for (k, name) in wanted.iter().enumerate() {
        idx[k] = header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                let have: Vec<&str> = header.iter().collect();
                InputError::malformed(
                    path,
                    Location::Line(1),
                    format!(
                        "no column `{name}` in the header (columns: {}); choose them with \
                         --columns X,Y,Z,VALUE{}",
                        have.join(", "),
                        separator_hint(&have, delimiter)
                    ),
                )
            })?;
    }
    let mut table = PointTable {
        value_name: header[idx[3]].to_string(),
        ..Default::default()
    };
    let mut rec = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_error(path, e)),
        }
        let line = rec.position().map_or(0, |p| p.line());
        let mut v = [0.0; 4];
        for k in 0..4 {
            let field = rec.get(idx[k]).unwrap_or("");
            v[k] = parse_finite(field).map_err(|what| {
                InputError::malformed(
                    path,
                    Location::Field(line, idx[k] + 1),
                    format!("column `{}`: {what}", wanted[k]),
                )
            })?;
        }
        table.positions.push(Point3::new(v[0], v[1], v[2]));
        table.values.push(v[3]);
    }
    Ok(table)
}

/// The columns a 3D delimited file is read by: `columns` if given, else `x,y,z` and `value`
/// (or the column named by `--value`).
///
/// # Errors
/// [`InputError::Unsupported`] when both are given and `value` is not `columns`' fourth.
pub(super) fn columns_3d(
    path: &Path,
    columns: Option<&[String; 4]>,
    value: Option<&str>,
) -> Result<Option<[String; 4]>, InputError> {
    match (columns, value) {
        (Some(c), Some(v)) if !c[3].eq_ignore_ascii_case(v) => Err(InputError::unsupported(
            path,
            format!(
                "--value {v} and --columns {} name different value columns: give one",
                c.join(",")
            ),
        )),
        (Some(c), _) => Ok(Some(c.clone())),
        (None, Some(v)) => Ok(Some(["x", "y", "z", v].map(String::from))),
        (None, None) => Ok(None),
    }
}

/// A hint when a header of one field holds another separator (`;`, a tab, a comma).
pub(crate) fn separator_hint(header: &[&str], delimiter: u8) -> String {
    let [only] = header else {
        return String::new();
    };
    let found = [(';', "`;`"), ('\t', "tabs"), (',', "commas"), ('|', "`|`")]
        .into_iter()
        .find(|(c, _)| *c as u8 != delimiter && only.contains(*c));
    match found {
        Some(('\t', what)) => {
            format!("; the header seems separated by {what}: read it with --format tsv")
        }
        Some((',', what)) => {
            format!("; the header seems separated by {what}: read it with --format csv")
        }
        Some((_, what)) => format!(
            "; the header seems separated by {what}, but this reader splits at {}: convert \
             the separators",
            if delimiter == b'\t' { "tabs" } else { "commas" }
        ),
        None => String::new(),
    }
}

fn csv_error(path: &Path, e: csv::Error) -> InputError {
    let line = e.position().map(|p| p.line());
    match e.into_kind() {
        csv::ErrorKind::Io(io) => fix_line_error(InputError::io(path, io), path),
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => InputError::malformed(
            path,
            Location::Line(pos.map_or(line.unwrap_or(0), |p| p.line())),
            format!("{len} fields where the header has {expected_len}"),
        ),
        csv::ErrorKind::Utf8 { pos, err } => InputError::malformed(
            path,
            Location::Line(pos.map_or(line.unwrap_or(0), |p| p.line())),
            format!("not UTF-8 text ({err})"),
        ),
        other => InputError::malformed(
            path,
            Location::Line(line.unwrap_or(0)),
            format!("{other:?}"),
        ),
    }
}
