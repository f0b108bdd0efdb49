//! The report carries the interpolant's local-fit outcomes: fallbacks, rescues and retries
//! reach `Report` (and report.json, which the CLI serializes from it).

use isoscatter::core::datasets;
use isoscatter::{extract, MpuField, Params, Point3, ScalarField, ScatteredData, Vector3};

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

/// A spherical shell of `F > 1/2` about `thick` thick around radius 0.3: a Gaussian bump of
/// the distance to the sphere.
struct Shell {
    thick: f64,
}

impl isoscatter::ScalarField for Shell {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let d = p - Point3::new(0.5, 0.5, 0.5);
        let r = d.norm();
        // exp(-(t/w)²) = 1/2 at t = ± thick / 2.
        let w = self.thick / 2.0 / std::f64::consts::LN_2.sqrt();
        let t = (r - 0.3) / w;
        let v = (-t * t).exp();
        (v, d / r * (-2.0 * t / w * v))
    }
}

#[test]
fn a_shell_thinner_than_the_lattice_step_refines_the_lattice_or_is_warned() {
    let shell = Shell { thick: 0.015 };
    let pts = datasets::uniform_cube(20_000, 8);
    let vals = pts.iter().map(|p| shell.value(p)).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let run = |max_refinement: u32| {
        let mut params = Params::default();
        params.max_refinement = max_refinement;
        let mut s = isoscatter::Surface::new();
        isoscatter::extract_with_field(
            &data,
            &shell,
            &[0.5],
            &params,
            &mut s,
            isoscatter::Options::default(),
        )
        .unwrap()
    };
    let warned = |r: &isoscatter::Report| r.messages.iter().any(|m| m.contains("thinner than"));
    // Without refinement, the default step (2/3 of a 1/16 cell, 0.042) is about three times
    // the shell: most samples are thin, and the run warns.
    let coarse = run(0);
    let c = &coarse.contour;
    eprintln!(
        "coarse: thin {:?} of {}",
        c.thin_samples, c.projected_samples
    );
    assert_eq!(c.refinement, 0);
    assert!(c.lattice_step > 2.0 * shell.thick);
    assert!(c.thin_share() > 0.5);
    assert!(warned(&coarse), "{:?}", coarse.messages);
    // By default the step is halved until the shell is resolved: twice (0.0104 < 0.015).
    let fine = run(2);
    let f = &fine.contour;
    eprintln!(
        "refined: thin {:?} of {}",
        f.thin_samples, f.projected_samples
    );
    assert_eq!(f.refinement, 2);
    approx::assert_relative_eq!(f.lattice_step, c.lattice_step / 4.0, max_relative = 1e-12);
    assert!(f.thin_share() <= 0.01);
    assert!(!warned(&fine), "{:?}", fine.messages);
    assert!(f.projected > 8 * c.projected);
    // A surface that is not thin is not refined.
    let sphere_vals = data
        .positions()
        .iter()
        .map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm())
        .collect();
    let sphere = ScatteredData::new(data.positions().to_vec(), sphere_vals).unwrap();
    let (_, r) = extract(&sphere, &[0.3], &Params::default()).unwrap();
    assert_eq!(r.contour.refinement, 0);
    assert_eq!(r.contour.thin_samples[0], 0);
}
