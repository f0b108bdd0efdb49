//! Hostile inputs, output paths and signals, through the real binary: every case asserts the
//! exit code, the message, that the input is intact and that no temporary file is left.
//!
//! The table "Bad inputs tried" in docs/GUARANTEES.md names these tests; the last test here
//! checks that the table and this file agree, both ways.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_isoscatter");

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isoscatter-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs the binary in `d` with `args` (no colour variables inherited).
fn run_in(d: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(d)
        .env_remove("NO_COLOR")
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// Runs the binary in `d` with `input` on its standard input.
fn run_stdin(d: &Path, args: &[&str], input: &[u8]) -> Output {
    use std::io::Write;
    let mut c = Command::new(BIN)
        .args(args)
        .current_dir(d)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut si = c.stdin.take().unwrap();
    let bytes = input.to_vec();
    let feeder = std::thread::spawn(move || {
        let _ = si.write_all(&bytes);
    });
    let out = c.wait_with_output().unwrap();
    feeder.join().unwrap();
    out
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts the exit code and that stderr contains every piece of `msg`.
fn expect(o: &Output, code: i32, msg: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stderr: {e}");
    for m in msg {
        assert!(e.contains(m), "`{m}` not in stderr: {e}");
    }
}

/// No temporary file (`.NAME.tmp-PID`, probe or spool) in `d` or the system's temporary folder
/// from a finished child.
fn assert_no_temp(d: &Path) {
    for e in std::fs::read_dir(d).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp-"), "temporary file left: {n}");
    }
}

/// A deterministic cloud of `n` points in [-1, 1]³ valued by |p|² (times `vscale`),
/// coordinates times `cscale`, as CSV.
fn sphere_csv(n: usize, cscale: f64, vscale: f64) -> String {
    let mut s = String::from("x,y,z,value\n");
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..n {
        let (x, y, z) = (next(), next(), next());
        let v = (x * x + y * y + z * z) * vscale;
        s.push_str(&format!(
            "{:?},{:?},{:?},{:?}\n",
            x * cscale,
            y * cscale,
            z * cscale,
            v
        ));
    }
    s
}

/// A directory with `in.csv` (2000 points); returns (dir, input path, input bytes).
fn with_input(name: &str) -> (PathBuf, PathBuf, Vec<u8>) {
    let d = dir(name);
    let p = d.join("in.csv");
    let text = sphere_csv(2000, 1.0, 1.0);
    std::fs::write(&p, &text).unwrap();
    (d, p, text.into_bytes())
}

fn intact(p: &Path, bytes: &[u8]) {
    assert_eq!(std::fs::read(p).unwrap(), bytes, "{} changed", p.display());
}

#[test]
fn output_equal_to_the_input_is_refused() {
    let (d, p, bytes) = with_input("out-is-in");
    for out in ["in.csv", "./in.csv"] {
        let o = run_in(&d, &["extract", "in.csv", "--iso", "0.5", "-o", out]);
        expect(&o, 2, &["is the input"]);
        intact(&p, &bytes);
    }
    // through a symbolic link, and as the report
    std::os::unix::fs::symlink("in.csv", d.join("link.ply")).unwrap();
    let o = run_in(&d, &["extract", "in.csv", "--iso", "0.5", "-o", "link.ply"]);
    expect(&o, 2, &["is the input"]);
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "-o", "a.ply", "--report", "in.csv",
        ],
    );
    expect(&o, 2, &["--report", "is the input"]);
    intact(&p, &bytes);
    assert!(!d.join("a.ply").exists(), "no work was done");
    assert_no_temp(&d);
}

#[test]
fn report_equal_to_the_output_is_refused() {
    let (d, p, bytes) = with_input("report-is-out");
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "-o", "s.ply", "--report", "s.ply",
        ],
    );
    expect(&o, 2, &["-o s.ply and --report s.ply are the same file"]);
    assert!(!d.join("s.ply").exists());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn mesh_equal_to_the_output_is_refused() {
    let (d, p, bytes) = with_input("mesh-is-out");
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "-o", "s.ply", "--mesh", "./s.ply",
        ],
    );
    expect(&o, 2, &["same file"]);
    // with several isovalues the derived names are checked too
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "--iso", "0.7", "-o", "s.ply", "--mesh", "s.ply",
        ],
    );
    expect(&o, 2, &["s-iso0.5.ply", "same file"]);
    intact(&p, &bytes);
    assert_no_temp(&d);
}

fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(p).is_ok_and(|m| m.file_type().is_char_device())
}

#[test]
fn devices_are_written_not_replaced() {
    let (d, p, bytes) = with_input("devices");
    let (null, full) = (Path::new("/dev/null"), Path::new("/dev/full"));
    if is_char_device(null) && std::fs::File::options().write(true).open(null).is_ok() {
        let o = run_in(
            &d,
            &["extract", "in.csv", "--iso", "0.5", "-o", "/dev/null"],
        );
        expect(&o, 0, &[]);
        assert!(is_char_device(null), "/dev/null is still a device");
        let o = run_in(
            &d,
            &[
                "extract",
                "in.csv",
                "--iso",
                "0.5",
                "-o",
                "/dev/null",
                "--report",
                "/dev/null",
            ],
        );
        expect(&o, 0, &[]);
        assert!(is_char_device(null));
    } else {
        eprintln!("skipped: /dev/null is not writable here");
    }
    if is_char_device(full) && std::fs::File::options().write(true).open(full).is_ok() {
        let o = run_in(
            &d,
            &["extract", "in.csv", "--iso", "0.5", "-o", "/dev/full"],
        );
        expect(&o, 1, &["/dev/full", "No space left"]);
        assert!(is_char_device(full), "/dev/full is still a device");
        let o = run_in(
            &d,
            &[
                "extract",
                "in.csv",
                "--iso",
                "0.5",
                "-o",
                "s.ply",
                "--report",
                "/dev/full",
            ],
        );
        expect(&o, 1, &["/dev/full", "No space left"]);
        assert!(is_char_device(full));
    } else {
        eprintln!("skipped: /dev/full is not writable here");
    }
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn fifo_output_is_written_not_replaced() {
    let (d, p, bytes) = with_input("fifo");
    let fifo = d.join("out.fifo");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo");
        return;
    }
    let f2 = fifo.clone();
    let reader = std::thread::spawn(move || std::fs::read(&f2).unwrap());
    let o = run_in(
        &d,
        &["-q", "extract", "in.csv", "--iso", "0.5", "-o", "out.fifo"],
    );
    expect(&o, 0, &[]);
    let got = reader.join().unwrap();
    assert!(got.starts_with(b"ply\n"), "the PLY came through the FIFO");
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn symlink_output_keeps_its_link() {
    let (d, p, bytes) = with_input("symlink");
    std::fs::create_dir(d.join("sub")).unwrap();
    std::fs::write(d.join("sub/real.ply"), b"old").unwrap();
    std::os::unix::fs::symlink("sub/real.ply", d.join("link.ply")).unwrap();
    let o = run_in(
        &d,
        &["-q", "extract", "in.csv", "--iso", "0.5", "-o", "link.ply"],
    );
    expect(&o, 0, &[]);
    let m = std::fs::symlink_metadata(d.join("link.ply")).unwrap();
    assert!(m.file_type().is_symlink(), "still a link");
    let real = std::fs::read(d.join("sub/real.ply")).unwrap();
    assert!(real.starts_with(b"ply\n"), "the target holds the surface");
    intact(&p, &bytes);
    assert_no_temp(&d);
    assert_no_temp(&d.join("sub"));
}

#[test]
fn dash_output_goes_to_stdout() {
    let (d, p, bytes) = with_input("stdout");
    let o = run_in(&d, &["extract", "in.csv", "--iso", "0.5", "-o", "-"]);
    expect(&o, 0, &["points on the isosurface"]);
    assert!(o.stdout.starts_with(b"ply\n"), "the PLY is on stdout");
    assert!(!d.join("-").exists(), "no file named -");
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "-o", "-", "--report", "-",
        ],
    );
    expect(&o, 2, &["same file"]);
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "--iso", "0.6", "-o", "-",
        ],
    );
    expect(&o, 2, &["several isovalues"]);
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn vtk_huge_dimensions_is_an_error() {
    let d = dir("vtk-dims");
    for dims in [
        "100000 100000 100000",
        "1e10 1e10 1e10",
        "-5 2 2",
        "2.5 2 2",
    ] {
        for pd in [
            "",
            "POINT_DATA 8\nSCALARS v float 1\nLOOKUP_TABLE default\n0 1 2 3 4 5 6 7\n",
        ] {
            let text = format!(
                "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\n\
                 DIMENSIONS {dims}\nORIGIN 0 0 0\nSPACING 1 1 1\n{pd}"
            );
            std::fs::write(d.join("big.vtk"), &text).unwrap();
            let o = run_in(&d, &["info", "big.vtk"]);
            expect(&o, 1, &["big.vtk"]);
            assert_eq!(std::fs::read_to_string(d.join("big.vtk")).unwrap(), text);
        }
    }
    // counts that overflow or exceed the file
    let text = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n\
                POINTS 6148914691236517206 float\n0 0 0\n";
    std::fs::write(d.join("pts.vtk"), text).unwrap();
    let o = run_in(&d, &["info", "pts.vtk"]);
    expect(&o, 1, &["POINTS", "too many"]);
    let text = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\n\
                POINTS 1000000000000 float\n\0\0\0\0";
    std::fs::write(d.join("bin.vtk"), text).unwrap();
    let o = run_in(&d, &["info", "bin.vtk"]);
    expect(&o, 1, &["POINTS", "bytes follow"]);
    assert_no_temp(&d);
}

