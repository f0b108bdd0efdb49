//! Fuzz target: small point sets with coordinates on a small lattice (to hit coplanar,
//! cospherical and duplicate configurations), optionally nudged by one ulp or scaled to voxel
//! centres; a set that spans 3D (decided by an exact oracle, `tests/support/dimension.rs`)
//! must be tetrahedrized and pass `sanity_check`, and any other set must be refused with the
//! degeneracy it has.
#![no_main]

use isoscatter_core::Point3;
use isoscatter_mesh::Delaunay3;
use libfuzzer_sys::fuzz_target;

#[path = "../../tests/support/dimension.rs"]
mod dimension;

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let mode = data[0];
    let side = 2 + (data[1] % 6) as u32; // lattice of 2..7 values per axis
    let coord = |b: u8| -> f64 {
        let k = (b as u32 % side) as f64;
        match mode % 4 {
            0 => k,                                   // integer lattice
            1 => (k + 0.5) * 0.1,                     // voxel centres, rounded
            2 => {
                // one-ulp nudges of lattice values
                let x = k * 0.25;
                match b >> 6 {
                    1 => f64::from_bits(x.to_bits() + 1),
                    2 if x > 0.0 => f64::from_bits(x.to_bits() - 1),
                    _ => x,
                }
            }
            _ => k * 1e-9, // a tiny lattice
        }
    };
    let pts: Vec<Point3> = data[2..]
        .chunks_exact(3)
        .take(64)
        .map(|c| Point3::new(coord(c[0]), coord(c[1]), coord(c[2])))
        .collect();
    let mut dt = Delaunay3::new();
    let outcome = dt.triangulate(&pts);
    if let Err(e) = dimension::check_outcome(&pts, outcome, || dt.sanity_check(&pts)) {
        panic!("{e}\npoints: {pts:?}");
    }
});
