//! PLY, ascii and binary, read with `ply-rs-bw`: the `vertex` element's scalar properties.

use std::io::{BufRead, Read};
use std::path::Path;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{Encoding, Property, PropertyAccess, PropertyAccessResult, PropertyType};

use isoscatter_core::Point3;

use super::{check_finite, fix_line_error, InputError, Location, PointTable, Source};

/// Properties that are never the scalar value by default.
const NOT_VALUES: [&str; 11] = [
    "x", "y", "z", "nx", "ny", "nz", "red", "green", "blue", "alpha", "radius",
];

/// One element's properties in header order (lists become NaN).
struct Row(Vec<f64>);

impl PropertyAccess for Row {
    fn new() -> Self {
        Row(Vec::with_capacity(8))
    }
    fn set_property(&mut self, _name: &str, p: Property) -> PropertyAccessResult {
        let v = match p {
            Property::Char(v) => v as f64,
            Property::UChar(v) => v as f64,
            Property::Short(v) => v as f64,
            Property::UShort(v) => v as f64,
            Property::Int(v) => v as f64,
            Property::UInt(v) => v as f64,
            Property::Float(v) => v as f64,
            Property::Double(v) => v,
            _ => f64::NAN,
        };
        self.0.push(v);
        PropertyAccessResult::Set
    }
}

/// A `BufRead` that counts the bytes consumed, so errors in binary payloads get a byte offset.
struct Counting<R> {
    inner: R,
    pos: u64,
}

impl<R: BufRead> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.pos += n as u64;
        Ok(n)
    }
}

impl<R: BufRead> BufRead for Counting<R> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        self.inner.fill_buf()
    }
    fn consume(&mut self, amt: usize) {
        self.pos += amt as u64;
        self.inner.consume(amt)
    }
}

/// Columns of a PLY file's `vertex` element.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlyColumns {
    /// The scalar property names of the vertex element, in header order.
    pub names: Vec<String>,
    /// For each requested name, its values (`None` when the file has no such property).
    pub columns: Vec<Option<Vec<f64>>>,
    /// Number of vertices.
    pub count: usize,
    /// The header's comments.
    pub comments: Vec<String>,
}

fn scalar_size(t: &PropertyType) -> Option<u64> {
    use ply_rs_bw::ply::ScalarType::*;
    match t {
        PropertyType::Scalar(s) => Some(match s {
            Char | UChar => 1,
            Short | UShort => 2,
            Int | UInt | Float => 4,
            Double => 8,
        }),
        PropertyType::List(..) => None,
    }
}

/// Reads the `vertex` element of a PLY file and returns the requested scalar properties.
///
/// # Errors
/// [`InputError`] with the line (ascii) or byte and vertex (binary) where the file broke, or
/// naming a missing `vertex` element.
pub fn read_ply_columns(path: &Path, wanted: &[&str]) -> Result<PlyColumns, InputError> {
    read_ply_columns_from(&mut Source::open(path)?, wanted)
}

/// [`read_ply_columns`] of an opened [`Source`].
///
/// # Errors
/// As [`read_ply_columns`].
pub fn read_ply_columns_from(
    src: &mut Source<'_>,
    wanted: &[&str],
) -> Result<PlyColumns, InputError> {
    let wanted: Vec<String> = wanted.iter().map(|s| s.to_string()).collect();
    read_selected(src, |_| Ok(wanted))
}