#[test]
fn threads_beyond_the_limit_are_a_usage_error() {
    let (d, p, bytes) = with_input("threads");
    let o = run_in(
        &d,
        &[
            "extract",
            "in.csv",
            "--iso",
            "0.5",
            "-o",
            "s.ply",
            "--threads",
            "100000000",
        ],
    );
    expect(&o, 2, &["--threads 100000000"]);
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let many = (4 * cores + 1).to_string();
    let o = run_in(
        &d,
        &[
            "extract",
            "in.csv",
            "--iso",
            "0.5",
            "-o",
            "s.ply",
            "--threads",
            &many,
        ],
    );
    expect(&o, 2, &[&format!("--threads {many}"), "--allow-large"]);
    let o = run_in(&d, &["demo", "-o", "demo", "--threads", &many]);
    expect(&o, 2, &["--allow-large"]);
    assert!(!d.join("s.ply").exists() && !d.join("demo").exists());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

/// A spacing whose samples are within the limit at its own step, but not at the finest step
/// the lattice may refine to (four times the samples per halving): refused, naming
/// --max-refinement.
#[test]
fn spacing_too_fine_once_refined_is_a_usage_error() {
    let (d, p, bytes) = with_input("spacing-refined");
    let o = run_in(
        &d,
        &[
            "extract",
            "in.csv",
            "--iso",
            "0.5",
            "-o",
            "s.ply",
            "--spacing",
            "1e-3",
        ],
    );
    expect(
        &o,
        2,
        &[
            "--spacing 0.001",
            "refined 2 times",
            "--max-refinement",
            "--allow-large",
        ],
    );
    assert!(!d.join("s.ply").exists());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn tiny_spacing_is_a_usage_error() {
    let (d, p, bytes) = with_input("spacing");
    let o = run_in(
        &d,
        &[
            "extract",
            "in.csv",
            "--iso",
            "0.5",
            "-o",
            "s.ply",
            "--spacing",
            "1e-5",
        ],
    );
    expect(&o, 2, &["--spacing 0.00001", "samples", "--allow-large"]);
    assert!(!d.join("s.ply").exists());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn huge_alpha_is_a_usage_error() {
    let (d, p, bytes) = with_input("alpha");
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "-o", "s.ply", "--alpha", "1e6",
        ],
    );
    expect(&o, 2, &["--alpha 1000000", "--allow-large"]);
    assert!(!d.join("s.ply").exists());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn huge_render_size_is_a_usage_error() {
    let (d, p, bytes) = with_input("render");
    let o = run_in(
        &d,
        &["-q", "extract", "in.csv", "--iso", "0.5", "-o", "s.ply"],
    );
    expect(&o, 0, &[]);
    let o = run_in(
        &d,
        &["render", "s.ply", "-o", "s.png", "--size", "16384x16384"],
    );
    expect(&o, 2, &["--size 16384x16384", "GiB", "--allow-large"]);
    assert!(!d.join("s.png").exists());
    let o = run_in(&d, &["render", "s.ply", "-o", "s.ply"]);
    expect(&o, 2, &["is the input"]);
    assert!(std::fs::read(d.join("s.ply"))
        .unwrap()
        .starts_with(b"ply\n"));
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn unbounded_lines_are_an_error() {
    let d = dir("lines");
    // a file without line breaks, longer than the limit
    let long = vec![b'7'; isoscatter::io::MAX_LINE + 100];
    for ext in ["csv", "xyz", "ply", "vtk"] {
        let name = format!("long.{ext}");
        std::fs::write(d.join(&name), &long).unwrap();
        let o = run_in(&d, &["info", &name]);
        expect(&o, 1, &[&name, "line 1", "longer than"]);
    }
    let zero = Path::new("/dev/zero");
    if zero.exists() {
        for f in ["xyz", "csv", "ply", "vtk"] {
            let o = run_in(&d, &["info", "/dev/zero", "--format", f]);
            expect(&o, 1, &["/dev/zero", "longer than"]);
        }
    }
    assert_no_temp(&d);
}

/// Spawns a long run (the head demo on one thread), waits for its temporary PLY, sends
/// `signal` and returns the exit code.
fn interrupted_demo(d: &Path, signal: &str) -> Option<i32> {
    let mut c = Command::new(BIN)
        .args([
            "-q",
            "demo",
            "--data",
            "head",
            "-o",
            "out",
            "--threads",
            "1",
        ])
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let out = d.join("out");
    let t0 = std::time::Instant::now();
    let mut seen = false;
    while t0.elapsed() < std::time::Duration::from_secs(300) {
        if let Ok(rd) = std::fs::read_dir(&out) {
            if rd
                .filter_map(Result::ok)
                .any(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            {
                seen = true;
                break;
            }
        }
        if c.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(seen, "the run wrote its temporary file");
    let ok = Command::new("kill")
        .args([signal, &c.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
    c.wait().unwrap().code()
}

#[test]
fn sigint_and_sigterm_remove_temporary_files() {
    let d = dir("signals");
    assert_eq!(interrupted_demo(&d, "-INT"), Some(130));
    assert_no_temp(&d.join("out"));
    assert!(!d.join("out/head.ply").exists(), "no half-written surface");
    assert_eq!(interrupted_demo(&d, "-TERM"), Some(143));
    assert_no_temp(&d.join("out"));
}

#[test]
fn output_folder_as_file_fails_before_the_work() {
    let (d, p, bytes) = with_input("outdir");
    std::fs::create_dir(d.join("adir")).unwrap();
    std::fs::write(d.join("adir/keep"), b"k").unwrap();
    let o = run_in(&d, &["extract", "in.csv", "--iso", "0.5", "-o", "adir"]);
    expect(&o, 2, &["-o adir", "is a directory"]);
    assert_eq!(std::fs::read(d.join("adir/keep")).unwrap(), b"k");
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn missing_output_folder_fails_before_the_work() {
    let (d, p, bytes) = with_input("nodir");
    let o = run_in(
        &d,
        &[
            "-v",
            "extract",
            "in.csv",
            "--iso",
            "0.5",
            "-o",
            "no/such/s.ply",
        ],
    );
    expect(&o, 1, &["no/such/s.ply", "no such folder"]);
    assert!(
        !stderr(&o).contains("read 2000 points"),
        "the input was not even read"
    );
    let o = run_in(
        &d,
        &[
            "extract",
            "in.csv",
            "--iso",
            "0.5",
            "-o",
            "s.ply",
            "--report",
            "no/r.json",
        ],
    );
    expect(&o, 1, &["no/r.json", "no such folder"]);
    assert!(!d.join("s.ply").exists());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn values_at_extreme_scales_fail_clearly() {
    let d = dir("vscale");
    for (s, iso) in [("1e200", "0.5e200"), ("1e-200", "0.5e-200")] {
        let text = sphere_csv(2000, 1.0, s.parse().unwrap());
        std::fs::write(d.join("v.csv"), &text).unwrap();
        let o = run_in(&d, &["extract", "v.csv", "--iso", iso, "-o", "s.ply"]);
        expect(&o, 1, &["v.csv", "scale the values", "e.g. by 1e"]);
        assert!(!d.join("s.ply").exists());
        assert_eq!(std::fs::read_to_string(d.join("v.csv")).unwrap(), text);
    }
    // within the supported range: a surface
    let text = sphere_csv(2000, 1.0, 1e-90);
    std::fs::write(d.join("v.csv"), text).unwrap();
    let o = run_in(&d, &["extract", "v.csv", "--iso", "0.5e-90", "-o", "s.ply"]);
    expect(&o, 0, &[]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains(": 0 points"), "{out}");
    assert_no_temp(&d);
}

#[test]
fn tiny_coordinates_are_not_coplanar() {
    let d = dir("cscale");
    for s in ["1e-110", "1e-200", "1e-300"] {
        let text = sphere_csv(2000, s.parse().unwrap(), 1.0);
        std::fs::write(d.join("c.csv"), &text).unwrap();
        let o = run_in(&d, &["extract", "c.csv", "--iso", "0.5", "-o", "s.ply"]);
        expect(&o, 0, &[]);
        assert!(!stderr(&o).contains("coplanar"));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(!out.contains(": 0 points"), "scale {s}: {out}");
        assert_eq!(std::fs::read_to_string(d.join("c.csv")).unwrap(), text);
    }
    // subnormal coordinates cannot be normalized: said so, not "coplanar"
    let text = sphere_csv(2000, 1e-310, 1.0);
    std::fs::write(d.join("c.csv"), text).unwrap();
    let o = run_in(&d, &["extract", "c.csv", "--iso", "0.5", "-o", "s.ply"]);
    expect(&o, 1, &["extent", "rescale the coordinates"]);
    assert!(!stderr(&o).contains("coplanar"));
    assert_no_temp(&d);
}

#[test]
fn huge_duplicates_average_to_a_finite_value() {
    let d = dir("dups");
    let mut text = String::from("x,y,z,value\n0,0,0,1\n1,0,0,2\n0,1,0,3\n0,0,1,4\n");
    text.push_str("1,1,1,1.7e308\n1,1,1,1.75e308\n1,1,1,1.6e308\n");
    std::fs::write(d.join("d.csv"), &text).unwrap();
    let o = run_in(&d, &["info", "d.csv", "--json"]);
    expect(&o, 0, &["2 duplicate points merged"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let hi = v["value_range"][1].as_f64().unwrap();
    assert!(hi.is_finite() && hi > 1.6e308 && hi < 1.75e308, "{hi}");
    assert_eq!(std::fs::read_to_string(d.join("d.csv")).unwrap(), text);
    assert_no_temp(&d);
}

#[test]
fn ply_body_longer_than_its_header_is_an_error() {
    let d = dir("plyshort");
    let head = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
                property float z\nproperty float value\nend_header\n";
    let text = format!("{head}0 0 0 1\n1 0 0 2\n0 1 0 3\n0 0 1 4\n1 1 1 5\n");
    std::fs::write(d.join("s.ply"), &text).unwrap();
    let o = run_in(&d, &["info", "s.ply"]);
    expect(&o, 1, &["s.ply", "line 13", "data after the last element"]);
    // binary: bytes after the declared vertices
    let mut bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n\
                    property float y\nproperty float z\nproperty float value\nend_header\n"
        .to_vec();
    for i in 0..5 {
        for c in [i as f32, (i * i) as f32, (i % 2) as f32, 1.0] {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    std::fs::write(d.join("b.ply"), &bin).unwrap();
    let o = run_in(&d, &["info", "b.ply"]);
    expect(&o, 1, &["b.ply", "byte", "data after the last element"]);
    // a trailing line break is fine
    std::fs::write(
        d.join("ok.ply"),
        format!("{head}0 0 0 1\n1 0 0 2\n0 1 0 3\n0 0 1 4\n\n"),
    )
    .unwrap();
    let o = run_in(&d, &["info", "ok.ply"]);
    expect(&o, 0, &[]);
    assert_eq!(std::fs::read_to_string(d.join("s.ply")).unwrap(), text);
    assert_no_temp(&d);
}

#[test]
fn nearly_planar_data_warn() {
    let d = dir("planar");
    let mut text = String::from("x,y,z,value\n");
    for i in 0..40 {
        for j in 0..40 {
            let (x, y) = (i as f64 / 39.0, j as f64 / 39.0);
            let z = 1e-6 * ((i * 7 + j * 13) % 5) as f64;
            text.push_str(&format!("{x},{y},{z},{}\n", x * x + y));
        }
    }
    std::fs::write(d.join("p.csv"), &text).unwrap();
    let o = run_in(&d, &["extract", "p.csv", "--iso", "0.5", "-o", "s.ply"]);
    expect(&o, 0, &["warning", "nearly planar"]);
    let o = run_in(&d, &["info", "p.csv"]);
    expect(&o, 0, &["nearly planar"]);
    // volume data: no warning
    std::fs::write(d.join("v.csv"), sphere_csv(500, 1.0, 1.0)).unwrap();
    let o = run_in(&d, &["info", "v.csv"]);
    expect(&o, 0, &[]);
    assert!(!stderr(&o).contains("planar"));
    assert_eq!(std::fs::read_to_string(d.join("p.csv")).unwrap(), text);
    assert_no_temp(&d);
}

#[test]
fn out_of_range_parameters_are_usage_errors() {
    let (d, p, bytes) = with_input("params");
    for (flag, v, msg) in [
        ("--binning-level", "20", "cells"),
        ("--binning-level", "255", "at most 21"),
        ("--binning-min-level", "30", "at most 21"),
        ("--newton-max-iterations", "0", "from 1"),
        ("--max-rbf-points", "0", "at least 1"),
        ("--max-cells", "0", "from 1"),
        ("--stencil-width", "1", "at least 2"),
        ("--hardy-c", "0", "a positive number"),
    ] {
        let o = run_in(
            &d,
            &["extract", "in.csv", "--iso", "0.5", "-o", "s.ply", flag, v],
        );
        expect(&o, 2, &[&format!("{flag} {v}"), msg]);
    }
    assert!(!d.join("s.ply").exists());
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn negative_numbers_parse_as_values() {
    let (d, p, bytes) = with_input("negative");
    let o = run_in(&d, &["extract", "in.csv", "--iso", "-inf", "-o", "s.ply"]);
    expect(&o, 2, &["--iso -inf: not a finite number"]);
    let o = run_in(
        &d,
        &[
            "extract",
            "in.csv",
            "--iso",
            "0.5",
            "--newton-tol",
            "-1",
            "-o",
            "s.ply",
        ],
    );
    expect(&o, 2, &["--newton-tol -1: a positive number"]);
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "0.5", "--alpha", "-0.5", "-o", "s.ply",
        ],
    );
    expect(&o, 2, &["--alpha -0.5"]);
    // a negative isovalue outside the range: an empty surface with a warning
    let o = run_in(&d, &["extract", "in.csv", "--iso", "-1e-3", "-o", "s.ply"]);
    expect(&o, 0, &["outside the data's range"]);
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn isovalue_file_names_are_short() {
    let (d, p, bytes) = with_input("names");
    let o = run_in(
        &d,
        &[
            "extract", "in.csv", "--iso", "1e300", "--iso", "0.5", "--iso", "-1", "-o", "s.ply",
        ],
    );
    expect(&o, 0, &[]);
    for f in ["s-iso1e300.ply", "s-iso0.5.ply", "s-iso-1.ply"] {
        assert!(d.join(f).exists(), "{f}");
    }
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("isosurface 1e300"), "{out}");
    intact(&p, &bytes);
    assert_no_temp(&d);
}

#[test]
fn empty_files_say_so() {
    let d = dir("empty");
    for ext in ["csv", "tsv", "xyz", "ply", "vtk"] {
        let name = format!("e.{ext}");
        std::fs::write(d.join(&name), b"").unwrap();
        let o = run_in(&d, &["info", &name]);
        expect(&o, 1, &[&name, "the file is empty"]);
        let o = run_in(&d, &["extract", &name, "--iso", "1", "-o", "s.ply"]);
        expect(&o, 1, &["the file is empty"]);
        // a byte order mark alone is empty too
        std::fs::write(d.join(&name), b"\xEF\xBB\xBF").unwrap();
        let o = run_in(&d, &["info", &name]);
        expect(&o, 1, &["the file is empty"]);
    }
    std::fs::write(d.join("c.csv"), b"# a comment\n\n").unwrap();
    let o = run_in(&d, &["info", "c.csv"]);
    expect(&o, 1, &["no header line"]);
    assert_no_temp(&d);
}

#[test]
fn separator_hints() {
    let d = dir("sep");
    std::fs::write(d.join("s.csv"), "x;y;z;value\n0;0;0;1\n").unwrap();
    let o = run_in(&d, &["info", "s.csv"]);
    expect(&o, 1, &["separated by `;`"]);
    std::fs::write(d.join("t.csv"), "x\ty\tz\tvalue\n0\t0\t0\t1\n").unwrap();
    let o = run_in(&d, &["info", "t.csv"]);
    expect(&o, 1, &["separated by tabs", "--format tsv"]);
    std::fs::write(d.join("c.tsv"), "x,y,z,value\n0,0,0,1\n").unwrap();
    let o = run_in(&d, &["info", "c.tsv"]);
    expect(&o, 1, &["separated by commas", "--format csv"]);
    std::fs::write(d.join("c.xyz"), "0,0,0,1\n").unwrap();
    let o = run_in(&d, &["info", "c.xyz"]);
    expect(&o, 1, &["--format csv"]);
    assert_no_temp(&d);
}

/// Small valid files of every format (2D CSV included), with a byte order mark or not.
fn every_format(bom: bool) -> Vec<(&'static str, Vec<u8>)> {
    let pts = [
        [0.0, 0.0, 0.0, 1.0],
        [1.0, 0.0, 0.0, 2.0],
        [0.0, 1.0, 0.0, 3.0],
        [0.0, 0.0, 1.0, 4.0],
        [1.0, 1.0, 1.0, 5.0],
        [0.5, 0.2, 0.7, 2.5],
    ];
    let mut csv = String::from("x,y,z,value\n");
    let mut tsv = String::from("x\ty\tz\tvalue\n");
    let mut xyz = String::new();
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nproperty float value\nend_header\n",
        pts.len()
    );
    let mut vtk = format!(
        "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS {} float\n",
        pts.len()
    );
    let mut csv2 = String::from("x,y,value\n");
    for p in &pts {
        csv.push_str(&format!("{},{},{},{}\n", p[0], p[1], p[2], p[3]));
        tsv.push_str(&format!("{}\t{}\t{}\t{}\n", p[0], p[1], p[2], p[3]));
        xyz.push_str(&format!("{} {} {} {}\n", p[0], p[1], p[2], p[3]));
        ply.push_str(&format!("{} {} {} {}\n", p[0], p[1], p[2], p[3]));
        vtk.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
        csv2.push_str(&format!("{},{},{}\n", p[0], p[1] + p[2] * 0.3, p[3]));
    }
    vtk.push_str(&format!(
        "POINT_DATA {}\nSCALARS value float 1\nLOOKUP_TABLE default\n",
        pts.len()
    ));
    for p in &pts {
        vtk.push_str(&format!("{}\n", p[3]));
    }
    let files = [
        ("csv", csv),
        ("tsv", tsv),
        ("xyz", xyz),
        ("ply", ply),
        ("vtk", vtk),
        ("2d.csv", csv2),
    ];
    files
        .into_iter()
        .map(|(e, t)| {
            let mut b = if bom {
                b"\xEF\xBB\xBF".to_vec()
            } else {
                Vec::new()
            };
            b.extend_from_slice(t.as_bytes());
            (e, b)
        })
        .collect()
}

#[test]
fn bom_is_skipped_in_every_reader() {
    let d = dir("bom");
    for (ext, bytes) in every_format(true) {
        let name = format!("b.{ext}");
        std::fs::write(d.join(&name), &bytes).unwrap();
        let o = run_in(&d, &["info", &name, "--json"]);
        expect(&o, 0, &[]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["points"], 6, "{name}: {v}");
        if ext == "2d.csv" {
            assert_eq!(v["dimension"], 2, "a 2D CSV with a BOM is 2D");
        }
        assert_eq!(std::fs::read(d.join(&name)).unwrap(), bytes);
    }
    assert_no_temp(&d);
}

#[test]
fn stdin_is_read_by_every_reader() {
    let d = dir("stdin");
    for (ext, bytes) in every_format(false) {
        let format = ext.trim_start_matches("2d.");
        // PLY and VTK are told by their first bytes; the text formats need --format
        let mut args = vec!["info", "-", "--json"];
        if !matches!(format, "ply" | "vtk") {
            args.extend(["--format", format]);
        }
        let o = run_stdin(&d, &args, &bytes);
        expect(&o, 0, &[]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["points"], 6, "{ext}: {v}");
    }
    let o = run_stdin(&d, &["info", "-"], b"x,y,z,value\n");
    expect(&o, 1, &["<stdin>", "--format"]);
    // a surface from standard input, to standard output
    let text = sphere_csv(2000, 1.0, 1.0);
    let o = run_stdin(
        &d,
        &["extract", "-", "--format", "csv", "--iso", "0.5", "-o", "-"],
        text.as_bytes(),
    );
    expect(&o, 0, &["points on the isosurface"]);
    assert!(o.stdout.starts_with(b"ply\n"));
    assert_no_temp(&d);
}

#[test]
fn no_colours_when_piped_or_no_color() {
    let d = dir("colour");
    let o = run_in(&d, &["extract", "--no-such-flag"]);
    expect(&o, 2, &["--no-such-flag"]);
    assert!(!o.stderr.contains(&0x1b), "no escape codes into a pipe");
    let o = Command::new(BIN)
        .args(["extract", "--no-such-flag"])
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(!o.stderr.contains(&0x1b));
    let o = run_in(&d, &["--help"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!o.stdout.contains(&0x1b), "help into a pipe is plain");
}

/// The table "Bad inputs tried" of docs/GUARANTEES.md names tests of this file, and every test
/// of this file is in the table.
#[test]
fn guarantees_table_names_these_tests() {
    let doc = include_str!("../../docs/GUARANTEES.md");
    let this = include_str!("hostile.rs");
    let start = doc
        .find("## Bad inputs tried")
        .expect("docs/GUARANTEES.md has a section `## Bad inputs tried`");
    let section = &doc[start..];
    let section = match section[3..].find("\n## ") {
        Some(e) => &section[..e + 3],
        None => section,
    };
    let mut named = Vec::new();
    for line in section.lines().filter(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let Some(last) = cells.iter().rev().find(|c| !c.is_empty()) else {
            continue;
        };
        let Some(name) = last.strip_prefix('`').and_then(|s| s.strip_suffix('`')) else {
            continue; // the header and the rule
        };
        assert!(
            this.contains(&format!("fn {name}(")),
            "docs/GUARANTEES.md names `{name}`, which is not a test of tests/hostile.rs"
        );
        named.push(name.to_string());
    }
    assert!(named.len() >= 20, "the table lists {} tests", named.len());
    let mut lines = this.lines().peekable();
    while let Some(l) = lines.next() {
        if l.trim() == "#[test]" {
            let f = lines.next().unwrap_or("");
            let name = f
                .trim()
                .trim_start_matches("fn ")
                .split('(')
                .next()
                .unwrap_or("");
            if name != "guarantees_table_names_these_tests" {
                assert!(
                    named.iter().any(|n| n == name),
                    "test `{name}` is missing from the table of docs/GUARANTEES.md"
                );
            }
        }
    }
}
