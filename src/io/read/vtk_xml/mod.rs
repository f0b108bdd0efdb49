//! VTK XML files: `.vtp` (PolyData) and `.vtu` (UnstructuredGrid) points with point data.
//!
//! The markup is read with `quick-xml`; the arrays may be `ascii`, inline `binary` (base64)
//! or `appended` (raw or base64), little- or big-endian, with `UInt32` or `UInt64` headers,
//! uncompressed or compressed by `vtkZLibDataCompressor` (ParaView's default). Other
//! compressors (LZ4, LZMA) are refused with a clear error. Several pieces are joined. What is
//! kept: the points, every point-data array, and for PolyData the polygons (for meshes read
//! back); cells and cell data are skipped.
//!
//! Raw appended data is not XML: the markup is parsed up to the `<AppendedData>` tag and the
//! arrays are then taken from the bytes after its `_` by their offsets, as VTK does.

mod base64;
mod payload;
mod scalar;

use std::path::Path;

use quick_xml::events::{BytesStart, Event};

use isoscatter_core::Point3;

use self::base64::Base64;
use self::payload::{read_block, Bytes, Layout};
use self::scalar::Scalar;
use super::{Format, InputError, Location, PointTable, Source};

/// A point-data array of a VTK XML file.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedArray {
    /// Its `Name`.
    pub name: String,
    /// Its `NumberOfComponents`.
    pub components: usize,
    /// `components` numbers per point, point after point.
    pub values: Vec<f64>,
}

/// What a VTK XML file holds that the readers use.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VtkXml {
    /// The points (of every piece, in order).
    pub points: Vec<Point3>,
    /// The point-data arrays (arrays of several pieces joined by name).
    pub arrays: Vec<NamedArray>,
    /// PolyData's polygons as vertex indices (empty for UnstructuredGrid).
    pub polygons: Vec<Vec<u64>>,
}

impl VtkXml {
    /// The array named `name`.
    pub fn array(&self, name: &str) -> Option<&NamedArray> {
        self.arrays.iter().find(|a| a.name == name)
    }
}

/// Where an array's numbers are.
#[derive(Clone, Debug)]
enum Data {
    /// In the element's text, from this byte of the file.
    Inline { text: Vec<u8>, at: usize },
    /// In the appended data, from this offset.
    Appended(u64),
}

/// A `DataArray` element.
#[derive(Clone, Debug)]
struct Spec {
    name: String,
    scalar: Scalar,
    components: usize,
    binary: bool,
    data: Data,
    at: usize,
}

/// The sections a `DataArray` can be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Section {
    Points,
    PointData,
    Polys,
    Other,
}

/// One `Piece`: its counts and arrays.
#[derive(Debug, Default)]
struct Piece {
    points: usize,
    arrays: Vec<(Section, Spec)>,
}

struct Parser<'a> {
    buf: &'a [u8],
    path: &'a Path,
}

