//! NumPy `.npy` files: an N×4 numeric array (columns x, y, z, value; C or Fortran order) or a
//! one-dimensional structured array with named fields (`x`, `y`, `z` and the value field).
//!
//! The header (a Python dict literal) is parsed by `npyz`, after checks of our own that keep a
//! hostile header from costing memory or stack: at most [`MAX_HEADER`] bytes (NumPy's own
//! default limit) and brackets nested at most 16 deep. The numbers are then read here, a record
//! at a time, so memory grows with the data actually present, never with a declared shape.

use std::io::Read;

use npyz::{DType, Endianness, TypeChar, TypeStr};

use isoscatter_core::Point3;

use super::part::{Decode, Records};
use super::{InputError, Location, PointTable, Source};

/// The longest header read (bytes; NumPy refuses longer ones by default too).
pub const MAX_HEADER: usize = 10_000;

/// A number type of a column or field.
#[derive(Clone, Copy, Debug)]
struct Num {
    kind: TypeChar,
    size: usize,
    big: bool,
}

impl Num {
    fn of(t: &TypeStr) -> Option<Self> {
        let size = usize::try_from(t.size_field()).ok()?;
        let ok = match t.type_char() {
            TypeChar::Float => matches!(size, 4 | 8),
            TypeChar::Int | TypeChar::Uint => matches!(size, 1 | 2 | 4 | 8),
            _ => false,
        };
        ok.then_some(Num {
            kind: t.type_char(),
            size,
            big: t.endianness() == Endianness::Big,
        })
    }

    fn decode(self, b: &[u8]) -> f64 {
        let mut x = [0u8; 8];
        x[..self.size].copy_from_slice(&b[..self.size]);
        if self.big {
            x[..self.size].reverse();
        }
        let [a0, a1, a2, a3, ..] = x;
        match (self.kind, self.size) {
            (TypeChar::Float, 4) => f32::from_le_bytes([a0, a1, a2, a3]) as f64,
            (TypeChar::Float, _) => f64::from_le_bytes(x),
            (TypeChar::Int, 1) => a0 as i8 as f64,
            (TypeChar::Int, 2) => i16::from_le_bytes([a0, a1]) as f64,
            (TypeChar::Int, 4) => i32::from_le_bytes([a0, a1, a2, a3]) as f64,
            (TypeChar::Int, _) => i64::from_le_bytes(x) as f64,
            (_, 1) => a0 as f64,
            (_, 2) => u16::from_le_bytes([a0, a1]) as f64,
            (_, 4) => u32::from_le_bytes([a0, a1, a2, a3]) as f64,
            _ => u64::from_le_bytes(x) as f64,
        }
    }
}

/// How the numbers of one point are found: (offset within the record, type) for x, y, z and
/// the value, and the record size.
struct Layout {
    fields: [(usize, Num); 4],
    record: usize,
    /// Fortran order of an N×4 array: column after column.
    columns: bool,
    value_name: String,
}

fn unsupported(src: &Source<'_>, what: impl Into<String>) -> InputError {
    InputError::unsupported(src.name(), what)
}

/// Checks the header's length and nesting before `npyz` parses it; the byte offset of the
/// data after it.
fn check_header(src: &mut Source<'_>) -> Result<u64, InputError> {
    let head = src.peek(12)?.to_vec();
    if head.len() < 10 || !head.starts_with(b"\x93NUMPY") {
        return Err(InputError::malformed(
            src.name(),
            Location::Byte(0),
            "not a NumPy .npy file (no `\\x93NUMPY` magic)",
        ));
    }
    let (len, start) = match head[6] {
        1 => (u16::from_le_bytes([head[8], head[9]]) as usize, 10),
        2 | 3 if head.len() >= 12 => (
            u32::from_le_bytes([head[8], head[9], head[10], head[11]]) as usize,
            12,
        ),
        v => {
            return Err(InputError::malformed(
                src.name(),
                Location::Byte(6),
                format!("NumPy format version {v}: 1, 2 or 3 expected"),
            ))
        }
    };
    if len > MAX_HEADER {
        return Err(InputError::malformed(
            src.name(),
            Location::Byte(8),
            format!("a header of {len} bytes (at most {MAX_HEADER} are read)"),
        ));
    }
    let text = src
        .peek(start + len)?
        .get(start..)
        .unwrap_or_default()
        .to_vec();
    let mut depth = 0i32;
    for &b in &text {
        match b {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            _ => {}
        }
        if depth > 16 {
            return Err(InputError::malformed(
                src.name(),
                Location::Byte(start as u64),
                "the header nests brackets more than 16 deep",
            ));
        }
    }
    Ok((start + len) as u64)
}

