//! Legacy VTK (`.vtk`) point data, ascii and binary, read by hand.
//!
//! No maintained Rust crate reads legacy VTK files with point data while reporting where a file
//! breaks (`vtkio` is unmaintained since 2022 and pulls in a large dependency tree), and the
//! format is small: a header of four lines, then keyword lines each followed by their numbers
//! (ascii tokens, or big-endian binary). Supported: `DATASET` `POLYDATA`, `UNSTRUCTURED_GRID`,
//! `STRUCTURED_GRID` (explicit `POINTS`) and `STRUCTURED_POINTS` (a lattice from `DIMENSIONS`,
//! `ORIGIN`, `SPACING`); cell sections (legacy and the 5.x `OFFSETS`/`CONNECTIVITY` layout) and
//! cell data are skipped; the values are a one-component `SCALARS` or `FIELD` array of
//! `POINT_DATA`. `RECTILINEAR_GRID` and the `bit` type are refused with a clear error.

use std::path::Path;

use isoscatter_core::Point3;

use std::io::BufRead;

use super::{fix_line_error, InputError, Location, PointTable, Source};

struct Cursor<'a> {
    buf: &'a [u8],
    pos: usize,
    path: &'a Path,
    binary: bool,
}

/// An array read from the file, with the location of its first non-finite number, if any.
struct Array {
    values: Vec<f64>,
    bad: Option<(Location, f64)>,
}

