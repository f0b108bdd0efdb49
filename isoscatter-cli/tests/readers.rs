//! The input readers on small fixtures written by the tests: every format, and malformed
//! files whose errors must name the right line or byte.

use std::path::{Path, PathBuf};

use isoscatter::io::{read_points, Format, InputError, Location, ReadOptions};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("isoscatter-readers-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn read(p: &Path) -> Result<isoscatter::io::PointTable, InputError> {
    read_points(p, &ReadOptions::default())
}

fn loc(e: &InputError) -> Location {
    e.location().unwrap_or_else(|| panic!("no location in {e}"))
}

#[test]
fn csv_with_header_comments_and_spaces() {
    let p = write(
        "a.csv",
        b"# a comment\nid, x, y, z, value\n1, 0, 0, 0, 1.5\n2, 1, 0, 0, 2\n3,0,1,0,-3e-1\n",
    );
    let t = read(&p).unwrap();
    assert_eq!(t.positions.len(), 3);
    assert_eq!(t.values, vec![1.5, 2.0, -0.3]);
    assert_eq!(t.positions[1].x, 1.0);
    assert_eq!(t.value_name, "value");
}

#[test]
fn csv_columns_by_name() {
    let p = write("b.csv", b"px,py,pz,rho\n0,0,0,7\n1,2,3,8\n");
    let e = read(&p).unwrap_err();
    assert_eq!(loc(&e), Location::Line(1));
    assert!(e.to_string().contains("no column `x`"), "{e}");
    assert!(e.to_string().contains("px, py, pz, rho"), "{e}");
    let opts = ReadOptions {
        columns: Some(["px", "py", "pz", "rho"].map(String::from)),
        ..Default::default()
    };
    let t = read_points(&p, &opts).unwrap();
    assert_eq!(t.values, vec![7.0, 8.0]);
    assert_eq!(t.positions[1].z, 3.0);
    assert_eq!(t.value_name, "rho");
}

#[test]
fn csv_errors_name_line_and_field() {
    let p = write("c.csv", b"x,y,z,value\n0,0,0,1\n0,0,1,abc\n");
    let e = read(&p).unwrap_err();
    assert_eq!(loc(&e), Location::Field(3, 4));
    let s = e.to_string();
    assert!(
        s.contains("c.csv") && s.contains("line 3") && s.contains("`abc` is not a number"),
        "{s}"
    );

    let p = write("d.csv", b"x,y,z,value\n0,0,0,1\nNaN,0,1,2\n");
    let e = read(&p).unwrap_err();
    assert_eq!(loc(&e), Location::Field(3, 1));
    assert!(e.to_string().contains("not finite"), "{e}");

    let p = write("e.csv", b"x,y,z,value\n0,0,0,1\n0,0,1,2\n0,1\n");
    let e = read(&p).unwrap_err();
    assert_eq!(loc(&e), Location::Line(4));
    assert!(
        e.to_string().contains("2 fields where the header has 4"),
        "{e}"
    );
}

#[test]
fn tsv_by_extension_and_format_override() {
    let p = write("f.tsv", b"x\ty\tz\tvalue\n0\t0\t0\t1\n1\t1\t1\t2\n");
    assert_eq!(read(&p).unwrap().values, vec![1.0, 2.0]);
    let q = write("f.dat", b"x\ty\tz\tvalue\n0\t0\t0\t1\n");
    assert!(matches!(read(&q), Err(InputError::Unsupported { .. })));
    let opts = ReadOptions {
        format: Some(Format::Tsv),
        ..Default::default()
    };
    assert_eq!(read_points(&q, &opts).unwrap().values, vec![1.0]);
}

#[test]
fn xyz_text() {
    let p = write("g.xyz", b"x y z rho\n# comment\n0 0 0 1\n\n1\t2  3 4.5\n");
    let t = read(&p).unwrap();
    assert_eq!(t.values, vec![1.0, 4.5]);
    assert_eq!(t.value_name, "rho");
    assert_eq!(t.positions[1].y, 2.0);
    let p = write("h.xyz", b"0 0 0 1\n1 2 3\n");
    let e = read(&p).unwrap_err();
    assert_eq!(loc(&e), Location::Line(2));
    assert!(e.to_string().contains("3 fields where 4"), "{e}");
    let p = write("i.xyz", b"0 0 0 1\n1 2 inf 3\n");
    assert_eq!(loc(&read(&p).unwrap_err()), Location::Field(2, 3));
}

fn ply_ascii(body: &str, count: usize) -> String {
    format!(
        "ply\nformat ascii 1.0\ncomment test\nelement vertex {count}\nproperty float x\n\
         property float y\nproperty float z\nproperty double density\nelement face 1\n\
         property list uchar int vertex_indices\nend_header\n{body}"
    )
}

