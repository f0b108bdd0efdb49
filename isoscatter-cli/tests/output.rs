//! The streaming PLY writer round-trips through our reader and through `ply-rs-bw`; the
//! renderer draws a synthetic point sphere as a shaded disk.

use std::path::PathBuf;

use isoscatter::io::read_ply_columns;
use isoscatter::io::SurfaceCloud;
use isoscatter::io::{PlyPointWriter, Precision, Vertex, PLY_PROPERTIES};
use isoscatter_cli::{render, ColorMode, RenderOptions};

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("isoscatter-output-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `n` points on the sphere of radius `r` (Fibonacci lattice), outward normals.
fn sphere(n: usize, r: f64) -> Vec<Vertex> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let spacing = r * (4.0 * std::f64::consts::PI / n as f64).sqrt();
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let s = (1.0 - z * z).sqrt();
            let t = golden * i as f64;
            let nrm = [s * t.cos(), s * t.sin(), z];
            Vertex {
                position: nrm.map(|c| r * c),
                normal: nrm,
                radius: 0.75 * spacing,
                value: z,
            }
        })
        .collect()
}

#[test]
fn double_precision_round_trips_exactly_and_float_does_not_far_from_the_origin() {
    let pts: Vec<Vertex> = sphere(500, 2.0)
        .into_iter()
        .map(|mut p| {
            p.position = p.position.map(|c| c + 6.4e6); // a UTM-like offset
            p
        })
        .collect();
    let mut worst = [0.0f64; 2];
    for (k, precision) in [Precision::Float, Precision::Double]
        .into_iter()
        .enumerate()
    {
        let path = dir().join(format!("offset-{}.ply", precision.name()));
        let mut w = PlyPointWriter::create_with(&path, &[], precision).unwrap();
        for p in &pts {
            w.push(p).unwrap();
        }
        assert_eq!(w.finish().unwrap(), 500);
        let header = std::fs::read(&path).unwrap();
        let header = String::from_utf8_lossy(&header[..300]);
        assert!(
            header.contains(&format!("property {} x", precision.name())),
            "{header}"
        );
        let c = read_ply_columns(&path, &PLY_PROPERTIES).unwrap();
        let x = c.columns[0].as_ref().unwrap();
        for (i, p) in pts.iter().enumerate() {
            worst[k] = worst[k].max((x[i] - p.position[0]).abs());
        }
    }
    assert_eq!(worst[1], 0.0, "double is exact");
    assert!(
        worst[0] > 0.05,
        "float rounds 6.4e6 to 0.5 units: {}",
        worst[0]
    );
    // The automatic rule: double exactly when float could move points by a tenth of the
    // tolerance.
    let at = |o: f64| Precision::for_bounds([o - 1.0; 3], [o + 1.0; 3], 2e-5);
    assert_eq!(at(0.0), Precision::Float);
    assert_eq!(at(30.0), Precision::Float);
    assert_eq!(at(40.0), Precision::Double); // 41 * 2^-24 = 2.4e-6 > 2e-6
    assert_eq!(at(6.4e6), Precision::Double);
    assert_eq!(at(f64::NAN), Precision::Float);
}