impl<'a> Cursor<'a> {
    fn line_at(&self, pos: usize) -> u64 {
        self.buf[..pos.min(self.buf.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64
            + 1
    }

    fn err(&self, pos: usize, what: impl Into<String>) -> InputError {
        let at = if self.binary {
            Location::Byte(pos as u64)
        } else {
            Location::Line(self.line_at(pos))
        };
        InputError::malformed(self.path, at, what)
    }

    fn err_line(&self, pos: usize, what: impl Into<String>) -> InputError {
        InputError::malformed(self.path, Location::Line(self.line_at(pos)), what)
    }

    /// The next line (without its line break), or `None` at the end.
    fn line(&mut self) -> Option<(usize, String)> {
        if self.pos >= self.buf.len() {
            return None;
        }
        let start = self.pos;
        let end = self.buf[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(self.buf.len(), |i| start + i);
        self.pos = (end + 1).min(self.buf.len());
        let s = String::from_utf8_lossy(&self.buf[start..end])
            .trim()
            .to_string();
        Some((start, s))
    }

    /// The next non-blank line.
    fn keyword_line(&mut self) -> Option<(usize, String)> {
        loop {
            let (p, l) = self.line()?;
            if !l.is_empty() {
                return Some((p, l));
            }
        }
    }

    /// Peeks at the next non-blank line without consuming it.
    fn peek_keyword(&mut self) -> Option<String> {
        let save = self.pos;
        let l = self.keyword_line().map(|(_, l)| l);
        self.pos = save;
        l
    }

    fn token(&mut self) -> Option<(usize, &'a str)> {
        let buf = self.buf;
        while self.pos < buf.len() && buf[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if self.pos >= buf.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < buf.len() && !buf[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        std::str::from_utf8(&buf[start..self.pos])
            .ok()
            .map(|s| (start, s))
    }

    /// Reads `n` numbers of type `ty` (ascii tokens or big-endian binary), for `what`.
    fn numbers(&mut self, n: usize, ty: &str, what: &str) -> Result<Array, InputError> {
        let left = self.buf.len() - self.pos;
        // an ascii number takes at least two bytes (a digit and a separator, but for the
        // last), a binary one at least one: a count beyond that cannot be honest
        if (!self.binary && n > left / 2 + 1) || (self.binary && n > left) {
            return Err(self.err(
                self.pos,
                format!("{what}: {n} numbers declared, but only {left} bytes follow"),
            ));
        }
        let mut out = Array {
            values: Vec::with_capacity(n),
            bad: None,
        };
        if !self.binary {
            for i in 0..n {
                let Some((p, t)) = self.token() else {
                    return Err(self.err(
                        self.buf.len(),
                        format!("file ends in {what}: {i} of {n} numbers read"),
                    ));
                };
                let v: f64 = t
                    .parse()
                    .map_err(|_| self.err(p, format!("{what}: `{t}` is not a number")))?;
                if !v.is_finite() && out.bad.is_none() {
                    out.bad = Some((Location::Line(self.line_at(p)), v));
                }
                out.values.push(v);
            }
            // the rest of the last line
            while self.pos < self.buf.len() && self.buf[self.pos] != b'\n' {
                self.pos += 1;
            }
            return Ok(out);
        }
        let size = type_size(ty)
            .ok_or_else(|| self.err(self.pos, format!("{what}: unsupported data type `{ty}`")))?;
        let need = n.saturating_mul(size);
        if self.buf.len() - self.pos < need {
            let have = (self.buf.len() - self.pos) / size;
            return Err(InputError::malformed(
                self.path,
                Location::Element(self.buf.len() as u64, have as u64),
                format!("file ends in {what}: {have} of {n} binary numbers present"),
            ));
        }
        let t = ty.to_ascii_lowercase();
        for i in 0..n {
            let p = self.pos + i * size;
            let b = &self.buf[p..p + size];
            let v = decode(&t, b);
            if !v.is_finite() && out.bad.is_none() {
                out.bad = Some((Location::Element(p as u64, i as u64), v));
            }
            out.values.push(v);
        }
        self.pos += need;
        if self.pos < self.buf.len() && self.buf[self.pos] == b'\n' {
            self.pos += 1;
        }
        Ok(out)
    }
}

fn type_size(ty: &str) -> Option<usize> {
    Some(match ty.to_ascii_lowercase().as_str() {
        "unsigned_char" | "char" => 1,
        "unsigned_short" | "short" => 2,
        "unsigned_int" | "int" | "float" => 4,
        "unsigned_long" | "long" | "double" | "vtktypeint64" | "vtktypeuint64" => 8,
        _ => return None,
    })
}

fn decode(ty: &str, b: &[u8]) -> f64 {
    let a = |n: usize| -> [u8; 8] {
        let mut x = [0u8; 8];
        x[..n].copy_from_slice(&b[..n]);
        x
    };
    match ty {
        "unsigned_char" => b[0] as f64,
        "char" => b[0] as i8 as f64,
        "unsigned_short" => u16::from_be_bytes([b[0], b[1]]) as f64,
        "short" => i16::from_be_bytes([b[0], b[1]]) as f64,
        "unsigned_int" => u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "int" => i32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "float" => f32::from_be_bytes([b[0], b[1], b[2], b[3]]) as f64,
        "unsigned_long" | "vtktypeuint64" => u64::from_be_bytes(a(8)) as f64,
        "long" | "vtktypeint64" => i64::from_be_bytes(a(8)) as f64,
        _ => f64::from_be_bytes(a(8)),
    }
}

fn count(c: &Cursor, pos: usize, s: Option<&str>, what: &str) -> Result<usize, InputError> {
    s.and_then(|s| s.parse::<usize>().ok())
        .ok_or_else(|| c.err_line(pos, format!("{what}: expected a count")))
}

/// `a × b` for a count of numbers, or an error naming both when it overflows.
fn times(c: &Cursor, pos: usize, a: usize, b: usize, what: &str) -> Result<usize, InputError> {
    a.checked_mul(b)
        .ok_or_else(|| c.err_line(pos, format!("{what}: {a} × {b} numbers is too many")))
}

/// Reads a legacy VTK file's points and one point-data scalar array.
pub(super) fn read(src: &mut Source<'_>, value: Option<&str>) -> Result<PointTable, InputError> {
    let path = &src.name().to_path_buf();
    // the first line under the line limit (a file of no line breaks stops here), the rest
    // whole: binary sections have no lines
    let mut buf = Vec::new();
    src.read_until(b'\n', &mut buf)
        .map_err(|e| fix_line_error(InputError::io(path, e), path))?;
    src.unlimit_lines();
    if buf.to_ascii_lowercase().starts_with(b"# vtk datafile") {
        buf.extend_from_slice(&src.read_all()?);
    }
    read_bytes(&buf, path, value)
}

/// Reads a legacy VTK file held in `buf` (named `path` in messages).
fn read_bytes(buf: &[u8], path: &Path, value: Option<&str>) -> Result<PointTable, InputError> {
    let mut c = Cursor {
        buf,
        pos: 0,
        path,
        binary: false,
    };
    let (_, magic) = c.line().unwrap_or_default();
    if !magic.to_ascii_lowercase().starts_with("# vtk datafile") {
        return Err(InputError::malformed(
            path,
            Location::Line(1),
            "not a legacy VTK file (the first line must be `# vtk DataFile Version x.y`)",
        ));
    }
    let _title = c.line();
    let (p3, enc) = c
        .line()
        .ok_or_else(|| c.err_line(c.pos, "file ends in the header"))?;
    c.binary = match enc.to_ascii_uppercase().as_str() {
        "ASCII" => false,
        "BINARY" => true,
        _ => {
            return Err(c.err_line(p3, format!("expected ASCII or BINARY, found `{enc}`")));
        }
    };
    let mut positions: Option<Vec<Point3>> = None;
    let mut lattice: [Option<[f64; 3]>; 3] = [None, None, None]; // dims, origin, spacing
    let mut structured_points = false;
    let mut in_point_data = false;
    let mut npoint_data = 0usize;
    let mut nattr = 0usize; // tuples of the current attribute section
    let mut arrays: Vec<(String, Array)> = Vec::new();
    while let Some((p, line)) = c.keyword_line() {
        let mut w = line.split_whitespace();
        let kw = w.next().unwrap_or("").to_ascii_uppercase();
        match kw.as_str() {
            "DATASET" => {
                let ds = w.next().unwrap_or("").to_ascii_uppercase();
                match ds.as_str() {
                    "POLYDATA" | "UNSTRUCTURED_GRID" | "STRUCTURED_GRID" => {}
                    "STRUCTURED_POINTS" => structured_points = true,
                    _ => return Err(c.err_line(p, format!("DATASET {ds} is not supported"))),
                }
            }
            "DIMENSIONS" | "ORIGIN" | "SPACING" | "ASPECT_RATIO" => {
                let v: Vec<f64> = w.filter_map(|t| t.parse().ok()).collect();
                if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
                    return Err(c.err_line(p, format!("{kw}: expected three numbers")));
                }
                let k = match kw.as_str() {
                    "DIMENSIONS" => 0,
                    "ORIGIN" => 1,
                    _ => 2,
                };
                lattice[k] = Some([v[0], v[1], v[2]]);
            }
            "POINTS" => {
                let n = count(&c, p, w.next(), "POINTS")?;
                let ty = w.next().unwrap_or("float").to_string();
                let a = c.numbers(times(&c, p, 3, n, "POINTS")?, &ty, "POINTS")?;
                if let Some((at, v)) = a.bad {
                    return Err(InputError::malformed(
                        path,
                        at,
                        format!("POINTS: a coordinate is not finite ({v})"),
                    ));
                }
                positions = Some(
                    a.values
                        .chunks_exact(3)
                        .map(|q| Point3::new(q[0], q[1], q[2]))
                        .collect(),
                );
            }
            "VERTICES" | "LINES" | "POLYGONS" | "TRIANGLE_STRIPS" | "CELLS" => {
                let n = count(&c, p, w.next(), &kw)?;
                let size = count(&c, p, w.next(), &kw)?;
                let next = c.peek_keyword().unwrap_or_default().to_ascii_uppercase();
                if next.starts_with("OFFSETS") {
                    let (_, l) = c.keyword_line().unwrap_or_default();
                    let ty = l
                        .split_whitespace()
                        .nth(1)
                        .unwrap_or("vtktypeint64")
                        .to_string();
                    c.numbers(n, &ty, "OFFSETS")?;
                    let (pc, l) = c.keyword_line().unwrap_or_default();
                    if !l.to_ascii_uppercase().starts_with("CONNECTIVITY") {
                        return Err(c.err_line(pc, "expected CONNECTIVITY after OFFSETS"));
                    }
                    let ty = l
                        .split_whitespace()
                        .nth(1)
                        .unwrap_or("vtktypeint64")
                        .to_string();
                    c.numbers(size, &ty, "CONNECTIVITY")?;
                } else {
                    c.numbers(size, "int", &kw)?;
                }
            }
            "CELL_TYPES" => {
                let n = count(&c, p, w.next(), &kw)?;
                c.numbers(n, "int", &kw)?;
            }
            "POINT_DATA" | "CELL_DATA" => {
                nattr = count(&c, p, w.next(), &kw)?;
                in_point_data = kw == "POINT_DATA";
                if in_point_data {
                    npoint_data = nattr;
                }
            }
            "SCALARS" => {
                let name = w.next().unwrap_or("scalars").to_string();
                let ty = w.next().unwrap_or("float").to_string();
                let ncomp: usize = w.next().and_then(|s| s.parse().ok()).unwrap_or(1);
                if c.peek_keyword()
                    .is_some_and(|l| l.to_ascii_uppercase().starts_with("LOOKUP_TABLE"))
                {
                    c.keyword_line();
                }
                let k = times(&c, p, nattr, ncomp, "SCALARS")?;
                let a = c.numbers(k, &ty, &format!("SCALARS {name}"))?;
                if in_point_data && ncomp == 1 {
                    arrays.push((name, a));
                }
            }
            "LOOKUP_TABLE" => {
                let _name = w.next();
                let n = count(&c, p, w.next(), &kw)?;
                let k = times(&c, p, 4, n, &kw)?;
                c.numbers(k, if c.binary { "unsigned_char" } else { "float" }, &kw)?;
            }
            "COLOR_SCALARS" => {
                let _name = w.next();
                let k = count(&c, p, w.next(), &kw)?;
                let k = times(&c, p, nattr, k, &kw)?;
                c.numbers(k, if c.binary { "unsigned_char" } else { "float" }, &kw)?;
            }
            "VECTORS" | "NORMALS" | "TENSORS" | "TENSORS6" => {
                let _name = w.next();
                let ty = w.next().unwrap_or("float").to_string();
                let k = match kw.as_str() {
                    "TENSORS" => 9,
                    "TENSORS6" => 6,
                    _ => 3,
                };
                let k = times(&c, p, nattr, k, &kw)?;
                c.numbers(k, &ty, &kw)?;
            }
            "TEXTURE_COORDINATES" => {
                let _name = w.next();
                let dim = count(&c, p, w.next(), &kw)?;
                let ty = w.next().unwrap_or("float").to_string();
                let k = times(&c, p, nattr, dim, &kw)?;
                c.numbers(k, &ty, &kw)?;
            }
            "FIELD" => {
                let _name = w.next();
                let k = count(&c, p, w.next(), &kw)?;
                for _ in 0..k {
                    let (pa, l) = c
                        .keyword_line()
                        .ok_or_else(|| c.err_line(c.buf.len(), "file ends in FIELD"))?;
                    let mut f = l.split_whitespace();
                    let name = f.next().unwrap_or("").to_string();
                    let ncomp = count(&c, pa, f.next(), &format!("FIELD array {name}"))?;
                    let ntup = count(&c, pa, f.next(), &format!("FIELD array {name}"))?;
                    let ty = f.next().unwrap_or("float").to_string();
                    let what = format!("FIELD array {name}");
                    let a = c.numbers(times(&c, pa, ncomp, ntup, &what)?, &ty, &what)?;
                    if in_point_data && ncomp == 1 && ntup == nattr {
                        arrays.push((name, a));
                    }
                }
            }
            "METADATA" => {
                while let Some((_, l)) = c.line() {
                    if l.is_empty() {
                        break;
                    }
                }
            }
            _ => {
                return Err(c.err_line(p, format!("unknown or unsupported keyword `{kw}`")));
            }
        }
    }
    let positions = match (positions, structured_points) {
        (Some(p), _) => p,
        (None, true) => {
            let [Some(d), o, s] = lattice else {
                return Err(InputError::unsupported(
                    path,
                    "STRUCTURED_POINTS without DIMENSIONS",
                ));
            };
            let o = o.unwrap_or([0.0; 3]);
            let s = s.unwrap_or([1.0; 3]);
            if d.iter().any(|&x| !(x >= 1.0 && x.fract() == 0.0)) {
                return Err(InputError::unsupported(
                    path,
                    format!(
                        "DIMENSIONS {} {} {}: three positive integers expected",
                        d[0], d[1], d[2]
                    ),
                ));
            }
            // checked, and bounded by the file: every lattice point has a value in the file
            let total = d.iter().try_fold(1u64, |acc, &x| {
                (x <= u64::MAX as f64).then(|| acc.checked_mul(x as u64))?
            });
            let n = match total {
                Some(n) if n == npoint_data as u64 && n <= buf.len() as u64 => n as usize,
                _ => {
                    return Err(InputError::unsupported(
                        path,
                        format!(
                            "DIMENSIONS {} {} {} make {} lattice points, but POINT_DATA has \
                             {npoint_data} tuples in a file of {} bytes",
                            d[0],
                            d[1],
                            d[2],
                            total.map_or("too many".into(), |n| n.to_string()),
                            buf.len()
                        ),
                    ))
                }
            };
            let d = d.map(|x| x as usize);
            let mut pts = Vec::with_capacity(n);
            for k in 0..d[2] {
                for j in 0..d[1] {
                    for i in 0..d[0] {
                        pts.push(Point3::new(
                            o[0] + i as f64 * s[0],
                            o[1] + j as f64 * s[1],
                            o[2] + k as f64 * s[2],
                        ));
                    }
                }
            }
            pts
        }
        (None, false) => return Err(InputError::unsupported(path, "no POINTS section")),
    };
    let chosen = match value {
        Some(v) => arrays.iter().position(|(n, _)| n == v).ok_or_else(|| {
            let names: Vec<&str> = arrays.iter().map(|(n, _)| n.as_str()).collect();
            InputError::unsupported(
                path,
                format!(
                    "no point-data array `{v}` (one-component arrays: {})",
                    if names.is_empty() {
                        "none".into()
                    } else {
                        names.join(", ")
                    }
                ),
            )
        })?,
        None if arrays.is_empty() => {
            return Err(InputError::unsupported(
                path,
                "no one-component POINT_DATA array (SCALARS or FIELD) to take the values from",
            ))
        }
        None => 0,
    };
    let (name, arr) = arrays.swap_remove(chosen);
    // several POINT_DATA sections may disagree: the chosen array's own length decides
    if arr.values.len() != positions.len() {
        return Err(InputError::unsupported(
            path,
            format!(
                "array `{name}` has {} values but the data set has {} points",
                arr.values.len(),
                positions.len()
            ),
        ));
    }
    if npoint_data != positions.len() {
        return Err(InputError::unsupported(
            path,
            format!(
                "POINT_DATA has {npoint_data} tuples but the data set has {} points",
                positions.len()
            ),
        ));
    }
    if let Some((at, v)) = arr.bad {
        return Err(InputError::malformed(
            path,
            at,
            format!("array `{name}`: a value is not finite ({v})"),
        ));
    }
    Ok(PointTable {
        positions,
        values: arr.values,
        value_name: name,
    })
}