#[test]
fn ply_ascii_with_faces() {
    let p = write(
        "a.ply",
        ply_ascii("0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n", 3).as_bytes(),
    );
    let t = read(&p).unwrap();
    assert_eq!(t.values, vec![1.0, 2.0, 3.0]);
    assert_eq!(t.value_name, "density", "the only non-coordinate scalar");
    assert_eq!(t.positions[2].y, 1.0);
    let bad = write(
        "b.ply",
        ply_ascii("0 0 0 1\n1 0 x 2\n0 1 0 3\n3 0 1 2\n", 3).as_bytes(),
    );
    let e = read(&bad).unwrap_err();
    // header: 11 lines; the second vertex is on line 13
    assert_eq!(loc(&e), Location::Line(13), "{e}");
    let short = write("c.ply", ply_ascii("0 0 0 1\n1 0 0 2\n", 3).as_bytes());
    let e = read(&short).unwrap_err();
    assert!(e.to_string().contains("c.ply"), "{e}");
    assert!(matches!(loc(&e), Location::Line(_)), "{e}");
}

fn ply_binary(n: usize, truncate: usize, nan_at: Option<usize>) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\n\
         property float y\nproperty float z\nproperty float nx\nproperty uchar label\n\
         property double rho\nend_header\n"
    )
    .into_bytes();
    for i in 0..n {
        for v in [i as f32, 2.0 * i as f32, -(i as f32), 0.5] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.push(i as u8);
        let rho = if nan_at == Some(i) {
            f64::NAN
        } else {
            i as f64 / 10.0
        };
        b.extend_from_slice(&rho.to_le_bytes());
    }
    b.truncate(b.len() - truncate);
    b
}

#[test]
fn ply_binary_value_choice_and_errors() {
    let p = write("d.ply", &ply_binary(10, 0, None));
    // two candidate scalars: the reader asks which one
    let e = read(&p).unwrap_err();
    assert!(e.to_string().contains("--value"), "{e}");
    let opts = ReadOptions {
        value: Some("rho".into()),
        ..Default::default()
    };
    let t = read_points(&p, &opts).unwrap();
    assert_eq!(t.positions.len(), 10);
    assert_eq!(t.values[7], 0.7);
    assert_eq!(t.positions[3].y, 6.0);
    let stride = 4 * 4 + 1 + 8;
    let header_len = (ply_binary(10, 0, None).len() - 10 * stride) as u64;
    // cut in the middle of the 7th vertex (index 6)
    let q = write("e.ply", &ply_binary(10, 3 * stride + 5, None));
    let e = read_points(&q, &opts).unwrap_err();
    match loc(&e) {
        Location::Element(byte, k) => {
            assert_eq!(k, 6, "{e}");
            assert!(byte >= header_len + 6 * stride as u64, "{e}");
        }
        other => panic!("expected a byte location, got {other:?}: {e}"),
    }
    let r = write("f.ply", &ply_binary(10, 0, Some(4)));
    let e = read_points(&r, &opts).unwrap_err();
    assert_eq!(
        loc(&e),
        Location::Element(header_len + 4 * stride as u64, 4),
        "{e}"
    );
    let opts = ReadOptions {
        value: Some("nope".into()),
        ..Default::default()
    };
    let e = read_points(&p, &opts).unwrap_err();
    assert!(e.to_string().contains("no vertex property `nope`"), "{e}");
}

#[test]
fn ply_written_by_ply_rs_reads_back() {
    use ply_rs_bw::ply::{
        Addable, DefaultElement, ElementDef, Encoding, Ply, Property, PropertyDef, PropertyType,
        ScalarType,
    };
    for enc in [
        Encoding::Ascii,
        Encoding::BinaryLittleEndian,
        Encoding::BinaryBigEndian,
    ] {
        let mut ply = Ply::<DefaultElement>::new();
        ply.header.encoding = enc;
        let mut el = ElementDef::new("vertex".into());
        for n in ["x", "y", "z", "value"] {
            el.properties.add(PropertyDef::new(
                n.into(),
                PropertyType::Scalar(ScalarType::Double),
            ));
        }
        ply.header.elements.add(el);
        let pts: Vec<DefaultElement> = (0..20)
            .map(|i| {
                let mut e = DefaultElement::new();
                for (k, n) in ["x", "y", "z", "value"].iter().enumerate() {
                    e.insert(n.to_string(), Property::Double((i * 4 + k) as f64 * 0.25));
                }
                e
            })
            .collect();
        ply.payload.insert("vertex".into(), pts);
        let mut buf = Vec::new();
        ply_rs_bw::writer::Writer::new()
            .write_ply(&mut buf, &mut ply)
            .unwrap();
        let p = write(&format!("g-{enc}.ply"), &buf);
        let t = read(&p).unwrap();
        assert_eq!(t.positions.len(), 20);
        assert_eq!(t.values[5], (5 * 4 + 3) as f64 * 0.25);
        assert_eq!(t.positions[19].z, (19 * 4 + 2) as f64 * 0.25);
    }
}