/// The layout of the points in an array of `dtype` and `shape`.
fn layout(
    src: &Source<'_>,
    dtype: &DType,
    shape: &[u64],
    fortran: bool,
    value: Option<&str>,
) -> Result<(Layout, u64), InputError> {
    match dtype {
        DType::Plain(t) => {
            let num = Num::of(t).ok_or_else(|| {
                unsupported(src, format!("dtype `{}`: not a real number type", t))
            })?;
            let [n, 4] = shape else {
                return Err(unsupported(
                    src,
                    format!(
                        "shape {shape:?}: a plain array must be N×4 (x, y, z, value); for named \
                         columns save a structured array"
                    ),
                ));
            };
            if let Some(v) = value {
                return Err(unsupported(
                    src,
                    format!("--value {v}: an N×4 array has no named fields (its 4th column is the value)"),
                ));
            }
            let s = num.size;
            Ok((
                Layout {
                    fields: [(0, num), (s, num), (2 * s, num), (3 * s, num)],
                    record: 4 * s,
                    columns: fortran,
                    value_name: "value".into(),
                },
                *n,
            ))
        }
        DType::Record(fields) => {
            let n = match shape {
                [n] => *n,
                [n, 1] | [1, n] => *n,
                _ => {
                    return Err(unsupported(
                        src,
                        format!("shape {shape:?}: a structured array must be one-dimensional"),
                    ))
                }
            };
            let mut at = 0usize;
            let mut found: Vec<(String, usize, Option<Num>)> = Vec::new();
            for f in fields {
                let size = f.dtype.num_bytes().ok_or_else(|| {
                    unsupported(src, format!("field `{}`: a type of no fixed size", f.name))
                })?;
                let num = match &f.dtype {
                    DType::Plain(t) => Num::of(t),
                    _ => None,
                };
                found.push((f.name.clone(), at, num));
                at = at
                    .checked_add(size)
                    .ok_or_else(|| unsupported(src, "records too large"))?;
            }
            let names: Vec<&str> = found.iter().map(|f| f.0.as_str()).collect();
            let pick = |name: &str| -> Result<(usize, Num), InputError> {
                let f = found
                    .iter()
                    .find(|f| f.0.eq_ignore_ascii_case(name))
                    .ok_or_else(|| {
                        unsupported(
                            src,
                            format!("no field `{name}` (fields: {})", names.join(", ")),
                        )
                    })?;
                let num = f.2.ok_or_else(|| {
                    unsupported(src, format!("field `{name}`: not a real number"))
                })?;
                Ok((f.1, num))
            };
            let value_name = match value {
                Some(v) => v.to_string(),
                None if found.iter().any(|f| f.0 == "value") => "value".into(),
                None => {
                    let others: Vec<&str> = names
                        .iter()
                        .copied()
                        .filter(|n| !["x", "y", "z"].contains(&n.to_ascii_lowercase().as_str()))
                        .collect();
                    match others.as_slice() {
                        [one] => one.to_string(),
                        _ => {
                            return Err(unsupported(
                                src,
                                format!(
                                    "which field holds the values? fields: {}; choose with \
                                     --value NAME",
                                    names.join(", ")
                                ),
                            ))
                        }
                    }
                }
            };
            Ok((
                Layout {
                    fields: [pick("x")?, pick("y")?, pick("z")?, pick(&value_name)?],
                    record: at,
                    columns: false,
                    value_name,
                },
                n,
            ))
        }
        DType::Array(..) => Err(unsupported(src, "a sub-array dtype is not supported")),
    }
}

