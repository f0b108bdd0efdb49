//! A contour map: the data points coloured by value and the isolines on top, as SVG (by
//! hand) or PNG (rasterized at twice the size and averaged down, for smooth lines).

use std::io::{self, BufWriter, Write};
use std::path::Path;

use isoscatter::plane::{Aabb2, Isolines, Point2};

use crate::render::viridis;
use crate::render::Image;
use isoscatter::io::AtomicFile;

/// What to draw.
#[derive(Clone, Copy, Debug)]
pub struct PlotInput<'a> {
    /// The data positions (caller's coordinates).
    pub positions: &'a [Point2],
    /// Their values.
    pub values: &'a [f64],
    /// The isolines.
    pub lines: &'a Isolines,
    /// Size of the longer side of the picture, pixels.
    pub size: u32,
}

/// The SVG holds at most this many data points (every k-th, in file order); the PNG all.
pub const SVG_MAX_POINTS: usize = 20_000;

const MARGIN: f64 = 16.0;

/// The map from data coordinates to pixels (y up in the data, down in the picture).
#[derive(Clone, Copy, Debug)]
struct Frame {
    b: Aabb2,
    s: f64,
    w: u32,
    h: u32,
}

impl Frame {
    fn new(input: &PlotInput<'_>) -> Self {
        let mut b = Aabb2::from_points(input.positions)
            .unwrap_or(Aabb2::new(Point2::origin(), Point2::new(1.0, 1.0)));
        for p in &input.lines.points {
            b.grow(&p.position);
        }
        let e = b.extent();
        let long = e.x.max(e.y).max(1e-300);
        let inner = input.size.max(64) as f64 - 2.0 * MARGIN;
        let s = inner / long;
        let w = (e.x * s + 2.0 * MARGIN).ceil().max(32.0) as u32;
        let h = (e.y * s + 2.0 * MARGIN).ceil().max(32.0) as u32;
        Self { b, s, w, h }
    }
    fn px(&self, p: &Point2) -> (f64, f64) {
        (
            MARGIN + (p.x - self.b.min.x) * self.s,
            self.h as f64 - MARGIN - (p.y - self.b.min.y) * self.s,
        )
    }
}

fn range(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if lo < hi {
        (lo, hi)
    } else {
        (lo, lo + 1.0)
    }
}