const VTK_ASCII: &str = "# vtk DataFile Version 3.0
test data
ASCII
DATASET POLYDATA
POINTS 4 float
0 0 0  1 0 0
0 1 0  0 0 1
VERTICES 4 8
1 0
1 1
1 2
1 3
POINT_DATA 4
VECTORS vel float
0 0 0 0 0 0 0 0 0 0 0 0
SCALARS temperature double 1
LOOKUP_TABLE default
10 20 30 40
FIELD FieldData 1
pressure 1 4 float
1.5 2.5 3.5 4.5
";

#[test]
fn vtk_ascii_polydata() {
    let p = write("a.vtk", VTK_ASCII.as_bytes());
    let t = read(&p).unwrap();
    assert_eq!(t.value_name, "temperature");
    assert_eq!(t.values, vec![10.0, 20.0, 30.0, 40.0]);
    assert_eq!(t.positions[3].z, 1.0);
    let opts = ReadOptions {
        value: Some("pressure".into()),
        ..Default::default()
    };
    assert_eq!(read_points(&p, &opts).unwrap().values[2], 3.5);
    let bad = write(
        "b.vtk",
        VTK_ASCII.replace("10 20 30", "10 2x0 30").as_bytes(),
    );
    let e = read(&bad).unwrap_err();
    assert_eq!(loc(&e), Location::Line(18), "{e}");
    assert!(e.to_string().contains("`2x0` is not a number"), "{e}");
    let nan = write("c.vtk", VTK_ASCII.replace("2.5", "nan").as_bytes());
    let opts = ReadOptions {
        value: Some("pressure".into()),
        ..Default::default()
    };
    let e = read_points(&nan, &opts).unwrap_err();
    assert_eq!(loc(&e), Location::Line(21), "{e}");
    // a NaN in an array that is not used is no error
    assert!(read(&nan).is_ok());
    let e = read(&write("d.vtk", b"hello\n")).unwrap_err();
    assert_eq!(loc(&e), Location::Line(1));
}

fn vtk_binary(n: usize, truncate: usize) -> Vec<u8> {
    let mut b = format!(
        "# vtk DataFile Version 3.0\nbinary\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS {n} double\n"
    )
    .into_bytes();
    for i in 0..n {
        for v in [i as f64, 1.0 + i as f64, (i * i) as f64] {
            b.extend_from_slice(&v.to_be_bytes());
        }
    }
    b.extend_from_slice(format!("\nCELLS {n} {}\n", 2 * n).as_bytes());
    for i in 0..n {
        b.extend_from_slice(&1i32.to_be_bytes());
        b.extend_from_slice(&(i as i32).to_be_bytes());
    }
    b.extend_from_slice(format!("\nCELL_TYPES {n}\n").as_bytes());
    for _ in 0..n {
        b.extend_from_slice(&1i32.to_be_bytes());
    }
    b.extend_from_slice(
        format!("\nPOINT_DATA {n}\nSCALARS rho float\nLOOKUP_TABLE default\n").as_bytes(),
    );
    for i in 0..n {
        b.extend_from_slice(&(i as f32 * 0.5).to_be_bytes());
    }
    b.push(b'\n');
    b.truncate(b.len() - truncate);
    b
}

#[test]
fn vtk_binary_unstructured_grid() {
    let p = write("e.vtk", &vtk_binary(6, 0));
    let t = read(&p).unwrap();
    assert_eq!(t.values, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5]);
    assert_eq!(t.positions[4].z, 16.0);
    let q = write("f.vtk", &vtk_binary(6, 1 + 4 * 2 + 2));
    let e = read(&q).unwrap_err();
    assert!(matches!(loc(&e), Location::Element(_, 3)), "{e}");
    assert!(e.to_string().contains("3 of 6"), "{e}");
}

#[test]
fn vtk_structured_points() {
    let mut s = String::from(
        "# vtk DataFile Version 2.0\nvolume\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 3 2 2\n\
         ORIGIN 1 0 0\nSPACING 0.5 1 2\nPOINT_DATA 12\nSCALARS density float\nLOOKUP_TABLE default\n",
    );
    for i in 0..12 {
        s.push_str(&format!("{i} "));
    }
    let t = read(&write("g.vtk", s.as_bytes())).unwrap();
    assert_eq!(t.positions.len(), 12);
    assert_eq!(t.positions[2].x, 2.0);
    assert_eq!(t.positions[11].z, 2.0);
    assert_eq!(t.values[11], 11.0);
}

#[test]
fn missing_file_is_an_io_error_with_the_path() {
    let e = read(Path::new("/nonexistent/x.csv")).unwrap_err();
    assert!(matches!(e, InputError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/x.csv"));
}
