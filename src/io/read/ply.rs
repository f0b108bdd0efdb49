//! PLY, ascii and binary, read with `ply-rs-bw`: the `vertex` element's scalar properties.

use std::io::{BufRead, Read};
use std::path::Path;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{Encoding, Property, PropertyAccess, PropertyAccessResult, PropertyType};

use isoscatter_core::Point3;

use super::part::{Decode, Records};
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
    read_selected(src, |_| Ok(wanted), true)
}

/// Reads the vertex properties that `pick` chooses from the header's property names; a binary
/// vertex element of scalars is read by [`read_binary_columns`] when `direct` (else by the
/// generic parser: the same columns and errors, tested against each other).
fn read_selected(
    src: &mut Source<'_>,
    pick: impl FnOnce(&[String]) -> Result<Vec<String>, InputError>,
    direct: bool,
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
        // where a binary payload broke (the element, when the rows have a fixed size), and
        // what, for both readers
        let binary_at = |pos: u64| match stride.and_then(|s| (pos - start).checked_div(s)) {
            Some(k) => Location::Element(pos, k),
            None => Location::Byte(pos),
        };
        let payload_error = |at: Location, eof: bool, e: &dyn std::fmt::Display| {
            let what = if eof {
                eof_message(name, def.count, header_end)
            } else {
                format!("bad `{name}` data: {e}")
            };
            InputError::malformed(path, at, what)
        };
        if direct && name == "vertex" && header.encoding != Encoding::Ascii && stride.is_some() {
            let big = header.encoding == Encoding::BinaryBigEndian;
            let cols = read_binary_columns(reader.get_mut(), def, &wanted, big).map_err(|e| {
                let eof = e.kind() == std::io::ErrorKind::UnexpectedEof;
                payload_error(binary_at(reader.get_ref().pos), eof, &e)
            })?;
            for (k, (w, col)) in wanted.iter().zip(cols).enumerate() {
                let Some(col) = col else { continue };
                let what = format!("property `{w}`");
                if let Some(i) = col.iter().position(|v| !v.is_finite()) {
                    let s = stride.unwrap_or(0);
                    let at = Location::Element(start + i as u64 * s, i as u64);
                    let msg = check_finite(col[i], &what).expect_err("not finite");
                    return Err(InputError::malformed(path, at, msg));
                }
                out.columns[k] = Some(col);
            }
            continue;
        }
        let rows = parser
            .read_payload_for_element(&mut reader, def, &header)
            .map_err(|e| {
                let at = match (header.encoding, e.line()) {
                    (Encoding::Ascii, Some(l)) => Location::Line(l as u64),
                    (Encoding::Ascii, None) => Location::Line(reader.line() as u64),
                    _ => binary_at(reader.get_ref().pos),
                };
                payload_error(at, e.kind() == std::io::ErrorKind::UnexpectedEof, &e)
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
            let label = format!("property `{w}`");
            for (i, r) in rows.iter().enumerate() {
                let v = check_finite(r.0[j], &label).map_err(|what| {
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

/// The error text of a payload that ends before the header's count of elements.
fn eof_message(name: &str, count: usize, header_bytes: u64) -> String {
    format!(
        "file ends inside element `{name}` (header declares {count} of them, {header_bytes} \
         header bytes)"
    )
}

/// Rows of binary elements read at a time by [`read_binary_columns`].
const BINARY_ROWS: usize = 1 << 14;

/// The wanted scalar properties of a binary element whose properties are all scalars, read
/// straight from the bytes in blocks of [`BINARY_ROWS`] rows (the generic parser builds a map
/// per row, which made reading most of the time of loading a large file). The columns hold
/// the same values as the generic path's (every type converts to `f64` exactly); `None` for a
/// name the element does not have. The stream is left after the element.
fn read_binary_columns<R: Read>(
    r: &mut R,
    def: &ply_rs_bw::ply::ElementDef,
    wanted: &[String],
    big: bool,
) -> std::io::Result<Vec<Option<Vec<f64>>>> {
    use ply_rs_bw::ply::ScalarType;
    let mut layout = Vec::new(); // (offset in the row, type) of each property
    let mut row = 0usize;
    for p in def.properties.values() {
        let PropertyType::Scalar(t) = &p.data_type else {
            return Err(std::io::Error::other("a list property"));
        };
        layout.push((p.name.as_str(), row, t));
        row += scalar_size(&p.data_type).unwrap_or(0) as usize;
    }
    let picked: Vec<Option<(usize, &ScalarType)>> = wanted
        .iter()
        .map(|w| layout.iter().find(|l| l.0 == w).map(|l| (l.1, l.2)))
        .collect();
    let mut cols: Vec<Option<Vec<f64>>> = picked
        .iter()
        .map(|p| p.map(|_| Vec::with_capacity(def.count)))
        .collect();
    let mut buf = vec![0u8; row * BINARY_ROWS.min(def.count.max(1))];
    let mut left = def.count;
    while left > 0 {
        let n = left.min(BINARY_ROWS);
        let bytes = &mut buf[..n * row];
        r.read_exact(bytes)?;
        for (col, p) in cols.iter_mut().zip(&picked) {
            let (Some(col), Some((off, t))) = (col.as_mut(), p) else {
                continue;
            };
            col.extend(
                bytes
                    .chunks_exact(row)
                    .map(|rw| decode(&rw[*off..], t, big)),
            );
        }
        left -= n;
    }
    Ok(cols)
}

/// One binary scalar of type `t` at the start of `b`, as `f64` (exact for every PLY type).
fn decode(b: &[u8], t: &ply_rs_bw::ply::ScalarType, big: bool) -> f64 {
    use ply_rs_bw::ply::ScalarType::*;
    macro_rules! num {
        ($ty:ty, $n:expr) => {{
            let a: [u8; $n] = b[..$n].try_into().expect("row holds the property");
            if big {
                <$ty>::from_be_bytes(a) as f64
            } else {
                <$ty>::from_le_bytes(a) as f64
            }
        }};
    }
    match t {
        Char => b[0] as i8 as f64,
        UChar => b[0] as f64,
        Short => num!(i16, 2),
        UShort => num!(u16, 2),
        Int => num!(i32, 4),
        UInt => num!(u32, 4),
        Float => num!(f32, 4),
        Double => num!(f64, 8),
    }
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

/// Where the points of a binary PLY file are ([`read_points_part`](super::read_points_part)):
/// `None` for an ascii file, a vertex element with a list property or after an element with
/// one, and for any header the whole reader refuses (it then names the error).
pub(super) fn records(
    src: &mut Source<'_>,
    value: Option<&str>,
) -> Result<Option<Records>, InputError> {
    let path = &src.name().to_path_buf();
    let mut reader = Reader::new(Counting { inner: src, pos: 0 });
    let Ok(header) = Parser::<Row>::new().read_header(&mut reader) else {
        return Ok(None);
    };
    if header.encoding == Encoding::Ascii {
        return Ok(None);
    }
    let big = header.encoding == Encoding::BinaryBigEndian;
    let mut at = Some(reader.get_ref().pos);
    let mut vertex = None;
    for (name, def) in &header.elements {
        let Some(stride) = def
            .properties
            .values()
            .map(|p| scalar_size(&p.data_type))
            .sum::<Option<u64>>()
        else {
            return Ok(None);
        };
        if name == "vertex" {
            vertex = at.map(|a| (a, def, stride));
        }
        at = at.and_then(|a| a.checked_add((def.count as u64).checked_mul(stride)?));
    }
    let (Some((start, vdef, stride)), Some(file_len)) = (vertex, at) else {
        return Ok(None);
    };
    let names: Vec<String> = vdef.properties.keys().cloned().collect();
    let Ok(chosen) = choose_value(path, &names, value) else {
        return Ok(None);
    };
    let mut offsets = Vec::new();
    let mut row = 0u64;
    for p in vdef.properties.values() {
        offsets.push((p.name.as_str(), row, &p.data_type));
        row += scalar_size(&p.data_type).unwrap_or(0);
    }
    let wanted = ["x", "y", "z", chosen.as_str()];
    let mut fields = Vec::with_capacity(4);
    for w in wanted {
        let Some(&(_, off, PropertyType::Scalar(t))) = offsets.iter().find(|o| o.0 == w) else {
            return Ok(None);
        };
        let t = t.clone();
        let size = scalar_size(&PropertyType::Scalar(t.clone())).unwrap_or(0);
        let decode: Decode = Box::new(move |b: &[u8]| decode(b, &t, big));
        fields.push((off, size, decode));
    }
    let Ok(fields) = <[(u64, u64, Decode); 4]>::try_from(fields) else {
        return Ok(None);
    };
    Ok(Some(Records {
        start,
        count: vdef.count as u64,
        stride,
        column_step: 0,
        fields,
        labels: wanted.map(|w| format!("property `{w}`")),
        value_name: chosen,
        file_len,
        by_byte: true,
    }))
}

/// Reads x, y, z and the value property (`value`, or the only scalar that is not a
/// coordinate, normal, colour or radius).
pub(super) fn read_points(
    src: &mut Source<'_>,
    value: Option<&str>,
) -> Result<PointTable, InputError> {
    let path = &src.name().to_path_buf();
    let mut chosen = String::new();
    let c = read_selected(
        src,
        |names| {
            chosen = choose_value(path, names, value)?;
            Ok(["x", "y", "z", chosen.as_str()].map(String::from).to_vec())
        },
        true,
    )?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const TYPES: [(&str, usize); 8] = [
        ("char", 1),
        ("uchar", 1),
        ("short", 2),
        ("ushort", 2),
        ("int", 4),
        ("uint", 4),
        ("float", 4),
        ("double", 8),
    ];

    /// The bytes of `v` as PLY type `t` (truncated toward the type's range).
    fn bytes(t: &str, v: f64, big: bool) -> Vec<u8> {
        macro_rules! b {
            ($x:expr) => {
                if big {
                    $x.to_be_bytes().to_vec()
                } else {
                    $x.to_le_bytes().to_vec()
                }
            };
        }
        match t {
            "char" => vec![v as i8 as u8],
            "uchar" => vec![v as u8],
            "short" => b!(v as i16),
            "ushort" => b!(v as u16),
            "int" => b!(v as i32),
            "uint" => b!(v as u32),
            "float" => b!(v as f32),
            _ => b!(v),
        }
    }

    /// A binary PLY file: an `info` element before `vertex` (so the vertex payload does not
    /// start right after the header), vertex properties of the given types (named x, y, z,
    /// value, then p4...), `rows` rows of `vals` (cycled), cut to `keep` bytes of payload.
    fn file(types: &[usize], rows: usize, vals: &[f64], big: bool, cut: usize) -> Vec<u8> {
        let names = ["x", "y", "z", "value", "p4", "p5"];
        let mut h = format!(
            "ply\nformat binary_{}_endian 1.0\nelement info 2\nproperty short a\n\
             element vertex {rows}\n",
            if big { "big" } else { "little" }
        );
        for (k, &t) in types.iter().enumerate() {
            h += &format!("property {} {}\n", TYPES[t].0, names[k]);
        }
        h += "end_header\n";
        let mut body = bytes("short", 3.0, big);
        body.extend(bytes("short", -3.0, big));
        let mut i = 0;
        for _ in 0..rows {
            for &t in types {
                body.extend(bytes(TYPES[t].0, vals[i % vals.len()], big));
                i += 1;
            }
        }
        body.truncate(body.len().saturating_sub(cut));
        let mut out = h.into_bytes();
        out.extend(body);
        out
    }

    fn read(b: &[u8], direct: bool) -> Result<PlyColumns, String> {
        let mut src = Source::from_reader(
            Path::new("t.ply"),
            Box::new(std::io::Cursor::new(b.to_vec())),
            None,
        )
        .unwrap();
        read_selected(
            &mut src,
            |_| {
                Ok(["x", "y", "z", "value", "missing"]
                    .map(String::from)
                    .to_vec())
            },
            direct,
        )
        .map_err(|e| e.to_string())
    }

    proptest! {
        /// The direct binary reader gives the generic parser's columns, and its errors
        /// (truncated payloads, non-finite values) with the same locations.
        #[test]
        fn the_direct_reader_agrees_with_the_parser(
            types in proptest::collection::vec(0usize..8, 4..6),
            rows in 0usize..40,
            vals in proptest::collection::vec(
                prop_oneof![8 => -200.0f64..200.0, 1 => Just(f64::NAN), 1 => Just(f64::INFINITY)],
                1..30,
            ),
            big in any::<bool>(),
            cut in prop_oneof![4 => Just(0usize), 1 => 1usize..20],
        ) {
            let b = file(&types, rows, &vals, big, cut);
            let (generic, direct) = (read(&b, false), read(&b, true));
            prop_assert_eq!(&generic, &direct);
        }
    }

    #[test]
    fn a_truncated_binary_vertex_payload_names_the_point() {
        let b = file(&[7, 7, 7, 7], 10, &[1.0, 2.0], false, 12);
        let e = read(&b, true).unwrap_err();
        // 2 info rows of 2 bytes, then 9 whole rows of 32 bytes, and 20 bytes of the tenth
        assert!(
            e.contains("point 9") && e.contains("file ends inside element `vertex`"),
            "{e}"
        );
        assert_eq!(read(&b, false).unwrap_err(), e);
    }
}