#[test]
fn ply_writer_round_trips() {
    let path = dir().join("sphere.ply");
    let pts = sphere(3000, 2.0);
    let mut w = PlyPointWriter::create(&path, &["isovalue 0.5".into()]).unwrap();
    for p in &pts {
        w.push(p).unwrap();
    }
    assert!(!path.exists(), "the destination appears only when complete");
    assert_eq!(w.finish().unwrap(), 3000);
    let c = read_ply_columns(&path, &PLY_PROPERTIES).unwrap();
    assert_eq!(c.count, 3000);
    assert_eq!(c.names, PLY_PROPERTIES.map(String::from).to_vec());
    assert!(c.comments.iter().any(|s| s == "isovalue 0.5"));
    for (k, col) in c.columns.iter().enumerate() {
        let col = col.as_ref().unwrap();
        for (i, p) in pts.iter().enumerate() {
            let want = [
                p.position[0],
                p.position[1],
                p.position[2],
                p.normal[0],
                p.normal[1],
                p.normal[2],
                p.radius,
                p.value,
            ][k];
            assert_eq!(col[i], want as f32 as f64);
        }
    }
    // the same file through ply-rs-bw's generic reader
    let mut f = std::fs::File::open(&path).unwrap();
    let ply = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new()
        .read_ply(&mut f)
        .unwrap();
    let v = &ply.payload["vertex"];
    assert_eq!(v.len(), 3000);
    assert_eq!(
        v[17]["nz"],
        ply_rs_bw::ply::Property::Float(pts[17].normal[2] as f32)
    );
    // as a surface for the renderer
    let s = SurfaceCloud::read_ply(&path, "value").unwrap();
    assert_eq!(s.len(), 3000);
    assert!(s.normals.is_some() && s.radii.is_some() && s.values.is_some());
}

#[test]
fn empty_and_abandoned_writers() {
    let path = dir().join("empty.ply");
    let w = PlyPointWriter::create(&path, &[]).unwrap();
    assert_eq!(w.finish().unwrap(), 0);
    let c = read_ply_columns(&path, &["x"]).unwrap();
    assert_eq!(c.count, 0);
    let half = dir().join("half.ply");
    let mut w = PlyPointWriter::create(&half, &[]).unwrap();
    w.push(&Vertex::default()).unwrap();
    drop(w);
    assert!(!half.exists());
    let leftovers = std::fs::read_dir(dir())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains("half.ply.tmp")
        })
        .count();
    assert_eq!(leftovers, 0, "no temporary file left behind");
}

#[test]
fn renders_a_shaded_sphere() {
    let pts = sphere(20_000, 1.0);
    let cloud = SurfaceCloud {
        positions: pts.iter().map(|p| p.position).collect(),
        normals: Some(pts.iter().map(|p| p.normal).collect()),
        radii: Some(pts.iter().map(|p| p.radius).collect()),
        values: Some(pts.iter().map(|p| p.value).collect()),
    };
    let opts = RenderOptions {
        width: 200,
        height: 150,
        view: [0.0, -1.0, 0.0],
        color: ColorMode::Uniform,
        ..Default::default()
    };
    let img = render(&cloud, &opts);
    assert_eq!((img.width(), img.height()), (200, 150));
    let bg = opts.background;
    let covered = (0..150)
        .flat_map(|y| (0..200).map(move |x| (x, y)))
        .filter(|&(x, y)| img.get(x, y) != bg)
        .count() as f64;
    // the box [-1, 1]³ fills 94 % of the height: a disk of radius 70.5 px
    let disk = std::f64::consts::PI * 70.5f64.powi(2);
    assert!((covered / disk - 1.0).abs() < 0.06, "{covered} vs {disk}");
    assert_eq!(img.get(2, 2), bg);
    assert_eq!(img.get(197, 147), bg);
    // the light is above the viewer's left shoulder: upper left brighter than lower right
    let lum = |c: [u8; 3]| c.iter().map(|&v| v as u32).sum::<u32>();
    let ul = lum(img.get(100 - 30, 75 - 30));
    let lr = lum(img.get(100 + 30, 75 + 30));
    assert!(ul > lr + 60, "upper left {ul}, lower right {lr}");
    // by value: the top (z = 1) is the bright end of the colour map
    let v = render(
        &cloud,
        &RenderOptions {
            color: ColorMode::Value,
            ..opts.clone()
        },
    );
    let (top, bottom) = (v.get(100, 75 - 60), v.get(100, 75 + 60));
    assert!(top[1] > bottom[1], "{top:?} vs {bottom:?}");
    let path = dir().join("sphere.png");
    img.write_png(&path).unwrap();
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let reader = dec.read_info().unwrap();
    assert_eq!(reader.info().width, 200);
    assert_eq!(reader.info().height, 150);
}