/// Reads the vertex properties that `pick` chooses from the header's property names.
fn read_selected(
    src: &mut Source<'_>,
    pick: impl FnOnce(&[String]) -> Result<Vec<String>, InputError>,
) -> Result<PlyColumns, InputError> {
    let path = &src.name().to_path_buf();
    if src.is_empty()? {
        return Err(InputError::unsupported(path, "the file is empty"));
    }
    let mut reader = Reader::new(Counting { inner: src, pos: 0 });
    let parser = Parser::<Row>::new();
    let header = parser.read_header(&mut reader).map_err(|e| {
        let at = Location::Line(e.line().unwrap_or(reader.line().max(1)) as u64);
        InputError::malformed(path, at, format!("bad PLY header: {e}"))
    })?;
    if header.encoding != Encoding::Ascii {
        reader.get_mut().inner.unlimit_lines();
    }
    let Some(vdef) = header.elements.get("vertex") else {
        return Err(InputError::unsupported(path, "no `vertex` element"));
    };
    let names: Vec<String> = vdef.properties.keys().cloned().collect();
    let wanted = pick(&names)?;
    let mut out = PlyColumns {
        names: names.clone(),
        columns: vec![None; wanted.len()],
        count: vdef.count,
        comments: header.comments.clone(),
    };
    let header_end = reader.get_ref().pos;
    for (name, def) in &header.elements {
        let start = reader.get_ref().pos;
        let stride: Option<u64> = def
            .properties
            .values()
            .map(|p| scalar_size(&p.data_type))
            .sum();
        let rows = parser
            .read_payload_for_element(&mut reader, def, &header)
            .map_err(|e| {
                let at = match (header.encoding, e.line()) {
                    (Encoding::Ascii, Some(l)) => Location::Line(l as u64),
                    (Encoding::Ascii, None) => Location::Line(reader.line() as u64),
                    _ => {
                        let pos = reader.get_ref().pos;
                        match stride {
                            Some(s) if s > 0 => Location::Element(pos, (pos - start) / s),
                            _ => Location::Byte(pos),
                        }
                    }
                };
                let what = if e.kind() == std::io::ErrorKind::UnexpectedEof {
                    format!(
                        "file ends inside element `{name}` (header declares {} of them, {} \
                         header bytes)",
                        def.count, header_end
                    )
                } else {
                    format!("bad `{name}` data: {e}")
                };
                InputError::malformed(path, at, what)
            })?;
        if name != "vertex" {
            continue;
        }
        for (k, w) in wanted.iter().enumerate() {
            let Some(j) = names.iter().position(|n| n == w) else {
                continue;
            };
            if scalar_size(&vdef.properties[w.as_str()].data_type).is_none() {
                return Err(InputError::unsupported(
                    path,
                    format!("vertex property `{w}` is a list, not a scalar"),
                ));
            }
            let mut col = Vec::with_capacity(rows.len());
            for (i, r) in rows.iter().enumerate() {
                let v = check_finite(r.0[j], &format!("property `{w}`")).map_err(|what| {
                    let at = match header.encoding {
                        // the ascii payload starts on the line after `end_header`
                        Encoding::Ascii => Location::Line(header_lines(&header) + i as u64 + 1),
                        _ => Location::Element(start + i as u64 * stride.unwrap_or(0), i as u64),
                    };
                    InputError::malformed(path, at, what)
                })?;
                col.push(v);
            }
            out.columns[k] = Some(col);
        }
    }
    // Data after the last element: the header declares fewer elements than the body holds.
    let end = reader.get_ref().pos;
    let mut rest = Vec::new();
    Read::by_ref(reader.get_mut())
        .take(4096)
        .read_to_end(&mut rest)
        .map_err(|e| fix_line_error(InputError::io(path, e), path))?;
    if let Some(i) = rest.iter().position(|b| !b.is_ascii_whitespace()) {
        let at = match header.encoding {
            Encoding::Ascii => {
                let rows: usize = header.elements.values().map(|e| e.count).sum();
                let blank = rest[..i].iter().filter(|&&b| b == b'\n').count();
                Location::Line(header_lines(&header) + (rows + blank) as u64 + 1)
            }
            _ => Location::Byte(end + i as u64),
        };
        let counts: Vec<String> = header
            .elements
            .iter()
            .map(|(n, e)| format!("{} `{n}`", e.count))
            .collect();
        return Err(InputError::malformed(
            path,
            at,
            format!(
                "data after the last element: the header declares {}, the body holds more",
                counts.join(", ")
            ),
        ));
    }
    Ok(out)
}

/// Number of header lines (ascii payloads start after them). Only used for error locations of
/// ascii files, where every header line is one of these.
fn header_lines(h: &ply_rs_bw::ply::Header) -> u64 {
    let props: usize = h.elements.values().map(|e| e.properties.len()).sum();
    (3 + h.comments.len() + h.obj_infos.len() + h.elements.len() + props) as u64
}

fn choose_value(path: &Path, names: &[String], value: Option<&str>) -> Result<String, InputError> {
    Ok(match value {
        Some(v) => v.to_string(),
        None if names.iter().any(|n| n == "value") => "value".into(),
        None => {
            let cands: Vec<&String> = names
                .iter()
                .filter(|n| !NOT_VALUES.contains(&n.as_str()))
                .collect();
            match cands.as_slice() {
                [one] => one.to_string(),
                _ => {
                    return Err(InputError::unsupported(
                        path,
                        format!(
                            "which vertex property holds the values? properties: {}; choose \
                             with --value NAME",
                            names.join(", ")
                        ),
                    ))
                }
            }
        }
    })
}

/// Reads x, y, z and the value property (`value`, or the only scalar that is not a
/// coordinate, normal, colour or radius).
pub(super) fn read_points(
    src: &mut Source<'_>,
    value: Option<&str>,
) -> Result<PointTable, InputError> {
    let path = &src.name().to_path_buf();
    let mut chosen = String::new();
    let c = read_selected(src, |names| {
        chosen = choose_value(path, names, value)?;
        Ok(["x", "y", "z", chosen.as_str()].map(String::from).to_vec())
    })?;
    let value_name = chosen;
    let mut cols = Vec::with_capacity(4);
    for (k, col) in c.columns.into_iter().enumerate() {
        let name = ["x", "y", "z", value_name.as_str()][k];
        cols.push(col.ok_or_else(|| {
            InputError::unsupported(
                path,
                format!(
                    "no vertex property `{name}` (properties: {})",
                    c.names.join(", ")
                ),
            )
        })?);
    }
    let positions = (0..c.count)
        .map(|i| Point3::new(cols[0][i], cols[1][i], cols[2][i]))
        .collect();
    Ok(PointTable {
        positions,
        values: cols.pop().unwrap_or_default(),
        value_name,
    })
}
