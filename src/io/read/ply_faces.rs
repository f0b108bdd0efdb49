//! The `face` element of a PLY file: triangles as vertex indices (for rendering meshes).

use std::path::Path;

use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{Property, PropertyAccess, PropertyAccessResult};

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
