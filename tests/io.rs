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

/// A `.npy` file of `descr` and `shape` holding `data`.
fn npy(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut h = format!(
        "{{'descr': {descr}, 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut v = b"\x93NUMPY\x01\x00".to_vec();
    v.extend_from_slice(&(h.len() as u16).to_le_bytes());
    v.extend_from_slice(h.as_bytes());
    v.extend_from_slice(data);
    v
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
