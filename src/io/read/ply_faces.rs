//! The `face` element of a PLY file: triangles as vertex indices (for rendering meshes).

use std::io::{BufRead, Read};
use std::path::Path;

use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{
    Encoding, Header, Property, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType,
};

use super::{InputError, Location};

/// One face: its vertex indices (any integer list type).
struct FaceRow(Vec<i64>);

impl PropertyAccess for FaceRow {
    fn new() -> Self {
        FaceRow(Vec::new())
    }
    fn set_property(&mut self, name: &str, p: Property) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Set;
        }
        self.0 = match p {
            Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
            _ => Vec::new(),
        };
        PropertyAccessResult::Set
    }
}

/// The triangles of a PLY file's `face` element (polygons fanned into triangles), or `None`
/// when it has no faces.
///
/// # Errors
/// [`InputError`] for unreadable files, and for a face whose index is not a vertex.
pub fn read_ply_faces(path: &Path) -> Result<Option<Vec<[u32; 3]>>, InputError> {
    read_faces(path, true)
}

/// [`read_ply_faces`], with the direct binary reader when `direct` (else the generic parser).
fn read_faces(path: &Path, direct: bool) -> Result<Option<Vec<[u32; 3]>>, InputError> {
    let file = std::fs::File::open(path).map_err(|e| InputError::io(path, e))?;
    let mut reader = ply_rs_bw::parser::Reader::new(std::io::BufReader::new(file));
    let vertex_parser = Parser::<ply_rs_bw::ply::DefaultElement>::new();
    let header = vertex_parser.read_header(&mut reader).map_err(|e| {
        InputError::malformed(path, Location::Line(1), format!("bad PLY header: {e}"))
    })?;
    let Some(fdef) = header.elements.get("face") else {
        return Ok(None);
    };
    if fdef.count == 0 {
        return Ok(None);
    }
    let vertices = header.elements.get("vertex").map_or(0, |v| v.count) as i64;
    if direct && header.encoding != Encoding::Ascii && binary_layout_known(&header) {
        return read_binary_faces(reader.get_mut(), &header, vertices, path).map(Some);
    }
    let face_parser = Parser::<FaceRow>::new();
    let mut out = Vec::new();
    for (name, def) in &header.elements {
        if name == "face" {
            let rows = face_parser
                .read_payload_for_element(&mut reader, def, &header)
                .map_err(|e| {
                    InputError::malformed(path, Location::Line(1), format!("bad faces: {e}"))
                })?;
            for (k, r) in rows.iter().enumerate() {
                if r.0.iter().any(|&i| !(0..vertices).contains(&i)) {
                    return Err(InputError::malformed(
                        path,
                        Location::Element(0, k as u64),
                        format!("face {k} refers to a vertex that is not in the file"),
                    ));
                }
                for j in 1..r.0.len().saturating_sub(1) {
                    out.push([r.0[0] as u32, r.0[j] as u32, r.0[j + 1] as u32]);
                }
            }
        } else {
            vertex_parser
                .read_payload_for_element(&mut reader, def, &header)
                .map_err(|e| {
                    InputError::malformed(path, Location::Line(1), format!("bad `{name}`: {e}"))
                })?;
        }
    }
    Ok(Some(out))
}

fn is_index_list(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

/// Bytes of a binary scalar.
fn scalar_size(t: &ScalarType) -> usize {
    match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    }
}

/// Whether [`read_binary_faces`] can read the payload: every element but `face` has scalar
/// properties only (so its rows have one size and are skipped whole), and the lists of `face`
/// have integer counts.
fn binary_layout_known(header: &Header) -> bool {
    let int = |t: &ScalarType| !matches!(t, ScalarType::Float | ScalarType::Double);
    header.elements.iter().all(|(name, def)| {
        def.properties.values().all(|p| match &p.data_type {
            PropertyType::Scalar(_) => true,
            PropertyType::List(count, item) => {
                name == "face" && int(count) && (!is_index_list(&p.name) || int(item))
            }
        })
    })
}