/// The header of a `.npy` file: the points' layout, their number and the data's offset.
fn header(src: &mut Source<'_>, value: Option<&str>) -> Result<(Layout, u64, u64), InputError> {
    src.unlimit_lines();
    let offset = check_header(src)?;
    let header = npyz::NpyHeader::from_reader(&mut *src).map_err(|e| {
        InputError::malformed(
            src.name(),
            Location::Byte(8),
            format!("bad NumPy header: {e}"),
        )
    })?;
    let fortran = header.order() == npyz::Order::Fortran;
    let (l, n) = layout(src, &header.dtype(), header.shape(), fortran, value)?;
    if l.record == 0 {
        return Err(unsupported(src, "records of no bytes"));
    }
    Ok((l, n, offset))
}

/// Where the points of a `.npy` file are ([`read_points_part`](super::read_points_part)).
pub(super) fn records(
    src: &mut Source<'_>,
    value: Option<&str>,
) -> Result<Option<Records>, InputError> {
    let (l, n, start) = header(src, value)?;
    let Some(file_len) = n
        .checked_mul(l.record as u64)
        .and_then(|b| b.checked_add(start))
    else {
        return Ok(None);
    };
    let size = l.fields[0].1.size as u64;
    let fields = l.fields.map(|(off, num)| {
        let decode: Decode = Box::new(move |b: &[u8]| num.decode(b));
        if l.columns {
            (0, size, decode)
        } else {
            (off as u64, num.size as u64, decode)
        }
    });
    Ok(Some(Records {
        start,
        count: n,
        stride: if l.columns { size } else { l.record as u64 },
        column_step: if l.columns { n * size } else { 0 },
        fields,
        labels: ["x", "y", "z", l.value_name.as_str()].map(String::from),
        value_name: l.value_name,
        file_len,
        by_byte: false,
    }))
}

/// Reads the points of a `.npy` file.
pub(super) fn read(src: &mut Source<'_>, value: Option<&str>) -> Result<PointTable, InputError> {
    let (l, n, _) = header(src, value)?;
    let path = src.name().to_path_buf();
    let mut bytes = Vec::new();
    let want = n.checked_mul(l.record as u64);
    let got = want.map_or(Ok(0), |w| {
        Read::by_ref(src)
            .take(w)
            .read_to_end(&mut bytes)
            .map_err(|e| InputError::io(&path, e))
    })?;
    if want != Some(got as u64) {
        return Err(InputError::malformed(
            &path,
            Location::Point((got / l.record) as u64),
            format!(
                "the file ends after {} of the {n} points its header declares",
                got / l.record
            ),
        ));
    }
    let n = n as usize;
    let mut t = PointTable {
        positions: Vec::with_capacity(n),
        values: Vec::with_capacity(n),
        value_name: l.value_name.clone(),
    };
    let s = l.fields[0].1.size;
    for i in 0..n {
        let mut v = [0.0; 4];
        for (k, (off, num)) in l.fields.iter().enumerate() {
            let at = if l.columns {
                (k * n + i) * s
            } else {
                i * l.record + off
            };
            v[k] = num.decode(&bytes[at..at + num.size]);
            if !v[k].is_finite() {
                return Err(InputError::malformed(
                    &path,
                    Location::Point(i as u64),
                    format!(
                        "{} is not finite ({})",
                        ["x", "y", "z", l.value_name.as_str()][k],
                        v[k]
                    ),
                ));
            }
        }
        t.positions.push(Point3::new(v[0], v[1], v[2]));
        t.values.push(v[3]);
    }
    Ok(t)
}
