//! The command line's file formats: `.vtp` output and input, output extensions refused (one
//! test each), `--value` on CSV, `-v`/`-vv`, the help's headings and enumerated values.

use std::path::{Path, PathBuf};

use isoscatter::core::datasets;
use isoscatter::io::{read_vtp_faces, Source, SurfaceCloud};
use isoscatter_cli::run_with;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isoscatter-formats-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let mut all = vec!["isoscatter"];
    all.extend_from_slice(args);
    let code = run_with(all, &mut out, &mut err);
    (
        code,
        String::from_utf8(out).unwrap(),
        String::from_utf8(err).unwrap(),
    )
}

/// A CSV of `n` buckyball samples with columns `x,y,z,rho,other`.
fn csv(d: &Path, n: usize) -> PathBuf {
    let data = datasets::Buckyball::new().sample(n, 4);
    let mut s = String::from("x,y,z,rho,other\n");
    for (p, v) in data.positions().iter().zip(data.values()) {
        s.push_str(&format!("{},{},{},{v},{}\n", p.x, p.y, p.z, -v));
    }
    let path = d.join("data.csv");
    std::fs::write(&path, s).unwrap();
    path
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// No file and no temporary file left in `d` but `keep`.
fn only(d: &Path, keep: &[&str]) {
    let mut names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = keep.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(names, want);
}

#[test]
fn extract_writes_vtp_points_and_mesh_and_render_reads_them() {
    let d = dir("vtp");
    let data = csv(&d, 3000);
    let (pts, mesh, png) = (d.join("s.vtp"), d.join("m.vtp"), d.join("m.png"));
    let (code, out, err) = cli(&[
        "extract",
        s(&data),
        "--value",
        "rho",
        "--iso",
        "0.5",
        "-o",
        s(&pts),
        "--mesh",
        s(&mesh),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("points on the isosurface"), "{out}");
    let c = SurfaceCloud::read_from(&mut Source::open(&pts).unwrap(), "value").unwrap();
    assert!(c.len() > 100);
    assert!(c.values.as_ref().unwrap().iter().all(|&v| v == 0.5));
    let faces = read_vtp_faces(&mesh).unwrap().unwrap();
    assert!(faces.len() > c.len());
    for (input, what) in [(&mesh, "triangles"), (&pts, "points")] {
        let (code, out, err) = cli(&["render", s(input), "-o", s(&png), "--size", "64x48"]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(what), "{out}");
    }
    // and the VTP file is input too (its `value` array)
    let (code, out, err) = cli(&["info", s(&pts)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains(&format!("points               {}", c.len())),
        "{out}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

/// `extract` with `args` fails with exit code 2, a message naming `what`, and no file.
fn refused(name: &str, args: &[&str], what: &str) {
    let d = dir(name);
    let data = csv(&d, 500);
    let mut all = vec![
        "extract",
        s(&data),
        "--columns",
        "x,y,z,rho",
        "--iso",
        "0.5",
    ];
    let args: Vec<String> = args.iter().map(|a| a.replace("DIR", s(&d))).collect();
    all.extend(args.iter().map(String::as_str));
    let (code, _, err) = cli(&all);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(what), "{err}");
    only(&d, &["data.csv"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn extract_refuses_obj_output() {
    refused("obj", &["-o", "DIR/s.obj"], "not .obj");
}

#[test]
fn extract_refuses_stl_mesh() {
    refused("stl", &["-o", "DIR/s.ply", "--mesh", "DIR/m.stl"], "--mesh");
}

#[test]
fn extract_refuses_vtk_and_vtu_output() {
    refused("vtk", &["-o", "DIR/s.vtk"], "ParaView reads the .vtp");
    refused("vtu", &["-o", "DIR/s.vtu"], "not .vtu");
}

#[test]
fn extract_refuses_unknown_2d_output() {
    let d = dir("2d-ext");
    let p = d.join("f.csv");
    let mut t = String::from("x,y,value\n");
    for i in 0..400 {
        let (x, y) = ((i % 20) as f64 / 19.0, (i / 20) as f64 / 19.0);
        t.push_str(&format!("{x},{y},{}\n", x * x + y));
    }
    std::fs::write(&p, t).unwrap();
    let o = d.join("lines.ply");
    let (code, _, err) = cli(&["extract", s(&p), "--iso", "0.5", "-o", s(&o)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("2D data give isolines as .csv"), "{err}");
    only(&d, &["f.csv"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn render_refuses_jpg() {
    let d = dir("jpg");
    let data = csv(&d, 2000);
    let surf = d.join("s.ply");
    assert_eq!(
        cli(&[
            "extract",
            s(&data),
            "--value",
            "rho",
            "--iso",
            "0.5",
            "-o",
            s(&surf)
        ])
        .0,
        0
    );
    let (code, _, err) = cli(&["render", s(&surf), "-o", s(&d.join("x.jpg"))]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("render writes PNG pictures, not .jpg"),
        "{err}"
    );
    only(&d, &["data.csv", "s.ply"]);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn value_works_for_csv_and_conflicts_with_columns() {
    let d = dir("value");
    let data = csv(&d, 500);
    let (code, out, err) = cli(&["-v", "info", s(&data), "--value", "other"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("values: `other`"), "{err}");
    assert!(out.contains("points"), "{out}");
    let (code, _, err) = cli(&[
        "info",
        s(&data),
        "--columns",
        "x,y,z,rho",
        "--value",
        "other",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("different value columns"), "{err}");
    // without either, the default column `value` is missing: the message says how to choose
    let (code, _, err) = cli(&["info", s(&data)]);
    assert_eq!(code, 1);
    assert!(err.contains("no column `value`"), "{err}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn verbosity_has_two_levels() {
    let d = dir("verbose");
    let data = csv(&d, 2000);
    let o = d.join("s.ply");
    let run = |v: &[&str]| {
        let mut a = v.to_vec();
        a.extend([
            "extract",
            s(&data),
            "--value",
            "rho",
            "--iso",
            "0.5",
            "-o",
            s(&o),
        ]);
        let (code, _, err) = cli(&a);
        assert_eq!(code, 0, "{err}");
        err
    };
    let (quiet, one, two) = (run(&[]), run(&["-v"]), run(&["-vv"]));
    assert!(!quiet.contains("binning level"), "{quiet}");
    assert!(
        one.contains("binning level") && !one.contains("parameters:"),
        "{one}"
    );
    assert!(
        two.contains("parameters: Params") && two.contains("dropped samples by reason"),
        "{two}"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn help_groups_options_and_lists_enumerated_values() {
    let (code, out, _) = cli(&["extract", "--help"]);
    assert_eq!(code, 0);
    for h in ["Input:", "Output:", "Method:", "Performance:"] {
        assert!(out.contains(h), "{h}: {out}");
    }
    for v in [
        "- vtp: VTK XML PolyData",
        "- npy:",
        "- average:",
        "- covered:",
        "- portable:",
    ] {
        assert!(out.contains(v), "{v}: {out}");
    }
    let (code, _, err) = cli(&[
        "extract", "a.csv", "--iso", "1", "-o", "a.ply", "--kernel", "fast",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("auto") && err.contains("portable"), "{err}");
    let (code, _, err) = cli(&["demo", "--data", "teapot"]);
    assert_eq!(code, 2);
    assert!(err.contains("buckyball"), "{err}");
    let (code, _, err) = cli(&["render", "s.ply", "-o", "s.png", "--color", "red"]);
    assert_eq!(code, 2);
    assert!(err.contains("normal, value, uniform"), "{err}");
}
