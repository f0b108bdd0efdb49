//! The command line run in process with `run_with` (messages captured), and through the real
//! binary for the demo and an error path.

use std::path::PathBuf;
use std::process::Command;

use isoscatter::core::datasets;
use isoscatter::io::{PlyPointWriter, Vertex};
use isoscatter_cli::run_with;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isoscatter-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the command line; returns (exit code, stdout, stderr).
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

/// `extract CSV --columns x,y,z,rho --iso 0.5 -o OUT` and `extra`: the exit code and stderr.
fn extract_iso_half(csv: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec![
        "extract",
        csv.to_str().unwrap(),
        "--columns",
        "x,y,z,rho",
        "--iso",
        "0.5",
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = cli(&args);
    (code, err)
}

fn bucky_csv(d: &std::path::Path, n: usize) -> PathBuf {
    let data = datasets::Buckyball::new().sample(n, 3);
    let mut s = String::from("x,y,z,rho\n");
    for (p, v) in data.positions().iter().zip(data.values()) {
        s.push_str(&format!("{},{},{},{}\n", p.x, p.y, p.z, v));
    }
    let path = d.join("bucky.csv");
    std::fs::write(&path, s).unwrap();
    path
}

#[test]
fn info_describes_the_data() {
    let d = dir("info");
    let csv = bucky_csv(&d, 3000);
    let (code, out, err) = cli(&["info", csv.to_str().unwrap(), "--columns", "x,y,z,rho"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("points               3000 (3000 given)"),
        "{out}"
    );
    assert!(out.contains("binning level"), "{out}");
    let (code, out, _) = cli(&[
        "info",
        csv.to_str().unwrap(),
        "--columns",
        "x,y,z,rho",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["points"], 3000);
    assert!(v["value_range"][1].as_f64().unwrap() > datasets::buckyball::ISOVALUE);
}

#[test]
fn usage_errors_exit_2_and_failures_exit_1() {
    let d = dir("errors");
    let (code, _, err) = cli(&["extract", "x.csv", "-o", "y.ply"]);
    assert_eq!(code, 2, "missing --iso");
    assert!(err.contains("--iso"), "{err}");
    assert_eq!(cli(&["frobnicate"]).0, 2);
    assert_eq!(cli(&["--help"]).0, 0);
    let bad = d.join("bad.csv");
    std::fs::write(&bad, "x,y,z,value\n0,0,0,1\n1,0,0,1\n0,1,0,oops\n").unwrap();
    let (code, _, err) = cli(&["info", bad.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        err.contains("bad.csv: line 4, field 4: column `value`: `oops` is not a number"),
        "{err}"
    );
    let flat = d.join("flat.xyz");
    std::fs::write(&flat, "0 0 0 1\n1 0 0 2\n0 1 0 3\n1 1 0 4\n").unwrap();
    let (code, _, err) = cli(&["info", flat.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("coplanar"), "{err}");
    let few = d.join("few.xyz");
    std::fs::write(&few, "0 0 0 1\n1 0 0 2\n0 1 0 3\n").unwrap();
    let (code, _, err) = cli(&["info", few.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("at least 4"), "{err}");
    let (code, _, err) = cli(&["info", "/nonexistent/data.csv"]);
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent/data.csv"), "{err}");
    let (code, _, err) = cli(&["info", few.to_str().unwrap(), "--format", "xls"]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn render_command_writes_a_png() {
    let d = dir("render");
    let ply = d.join("s.ply");
    let mut w = PlyPointWriter::create(&ply, &[]).unwrap();
    for i in 0..4000 {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / 4000.0;
        let s = (1.0 - z * z).sqrt();
        let t = 2.39996 * i as f64;
        let n = [s * t.cos(), s * t.sin(), z];
        w.push(&Vertex {
            position: n,
            normal: n,
            radius: 0.04,
            value: 0.0,
        })
        .unwrap();
    }
    w.finish().unwrap();
    let png = d.join("s.png");
    let (code, out, err) = cli(&[
        "render",
        ply.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--size",
        "120x90",
        "--view",
        "-z",
        "--color",
        "uniform",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("4000 points"), "{out}");
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let r = dec.read_info().unwrap();
    assert_eq!((r.info().width, r.info().height), (120, 90));
    assert_eq!(
        cli(&[
            "render",
            ply.to_str().unwrap(),
            "-o",
            "x.png",
            "--size",
            "12"
        ])
        .0,
        2
    );
    assert_eq!(
        cli(&[
            "render",
            ply.to_str().unwrap(),
            "-o",
            "x.png",
            "--color",
            "red"
        ])
        .0,
        2
    );
}

#[test]
fn binary_reports_errors_with_exit_code_1() {
    let d = dir("bin");
    let bad = d.join("bad.ply");
    std::fs::write(
        &bad,
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
         property float z\nproperty float value\nend_header\n1 2 3 4\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_isoscatter"))
        .args(["info", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.ply") && err.contains("line"), "{err}");
    assert!(out.stdout.is_empty());
    let out = Command::new(env!("CARGO_BIN_EXE_isoscatter"))
        .args(["render"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn extract_several_isovalues_with_mesh_and_report() {
    let d = dir("extract");
    let csv = bucky_csv(&d, 4000);
    let out = d.join("surf.ply");
    let mesh = d.join("mesh.ply");
    let report = d.join("report.json");
    let (code, stdout, err) = cli(&[
        "extract",
        csv.to_str().unwrap(),
        "--columns",
        "x,y,z,rho",
        "--iso",
        "0.4",
        "--iso",
        "0.6",
        "-o",
        out.to_str().unwrap(),
        "--mesh",
        mesh.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["data_points"], 4000);
    assert_eq!(r["outputs"].as_array().unwrap().len(), 2);
    for (k, iso) in ["0.4", "0.6"].iter().enumerate() {
        let p = d.join(format!("surf-iso{iso}.ply"));
        let m = d.join(format!("mesh-iso{iso}.ply"));
        let s = isoscatter::io::SurfaceCloud::read_ply(&p, "value").unwrap();
        assert!(s.len() > 100, "{iso}: {} points", s.len());
        let npts = s.len();
        assert_eq!(r["outputs"][k]["points"], s.len() as u64);
        let want: f64 = iso.parse().unwrap();
        assert!(s
            .values
            .as_ref()
            .unwrap()
            .iter()
            .all(|&v| v == want as f32 as f64));
        // every point near its isosurface of the true field (the interpolant is close)
        let f = datasets::Buckyball::new();
        let vals: Vec<f64> = s
            .positions
            .iter()
            .map(|q| isoscatter::ScalarField::value(&f, &isoscatter::Point3::from(*q)))
            .collect();
        let mean = vals.iter().sum::<f64>() / vals.len() as f64;
        assert!((mean - want).abs() < 0.1, "{iso}: mean true value {mean}");
        let c = isoscatter::io::read_ply_columns(&m, &["x"]).unwrap();
        let tris = r["outputs"][k]["triangles"].as_u64().unwrap();
        assert!(tris > 0);
        // An indexed mesh: its vertices are the points, each once (a closed surface has
        // about twice as many triangles as vertices).
        assert_eq!(c.count, npts, "the mesh's vertices are the points");
        assert!(
            tris as usize > c.count && (tris as usize) < 3 * c.count,
            "{tris} triangles"
        );
        assert!(stdout.contains(&format!("surf-iso{iso}.ply")), "{stdout}");
    }
}

#[test]
fn kernel_flag_reaches_the_interpolant_and_the_report() {
    let d = dir("kernel");
    let csv = bucky_csv(&d, 3000);
    let run = |k: &str| {
        let out = d.join(format!("{k}.ply"));
        let report = d.join(format!("{k}.json"));
        let (code, err) = extract_iso_half(
            &csv,
            &out,
            &["--report", report.to_str().unwrap(), "--kernel", k],
        );
        assert_eq!(code, 0, "{err}");
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        let s = isoscatter::io::SurfaceCloud::read_ply(&out, "value").unwrap();
        (r["kernel"].as_str().unwrap().to_string(), s.len())
    };
    let (portable, n_portable) = run("portable");
    assert_eq!(portable, "Portable");
    let (auto, n_auto) = run("auto");
    assert!(
        ["Portable", "Avx2", "Avx512"].contains(&auto.as_str()),
        "{auto}"
    );
    // The kernels differ by rounding only: the same surface up to a handful of samples.
    let diff = n_portable.abs_diff(n_auto);
    assert!(diff * 100 <= n_portable, "{n_portable} vs {n_auto} points");
    let (code, _, err) = cli(&["extract", csv.to_str().unwrap(), "--kernel", "sse9"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("[possible values: auto, portable, avx2, avx512]"),
        "{err}"
    );
}

/// Data far from the origin (a georeferenced survey, say): the outputs switch to `double` by
/// themselves, and keep the surface where `float` would shift it by its rounding.
#[test]
fn outputs_far_from_the_origin_are_written_in_double() {
    let d = dir("precision");
    let data = datasets::Buckyball::new().sample(3000, 3);
    let offset = 6.4e6;
    let mut s = String::from("x,y,z,rho\n");
    for (p, v) in data.positions().iter().zip(data.values()) {
        s.push_str(&format!("{},{},{},{}\n", p.x + offset, p.y, p.z, v));
    }
    let csv = d.join("far.csv");
    std::fs::write(&csv, s).unwrap();
    let run = |precision: &str| {
        let out = d.join(format!("far-{precision}.ply"));
        let (code, err) = extract_iso_half(&csv, &out, &["--precision", precision]);
        assert_eq!(code, 0, "{err}");
        let bytes = std::fs::read(&out).unwrap();
        let header = String::from_utf8_lossy(&bytes[..400]).into_owned();
        let cloud = isoscatter::io::SurfaceCloud::read_ply(&out, "value").unwrap();
        (header, cloud)
    };
    let (header, auto) = run("auto");
    assert!(header.contains("property double x"), "{header}");
    assert!(header.contains("comment precision double"), "{header}");
    let (header, float) = run("float");
    assert!(header.contains("property float x"), "{header}");
    assert_eq!(auto.len(), float.len());
    // the same points; float rounds x (about 6.4e6) to multiples of 0.5
    let shift = auto
        .positions
        .iter()
        .zip(&float.positions)
        .map(|(a, b)| (a[0] - b[0]).abs())
        .fold(0.0, f64::max);
    assert!(shift > 0.01 && shift <= 0.25, "float moved x by {shift}");
    let (code, _, err) = cli(&["extract", csv.to_str().unwrap(), "--precision", "half"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("possible values") && err.contains("half"),
        "{err}"
    );
}

#[test]
fn extract_is_deterministic_across_thread_counts() {
    let d = dir("determinism");
    let csv = bucky_csv(&d, 3000);
    let run = |t: &str| {
        let out = d.join(format!("t{t}.ply"));
        let (code, _, err) = cli(&[
            "-q",
            "extract",
            csv.to_str().unwrap(),
            "--columns",
            "x,y,z,rho",
            "--iso",
            "0.5",
            "-o",
            out.to_str().unwrap(),
            "--threads",
            t,
        ]);
        assert_eq!(code, 0, "{err}");
        std::fs::read(out).unwrap()
    };
    assert_eq!(run("1"), run("2"), "byte-identical output");
}

#[test]
fn isovalue_outside_the_range_warns_and_writes_an_empty_surface() {
    let d = dir("outside");
    let csv = bucky_csv(&d, 2000);
    let out = d.join("none.ply");
    let (code, stdout, err) = cli(&[
        "extract",
        csv.to_str().unwrap(),
        "--columns",
        "x,y,z,rho",
        "--iso",
        "7",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning") && err.contains("outside"), "{err}");
    assert!(stdout.contains("0 points"), "{stdout}");
    let c = isoscatter::io::read_ply_columns(&out, &["x"]).unwrap();
    assert_eq!(c.count, 0);
}

#[test]
fn demo_through_the_binary() {
    let d = dir("demo");
    let out = Command::new(env!("CARGO_BIN_EXE_isoscatter"))
        .args(["demo", "-o", d.to_str().unwrap(), "--threads", "2"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("octree") && stdout.contains("buckyball"),
        "{stdout}"
    );
    for f in ["bucky.ply", "bucky.png", "report.json"] {
        assert!(d.join(f).exists(), "{f}");
    }
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
    assert_eq!(r["data_points"], 20_000);
    let pts = r["outputs"][0]["points"].as_u64().unwrap();
    assert!(pts > 1000, "{pts}");
    let s = isoscatter::io::SurfaceCloud::read_ply(&d.join("bucky.ply"), "value").unwrap();
    assert_eq!(s.len() as u64, pts);
}