impl Parser<'_> {
    fn line(&self, pos: usize) -> u64 {
        self.buf[..pos.min(self.buf.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64
            + 1
    }

    fn err(&self, pos: usize, what: impl Into<String>) -> InputError {
        InputError::malformed(self.path, Location::Line(self.line(pos)), what)
    }

    fn attr(
        &self,
        e: &BytesStart<'_>,
        pos: usize,
        key: &str,
    ) -> Result<Option<String>, InputError> {
        for a in e.attributes() {
            let a = a.map_err(|x| self.err(pos, format!("bad attribute: {x}")))?;
            if a.key.as_ref() == key {
                let v = a
                    .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                    .map_err(|x| self.err(pos, format!("bad attribute `{key}`: {x}")))?;
                return Ok(Some(v.trim().to_string()));
            }
        }
        Ok(None)
    }

    fn count(&self, e: &BytesStart<'_>, pos: usize, key: &str) -> Result<usize, InputError> {
        match self.attr(e, pos, key)? {
            None => Ok(0),
            Some(v) => v
                .parse()
                .map_err(|_| self.err(pos, format!("{key}=\"{v}\": expected a count"))),
        }
    }
}

/// Reads a VTK XML file of `format` (`.vtp` or `.vtu`) held in `buf`.
fn parse(buf: &[u8], path: &Path, format: Format) -> Result<VtkXml, InputError> {
    let p = Parser { buf, path };
    let wanted = if format == Format::Vtu {
        "UnstructuredGrid"
    } else {
        "PolyData"
    };
    let markup_end = find(buf, b"<AppendedData").map_or(buf.len(), |i| {
        buf[i..]
            .iter()
            .position(|&b| b == b'>')
            .map_or(buf.len(), |j| i + j + 1)
    });
    let mut reader = quick_xml::Reader::from_reader(&buf[..markup_end]);
    let mut layout = Layout {
        header: 4,
        big_endian: false,
        zlib: false,
    };
    let mut seen_file = false;
    let mut pieces: Vec<Piece> = Vec::new();
    let mut section = Section::Other;
    let mut open: Option<Spec> = None;
    // elements inside the open DataArray (VTK's `InformationKey`): their text is not data
    let mut nested = 0usize;
    let mut appended: Option<(usize, bool)> = None; // start of the data, base64
    loop {
        let pos = reader.buffer_position() as usize;
        let ev = reader.read_event().map_err(|e| {
            p.err(
                reader.error_position() as usize,
                format!("not well-formed XML: {e}"),
            )
        })?;
        let empty = matches!(ev, Event::Empty(_));
        match ev {
            Event::Start(_) | Event::Empty(_) if open.is_some() => {
                nested += usize::from(!empty);
            }
            Event::End(_) if open.is_some() && nested > 0 => nested -= 1,
            Event::Start(e) | Event::Empty(e) => {
                let name = e.name().as_ref().to_string();
                match name.as_str() {
                    "VTKFile" => {
                        seen_file = true;
                        let ty = p.attr(&e, pos, "type")?.unwrap_or_default();
                        if ty != wanted {
                            return Err(InputError::unsupported(
                                path,
                                format!(
                                    "a VTK XML file of type `{ty}`: the {} reader reads \
                                     `{wanted}`",
                                    format.name()
                                ),
                            ));
                        }
                        layout.big_endian =
                            p.attr(&e, pos, "byte_order")?.as_deref() == Some("BigEndian");
                        layout.header = match p.attr(&e, pos, "header_type")?.as_deref() {
                            None | Some("UInt32") => 4,
                            Some("UInt64") => 8,
                            Some(h) => {
                                return Err(p.err(pos, format!("header_type `{h}`: not supported")))
                            }
                        };
                        layout.zlib = match p.attr(&e, pos, "compressor")?.as_deref() {
                            None | Some("") => false,
                            Some("vtkZLibDataCompressor") => true,
                            Some(c) => {
                                return Err(InputError::unsupported(
                                    path,
                                    format!(
                                        "compressor `{c}` is not supported (zlib is): save the \
                                         file with zlib compression or none"
                                    ),
                                ))
                            }
                        };
                    }
                    "Piece" => pieces.push(Piece {
                        points: p.count(&e, pos, "NumberOfPoints")?,
                        arrays: Vec::new(),
                    }),
                    "Points" => section = Section::Points,
                    "PointData" => section = Section::PointData,
                    "Polys" => section = Section::Polys,
                    "CellData" | "Cells" | "Verts" | "Lines" | "Strips" | "FieldData" => {
                        section = Section::Other
                    }
                    "DataArray" => {
                        let spec = data_array(&p, &e, pos)?;
                        if empty || matches!(spec.data, Data::Appended(_)) {
                            push(&p, &mut pieces, section, spec, pos)?;
                        } else {
                            open = Some(spec);
                        }
                    }
                    "AppendedData" => {
                        let enc = p.attr(&e, pos, "encoding")?.unwrap_or_default();
                        let end = reader.buffer_position() as usize;
                        let Some(u) = buf[end..].iter().position(|&b| b == b'_') else {
                            return Err(p.err(end, "AppendedData without the `_` that starts it"));
                        };
                        appended = Some((end + u + 1, enc != "raw"));
                        break;
                    }
                    _ => {}
                }
            }
            Event::Text(t) if nested == 0 => {
                if let Some(s) = open.as_mut() {
                    if let Data::Inline { text, .. } = &mut s.data {
                        text.extend_from_slice(t.as_bytes());
                    }
                }
            }
            Event::CData(t) if nested == 0 => {
                if let Some(s) = open.as_mut() {
                    if let Data::Inline { text, .. } = &mut s.data {
                        text.extend_from_slice(t.as_bytes());
                    }
                }
            }
            Event::End(e) => match e.name().as_ref() {
                "DataArray" => {
                    if let Some(s) = open.take() {
                        push(&p, &mut pieces, section, s, pos)?;
                    }
                }
                "Points" | "PointData" | "Polys" | "CellData" | "Cells" | "Verts" | "Lines"
                | "Strips" | "FieldData" => section = Section::Other,
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    if !seen_file {
        return Err(InputError::malformed(
            path,
            Location::Line(1),
            "not a VTK XML file (no `VTKFile` element)",
        ));
    }
    if pieces.is_empty() {
        return Err(InputError::unsupported(path, "no `Piece` element"));
    }
    let mut out = VtkXml::default();
    for piece in &pieces {
        let base = out.points.len() as u64;
        let mut offsets: Option<Vec<f64>> = None;
        let mut connectivity: Option<Vec<f64>> = None;
        let mut have_points = false;
        for (section, spec) in &piece.arrays {
            let tuples = match section {
                Section::Points | Section::PointData => Some(piece.points),
                _ => None,
            };
            let values = numbers(&p, spec, tuples, layout, appended)?;
            match section {
                Section::Points => {
                    if spec.components != 3 {
                        return Err(p.err(spec.at, "Points: NumberOfComponents must be 3"));
                    }
                    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                        return Err(InputError::malformed(
                            path,
                            Location::Point((out.points.len() + i / 3) as u64),
                            format!("Points: a coordinate is not finite ({})", values[i]),
                        ));
                    }
                    out.points.extend(
                        values
                            .chunks_exact(3)
                            .map(|q| Point3::new(q[0], q[1], q[2])),
                    );
                    have_points = true;
                }
                Section::PointData => match out.arrays.iter_mut().find(|a| a.name == spec.name) {
                    Some(a) if a.components == spec.components => a.values.extend(values),
                    Some(_) => {
                        return Err(p.err(
                            spec.at,
                            format!("array `{}`: pieces disagree on its components", spec.name),
                        ))
                    }
                    None => out.arrays.push(NamedArray {
                        name: spec.name.clone(),
                        components: spec.components,
                        values,
                    }),
                },
                Section::Polys if spec.name == "offsets" => offsets = Some(values),
                Section::Polys if spec.name == "connectivity" => connectivity = Some(values),
                _ => {}
            }
        }
        if !have_points && piece.points > 0 {
            return Err(InputError::unsupported(
                path,
                format!("a piece of {} points without `Points`", piece.points),
            ));
        }
        if let (Some(off), Some(conn)) = (offsets, connectivity) {
            let mut start = 0usize;
            for (k, &o) in off.iter().enumerate() {
                let end = o as usize;
                if !(o >= start as f64 && o as usize <= conn.len() && o.fract() == 0.0) {
                    return Err(InputError::malformed(
                        path,
                        Location::Cell(k as u64),
                        format!("Polys: offset {k} ({o}) is out of order or past the connectivity"),
                    ));
                }
                let mut poly = Vec::with_capacity(end - start);
                for &i in &conn[start..end] {
                    if !(i >= 0.0 && (i as usize) < piece.points && i.fract() == 0.0) {
                        return Err(InputError::malformed(
                            path,
                            Location::Cell(k as u64),
                            format!("Polys: polygon {k} refers to point {i}, not in its piece"),
                        ));
                    }
                    poly.push(base + i as u64);
                }
                out.polygons.push(poly);
                start = end;
            }
        }
    }
    for a in &out.arrays {
        if a.values.len() != out.points.len() * a.components {
            return Err(InputError::unsupported(
                path,
                format!(
                    "array `{}` has {} tuples but the data set has {} points (an array missing \
                     from a piece?)",
                    a.name,
                    a.values.len() / a.components.max(1),
                    out.points.len()
                ),
            ));
        }
    }
    Ok(out)
}

/// The first occurrence of `needle` in `hay`.
fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// A `DataArray` element's attributes.
fn data_array(p: &Parser<'_>, e: &BytesStart<'_>, pos: usize) -> Result<Spec, InputError> {
    let name = p.attr(e, pos, "Name")?.unwrap_or_default();
    let ty = p.attr(e, pos, "type")?.unwrap_or_default();
    let scalar = Scalar::parse(&ty).ok_or_else(|| {
        p.err(
            pos,
            format!("DataArray `{name}`: type `{ty}` is not supported"),
        )
    })?;
    let components = match p.attr(e, pos, "NumberOfComponents")? {
        None => 1,
        Some(v) => match v.parse::<usize>() {
            Ok(n) if (1..=1024).contains(&n) => n,
            _ => {
                return Err(p.err(
                    pos,
                    format!("DataArray `{name}`: NumberOfComponents=\"{v}\": 1 to 1024"),
                ))
            }
        },
    };
    let format = p.attr(e, pos, "format")?.unwrap_or_else(|| "ascii".into());
    let data = match format.as_str() {
        "ascii" | "binary" => Data::Inline {
            text: Vec::new(),
            at: pos,
        },
        "appended" => {
            let off = p.attr(e, pos, "offset")?.unwrap_or_default();
            Data::Appended(off.parse().map_err(|_| {
                p.err(
                    pos,
                    format!("DataArray `{name}`: offset=\"{off}\": expected a number"),
                )
            })?)
        }
        f => {
            return Err(p.err(
                pos,
                format!("DataArray `{name}`: format `{f}` (ascii, binary or appended expected)"),
            ))
        }
    };
    Ok(Spec {
        name,
        scalar,
        components,
        binary: format != "ascii",
        data,
        at: pos,
    })
}

/// Files the array `spec` of `section` under the last piece.
fn push(
    p: &Parser<'_>,
    pieces: &mut [Piece],
    section: Section,
    mut spec: Spec,
    pos: usize,
) -> Result<(), InputError> {
    if spec.name.is_empty() && section == Section::Points {
        spec.name = "Points".into();
    }
    match pieces.last_mut() {
        Some(piece) => {
            if section != Section::Other {
                piece.arrays.push((section, spec));
            }
            Ok(())
        }
        None => Err(p.err(pos, "a DataArray outside any Piece")),
    }
}

/// The numbers of `spec`: `tuples × components` of them when `tuples` is known.
fn numbers(
    p: &Parser<'_>,
    spec: &Spec,
    tuples: Option<usize>,
    layout: Layout,
    appended: Option<(usize, bool)>,
) -> Result<Vec<f64>, InputError> {
    let what = |m: String| p.err(spec.at, format!("DataArray `{}`: {m}", spec.name));
    let count = match tuples {
        Some(t) => Some(
            t.checked_mul(spec.components)
                .ok_or_else(|| what("too many numbers".into()))?,
        ),
        None => None,
    };
    let bytes = match (&spec.data, spec.binary) {
        (Data::Inline { text, at }, false) => {
            return ascii(p, text, *at, count, &spec.name);
        }
        (Data::Inline { text, .. }, true) => {
            let mut src = Bytes::Text(Base64::new(text));
            // inline binary data always has the uncompressed byte count first, or the table
            read_block(&mut src, layout, expected(count, spec.scalar)).map_err(what)?
        }
        (Data::Appended(off), _) => {
            let Some((start, b64)) = appended else {
                return Err(what("appended, but the file has no AppendedData".into()));
            };
            let off = usize::try_from(*off)
                .ok()
                .filter(|o| start.checked_add(*o).is_some_and(|s| s <= p.buf.len()))
                .ok_or_else(|| what(format!("offset {off} is past the end of the file")))?;
            let data = &p.buf[start + off..];
            let mut src = if b64 {
                Bytes::Text(Base64::new(data))
            } else {
                Bytes::Raw { buf: data, pos: 0 }
            };
            read_block(&mut src, layout, expected(count, spec.scalar)).map_err(what)?
        }
    };
    let size = spec.scalar.size();
    if bytes.len() % size != 0 {
        return Err(what(format!(
            "{} bytes: not a whole number of {size}-byte numbers",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(size)
        .map(|b| spec.scalar.decode(b, layout.big_endian))
        .collect())
}

fn expected(count: Option<usize>, s: Scalar) -> Option<u64> {
    count.map(|c| c as u64 * s.size() as u64)
}

/// Numbers of an ascii `DataArray`: `count` of them when known.
fn ascii(
    p: &Parser<'_>,
    text: &[u8],
    at: usize,
    count: Option<usize>,
    name: &str,
) -> Result<Vec<f64>, InputError> {
    let s = std::str::from_utf8(text)
        .map_err(|_| p.err(at, format!("DataArray `{name}`: not text")))?;
    let mut out = Vec::with_capacity(count.unwrap_or(0).min(text.len() / 2 + 1));
    for t in s.split_ascii_whitespace() {
        let v: f64 = t
            .parse()
            .map_err(|_| p.err(at, format!("DataArray `{name}`: `{t}` is not a number")))?;
        out.push(v);
    }
    if let Some(c) = count {
        if out.len() != c {
            return Err(p.err(
                at,
                format!(
                    "DataArray `{name}`: {} numbers where {c} are needed",
                    out.len()
                ),
            ));
        }
    }
    Ok(out)
}

/// Reads a whole VTK XML file of `format` (`Vtp` or `Vtu`) from `src`.
///
/// # Errors
/// [`InputError`] naming the line (markup) or the array and element (data) where it broke.
pub fn read_vtk_xml(src: &mut Source<'_>, format: Format) -> Result<VtkXml, InputError> {
    let path = src.name().to_path_buf();
    src.unlimit_lines();
    let buf = src.read_all()?;
    if buf.is_empty() {
        return Err(InputError::unsupported(&path, "the file is empty"));
    }
    parse(&buf, &path, format)
}

/// The polygons of a `.vtp` file fanned into triangles, or `None` when it has none.
///
/// # Errors
/// As [`read_vtk_xml`].
pub fn read_vtp_faces(path: &Path) -> Result<Option<Vec<[u32; 3]>>, InputError> {
    let x = read_vtk_xml(&mut Source::open(path)?, Format::Vtp)?;
    if x.polygons.is_empty() {
        return Ok(None);
    }
    let mut out = Vec::new();
    for poly in &x.polygons {
        for j in 1..poly.len().saturating_sub(1) {
            let t = [poly[0], poly[j], poly[j + 1]].map(|i| u32::try_from(i).ok());
            match t {
                [Some(a), Some(b), Some(c)] => out.push([a, b, c]),
                _ => {
                    return Err(InputError::unsupported(
                        path,
                        "a vertex index beyond 2^32 (meshes are drawn with 32-bit indices)",
                    ))
                }
            }
        }
    }
    Ok(Some(out))
}

/// Reads the points and one one-component point-data array (`value`, by default the array
/// named `value`, else the only one-component array).
pub(super) fn read_points(
    src: &mut Source<'_>,
    format: Format,
    value: Option<&str>,
) -> Result<PointTable, InputError> {
    let path = src.name().to_path_buf();
    let x = read_vtk_xml(src, format)?;
    let scalars: Vec<&NamedArray> = x.arrays.iter().filter(|a| a.components == 1).collect();
    let names = || {
        let n: Vec<&str> = scalars.iter().map(|a| a.name.as_str()).collect();
        if n.is_empty() {
            "none".to_string()
        } else {
            n.join(", ")
        }
    };
    let chosen = match value {
        Some(v) => scalars.iter().find(|a| a.name == v).ok_or_else(|| {
            InputError::unsupported(
                &path,
                format!(
                    "no one-component point-data array `{v}` (arrays: {})",
                    names()
                ),
            )
        })?,
        None => match scalars.iter().find(|a| a.name == "value") {
            Some(a) => a,
            None => match scalars.as_slice() {
                [one] => one,
                [] => {
                    return Err(InputError::unsupported(
                        &path,
                        "no one-component point-data array to take the values from",
                    ))
                }
                _ => {
                    return Err(InputError::unsupported(
                        &path,
                        format!(
                            "which point-data array holds the values? arrays: {}; choose with \
                             --value NAME",
                            names()
                        ),
                    ))
                }
            },
        },
    };
    if let Some(i) = chosen.values.iter().position(|v| !v.is_finite()) {
        return Err(InputError::malformed(
            &path,
            Location::Point(i as u64),
            format!(
                "array `{}`: a value is not finite ({})",
                chosen.name, chosen.values[i]
            ),
        ));
    }
    Ok(PointTable {
        values: chosen.values.clone(),
        value_name: chosen.name.clone(),
        positions: x.points,
    })
}
