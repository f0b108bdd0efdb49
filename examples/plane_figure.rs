//! The 2D domain cover in the spirit of the paper's Figure 3, drawn from real stencils: the
//! binning grid, two neighbouring stencils' Delaunay triangulations (overlapping, not
//! conforming), their owned boxes (which tile the covered box T), and the isoline.
//!
//! `cargo run --release --example plane_figure [OUT.png]` (default docs/img/plane_cover.png).

use isoscatter::core::plane::analytic::Franke;
use isoscatter::core::plane::datasets;
use isoscatter::mesh::plane::{StencilWorkspace2, Stencils2};
use isoscatter::plane::{extract_isolines, BinningGrid2, Params, Point2, ScatteredData2};
use isoscatter::ScalarField;
use isoscatter_cli::Image;

const SS: f64 = 3.0; // supersampling
const SIZE: f64 = 900.0;
const MARGIN: f64 = 30.0;

struct Canvas {
    img: Image,
    lo: Point2,
    scale: f64,
}

impl Canvas {
    fn px(&self, p: &Point2) -> (f64, f64) {
        let x = MARGIN + (p.x - self.lo.x) * self.scale;
        let y = SIZE - MARGIN - (p.y - self.lo.y) * self.scale;
        (x * SS, y * SS)
    }
    fn blend(&mut self, x: i64, y: i64, c: [u8; 3], a: f64) {
        let (w, h) = (self.img.width() as i64, self.img.height() as i64);
        if x < 0 || y < 0 || x >= w || y >= h {
            return;
        }
        let o = self.img.get(x as u32, y as u32);
        let m = [0, 1, 2].map(|k| (o[k] as f64 * (1.0 - a) + c[k] as f64 * a).round() as u8);
        self.img.set(x as u32, y as u32, m);
    }
    fn disc(&mut self, (x, y): (f64, f64), r: f64, c: [u8; 3], a: f64) {
        let r = r * SS;
        for py in (y - r).floor() as i64..=(y + r).ceil() as i64 {
            for px in (x - r).floor() as i64..=(x + r).ceil() as i64 {
                let (dx, dy) = (px as f64 + 0.5 - x, py as f64 + 0.5 - y);
                if dx * dx + dy * dy <= r * r {
                    self.blend(px, py, c, a);
                }
            }
        }
    }
    /// A line of width `w` pixels; `dash` > 0 draws dashes of that length (pixels).
    fn line(&mut self, a: &Point2, b: &Point2, w: f64, c: [u8; 3], dash: f64) {
        let (p, q) = (self.px(a), self.px(b));
        let len = ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt();
        let steps = (len / (0.5 * SS)).ceil().max(1.0) as usize;
        let r = 0.5 * w * SS;
        let mut last = (f64::NAN, f64::NAN);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            if dash > 0.0 && ((t * len / (dash * SS)) as i64) % 2 == 1 {
                continue;
            }
            let (x, y) = (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t);
            if (x - last.0).abs() < 0.5 && (y - last.1).abs() < 0.5 {
                continue;
            }
            last = (x, y);
            for py in (y - r).floor() as i64..=(y + r).ceil() as i64 {
                for px in (x - r).floor() as i64..=(x + r).ceil() as i64 {
                    let (dx, dy) = (px as f64 + 0.5 - x, py as f64 + 0.5 - y);
                    if dx * dx + dy * dy <= r * r {
                        self.blend(px, py, c, 1.0);
                    }
                }
            }
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "docs/img/plane_cover.png".into());
    // 300 scattered points, uniform, valued by Franke's function.
    let pts = datasets::uniform_square(300, 5);
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let data = ScatteredData2::new(pts.clone(), vals.clone())?;
    let params = Params::default();
    let iso = 0.5;
    let (lines, report) = extract_isolines(&data, &[iso], &params)?;
    // The same grid and stencils as the pipeline (the data already fill the unit square's
    // longest side, so the unit coordinates are the data's up to a shift).
    let norm = report.normalization.expect("set by the pipeline");
    let unit: Vec<Point2> = pts.iter().map(|p| norm.to_unit(p)).collect();
    let tree = isoscatter::core::plane::Quadtree::new(&unit);
    let grid = BinningGrid2::new(&tree, &params.binning)?;
    let field = isoscatter::plane::MpuField2::from_quadtree(
        &tree,
        &vals,
        &params,
        &isoscatter::interp::MpuOptions::default(),
    )?;
    let stencils = Stencils2::new(&grid, &unit, &vals, &field, params.stencil_width)?;
    let plan = stencils.plan();
    // Two horizontal neighbours near the middle that the isoline crosses.
    let [cx, cy] = plan.counts();
    let mut pick = None;
    'outer: for dy in 0..cy {
        for j in [
            (cy / 2 + dy / 2).min(cy - 1),
            (cy / 2).saturating_sub(dy.div_ceil(2)),
        ] {
            for i in (cx / 2).saturating_sub(1).max(1)..(cx / 2 + 2).min(cx - 1) {
                let (a, b) = (plan.id_of([i, j]), plan.id_of([i + 1, j]));
                let crosses = |id: usize| {
                    let o = plan.owned_box(id);
                    lines
                        .points
                        .iter()
                        .any(|p| o.contains(&norm.to_unit(&p.position)))
                };
                if crosses(a) && crosses(b) {
                    pick = Some((a, b));
                    break 'outer;
                }
            }
        }
    }
    let (sa, sb) = pick.ok_or("no pair of neighbouring stencils on the isoline")?;
    let t = grid.covered_box();
    let gb = grid.bounds();
    let ext = gb.extent();
    let mut cv = Canvas {
        img: Image::new((SIZE * SS) as u32, (SIZE * SS) as u32, [255, 255, 255]),
        lo: gb.min,
        scale: (SIZE - 2.0 * MARGIN) / ext.x.max(ext.y),
    };
    // The binning grid.
    let [nx, ny] = grid.dims();
    let h = grid.cell_size();
    for i in 0..=nx {
        let x = gb.min.x + i as f64 * h;
        cv.line(
            &Point2::new(x, gb.min.y),
            &Point2::new(x, gb.max.y),
            1.0,
            [210, 210, 210],
            0.0,
        );
    }
    for j in 0..=ny {
        let y = gb.min.y + j as f64 * h;
        cv.line(
            &Point2::new(gb.min.x, y),
            &Point2::new(gb.max.x, y),
            1.0,
            [210, 210, 210],
            0.0,
        );
    }
    // Every owned box (they tile T), thin.
    let rect = |cv: &mut Canvas, o: &isoscatter::plane::Aabb2, w: f64, c: [u8; 3], dash: f64| {
        let q = [
            o.min,
            Point2::new(o.max.x, o.min.y),
            o.max,
            Point2::new(o.min.x, o.max.y),
        ];
        for k in 0..4 {
            cv.line(&q[k], &q[(k + 1) % 4], w, c, dash);
        }
    };
    for id in 0..plan.len() {
        rect(&mut cv, &plan.owned_box(id), 1.0, [150, 150, 150], 4.0);
    }
    rect(&mut cv, &t, 1.5, [90, 90, 90], 0.0);
    // The two stencils' triangulations.
    let colors = [[31, 119, 180], [230, 120, 20]];
    let light = [[140, 185, 225], [245, 185, 130]];
    let mut ws = StencilWorkspace2::new();
    for (k, &id) in [sa, sb].iter().enumerate() {
        let v = stencils.build(id, &mut ws)?;
        for tri in v.simplices {
            for e in 0..3 {
                let (a, b) = (tri[e] as usize, tri[(e + 1) % 3] as usize);
                cv.line(&v.points[a], &v.points[b], 1.4, light[k], 0.0);
            }
        }
        for (p, &s) in v.points.iter().zip(v.synthetic) {
            if s {
                cv.disc(cv.px(p), 4.0, colors[k], 1.0);
                cv.disc(cv.px(p), 2.2, [255, 255, 255], 1.0);
            }
        }
    }
    for (k, &id) in [sa, sb].iter().enumerate() {
        rect(&mut cv, &plan.owned_box(id), 3.5, colors[k], 0.0);
    }
    // The data points.
    for p in &unit {
        cv.disc(cv.px(p), 2.6, [20, 20, 20], 1.0);
    }
    // The isoline (polylines of projected points).
    for l in &lines.polylines {
        let q: Vec<Point2> = lines.positions(l).map(|p| norm.to_unit(&p)).collect();
        let m = q.len();
        let segs = if l.closed { m } else { m.saturating_sub(1) };
        for k in 0..segs {
            cv.line(&q[k], &q[(k + 1) % m], 3.0, [200, 20, 60], 0.0);
        }
    }
    cv.img
        .downsample(SS as u32)
        .write_png(std::path::Path::new(&out))?;
    println!(
        "{out}: {} points, l_b {} ({}×{} cells), {} stencils; stencils {sa} and {sb} drawn; \
         isoline {iso}: {} points in {} polylines",
        pts.len(),
        grid.level(),
        nx,
        ny,
        plan.len(),
        lines.len(),
        lines.polylines.len()
    );
    Ok(())
}
