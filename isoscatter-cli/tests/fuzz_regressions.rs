//! The inputs kept from fuzzing the readers (`isoscatter-cli/fuzz/`): the seeds of each target
//! and every crash or hang the fuzzers found (`fuzz/regressions/<target>/`), replayed through
//! the same checks the targets run ([`isoscatter_cli::fuzz::check`]). A crash found later is
//! kept by copying its file into `fuzz/regressions/<target>/`, and gets a named test below
//! when it says something about a reader.

use std::path::Path;

use isoscatter::io::Format;

fn format_of(target: &str) -> Format {
    match target {
        "read_csv" => Format::Csv,
        "read_xyz" => Format::Xyz,
        "read_ply" => Format::Ply,
        "read_vtk" => Format::Vtk,
        "read_vtp" => Format::Vtp,
        "read_vtu" => Format::Vtu,
        "read_npy" => Format::Npy,
        other => panic!("unknown fuzz target {other}"),
    }
}

/// Replays every file under `fuzz/<kind>/<target>/`; returns how many.
fn replay(kind: &str) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz")
        .join(kind);
    let mut n = 0;
    let Ok(targets) = std::fs::read_dir(&root) else {
        return 0;
    };
    for t in targets {
        let t = t.unwrap();
        if !t.file_type().unwrap().is_dir() {
            continue;
        }
        let target = t.file_name().to_string_lossy().into_owned();
        let format = format_of(&target);
        for f in std::fs::read_dir(t.path()).unwrap() {
            let f = f.unwrap().path();
            let bytes = std::fs::read(&f).unwrap();
            let r = std::panic::catch_unwind(|| isoscatter_cli::fuzz::check(format, &bytes));
            assert!(r.is_ok(), "{target}: {} panics", f.display());
            n += 1;
        }
    }
    n
}

#[test]
fn fuzz_seeds_read_without_panic() {
    assert!(replay("seeds") >= 4, "the seeds are there");
}

#[test]
fn fuzz_regressions_read_without_panic() {
    replay("regressions");
}

/// The seeds are valid files: each reads to the six points it holds (so that the fuzzers start
/// from inputs that reach the readers' depths).
#[test]
fn fuzz_seeds_are_valid_files() {
    use isoscatter::io::{read_bytes, ReadOptions};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds");
    for (target, files) in [
        ("read_csv", &["3d.csv", "bom.csv"][..]),
        ("read_xyz", &["4.xyz"][..]),
        (
            "read_ply",
            &["ascii.ply", "faces.ply", "le.ply", "be.ply", "normals.ply"][..],
        ),
        ("read_vtk", &["poly.vtk", "bin.vtk", "v5.vtk"][..]),
        ("read_vtp", &["ascii.vtp", "zlib.vtp", "raw.vtp"][..]),
        ("read_vtu", &["ascii.vtu", "zlib.vtu"][..]),
        ("read_npy", &["plain.npy", "fortran.npy", "fields.npy"][..]),
    ] {
        for f in files {
            let bytes = std::fs::read(root.join(target).join(f)).unwrap();
            let t = read_bytes(
                &bytes,
                Path::new(f),
                format_of(target),
                &ReadOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{f}: {e}"));
            assert_eq!(t.positions.len(), 6, "{f}");
        }
    }
}

/// `read_vtk` crash-dcd2013b: two POINT_DATA sections of different sizes; the first array
/// (5 values) was taken for 6 points, because only the last section's count was compared.
/// Now the chosen array's own length is.
#[test]
fn crash_dcd2013b_vtk_point_data_sections_disagree() {
    use isoscatter::io::{read_bytes, ReadOptions};
    let text = "# vtk DataFile Version 2.1\nt\nASCII\nDATASET POLYDATA\nPOINTS 6 float\n\
                0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n0 0.2 0.7\n\
                POINT_DATA 5\nSCALARS a double\nLOOKUP_TABLE default\n0 1 2 3 4\n\
                POINT_DATA 6\nSCALARS b double\nLOOKUP_TABLE default\n0 1 2 3 4 5\n";
    let name = Path::new("two.vtk");
    let e = read_bytes(text.as_bytes(), name, Format::Vtk, &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("array `a` has 5 values"), "{e}");
    let opts = ReadOptions {
        value: Some("b".into()),
        ..Default::default()
    };
    let t = read_bytes(text.as_bytes(), name, Format::Vtk, &opts).unwrap();
    assert_eq!((t.positions.len(), t.values.len()), (6, 6));
    isoscatter_cli::fuzz::check(Format::Vtk, text.as_bytes());
}
