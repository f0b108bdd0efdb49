//! Isolines over the mesh crate's 2D stencils (quadtree, binning grid by the median rule,
//! 3×3 stencils, spade triangulations), with analytic fields: tolerance, no gaps along the
//! exact circle, one closed polyline, the same output whatever the thread count.

use isoscatter_contour::plane::{run, IsolineParams, IsolineReport, Isolines};
use isoscatter_core::plane::analytic::{CircleDistance, Franke};
use isoscatter_core::plane::{datasets, BinningGrid2, Normalization2, Point2, Quadtree, Vector2};
use isoscatter_core::BinningRule;
use isoscatter_core::ScalarField;
use isoscatter_mesh::plane::Stencils2;

fn contour<F: ScalarField<2>>(
    field: &F,
    pts: &[Point2],
    isovalues: &[f64],
) -> (Isolines, IsolineReport, IsolineParams) {
    let vals: Vec<f64> = pts.iter().map(|p| field.value(p)).collect();
    let grid = BinningGrid2::new(&Quadtree::new(pts), &BinningRule::default()).unwrap();
    let stencils = Stencils2::new(&grid, pts, &vals, field, 3).unwrap();
    let params = IsolineParams::for_cell_size(grid.cell_size());
    let (l, r) = run(
        &stencils,
        field,
        isovalues,
        &params,
        &Normalization2::identity(),
        None,
    )
    .unwrap();
    (l, r, params)
}

#[test]
fn circle_over_real_stencils() {
    for (seed, clustered, r) in [
        (1, false, 0.33),
        (2, true, 0.33),
        (3, false, 0.21),
        (4, true, 0.27),
        (5, false, 0.4),
        (6, true, 0.12),
    ] {
        let c = CircleDistance {
            center: Point2::new(0.51, 0.48),
            radius: r,
        };
        let pts = if clustered {
            datasets::clustered_square(20_000, seed)
        } else {
            datasets::uniform_square(20_000, seed)
        };
        let (lines, rep, p) = contour(&c, &pts, &[0.0]);
        let h = p.contour.spacing;
        assert_eq!(rep.dropped.total(), 0, "{rep:?}");
        for q in &lines.points {
            assert!(((q.position - c.center).norm() - c.radius).abs() <= p.contour.tolerance);
        }
        for k in 0..3000 {
            let t = k as f64 / 3000.0 * std::f64::consts::TAU;
            let x = c.center + c.radius * Vector2::new(t.cos(), t.sin());
            let near = lines
                .points
                .iter()
                .map(|q| (q.position - x).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(near <= 2.0 * h, "gap: {near} > 2h = {}", 2.0 * h);
        }
        assert_eq!(lines.polylines.len(), 1, "{rep:?}");
        let l0 = &lines.polylines[0];
        let ends = (
            lines.points[l0.points[0] as usize].position,
            lines.points[*l0.points.last().unwrap() as usize].position,
        );
        assert!(l0.closed, "{rep:?} {ends:?}");
        assert_eq!(lines.polylines[0].points.len(), lines.len());
    }
}

#[test]
fn franke_over_real_stencils_is_deterministic() {
    let pts = datasets::uniform_square(20_000, 3);
    let isos = [0.25, 0.5, 0.75, 1.0];
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| contour(&Franke, &pts, &isos));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| contour(&Franke, &pts, &isos));
    assert_eq!(one.0, two.0);
    let (lines, rep, p) = one;
    assert!(lines.len() > 500);
    for q in &lines.points {
        let (v, g) = Franke.value_and_gradient(&q.position);
        let iso = isos[q.iso as usize];
        assert!((v - iso).abs() <= p.contour.tolerance * g.norm());
    }
    assert_eq!(rep.unmatched_ends, 0, "{rep:?}");
}
