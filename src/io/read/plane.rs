//! Reading 2D scattered data: CSV/TSV with `x,y,value` columns and whitespace `.xyz` files
//! with three numbers a line; and telling 2D files from 3D ones.

use isoscatter_core::plane::Point2;

use super::{fix_line_error, parse_finite, separator_hint, Format, InputError, Location, Source};

/// Points and values of a 2D file, before validation.
pub type PointTable2 = super::PointTable<2>;

/// Whether `src` (of `format`) holds 2D data: a CSV/TSV header with `x` and `y` columns and
/// no `z` column, or an `.xyz` file whose first line has three fields. `columns` given with
/// three names means 2D, with four 3D. Only the first data line is read (into the source's
/// prefix, so that the readers see it again).
///
/// # Errors
/// When the source cannot be read.
pub fn is_2d(
    src: &mut Source<'_>,
    format: Format,
    columns: Option<usize>,
) -> Result<bool, InputError> {
    if let Some(n) = columns {
        return Ok(n == 3);
    }
    let delim = match format {
        Format::Csv => ',',
        Format::Tsv => '\t',
        Format::Xyz => {
            return Ok(src
                .first_data_line()?
                .is_some_and(|l| l.split_whitespace().count() == 3));
        }
        _ => return Ok(false),
    };
    let Some(header) = src.first_data_line()? else {
        return Ok(false);
    };
    let names: Vec<String> = header
        .split(delim)
        .map(|s| s.trim().trim_matches('"').to_ascii_lowercase())
        .collect();
    let has = |n: &str| names.iter().any(|h| h == n);
    Ok(has("x") && has("y") && !has("z"))
}

/// Reads a 2D delimited file: `columns` names x, y and the value (default `x,y,value`; when
/// the file has no `value` column and exactly one column besides x and y, that one).
///
/// # Errors
/// [`InputError`] naming the line and field where the file broke.
pub fn read_delimited_2d(
    src: &mut Source<'_>,
    delimiter: u8,
    columns: Option<&[String; 3]>,
) -> Result<PointTable2, InputError> {
    let path = &src.name().to_path_buf();
    if src.is_empty()? {
        return Err(InputError::unsupported(path, "the file is empty"));
    }
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(src);
    let bad = |line: u64, what: String| InputError::malformed(path, Location::Line(line), what);
    let csv_bad = |e: csv::Error| {
        let line = e.position().map_or(1, |p| p.line());
        if !e.is_io_error() {
            return bad(line, e.to_string());
        }
        match e.into_kind() {
            csv::ErrorKind::Io(io) => fix_line_error(InputError::io(path, io), path),
            _ => bad(line, "read error".into()),
        }
    };
    let header = rdr.headers().map_err(csv_bad)?.clone();
    let find = |name: &str| header.iter().position(|h| h.eq_ignore_ascii_case(name));
    let wanted: [String; 3] = match columns {
        Some(c) => c.clone(),
        None => {
            let v = if find("value").is_some() {
                "value".to_string()
            } else {
                let others: Vec<&str> = header
                    .iter()
                    .filter(|h| !h.eq_ignore_ascii_case("x") && !h.eq_ignore_ascii_case("y"))
                    .collect();
                if others.len() == 1 {
                    others[0].to_string()
                } else {
                    "value".to_string()
                }
            };
            ["x".into(), "y".into(), v]
        }
    };
    let mut idx = [0usize; 3];
    for (k, name) in wanted.iter().enumerate() {
        idx[k] = find(name).ok_or_else(|| {
            let have: Vec<&str> = header.iter().collect();
            bad(
                1,
                format!(
                    "no column `{name}` in the header (columns: {}); choose them with \
                     --columns X,Y,VALUE{}",
                    have.join(", "),
                    separator_hint(&have, delimiter)
                ),
            )
        })?;
    }
    let mut t = PointTable2 {
        value_name: header[idx[2]].to_string(),
        ..Default::default()
    };
    let mut rec = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_bad(e)),
        }
        let line = rec.position().map_or(0, |p| p.line());
        let mut v = [0.0; 3];
        for k in 0..3 {
            v[k] = parse_finite(rec.get(idx[k]).unwrap_or("")).map_err(|what| {
                InputError::malformed(
                    path,
                    Location::Field(line, idx[k] + 1),
                    format!("column `{}`: {what}", wanted[k]),
                )
            })?;
        }
        t.positions.push(Point2::new(v[0], v[1]));
        t.values.push(v[2]);
    }
    Ok(t)
}

/// Reads lines of three numbers `x y value`; blank lines and `#` comments are skipped; a
/// first line of three non-numbers is a header naming the value.
///
/// # Errors
/// [`InputError`] naming the line and field where the file broke.
pub fn read_xyz_2d(src: &mut Source<'_>) -> Result<PointTable2, InputError> {
    if src.is_empty()? {
        let path = src.name().to_path_buf();
        return Err(InputError::unsupported(&path, "the file is empty"));
    }
    super::xyz::read(src)
}
