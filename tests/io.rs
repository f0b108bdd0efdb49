//! The library's file I/O (feature `io`): VTP written and read back through our reader, the
//! VTK XML encodings other writers use (ascii, base64, zlib, big-endian, UInt32 headers),
//! `.npy` arrays, and hostile headers that must fail cleanly.

use std::io::Write;
use std::path::{Path, PathBuf};

use isoscatter::core::datasets;
use isoscatter::io::{
    read_points, read_vtp_faces, FileSink, Format, InputError, Precision, ReadOptions, Source,
    SurfaceCloud, Vertex, VtpCells, VtpWriter,
};
use isoscatter::{Options, Params, Point3, ScatteredData};

#[path = "support/npy.rs"]
mod npy;
use npy::npy;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isoscatter-io-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read(path: &Path, value: Option<&str>) -> Result<isoscatter::io::PointTable, InputError> {
    let opts = ReadOptions {
        value: value.map(String::from),
        ..Default::default()
    };
    read_points(path, &opts)
}

fn vertices(n: usize) -> Vec<Vertex> {
    (0..n)
        .map(|i| {
            let t = i as f64 * 0.37;
            Vertex {
                position: [t.cos(), t.sin(), 0.01 * i as f64],
                normal: [t.cos(), t.sin(), 0.0],
                radius: 0.05 + 0.001 * i as f64,
                value: 0.5,
            }
        })
        .collect()
}

