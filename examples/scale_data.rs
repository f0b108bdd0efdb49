//! Writes the scaling benchmark's inputs (issue 16): `n` points of the Marschner–Lobb field
//! on `[-1, 1]³`, uniform or clustered (`datasets::clustered_cube` mapped onto the cube), as
//! a binary little-endian PLY (`x y z value`, doubles: 32 bytes a point).
//!
//! ```sh
//! cargo run --release --example scale_data -- uniform 10000000 /tmp/scale/u10m.ply
//! isoscatter extract /tmp/scale/u10m.ply --iso 0.5 -o /tmp/scale/u10m-out.ply
//! ```

use isoscatter::core::analytic::MarschnerLobb;
use isoscatter::core::{datasets, ScalarField};
use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (kind, n, out) = match args.as_slice() {
        [_, kind, n, out] => (kind.as_str(), n.parse::<usize>()?, out.as_str()),
        _ => return Err("usage: scale_data uniform|clustered N OUT.ply".into()),
    };
    let unit = match kind {
        "uniform" => datasets::uniform_cube(n, 16),
        "clustered" => datasets::clustered_cube(n, 16),
        other => return Err(format!("unknown distribution `{other}`").into()),
    };
    let ml = MarschnerLobb::default();
    let tmp = format!("{out}.tmp");
    let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment Marschner-Lobb, {kind}\n\
         element vertex {n}\nproperty double x\nproperty double y\nproperty double z\n\
         property double value\nend_header\n"
    )?;
    for u in &unit {
        let p =
            isoscatter::core::Point3::from(u.coords * 2.0 - isoscatter::core::Vector3::repeat(1.0));
        for c in [p.x, p.y, p.z, ml.value(&p)] {
            w.write_all(&c.to_le_bytes())?;
        }
    }
    w.into_inner()?.sync_all()?;
    std::fs::rename(&tmp, out)?;
    println!("wrote {out}: {n} {kind} points of Marschner-Lobb");
    Ok(())
}
