//! The checks the fuzz targets (`isoscatter-cli/fuzz/`) and their regression tests
//! (`tests/fuzz_regressions.rs`) run on arbitrary bytes: every reader of a format must return
//! points or an [`InputError`](isoscatter::io::InputError), never panic, and what it returns must
//! hold together.

use std::path::Path;

use isoscatter::io::{
    is_2d, read_bytes, read_delimited_2d, read_ply_columns_from, read_xyz_2d, Format, ReadOptions,
    Source,
};

/// Runs every reader of `format` on `data` (3D with the default and with given columns, 2D,
/// the 2D/3D sniffing, and for PLY the surface reader of `render`), and checks the results.
///
/// # Panics
/// When a reader panics, or returns a table whose columns disagree in length or hold a
/// non-finite number: the bugs the fuzzers look for.
pub fn check(format: Format, data: &[u8]) {
    let name = Path::new("fuzz");
    let src = || Source::from_reader(name, Box::new(data), Some(data.len() as u64));
    let opts = [
        ReadOptions::default(),
        ReadOptions {
            columns: Some(["a", "b", "c", "d"].map(String::from)),
            value: Some("d".into()),
            ..Default::default()
        },
    ];
    for o in &opts {
        if let Ok(t) = read_bytes(data, name, format, o) {
            assert_eq!(t.positions.len(), t.values.len());
            assert!(t.values.iter().all(|v| v.is_finite()));
            assert!(t
                .positions
                .iter()
                .all(|p| p.x.is_finite() && p.y.is_finite() && p.z.is_finite()));
        }
    }
    if let Ok(mut s) = src() {
        let _ = is_2d(&mut s, format, None);
        // the sniffed prefix is replayed: reading on must be the same as reading afresh
        let again = read_bytes(data, name, format, &ReadOptions::default()).map(|t| t.positions);
        let after = isoscatter::io::read_points_from(
            &mut s,
            &ReadOptions {
                format: Some(format),
                ..Default::default()
            },
        )
        .map(|t| t.positions);
        assert_eq!(again.is_ok(), after.is_ok());
        if let (Ok(a), Ok(b)) = (again, after) {
            assert_eq!(a, b);
        }
    }
    match format {
        Format::Csv | Format::Tsv => {
            let d = if format == Format::Csv { b',' } else { b'\t' };
            if let Ok(mut s) = src() {
                if let Ok(t) = read_delimited_2d(&mut s, d, None) {
                    assert_eq!(t.positions.len(), t.values.len());
                    assert!(t.values.iter().all(|v| v.is_finite()));
                }
            }
        }
        Format::Xyz => {
            if let Ok(mut s) = src() {
                if let Ok(t) = read_xyz_2d(&mut s) {
                    assert_eq!(t.positions.len(), t.values.len());
                }
            }
        }
        Format::Ply => {
            if let Ok(mut s) = src() {
                if let Ok(c) = read_ply_columns_from(&mut s, &["x", "y", "z", "nx", "value"]) {
                    for col in c.columns.iter().flatten() {
                        assert_eq!(col.len(), c.count);
                    }
                }
            }
            if let Ok(mut s) = src() {
                if let Ok(c) = isoscatter::io::SurfaceCloud::read_ply_from(&mut s, "value") {
                    if let Some(n) = &c.normals {
                        assert_eq!(n.len(), c.len());
                    }
                }
            }
        }
        Format::Vtp => {
            if let Ok(mut s) = src() {
                if let Ok(c) = isoscatter::io::SurfaceCloud::read_vtp_from(&mut s, "value") {
                    if let Some(n) = &c.normals {
                        assert_eq!(n.len(), c.len());
                    }
                    if let Some(r) = &c.radii {
                        assert_eq!(r.len(), c.len());
                    }
                }
            }
        }
        _ => {}
    }
}
