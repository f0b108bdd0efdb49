//! [`read_points_part`]: one of `parts` contiguous ranges of a file's points, for a process
//! of a parallel job that reads only its own share of the input.
//!
//! Binary PLY (a `vertex` element of scalar properties, after elements of scalars only) and
//! NumPy `.npy` (C or Fortran order, plain or structured) hold their points as fixed-size
//! records at offsets the header gives: those are read **at their offsets**, only the part's
//! bytes. Every other format, standard input, and a file whose length is not the one its
//! header declares (truncated, or with bytes after the last element) is read whole and cut,
//! so that such a file fails with the whole reader's error, on every part.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::ops::Range;
use std::path::Path;

use isoscatter_core::Point3;

use super::{check_finite, Source};
use super::{npy, ply, read_points_from, Format, InputError, Location, PointTable, ReadOptions};

/// Decodes one number at the start of a byte slice.
pub(super) type Decode = Box<dyn Fn(&[u8]) -> f64 + Send + Sync>;

/// Where a binary file keeps its points: fixed-size records at known offsets.
pub(super) struct Records {
    /// The byte offset of the first point's record (rows), or of the first column's first
    /// number (columns).
    pub start: u64,
    /// The points the header declares.
    pub count: u64,
    /// Bytes from one point to the next.
    pub stride: u64,
    /// Bytes from one column to the next (a Fortran-order array), 0 for rows.
    pub column_step: u64,
    /// x, y, z and the value: offset within a record (0 in columns), size and decoder.
    pub fields: [(u64, u64, Decode); 4],
    /// How an error names the four numbers (`x` or ``property `x` ``).
    pub labels: [String; 4],
    /// The value's name.
    pub value_name: String,
    /// The bytes the header declares for the whole file.
    pub file_len: u64,
    /// Errors name the byte and the point ([`Location::Element`], PLY) or only the point
    /// ([`Location::Point`], `.npy`).
    pub by_byte: bool,
}

/// A part of a file's points ([`read_points_part`]).
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct PointPart {
    /// The part's points and values, in the file's order.
    pub table: PointTable,
    /// The index in the whole file of the part's first point.
    pub first: usize,
    /// The points of the whole file.
    pub total: usize,
    /// Whether only the part's bytes were read (binary PLY, `.npy`); `false`: the file was
    /// read whole and cut.
    pub ranged: bool,
}

/// The points of part `part` of `parts` of a file: the points `part · N / parts` up to
/// `(part + 1) · N / parts` of its `N`, so that the parts in order concatenate to
/// [`read_points`](super::read_points)'s table. Binary PLY and `.npy` files are read at
/// the part's offsets (see the module docs); other formats are read whole and cut.
///
/// # Errors
/// [`InputError`] as [`read_points`](super::read_points): a non-finite number in the
/// part's range names its point by its index in the whole file (a part without one reads
/// fine); [`InputError::Unsupported`] for `parts == 0` or `part >= parts`.
///
/// # Examples
/// ```
/// use isoscatter::io::{read_points, read_points_part, ReadOptions};
///
/// let path = std::env::temp_dir().join(format!("isoscatter-doc-part-{}.xyz", std::process::id()));
/// std::fs::write(&path, "0 0 0 1\n1 0 0 2\n0 1 0 3\n0 0 1 4\n1 1 1 5\n")?;
/// let opts = ReadOptions::default();
/// let (a, b) = (read_points_part(&path, &opts, 0, 2)?, read_points_part(&path, &opts, 1, 2)?);
/// assert_eq!((a.first, a.table.values.len(), b.first, b.total), (0, 2, 2, 5));
/// let mut values = a.table.values;
/// values.extend(b.table.values);
/// assert_eq!(values, read_points(&path, &opts)?.values);
/// # std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn read_points_part(
    path: &Path,
    opts: &ReadOptions,
    part: usize,
    parts: usize,
) -> Result<PointPart, InputError> {
    if part >= parts {
        return Err(InputError::unsupported(
            path,
            format!("part {part} of {parts}: the part must be below the number of parts"),
        ));
    }
    let mut src = Source::open(path)?;
    let format = Format::of(&mut src, opts.format)?;
    let records = match format {
        _ if src.is_empty()? => None,
        Format::Npy => npy::records(&mut src, opts.value.as_deref())?,
        Format::Ply => ply::records(&mut src, opts.value.as_deref())?,
        _ => None,
    };
    let len = std::fs::metadata(path)
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.len());
    match records {
        Some(r) if len == Some(r.file_len) && path.as_os_str() != "-" => {
            drop(src);
            let range = part_range(r.count, part, parts);
            let table = read_range(path, &r, range.clone())?;
            Ok(PointPart {
                table,
                first: range.start as usize,
                total: r.count as usize,
                ranged: true,
            })
        }
        _ => {
            drop(src);
            let mut whole = read_points_from(&mut Source::open(path)?, opts)?;
            let total = whole.values.len();
            let range = part_range(total as u64, part, parts);
            let (a, b) = (range.start as usize, range.end as usize);
            whole.positions.truncate(b);
            whole.values.truncate(b);
            whole.positions.drain(..a);
            whole.values.drain(..a);
            Ok(PointPart {
                table: whole,
                first: a,
                total,
                ranged: false,
            })
        }
    }
}

