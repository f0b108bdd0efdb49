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
/// [`InputError`] as [`read_points`](super::read_points). In a file read at offsets, a
/// non-finite number fails only the part whose range holds it, naming its point by its index
/// in the whole file (the other parts read); a file read whole fails every part with the
/// whole reader's error. [`InputError::Unsupported`] for `parts == 0` or `part >= parts`.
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