fn rgb(c: [f64; 3]) -> [u8; 3] {
    c.map(|x| (x.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// The colour of isovalue `v` for a line: the value's colour, darkened.
fn line_color(v: f64, lo: f64, hi: f64) -> [u8; 3] {
    rgb(viridis((v - lo) / (hi - lo)).map(|x| 0.45 * x))
}

/// Writes the contour map as SVG.
///
/// # Errors
/// When the file cannot be written.
pub fn write_svg(path: &Path, input: &PlotInput<'_>) -> io::Result<()> {
    let fr = Frame::new(input);
    let (lo, hi) = range(input.values);
    let mut f = AtomicFile::create(path)?;
    {
        let mut w = BufWriter::new(f.file());
        writeln!(
            w,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}">"#,
            fr.w, fr.h
        )?;
        writeln!(w, r#"<rect width="100%" height="100%" fill="white"/>"#)?;
        let n = input.positions.len();
        let step = n.div_ceil(SVG_MAX_POINTS).max(1);
        writeln!(w, r#"<g opacity="0.6">"#)?;
        for (p, v) in input.positions.iter().zip(input.values).step_by(step) {
            let (x, y) = fr.px(p);
            let [r, g, b] = rgb(viridis((v - lo) / (hi - lo)));
            writeln!(
                w,
                r##"<circle cx="{x:.2}" cy="{y:.2}" r="1.6" fill="#{r:02x}{g:02x}{b:02x}"/>"##
            )?;
        }
        writeln!(w, "</g>")?;
        let lines = input.lines;
        for l in &lines.polylines {
            let iso = lines.isovalues[l.iso as usize];
            let [r, g, b] = line_color(iso, lo, hi);
            let tag = if l.closed { "polygon" } else { "polyline" };
            write!(w, r#"<{tag} points=""#)?;
            for q in lines.positions(l) {
                let (x, y) = fr.px(&q);
                write!(w, "{x:.2},{y:.2} ")?;
            }
            writeln!(
                w,
                r##"" fill="none" stroke="#{r:02x}{g:02x}{b:02x}" stroke-width="1.8" stroke-linejoin="round"><title>{iso}</title></{tag}>"##
            )?;
        }
        let isos: Vec<String> = lines.isovalues.iter().map(|v| v.to_string()).collect();
        writeln!(
            w,
            r#"<text x="{MARGIN}" y="12" font-family="sans-serif" font-size="11" fill="black">isovalues {} (data {lo:.4} to {hi:.4})</text>"#,
            isos.join(", ")
        )?;
        writeln!(w, "</svg>")?;
        w.flush()?;
    }
    f.commit()
}

/// Draws a disc of radius `r` (pixels) at `(x, y)`, blending `c` with opacity `a`.
fn disc(img: &mut Image, x: f64, y: f64, r: f64, c: [u8; 3], a: f64) {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let (x0, x1) = ((x - r).floor() as i64, (x + r).ceil() as i64);
    let (y0, y1) = ((y - r).floor() as i64, (y + r).ceil() as i64);
    for py in y0.max(0)..=y1.min(h - 1) {
        for px in x0.max(0)..=x1.min(w - 1) {
            let (dx, dy) = (px as f64 + 0.5 - x, py as f64 + 0.5 - y);
            if dx * dx + dy * dy <= r * r {
                let o = img.get(px as u32, py as u32);
                let mix = [0, 1, 2].map(|k| (o[k] as f64 * (1.0 - a) + c[k] as f64 * a) as u8);
                img.set(px as u32, py as u32, mix);
            }
        }
    }
}

/// The contour map as an image (see the module docs).
pub fn raster(input: &PlotInput<'_>) -> Image {
    const SS: u32 = 2;
    let fr = Frame::new(input);
    let (lo, hi) = range(input.values);
    let mut img = Image::new(fr.w * SS, fr.h * SS, [255, 255, 255]);
    let s = SS as f64;
    let n = input.positions.len().max(1);
    // Fewer, fainter dots when there are many.
    let r = (1.6 * s * (20_000.0 / n as f64).sqrt().clamp(0.35, 1.0)).max(1.0);
    for (p, v) in input.positions.iter().zip(input.values) {
        let (x, y) = fr.px(p);
        disc(
            &mut img,
            x * s,
            y * s,
            r,
            rgb(viridis((v - lo) / (hi - lo))),
            0.6,
        );
    }
    let lines = input.lines;
    for l in &lines.polylines {
        let c = line_color(lines.isovalues[l.iso as usize], lo, hi);
        let pts: Vec<(f64, f64)> = lines.positions(l).map(|q| fr.px(&q)).collect();
        let m = pts.len();
        let segs = if l.closed { m } else { m.saturating_sub(1) };
        for k in 0..segs.max(1).min(m) {
            let (a, b) = (pts[k], pts[(k + 1) % m]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt() * s;
            let steps = (len / 0.5).ceil().max(1.0) as usize;
            for t in 0..=steps {
                let f = t as f64 / steps as f64;
                let (x, y) = (a.0 + (b.0 - a.0) * f, a.1 + (b.1 - a.1) * f);
                disc(&mut img, x * s, y * s, 0.9 * s, c, 1.0);
            }
        }
    }
    img.downsample(SS)
}

/// Writes the contour map as PNG.
///
/// # Errors
/// When the file cannot be written.
pub fn write_png(path: &Path, input: &PlotInput<'_>) -> io::Result<()> {
    raster(input).write_png(path)
}
