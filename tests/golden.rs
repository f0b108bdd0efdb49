//! Golden hashes of the outputs on fixed inputs, 3D and 2D: the pins that a refactor must
//! keep (issue "One method in two dimensions..."). The hash is FNV-1a of the output's
//! `Debug` text, whose numbers round-trip, so it changes with any bit of any point, normal,
//! radius, face or polyline. The 3D runs use the portable kernel (the same bits on every
//! CPU); the thread count does not matter (the outputs are deterministic).
//!
//! When a change moves an output on purpose, run
//! `GOLDEN_PRINT=1 cargo test --profile test-release --test golden -- --nocapture`, put the new hashes
//! here, and say in the commit why the output changed and that coverage and accuracy held
//! (`cargo run --release --example coverage`).

use isoscatter::core::datasets::{self, buckyball};
use isoscatter::core::plane::datasets as datasets2;
use isoscatter::interp::Kernel;
use isoscatter::plane::{extract_isolines, Point2, ScatteredData2};
use isoscatter::{extract_into, Options, Params, Point3, ScatteredData, Surface};

fn fnv1a(text: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The hash of the surface (points and welded mesh) of `data` at `isovalues`.
fn surface_hash(data: &ScatteredData, isovalues: &[f64], params: &Params) -> (u64, usize) {
    let mut surface = Surface::new();
    let mut options = Options::default();
    options.mesh = true;
    options.interpolant.kernel = Kernel::Portable;
    extract_into(data, isovalues, params, &mut surface, options).unwrap();
    (fnv1a(&format!("{surface:?}")), surface.len())
}

fn check(name: &str, got: (u64, usize), expected: (u64, usize)) {
    if std::env::var_os("GOLDEN_PRINT").is_some() {
        println!("{name}: ({:#018x}, {})", got.0, got.1);
        return;
    }
    assert_eq!(
        got, expected,
        "{name}: the output moved (hash, points); see the module docs"
    );
}

#[test]
fn buckyball_surface_and_mesh() {
    let data = buckyball::generate(1);
    let got = surface_hash(&data, &[0.5], &Params::default());
    check("buckyball", got, (0x07822e95c5abf26a, 7738));
}

#[test]
fn clustered_spheres_with_trust_region() {
    let pts = datasets::clustered_cube(8000, 3);
    let c = Point3::new(0.5, 0.5, 0.5);
    let vals = pts.iter().map(|p| (p - c).norm()).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let mut params = Params::default();
    params.trust = Some(1.5);
    let got = surface_hash(&data, &[0.2, 0.3], &params);
    check("clustered spheres", got, (0x94ec50b9be060660, 17019));
}

#[test]
fn isolines_of_two_circles() {
    let pts = datasets2::uniform_square(5000, 4);
    let c = Point2::new(0.5, 0.5);
    let vals = pts.iter().map(|p| (p - c).norm()).collect();
    let data = ScatteredData2::new(pts, vals).unwrap();
    let (lines, _) = extract_isolines(&data, &[0.2, 0.35], &Params::default()).unwrap();
    let got = (fnv1a(&format!("{lines:?}")), lines.len());
    check("isolines", got, (0xe75d6147469866d2, 592));
}