#[test]
fn vtp_points_read_back_through_our_reader() {
    let d = dir("vtp-points");
    for (precision, tol) in [(Precision::Float, 1e-6), (Precision::Double, 0.0)] {
        let path = d.join(format!("p-{precision:?}.vtp"));
        let pts = vertices(1000);
        let mut w = VtpWriter::create(
            &path,
            &["test -- comment".into()],
            precision,
            VtpCells::Vertices,
        )
        .unwrap();
        for p in &pts {
            w.push_vertex(p).unwrap();
        }
        assert_eq!(w.finish().unwrap(), (1000, 0));
        let x =
            isoscatter::io::read_vtk_xml(&mut Source::open(&path).unwrap(), Format::Vtp).unwrap();
        assert_eq!(x.points.len(), 1000);
        assert!(x.polygons.is_empty());
        let normals = x.array("Normals").unwrap();
        assert_eq!(normals.components, 3);
        let radius = x.array("radius").unwrap();
        let value = x.array("value").unwrap();
        for (i, p) in pts.iter().enumerate() {
            for k in 0..3 {
                assert!((x.points[i][k] - p.position[k]).abs() <= tol, "{i} {k}");
                assert!((normals.values[3 * i + k] - p.normal[k]).abs() <= tol);
            }
            assert!((radius.values[i] - p.radius).abs() <= tol);
            assert_eq!(value.values[i], 0.5);
        }
        // the point table of the data readers takes `value`
        let t = read(&path, None).unwrap();
        assert_eq!((t.positions.len(), t.value_name.as_str()), (1000, "value"));
        let t = read(&path, Some("radius")).unwrap();
        assert_eq!(t.value_name, "radius");
        // the surface reader of `render`
        let c = SurfaceCloud::read_from(&mut Source::open(&path).unwrap(), "value").unwrap();
        assert_eq!(c.len(), 1000);
        assert_eq!(c.normals.as_ref().map(Vec::len), Some(1000));
        assert_eq!(c.radii.as_ref().map(Vec::len), Some(1000));
        assert_eq!(read_vtp_faces(&path).unwrap(), None);
        let text = std::fs::read(&path).unwrap();
        let head = String::from_utf8_lossy(&text[..1200.min(text.len())]);
        let ty = if precision == Precision::Float {
            "Float32"
        } else {
            "Float64"
        };
        assert!(
            head.contains(&format!("type=\"{ty}\" Name=\"Points\"")),
            "{head}"
        );
        assert!(head.contains("NumberOfVerts=\"1000\""), "{head}");
        assert!(
            !head.contains("test -- comment"),
            "`--` is not allowed in XML comments"
        );
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_vtp_mesh_from_the_file_sink_reads_back_watertight() {
    let d = dir("vtp-mesh");
    let c = Point3::new(0.5, 0.5, 0.5);
    let pts = datasets::uniform_cube(3000, 9);
    let vals = pts.iter().map(|p| (p - c).norm()).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let (points, mesh) = (d.join("s.vtp"), d.join("m.vtp"));
    let mut sink = FileSink::new(
        vec![points.clone()],
        Some(vec![mesh.clone()]),
        vec!["x".into()],
    );
    let mut opts = Options::default();
    opts.mesh = true;
    isoscatter::extract_into(&data, &[0.3], &Params::default(), &mut sink, opts).unwrap();
    let (n, t) = (
        sink.counts()[0] as usize,
        sink.triangle_counts()[0] as usize,
    );
    assert!(n > 100 && t > 100);
    let cloud = SurfaceCloud::read_from(&mut Source::open(&mesh).unwrap(), "value").unwrap();
    assert_eq!(cloud.len(), n);
    let faces = read_vtp_faces(&mesh).unwrap().unwrap();
    assert_eq!(faces.len(), t);
    // watertight: every edge in two triangles
    let mut edges = std::collections::HashMap::new();
    for f in &faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    assert!(edges.values().all(|&c| c == 2));
    // the points file holds the same points with vertex cells
    let p = SurfaceCloud::read_from(&mut Source::open(&points).unwrap(), "value").unwrap();
    assert_eq!(p.positions, cloud.positions);
    for q in &p.positions {
        let r = (Point3::new(q[0], q[1], q[2]) - c).norm();
        assert!((r - 0.3).abs() < 0.01, "{r}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Standard base64 (for the fixtures).
fn b64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let v = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(v >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

const XYZ: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
];
const RHO: [f64; 4] = [0.5, 1.5, 2.5, 3.5];

fn vtu(header: &str, points: &str, rho: &str, appended: &[u8]) -> Vec<u8> {
    let mut v = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" {header}>\n\
         <UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"0\">\n\
         <PointData Scalars=\"rho\">{rho}</PointData>\n<Points>{points}</Points>\n\
         <Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\"></DataArray></Cells>\n\
         </Piece></UnstructuredGrid>\n"
    )
    .into_bytes();
    if !appended.is_empty() {
        v.extend_from_slice(b"<AppendedData encoding=\"raw\">\n _");
        v.extend_from_slice(appended);
        v.extend_from_slice(b"\n</AppendedData>\n");
    }
    v.extend_from_slice(b"</VTKFile>\n");
    v
}

fn check_vtu(d: &Path, name: &str, bytes: &[u8]) {
    let p = d.join(name);
    std::fs::write(&p, bytes).unwrap();
    let t = read(&p, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(t.value_name, "rho", "{name}");
    assert_eq!(t.values, RHO, "{name}");
    let want: Vec<Point3> = XYZ.iter().map(|q| Point3::new(q[0], q[1], q[2])).collect();
    assert_eq!(t.positions, want, "{name}");
}

#[test]
fn vtu_in_every_encoding_reads_the_same() {
    let d = dir("vtu");
    let pts: Vec<f64> = XYZ.iter().flatten().copied().collect();
    // ascii
    let pa = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{}</DataArray>",
        pts.iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    );
    let ra = format!(
        "<DataArray type=\"Float32\" Name=\"rho\" format=\"ascii\">\n{}\n</DataArray>",
        RHO.map(|v| v.to_string()).join(" ")
    );
    check_vtu(&d, "ascii.vtu", &vtu("", &pa, &ra, &[]));
    // inline base64, UInt32 headers, header and data in one stream (VTK's uncompressed way)
    let block = |data: &[u8], h8: bool, be: bool| {
        let mut b = if h8 {
            if be {
                (data.len() as u64).to_be_bytes().to_vec()
            } else {
                (data.len() as u64).to_le_bytes().to_vec()
            }
        } else if be {
            (data.len() as u32).to_be_bytes().to_vec()
        } else {
            (data.len() as u32).to_le_bytes().to_vec()
        };
        b.extend_from_slice(data);
        b
    };
    let le64: Vec<u8> = pts.iter().flat_map(|v| v.to_le_bytes()).collect();
    let le32: Vec<u8> = RHO.iter().flat_map(|v| (*v as f32).to_le_bytes()).collect();
    let pb = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">{}</DataArray>",
        b64(&block(&le64, false, false))
    );
    let rb = format!(
        "<DataArray type=\"Float32\" Name=\"rho\" format=\"binary\">{}</DataArray>",
        b64(&block(&le32, false, false))
    );
    check_vtu(
        &d,
        "base64.vtu",
        &vtu("byte_order=\"LittleEndian\"", &pb, &rb, &[]),
    );
    // header and data encoded apart (each padded), as VTK does for compressed data
    let pb2 = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">{}{}</DataArray>",
        b64(&(le64.len() as u32).to_le_bytes()),
        b64(&le64)
    );
    check_vtu(&d, "base64-apart.vtu", &vtu("", &pb2, &rb, &[]));
    // appended raw, big-endian, UInt64 headers
    let be64: Vec<u8> = pts.iter().flat_map(|v| v.to_be_bytes()).collect();
    let be32: Vec<u8> = RHO.iter().flat_map(|v| (*v as f32).to_be_bytes()).collect();
    let mut app = block(&be64, true, true);
    let off = app.len();
    app.extend_from_slice(&block(&be32, true, true));
    let pr =
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"0\"/>";
    let rr =
        format!("<DataArray type=\"Float32\" Name=\"rho\" format=\"appended\" offset=\"{off}\"/>");
    check_vtu(
        &d,
        "appended-be.vtu",
        &vtu(
            "byte_order=\"BigEndian\" header_type=\"UInt64\"",
            pr,
            &rr,
            &app,
        ),
    );
    // zlib-compressed blocks (ParaView's default), inline base64
    let z = |data: &[u8]| {
        let mut e = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        e.write_all(data).unwrap();
        let c = e.finish().unwrap();
        let mut h = Vec::new();
        for v in [1u32, data.len() as u32, data.len() as u32, c.len() as u32] {
            h.extend_from_slice(&v.to_le_bytes());
        }
        format!("{}{}", b64(&h), b64(&c))
    };
    let pz = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">{}</DataArray>",
        z(&le64)
    );
    let rz = format!(
        "<DataArray type=\"Float32\" Name=\"rho\" format=\"binary\">{}</DataArray>",
        z(&le32)
    );
    check_vtu(
        &d,
        "zlib.vtu",
        &vtu("compressor=\"vtkZLibDataCompressor\"", &pz, &rz, &[]),
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// Expects `bytes` (named `name`) to fail with a message containing `what`.
fn refuses(d: &Path, name: &str, bytes: &[u8], what: &str) {
    let p = d.join(name);
    std::fs::write(&p, bytes).unwrap();
    let e = read(&p, None).expect_err(name).to_string();
    assert!(e.contains(what), "{name}: {e}");
}

#[test]
fn hostile_vtk_xml_fails_cleanly() {
    let d = dir("vtu-hostile");
    let ra = "<DataArray type=\"Float32\" Name=\"rho\" format=\"ascii\">1 2 3 4</DataArray>";
    // a billion points declared, four given
    let huge = String::from_utf8(vtu(
        "",
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray>",
        ra,
        &[],
    ))
    .unwrap()
    .replace("NumberOfPoints=\"4\"", "NumberOfPoints=\"1000000000000\"");
    refuses(&d, "huge.vtu", huge.as_bytes(), "numbers where");
    // a binary block that claims 2^62 bytes
    let claim = format!(
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">{}</DataArray>",
        b64(&(1u64 << 62).to_le_bytes())
    );
    refuses(
        &d,
        "claim.vtu",
        &vtu("header_type=\"UInt64\"", &claim, ra, &[]),
        "Points",
    );
    // an offset past the end
    let pr = "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"appended\" offset=\"99999\"/>";
    refuses(
        &d,
        "offset.vtu",
        &vtu("", pr, ra, b"\0\0\0\0"),
        "past the end",
    );
    // broken markup, the wrong type, an unknown compressor, not base64, NaN
    refuses(
        &d,
        "markup.vtu",
        b"<VTKFile type=\"UnstructuredGrid\"><Piece NumberOfPoints=\"1\"></Points>",
        "XML",
    );
    let complex =
        "<DataArray type=\"Complex64\" NumberOfComponents=\"3\" format=\"ascii\">0</DataArray>";
    refuses(&d, "type.vtu", &vtu("", complex, ra, &[]), "Complex64");
    refuses(
        &d,
        "lz4.vtu",
        &vtu("compressor=\"vtkLZ4DataCompressor\"", ra, ra, &[]),
        "LZ4",
    );
    let bad =
        "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">@@@@</DataArray>";
    refuses(&d, "b64.vtu", &vtu("", bad, ra, &[]), "base64");
    let nan = "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 nan 1 0 0 0 1</DataArray>";
    refuses(&d, "nan.vtu", &vtu("", nan, ra, &[]), "point 2");
    let poly =
        b"<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"0\"/></PolyData></VTKFile>";
    refuses(&d, "poly.vtu", poly, "PolyData");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn npy_arrays_plain_structured_and_fortran() {
    let d = dir("npy");
    let rows: Vec<[f64; 4]> = (0..4)
        .map(|i| [XYZ[i][0], XYZ[i][1], XYZ[i][2], RHO[i]])
        .collect();
    let c: Vec<u8> = rows
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let f: Vec<u8> = (0..4)
        .flat_map(|k| rows.iter().map(move |r| r[k]))
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let want: Vec<Point3> = XYZ.iter().map(|q| Point3::new(q[0], q[1], q[2])).collect();
    for (name, bytes) in [
        ("c.npy", npy("'<f8'", false, "(4, 4)", &c)),
        ("f.npy", npy("'<f8'", true, "(4, 4)", &f)),
    ] {
        let p = d.join(name);
        std::fs::write(&p, bytes).unwrap();
        let t = read(&p, None).unwrap();
        assert_eq!(
            (t.positions.clone(), t.values.clone()),
            (want.clone(), RHO.to_vec()),
            "{name}"
        );
    }
    // structured: x, y, z as f4 big-endian, rho as i2, and a field we ignore
    let mut s = Vec::new();
    for r in &rows {
        for v in &r[..3] {
            s.extend_from_slice(&(*v as f32).to_be_bytes());
        }
        s.extend_from_slice(&((r[3] * 2.0) as i16).to_le_bytes());
        s.push(7);
    }
    let descr = "[('x', '>f4'), ('y', '>f4'), ('z', '>f4'), ('rho', '<i2'), ('flag', '|u1')]";
    let p = d.join("s.npy");
    std::fs::write(&p, npy(descr, false, "(4,)", &s)).unwrap();
    let e = read(&p, None).unwrap_err().to_string();
    assert!(e.contains("which field"), "{e}");
    let t = read(&p, Some("rho")).unwrap();
    assert_eq!(t.positions, want);
    assert_eq!(t.values, RHO.map(|v| (v * 2.0).trunc()));
    // hostile: truncated data, a huge header, a wrong shape, nesting
    refuses(
        &d,
        "short.npy",
        &npy("'<f8'", false, "(1000000000, 4)", &c),
        "ends after 4",
    );
    let mut big = b"\x93NUMPY\x02\x00".to_vec();
    big.extend_from_slice(&u32::MAX.to_le_bytes());
    refuses(&d, "big.npy", &big, "header of");
    refuses(
        &d,
        "shape.npy",
        &npy("'<f8'", false, "(4, 3)", &c[..96]),
        "N×4",
    );
    refuses(
        &d,
        "deep.npy",
        &npy(&"[".repeat(40), false, "(4,)", &[]),
        "nests",
    );
    refuses(&d, "magic.npy", b"\x93NUMPX\x01\x00", "magic");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn csv_value_picks_the_value_column() {
    let d = dir("csv-value");
    let p = d.join("t.csv");
    std::fs::write(&p, "x,y,z,rho,temp\n0,0,0,1,10\n1,0,0,2,20\n").unwrap();
    let t = read(&p, Some("temp")).unwrap();
    assert_eq!(
        (t.value_name.as_str(), t.values.clone()),
        ("temp", vec![10.0, 20.0])
    );
    let opts = ReadOptions {
        columns: Some(["x", "y", "z", "rho"].map(String::from)),
        value: Some("temp".into()),
        ..Default::default()
    };
    let e = read_points(&p, &opts).unwrap_err().to_string();
    assert!(e.contains("different value columns"), "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_unfinished_vtp_leaves_no_file_and_its_spools_are_registered_for_signals() {
    let d = dir("vtp-drop");
    let path = d.join("s.vtp");
    let mut w = VtpWriter::create(&path, &[], Precision::Float, VtpCells::Triangles).unwrap();
    for p in vertices(10) {
        w.push_vertex(&p).unwrap();
    }
    w.push_face([0, 1, 2]).unwrap();
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    // the output's temporary file and one spool per array, all hidden beside it
    assert_eq!(names.len(), 6, "{names:?}");
    assert!(
        names.iter().all(|n| n.starts_with(".s.vtp.tmp-")),
        "{names:?}"
    );
    drop(w);
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "nothing left");
    assert!(!path.exists());
    std::fs::remove_dir_all(&d).unwrap();
}

// ---- parts of a file (`read_points_part`): each process of a parallel job its share

mod parts {
    use super::npy;
    use isoscatter::io::{read_points, read_points_part, Location, PointTable, ReadOptions};
    use proptest::prelude::*;

    /// The points of part `part` of `parts` of `n`, as `read_points_part` documents them.
    fn part_range(n: u64, part: usize, parts: usize) -> std::ops::Range<u64> {
        let at = |k: usize| (n as u128 * k as u128 / parts as u128) as u64;
        at(part)..at(part + 1)
    }

    /// A binary PLY file: an element `meta` of one double before `vertex` (when `before`),
    /// the vertices with an extra float property `w` between y and z, x and y as `xt`
    /// (float or double), z and the value as double.
    fn ply(rows: &[[f64; 4]], big: bool, float: bool, before: bool) -> Vec<u8> {
        let xt = if float { "float" } else { "double" };
        let enc = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut h = format!("ply\nformat {enc} 1.0\n");
        if before {
            h += "element meta 2\nproperty double m\n";
        }
        h += &format!(
            "element vertex {}\nproperty {xt} x\nproperty {xt} y\nproperty float w\n\
             property double z\nproperty double value\nend_header\n",
            rows.len()
        );
        let mut b = h.into_bytes();
        let f64b = |v: f64| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        let f32b = |v: f32| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        if before {
            b.extend(f64b(1.0));
            b.extend(f64b(2.0));
        }
        for r in rows {
            for &c in &r[..2] {
                if float {
                    b.extend(f32b(c as f32));
                } else {
                    b.extend(f64b(c));
                }
            }
            b.extend(f32b(7.0));
            b.extend(f64b(r[2]));
            b.extend(f64b(r[3]));
        }
        b
    }

    /// A `.npy` file of `rows`: an N×4 `<f8` array in C or Fortran order, or a structured
    /// array with fields x, a, y, z, value (`a` a 4-byte int the reader skips).
    fn npy_rows(rows: &[[f64; 4]], fortran: bool, structured: bool) -> Vec<u8> {
        let n = rows.len();
        let mut b = Vec::new();
        if structured {
            for r in rows {
                b.extend(r[0].to_le_bytes());
                b.extend(5i32.to_le_bytes());
                for &v in &r[1..] {
                    b.extend(v.to_le_bytes());
                }
            }
            let descr =
                "[('x', '<f8'), ('a', '<i4'), ('y', '<f8'), ('z', '<f8'), ('value', '<f8')]";
            return npy(descr, false, &format!("({n},)"), &b);
        }
        if fortran {
            for k in 0..4 {
                for r in rows {
                    b.extend(r[k].to_le_bytes());
                }
            }
        } else {
            for r in rows {
                for &v in r {
                    b.extend(v.to_le_bytes());
                }
            }
        }
        npy("'<f8'", fortran, &format!("({n}, 4)"), &b)
    }

    fn csv(rows: &[[f64; 4]]) -> Vec<u8> {
        let mut s = String::from("x,y,z,value\n");
        for r in rows {
            s += &format!("{},{},{},{}\n", r[0], r[1], r[2], r[3]);
        }
        s.into_bytes()
    }

    /// Writes `bytes` as `name` in a fresh folder of the temporary directory.
    fn file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).expect("written");
        (dir, path)
    }

    /// Every kind of file the part reader knows, with whether it reads only the part.
    fn kinds(rows: &[[f64; 4]]) -> Vec<(&'static str, Vec<u8>, bool)> {
        vec![
            ("le.ply", ply(rows, false, false, false), true),
            ("be.ply", ply(rows, true, true, true), true),
            ("c.npy", npy_rows(rows, false, false), true),
            ("f.npy", npy_rows(rows, true, false), true),
            ("s.npy", npy_rows(rows, false, true), true),
            ("t.csv", csv(rows), false),
        ]
    }

    fn rows_strategy() -> impl Strategy<Value = Vec<[f64; 4]>> {
        // floats that survive the float PLY and the CSV text exactly
        prop::collection::vec(
            prop::array::uniform4((-1000i32..1000).prop_map(|k| k as f64 / 8.0)),
            0..60,
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        /// The parts in order concatenate to the whole reader's table, each part where
        /// `first` says, and binary files are read at offsets.
        #[test]
        fn parts_concatenate_to_the_whole_file(rows in rows_strategy(), parts in 1usize..6) {
            for (name, bytes, binary) in kinds(&rows) {
                let (_dir, path) = file(name, &bytes);
                let opts = ReadOptions::default();
                let whole = read_points(&path, &opts);
                if rows.is_empty() {
                    // an empty vertex list is refused by both, with the same error
                    for p in 0..parts {
                        let part = read_points_part(&path, &opts, p, parts);
                        match (&whole, &part) {
                            (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string()),
                            (Ok(w), Ok(b)) => prop_assert!(w.values.is_empty() && b.table.values.is_empty()),
                            _ => prop_assert!(false, "{name}: {whole:?} against {part:?}"),
                        }
                    }
                    continue;
                }
                let whole = whole.expect("the whole file reads");
                let mut cat = PointTable { value_name: whole.value_name.clone(), ..Default::default() };
                for p in 0..parts {
                    let part = read_points_part(&path, &opts, p, parts).expect("a part reads");
                    prop_assert_eq!(part.first, cat.values.len(), "{}", name);
                    prop_assert_eq!(part.total, rows.len());
                    prop_assert_eq!(part.ranged, binary, "{}", name);
                    prop_assert_eq!(&part.table.value_name, &whole.value_name);
                    cat.positions.extend(part.table.positions);
                    cat.values.extend(part.table.values);
                }
                prop_assert_eq!(&cat, &whole, "{}", name);
            }
        }

        /// A non-finite number fails the part that holds its point, naming that point by its
        /// index in the whole file; the other parts read.
        #[test]
        fn a_non_finite_number_fails_only_its_part(
            mut rows in rows_strategy(), at in 0usize..60, k in 0usize..4, parts in 1usize..5,
        ) {
            prop_assume!(!rows.is_empty());
            let at = at % rows.len();
            rows[at][k] = f64::NAN;
            for (name, bytes, _) in kinds(&rows) {
                if name == "t.csv" {
                    continue; // the CSV reader's error is the whole file's: every part fails
                }
                let (_dir, path) = file(name, &bytes);
                for p in 0..parts {
                    let holds = part_range(rows.len() as u64, p, parts).contains(&(at as u64));
                    match read_points_part(&path, &ReadOptions::default(), p, parts) {
                        Ok(_) => prop_assert!(!holds, "{}: part {} holds the NaN", name, p),
                        Err(e) => {
                            prop_assert!(holds, "{}: part {}: {}", name, p, e);
                            let point = match e.location() {
                                Some(Location::Element(_, i) | Location::Point(i)) => i,
                                other => panic!("{name}: {other:?}"),
                            };
                            prop_assert_eq!(point, at as u64);
                            prop_assert!(e.to_string().contains("not finite"));
                        }
                    }
                }
            }
        }
    }

    /// Truncated files and files with bytes after the data are read whole, so that every
    /// part fails with the whole reader's error (or reads, as it does).
    #[test]
    fn a_file_of_another_length_gets_the_whole_readers_answer() {
        let rows: Vec<[f64; 4]> = (0..20)
            .map(|i| [i as f64, 0.5, -1.0, 2.0 * i as f64])
            .collect();
        for (name, mut bytes, _) in kinds(&rows).into_iter().take(5) {
            for change in 0..2 {
                if change == 0 {
                    bytes.truncate(bytes.len() - 5);
                } else {
                    bytes.extend(b"garbage");
                }
                let (_dir, path) = file(name, &bytes);
                let whole = read_points(&path, &ReadOptions::default()).map_err(|e| e.to_string());
                for p in 0..3 {
                    let part = read_points_part(&path, &ReadOptions::default(), p, 3);
                    match (&whole, part) {
                        (Err(w), Err(e)) => assert_eq!(w, &e.to_string(), "{name}"),
                        // `.npy` ignores bytes after its data: the whole reader's table, cut
                        (Ok(w), Ok(part)) => {
                            assert!(!part.ranged, "{name}");
                            let r = part_range(w.values.len() as u64, p, 3);
                            let r = r.start as usize..r.end as usize;
                            assert_eq!(part.table.values, w.values[r], "{name}");
                        }
                        (w, part) => panic!("{name}, change {change}: {w:?}, part {p}: {part:?}"),
                    }
                }
            }
        }
    }

    #[test]
    fn a_part_beyond_the_parts_is_refused() {
        let (_dir, path) = file("c.npy", &npy_rows(&[[0.0; 4]; 4], false, false));
        let e = read_points_part(&path, &ReadOptions::default(), 2, 2).unwrap_err();
        assert!(e.to_string().contains("part 2 of 2"), "{e}");
        assert!(read_points_part(&path, &ReadOptions::default(), 0, 0).is_err());
    }
}
