//! 2D input through the command line: `x,y,value` CSV and three-column XYZ give isolines
//! (CSV), SVG and PNG contour maps; `demo --data franke`; `info` on 2D data; errors.

use isoscatter::ScalarField;
use std::path::{Path, PathBuf};

use isoscatter::core::plane::{analytic::Franke, datasets};
use isoscatter_cli::run_with;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isoscatter-cli2-{}-{name}", std::process::id()));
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

/// Franke's function on `n` points scaled to [0, 10] × [0, 5] (aspect kept by the method).
fn franke_file(d: &Path, n: usize, xyz: bool) -> PathBuf {
    let pts = datasets::uniform_square(n, 9);
    let mut s = String::from(if xyz {
        "# x y height\n"
    } else {
        "x,y,height\n"
    });
    for p in &pts {
        let v = Franke.value(p);
        if xyz {
            s.push_str(&format!("{} {} {v}\n", 10.0 * p.x, 5.0 * p.y));
        } else {
            s.push_str(&format!("{},{},{v}\n", 10.0 * p.x, 5.0 * p.y));
        }
    }
    let path = d.join(if xyz { "franke.xyz" } else { "franke.csv" });
    std::fs::write(&path, s).unwrap();
    path
}

/// Parses the isolines CSV: (line, closed, value, x, y, nx, ny) rows.
fn read_lines(path: &Path) -> Vec<(usize, bool, f64, f64, f64, f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut it = text.lines();
    assert_eq!(it.next(), Some("line,closed,value,x,y,nx,ny"));
    it.map(|l| {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), 7, "{l}");
        (
            f[0].parse().unwrap(),
            f[1].parse().unwrap(),
            f[2].parse().unwrap(),
            f[3].parse().unwrap(),
            f[4].parse().unwrap(),
            f[5].parse().unwrap(),
            f[6].parse().unwrap(),
        )
    })
    .collect()
}

#[test]
fn csv_input_gives_isolines_and_both_pictures() {
    let d = dir("csv");
    let input = franke_file(&d, 6000, false);
    let out = d.join("lines.csv");
    let (svg, png) = (d.join("map.svg"), d.join("map.png"));
    let (code, stdout, stderr) = cli(&[
        "extract",
        input.to_str().unwrap(),
        "--iso",
        "0.3",
        "--iso",
        "0.8",
        "-o",
        out.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
        "--report",
        d.join("r.json").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("isovalue 0.3:"), "{stdout}");
    let rows = read_lines(&out);
    assert!(rows.len() > 100);
    for &(_, _, v, x, y, nx, ny) in &rows {
        assert!(v == 0.3 || v == 0.8);
        // Within the covered box: the data box grown by the binning layer (half a cell).
        assert!(
            (-0.1..=10.1).contains(&x) && (-0.1..=5.1).contains(&y),
            "{x} {y}"
        );
        assert!(((nx * nx + ny * ny).sqrt() - 1.0).abs() < 1e-9);
        // On the exact isoline to within the interpolant's error (unit: the long side 10).
        let u = isoscatter::core::plane::Point2::new(x / 10.0, y / 5.0);
        let (f, g) = Franke.value_and_gradient(&u);
        let gw = (g.x / 10.0).hypot(g.y / 5.0);
        assert!(
            (f - v).abs() / gw < 0.05,
            "off the isoline by {}",
            (f - v).abs() / gw
        );
    }
    // Rows of a polyline are consecutive.
    let mut lines: Vec<usize> = rows.iter().map(|r| r.0).collect();
    lines.dedup();
    let n = lines.len();
    lines.sort_unstable();
    lines.dedup();
    assert_eq!(lines.len(), n);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
    assert!(s.contains("<polyline") || s.contains("<polygon"));
    let p = std::fs::read(&png).unwrap();
    assert_eq!(&p[1..4], b"PNG");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("r.json")).unwrap()).unwrap();
    assert_eq!(r["data_points"], 6000);
    assert_eq!(
        r["contour"]["projected"].as_u64().unwrap() as usize,
        rows.len()
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn xyz_with_three_columns_and_an_svg_output() {
    let d = dir("xyz");
    let input = franke_file(&d, 3000, true);
    let svg = d.join("map.svg");
    let (code, _, stderr) = cli(&[
        "-q",
        "extract",
        input.to_str().unwrap(),
        "--iso",
        "0.5",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(svg.exists());
    assert!(!read_lines(&d.join("map.csv")).is_empty());
    // info knows it is 2D
    let (code, stdout, _) = cli(&["info", input.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["dimension"], 2);
    assert_eq!(v["points"], 3000);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn errors_name_the_place() {
    let d = dir("err");
    let bad = d.join("bad.csv");
    std::fs::write(&bad, "x,y,value\n0,0,1\n1,nan,2\n").unwrap();
    let (code, _, stderr) = cli(&[
        "extract",
        bad.to_str().unwrap(),
        "--iso",
        "1",
        "-o",
        "o.csv",
    ]);
    assert_eq!(code, 1);
    assert!(stderr.contains("line 3"), "{stderr}");
    let input = franke_file(&d, 500, false);
    let (code, _, stderr) = cli(&[
        "extract",
        input.to_str().unwrap(),
        "--iso",
        "0.5",
        "-o",
        d.join("o.csv").to_str().unwrap(),
        "--plot",
        "map.pdf",
    ]);
    assert_eq!(code, 2, "{stderr}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn demo_franke_writes_the_data_isolines_and_pictures() {
    let d = dir("demo");
    let (code, stdout, stderr) = cli(&["demo", "--data", "franke", "-o", d.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    for f in [
        "franke-data.csv",
        "franke.csv",
        "franke.svg",
        "franke.png",
        "report.json",
    ] {
        assert!(d.join(f).exists(), "{f}: {stdout}");
    }
    let rows = read_lines(&d.join("franke.csv"));
    assert!(rows.iter().any(|r| r.1), "a closed isoline expected");
    // The written data reproduces the isolines through extract.
    let again = d.join("again.csv");
    let mut args: Vec<String> = vec![
        "-q".into(),
        "extract".into(),
        d.join("franke-data.csv").to_str().unwrap().into(),
    ];
    // the demo's isovalues, from its report
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap();
    let isovalues = report["isovalues"].as_array().unwrap();
    assert_eq!(isovalues.len(), 6);
    for v in isovalues {
        args.push("--iso".into());
        args.push(v.as_f64().unwrap().to_string());
    }
    args.push("-o".into());
    args.push(again.to_str().unwrap().into());
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, stderr) = cli(&refs);
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(read_lines(&again).len(), rows.len());
    std::fs::remove_dir_all(&d).ok();
}