/// The faces of a binary payload, read straight from the bytes (the generic parser builds a
/// map per row: most of the time of rendering a large mesh went there). The same triangles
/// and errors as the generic path.
fn read_binary_faces<R: BufRead>(
    r: &mut R,
    header: &Header,
    vertices: i64,
    path: &Path,
) -> Result<Vec<[u32; 3]>, InputError> {
    let big = header.encoding == Encoding::BinaryBigEndian;
    let truncated = |e: std::io::Error| {
        InputError::malformed(path, Location::Line(1), format!("bad faces: {e}"))
    };
    let mut buf = [0u8; 8];
    let mut int = |r: &mut R, t: &ScalarType| -> Result<i64, InputError> {
        let n = scalar_size(t);
        r.read_exact(&mut buf[..n]).map_err(truncated)?;
        let b = &buf[..n];
        Ok(match (t, big) {
            (ScalarType::Char, _) => b[0] as i8 as i64,
            (ScalarType::UChar, _) => b[0] as i64,
            (ScalarType::Short, false) => i16::from_le_bytes([b[0], b[1]]) as i64,
            (ScalarType::Short, true) => i16::from_be_bytes([b[0], b[1]]) as i64,
            (ScalarType::UShort, false) => u16::from_le_bytes([b[0], b[1]]) as i64,
            (ScalarType::UShort, true) => u16::from_be_bytes([b[0], b[1]]) as i64,
            (ScalarType::Int, false) => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as i64,
            (ScalarType::Int, true) => i32::from_be_bytes([b[0], b[1], b[2], b[3]]) as i64,
            (ScalarType::UInt, false) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as i64,
            (ScalarType::UInt, true) => u32::from_be_bytes([b[0], b[1], b[2], b[3]]) as i64,
            // Not an index type (excluded by `binary_layout_known`).
            (ScalarType::Float | ScalarType::Double, _) => 0,
        })
    };
    let skip = |r: &mut R, n: u64| -> Result<(), InputError> {
        let got =
            std::io::copy(&mut r.by_ref().take(n), &mut std::io::sink()).map_err(truncated)?;
        if got < n {
            return Err(truncated(std::io::ErrorKind::UnexpectedEof.into()));
        }
        Ok(())
    };
    let mut out = Vec::new();
    let mut row: Vec<i64> = Vec::new();
    for (name, def) in &header.elements {
        if name != "face" {
            let size: usize = def
                .properties
                .values()
                .map(|p| match &p.data_type {
                    PropertyType::Scalar(t) => scalar_size(t),
                    PropertyType::List(..) => 0,
                })
                .sum();
            skip(r, size as u64 * def.count as u64)?;
            continue;
        }
        out.reserve(def.count);
        for k in 0..def.count {
            row.clear();
            for p in def.properties.values() {
                match &p.data_type {
                    PropertyType::Scalar(t) => skip(r, scalar_size(t) as u64)?,
                    PropertyType::List(count, item) => {
                        let n = int(r, count)?.max(0) as u64;
                        if !is_index_list(&p.name) {
                            skip(r, n * scalar_size(item) as u64)?;
                            continue;
                        }
                        // The last index list wins, as in the generic path.
                        row.clear();
                        for _ in 0..n {
                            row.push(int(r, item)?);
                        }
                    }
                }
            }
            if row.iter().any(|&i| !(0..vertices).contains(&i)) {
                return Err(InputError::malformed(
                    path,
                    Location::Element(0, k as u64),
                    format!("face {k} refers to a vertex that is not in the file"),
                ));
            }
            for j in 1..row.len().saturating_sub(1) {
                out.push([row[0] as u32, row[j] as u32, row[j + 1] as u32]);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PLY file with 4 vertices (x y z float, a uchar tag), an extra element, and faces with
    /// a scalar before the index list, a float list after it, a quad and a triangle.
    fn write(path: &Path, encoding: &str, bad_index: bool) {
        let mut b: Vec<u8> = format!(
            "ply\nformat {encoding} 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
             property float z\nproperty uchar tag\nelement edge 1\nproperty int a\nproperty int b\n\
             element face 2\nproperty short flag\nproperty list uchar uint vertex_indices\n\
             property list ushort float extra\nend_header\n"
        )
        .into_bytes();
        let quad: [u32; 4] = [0, 1, 2, if bad_index { 4 } else { 3 }];
        if encoding == "ascii" {
            let mut t = String::new();
            for i in 0..4 {
                t += &format!("{i} {}.5 -1 7\n", i * 2);
            }
            t += "0 3\n";
            t += &format!(
                "-2 4 {} {} {} {} 1 0.25\n",
                quad[0], quad[1], quad[2], quad[3]
            );
            t += "9 3 3 2 1 0\n";
            b.extend_from_slice(t.as_bytes());
        } else {
            let be = encoding == "binary_big_endian";
            let f32b = |x: f32| if be { x.to_be_bytes() } else { x.to_le_bytes() };
            let u32b = |x: u32| if be { x.to_be_bytes() } else { x.to_le_bytes() };
            let u16b = |x: u16| if be { x.to_be_bytes() } else { x.to_le_bytes() };
            for i in 0..4 {
                for x in [i as f32, i as f32 * 2.0 + 0.5, -1.0] {
                    b.extend_from_slice(&f32b(x));
                }
                b.push(7);
            }
            b.extend_from_slice(&u32b(0));
            b.extend_from_slice(&u32b(3));
            b.extend_from_slice(&u16b(0xfffe));
            b.push(4);
            for i in quad {
                b.extend_from_slice(&u32b(i));
            }
            b.extend_from_slice(&u16b(1));
            b.extend_from_slice(&f32b(0.25));
            b.extend_from_slice(&u16b(9));
            b.push(3);
            for i in [3, 2, 1] {
                b.extend_from_slice(&u32b(i));
            }
            b.extend_from_slice(&u16b(0));
        }
        std::fs::write(path, b).unwrap();
    }

    #[test]
    fn the_direct_binary_reader_agrees_with_the_parser() {
        let dir = std::env::temp_dir().join(format!("isoscatter-plyfaces-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for enc in ["ascii", "binary_little_endian", "binary_big_endian"] {
            let p = dir.join(format!("{enc}.ply"));
            write(&p, enc, false);
            let want = Some(vec![[0, 1, 2], [0, 2, 3], [3, 2, 1]]);
            assert_eq!(read_faces(&p, false).unwrap(), want, "{enc}");
            assert_eq!(read_faces(&p, true).unwrap(), want, "{enc}");
            write(&p, enc, true);
            assert!(read_faces(&p, false).is_err(), "{enc}");
            assert!(read_faces(&p, true).is_err(), "{enc}");
            // Truncated payloads fail too.
            let b = std::fs::read(&p).unwrap();
            write(&p, enc, false);
            let full = std::fs::read(&p).unwrap();
            assert_eq!(b.len(), full.len());
            std::fs::write(&p, &full[..full.len() - 3]).unwrap();
            assert!(read_faces(&p, true).is_err(), "{enc}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