/// The points of part `part` of `parts` of `n`: `[part n / parts, (part + 1) n / parts)`.
pub(super) fn part_range(n: u64, part: usize, parts: usize) -> Range<u64> {
    let at = |k: usize| (n as u128 * k as u128 / parts as u128) as u64;
    at(part)..at(part + 1)
}

/// Points read at a time (rows, or one column's numbers).
const BLOCK: u64 = 1 << 14;

/// The points `range` of the records `r` of the file `path`.
fn read_range(path: &Path, r: &Records, range: Range<u64>) -> Result<PointTable, InputError> {
    let io = |e| InputError::io(path, e);
    let mut f = File::open(path).map_err(io)?;
    let n = (range.end - range.start) as usize;
    let mut columns: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
    let mut buf = Vec::new();
    // rows: one pass over the records; columns: one pass per column
    let passes: Vec<(u64, Vec<usize>)> = if r.column_step == 0 {
        vec![(r.start, vec![0, 1, 2, 3])]
    } else {
        (0..4)
            .map(|k| (r.start + k as u64 * r.column_step, vec![k]))
            .collect()
    };
    for (base, ks) in passes {
        f.seek(SeekFrom::Start(base + range.start * r.stride))
            .map_err(io)?;
        let mut at = range.start;
        while at < range.end {
            let rows = (range.end - at).min(BLOCK);
            buf.resize((rows * r.stride) as usize, 0);
            f.read_exact(&mut buf).map_err(io)?;
            for row in buf.chunks_exact(r.stride as usize) {
                for &k in &ks {
                    let (off, size, decode) = &r.fields[k];
                    columns[k].push(decode(&row[*off as usize..(*off + *size) as usize]));
                }
            }
            at += rows;
        }
    }
    let [x, y, z, values] = columns;
    for i in 0..n {
        for (k, v) in [x[i], y[i], z[i], values[i]].into_iter().enumerate() {
            if let Err(what) = check_finite(v, &r.labels[k]) {
                let p = range.start + i as u64;
                let at = if r.by_byte {
                    Location::Element(r.start + p * r.stride, p)
                } else {
                    Location::Point(p)
                };
                return Err(InputError::malformed(path, at, what));
            }
        }
    }
    let positions = (0..n).map(|i| Point3::new(x[i], y[i], z[i])).collect();
    Ok(PointTable {
        positions,
        values,
        value_name: r.value_name.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::read_points;
    use proptest::prelude::*;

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
    fn npy(rows: &[[f64; 4]], fortran: bool, structured: bool) -> Vec<u8> {
        let n = rows.len();
        let dict = if structured {
            format!(
                "{{'descr': [('x', '<f8'), ('a', '<i4'), ('y', '<f8'), ('z', '<f8'), \
                 ('value', '<f8')], 'fortran_order': False, 'shape': ({n},), }}"
            )
        } else {
            format!(
                "{{'descr': '<f8', 'fortran_order': {}, 'shape': ({n}, 4), }}",
                if fortran { "True" } else { "False" }
            )
        };
        let mut text = dict.into_bytes();
        while (10 + text.len() + 1) % 64 != 0 {
            text.push(b' ');
        }
        text.push(b'\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend((text.len() as u16).to_le_bytes());
        b.extend(text);
        if structured {
            for r in rows {
                b.extend(r[0].to_le_bytes());
                b.extend(5i32.to_le_bytes());
                for &v in &r[1..] {
                    b.extend(v.to_le_bytes());
                }
            }
        } else if fortran {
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
        b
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
            ("c.npy", npy(rows, false, false), true),
            ("f.npy", npy(rows, true, false), true),
            ("s.npy", npy(rows, false, true), true),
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
        let (_dir, path) = file("c.npy", &npy(&[[0.0; 4]; 4], false, false));
        let e = read_points_part(&path, &ReadOptions::default(), 2, 2).unwrap_err();
        assert!(e.to_string().contains("part 2 of 2"), "{e}");
        assert!(read_points_part(&path, &ReadOptions::default(), 0, 0).is_err());
    }
}
