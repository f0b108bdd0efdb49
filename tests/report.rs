//! The report carries the interpolant's local-fit outcomes: fallbacks, rescues and retries
//! reach `Report` (and report.json, which the CLI serializes from it).

use isoscatter::core::datasets;
use isoscatter::{extract, MpuField, Params, Point3, ScatteredData, Vector3};

#[test]
fn local_fallbacks_and_retries_are_reported() {
    let mut pts = datasets::uniform_cube(3000, 4);
    let mut vals: Vec<f64> = pts
        .iter()
        .map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm())
        .collect();
    // Two points 1e-14 apart with values 5 apart: no local system holding both passes its
    // residual check, with any c, so their nodes fall back to Shepard.
    pts[1] = pts[0] + Vector3::new(1e-14, 0.0, 0.0);
    vals[1] = vals[0] + 5.0;
    let data = ScatteredData::new(pts, vals).unwrap();
    let params = Params::default();
    let (_, rep) = extract(&data, &[0.3], &params).unwrap();
    let field = MpuField::build(&data, &params).unwrap();
    let s = field.stats();
    assert!(s.fallbacks > 0, "{s:?}");
    assert_eq!(rep.local_fallbacks, s.fallbacks);
    assert_eq!(rep.local_rescued, s.solved_rescued);
    assert_eq!(rep.local_retried, s.retried);
    assert!(rep.local_retried >= rep.local_fallbacks);
    let json = serde_json::to_value(&rep).unwrap();
    assert_eq!(json["local_fallbacks"], s.fallbacks);
    assert_eq!(json["local_retried"], s.retried);

    // Clean data: nothing to report.
    let pts = datasets::uniform_cube(3000, 5);
    let vals = pts.iter().map(|p| p.x + p.y * p.z).collect();
    let (_, rep) = extract(&ScatteredData::new(pts, vals).unwrap(), &[0.5], &params).unwrap();
    assert_eq!(
        (rep.local_fallbacks, rep.local_rescued, rep.local_retried),
        (0, 0, 0)
    );
}
