//! A splat renderer for point-based surfaces, and a rasterizer for triangle meshes
//! ([`render_mesh`]): good enough to see a surface at a glance, and the source of the
//! README's pictures.
//!
//! Orthographic view along a chosen direction, fitted to the bounding box; each point is a
//! disk of its splat radius in screen space, kept or hidden by a depth buffer; two-sided
//! Lambert and Blinn–Phong lighting from the normals with a light above the viewer's left
//! shoulder; depth-discontinuity outlines; 2×2 supersampling. Colour by normal direction, by
//! value (a viridis-like map) or uniform.

mod image;
mod mesh;

pub use image::Image;
pub use mesh::render_mesh;

use isoscatter::io::SurfaceCloud;

/// How points are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ColorMode {
    /// The normal direction mapped to RGB (`(n + 1) / 2`), shaded.
    #[default]
    Normal,
    /// The value through a viridis-like colour map over the values' range, shaded.
    Value,
    /// One colour, shaded.
    Uniform,
}

/// What to render and how.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Direction from the surface toward the viewer (need not be unit length).
    pub view: [f64; 3],
    /// Colouring.
    pub color: ColorMode,
    /// Background colour.
    pub background: [u8; 3],
    /// Splat radii are multiplied by this (larger closes gaps, smaller sharpens). The default
    /// 1.4 closes the pinholes that the pipeline's radii leave between disks seen at grazing
    /// angles.
    pub splat_scale: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            width: 800,
            height: 600,
            view: [1.0, -1.6, 0.9],
            color: ColorMode::Normal,
            background: [255, 255, 255],
            splat_scale: 1.4,
        }
    }
}

/// Parses `WxH` (e.g. `800x600`).
///
/// # Errors
/// A message when the text is not two positive integers up to 16384 joined by `x`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 800x600"))?;
    let p = |t: &str| {
        t.trim()
            .parse::<u32>()
            .ok()
            .filter(|&v| (1..=16384).contains(&v))
            .ok_or_else(|| format!("`{s}`: sizes are integers from 1 to 16384"))
    };
    Ok((p(w)?, p(h)?))
}

/// Parses a view direction: `x`, `-y`, `+z`, `iso`, or three numbers `X,Y,Z`.
///
/// # Errors
/// A message for anything else, or the zero vector.
pub fn parse_view(s: &str) -> Result<[f64; 3], String> {
    let v = match s.trim().to_ascii_lowercase().as_str() {
        "x" | "+x" => [1.0, 0.0, 0.0],
        "-x" => [-1.0, 0.0, 0.0],
        "y" | "+y" => [0.0, 1.0, 0.0],
        "-y" => [0.0, -1.0, 0.0],
        "z" | "+z" => [0.0, 0.0, 1.0],
        "-z" => [0.0, 0.0, -1.0],
        "iso" => [1.0, 1.0, 1.0],
        t => {
            let parts: Vec<f64> = t
                .split(',')
                .map(|p| p.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("`{s}`: expected x, -y, iso, … or three numbers X,Y,Z"))?;
            match parts.as_slice() {
                [a, b, c] if a.is_finite() && b.is_finite() && c.is_finite() => [*a, *b, *c],
                _ => return Err(format!("`{s}`: expected three numbers X,Y,Z")),
            }
        }
    };
    if v.iter().all(|&x| x == 0.0) {
        return Err(format!("`{s}`: the view direction cannot be zero"));
    }
    Ok(v)
}

type V3 = [f64; 3];

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn normalize(a: V3) -> V3 {
    let l = dot(a, a).sqrt();
    if l > 0.0 {
        a.map(|x| x / l)
    } else {
        a
    }
}
fn add(a: V3, b: V3, s: f64) -> V3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// An orthographic camera: `right`, `up` span the screen, `back` points to the viewer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Screen x axis (world).
    pub right: V3,
    /// Screen y axis (world).
    pub up: V3,
    /// Toward the viewer (world).
    pub back: V3,
    /// World point at the image centre.
    pub center: V3,
    /// Pixels per world unit.
    pub scale: f64,
}

impl Camera {
    /// The camera looking along `-view` (z up, or y up when looking along z), fitted so that
    /// the box `[lo, hi]` fills the `width × height` image with a 6 % margin.
    pub fn fit(view: V3, lo: V3, hi: V3, width: u32, height: u32) -> Self {
        let back = normalize(view);
        let world_up = if back[2].abs() > 0.95 {
            [0.0, 1.0, 0.0]
        } else {
            [0.0, 0.0, 1.0]
        };
        let right = normalize(cross(world_up, back));
        let up = cross(back, right);
        let center = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let (mut ex, mut ey) = (0.0f64, 0.0f64);
        for k in 0..8 {
            let c = [0, 1, 2].map(|a| if k >> a & 1 == 1 { hi[a] } else { lo[a] });
            let d = add(c, center, -1.0);
            ex = ex.max(dot(d, right).abs());
            ey = ey.max(dot(d, up).abs());
        }
        let sx = if ex > 0.0 {
            0.5 * width as f64 / ex
        } else {
            f64::INFINITY
        };
        let sy = if ey > 0.0 {
            0.5 * height as f64 / ey
        } else {
            f64::INFINITY
        };
        let mut scale = 0.94 * sx.min(sy);
        if !scale.is_finite() {
            scale = 1.0;
        }
        Self {
            right,
            up,
            back,
            center,
            scale,
        }
    }

    /// The camera looking along `-view`, fitted tightly to the projection of `points` (6 %
    /// margin): a round object fills the picture, where a box fit would leave it small.
    pub fn fit_points(view: V3, points: &[V3], width: u32, height: u32) -> Self {
        let mut cam = Self::fit(view, [0.0; 3], [0.0; 3], width, height);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            let s = [dot(*p, cam.right), dot(*p, cam.up)];
            for a in 0..2 {
                lo[a] = lo[a].min(s[a]);
                hi[a] = hi[a].max(s[a]);
            }
        }
        if points.is_empty() {
            return cam;
        }
        let mid = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let along: f64 =
            points.iter().map(|p| dot(*p, cam.back)).sum::<f64>() / points.len() as f64;
        cam.center = add(
            add(cam.right.map(|c| c * mid[0]), cam.up, mid[1]),
            cam.back,
            along,
        );
        let (ex, ey) = (0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]));
        let sx = if ex > 0.0 {
            0.5 * width as f64 / ex
        } else {
            f64::INFINITY
        };
        let sy = if ey > 0.0 {
            0.5 * height as f64 / ey
        } else {
            f64::INFINITY
        };
        cam.scale = 0.94 * sx.min(sy);
        if !cam.scale.is_finite() {
            cam.scale = 1.0;
        }
        cam
    }

    /// Pixel coordinates (x right, y down) and depth (larger is nearer) of `p`.
    pub fn project(&self, p: V3, width: u32, height: u32) -> (f64, f64, f64) {
        let d = add(p, self.center, -1.0);
        (
            0.5 * width as f64 + dot(d, self.right) * self.scale,
            0.5 * height as f64 - dot(d, self.up) * self.scale,
            dot(d, self.back),
        )
    }
}

/// A viridis-like colour map: `t` in `[0, 1]` to RGB in `[0, 1]`.
pub fn viridis(t: f64) -> V3 {
    const STOPS: [V3; 5] = [
        [0.267, 0.005, 0.329],
        [0.229, 0.322, 0.546],
        [0.128, 0.567, 0.551],
        [0.369, 0.789, 0.383],
        [0.993, 0.906, 0.144],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    [0, 1, 2].map(|a| STOPS[i][a] * (1.0 - f) + STOPS[i + 1][a] * f)
}

/// The typical splat radius when the file has none: the side of a square that `n` points
/// would tile on a sphere around the bounding box, halved, times 1.5.
fn default_radius(n: usize, lo: V3, hi: V3) -> f64 {
    let d = [0, 1, 2].map(|a| hi[a] - lo[a]);
    let area = 2.0 * (d[0] * d[1] + d[1] * d[2] + d[2] * d[0]);
    0.75 * (area.max(1e-300) / n.max(1) as f64).sqrt()
}

/// One splat prepared for rasterization.
struct Splat {
    x: f64,
    y: f64,
    z: f64,
    /// Radius, pixels.
    r: f64,
    /// Depth slope per pixel along screen x and y (oriented splats), in world units.
    dzdx: f64,
    dzdy: f64,
    /// The normal in screen axes (right, up, back), facing the viewer; zero without normals.
    n: V3,
    /// Whether the stored normal faced away from the viewer (flipped for two-sided light).
    back: bool,
    color: V3,
}

/// Renders `cloud` into an image.
///
/// Two passes over the splats, as surface splatting does: the first fills a depth buffer
/// with each splat's oriented disk (its plane, clipped to its radius); the second blends,
/// per pixel, the normals and colours of every splat within a depth tolerance of the
/// nearest, weighted by a Gaussian of the distance to the splat's centre; the pixel is then
/// shaded from the blended normal. Without normals the splats are flat screen disks.
pub fn render(cloud: &SurfaceCloud, opts: &RenderOptions) -> Image {
    let ss = 2u32; // supersampling factor
    let (w, h) = (opts.width * ss, opts.height * ss);
    let mut img = Image::new(w, h, opts.background);
    if cloud.is_empty() {
        return img.downsample(ss);
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &cloud.positions {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let cam = Camera::fit_points(opts.view, &cloud.positions, w, h);
    let fallback_r = default_radius(cloud.len(), lo, hi);
    let (vmin, vmax) = cloud
        .values
        .as_ref()
        .map(|v| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                })
        })
        .unwrap_or((0.0, 1.0));
    let splats: Vec<Splat> = cloud
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let r = cloud.radii.as_ref().map_or(fallback_r, |r| r[i]).max(0.0);
            let rp = (r * opts.splat_scale * cam.scale).clamp(0.75, 64.0);
            let (x, y, z) = cam.project(*p, w, h);
            let color = match opts.color {
                ColorMode::Normal => cloud.normals.as_ref().map_or([0.7, 0.7, 0.7], |n| {
                    n[i].map(|c| 0.2 + 0.65 * (c + 1.0) / 2.0)
                }),
                ColorMode::Value => {
                    let v = cloud.values.as_ref().map_or(0.5, |v| v[i]);
                    let t = if vmax > vmin {
                        (v - vmin) / (vmax - vmin)
                    } else {
                        0.5
                    };
                    viridis(t)
                }
                ColorMode::Uniform => [0.80, 0.82, 0.88],
            };
            let (mut n, mut dzdx, mut dzdy, mut back) = ([0.0; 3], 0.0, 0.0, false);
            if let Some(ns) = &cloud.normals {
                let m = ns[i];
                let mut sn = [dot(m, cam.right), dot(m, cam.up), dot(m, cam.back)];
                if sn[2] < 0.0 {
                    sn = sn.map(|c| -c); // two-sided
                    back = true;
                }
                n = sn;
                // plane n · (u, v, t) = 0 in screen axes; pixel y grows downward
                let nz = sn[2].max(0.25);
                dzdx = -sn[0] / nz / cam.scale;
                dzdy = sn[1] / nz / cam.scale;
            }
            Splat {
                x,
                y,
                z,
                r: rp,
                dzdx,
                dzdy,
                n,
                back,
                color,
            }
        })
        .collect();
    let rmean = splats.iter().map(|s| s.r).sum::<f64>() / splats.len() as f64 / cam.scale;
    let mut depth = vec![f64::NEG_INFINITY; (w * h) as usize];
    let mut facing = vec![false; (w * h) as usize];
    let visit = |s: &Splat, f: &mut dyn FnMut(usize, f64, f64)| {
        let (x0, x1) = (
            (s.x - s.r).floor().max(0.0),
            (s.x + s.r).ceil().min(w as f64 - 1.0),
        );
        let (y0, y1) = (
            (s.y - s.r).floor().max(0.0),
            (s.y + s.r).ceil().min(h as f64 - 1.0),
        );
        if x0 > x1 || y0 > y1 {
            return;
        }
        let r2 = s.r * s.r;
        for py in y0 as u32..=y1 as u32 {
            let dy = py as f64 + 0.5 - s.y;
            for px in x0 as u32..=x1 as u32 {
                let dx = px as f64 + 0.5 - s.x;
                let z = s.z + s.dzdx * dx + s.dzdy * dy;
                // the disk in its own plane: in-plane distance² = screen² + depth offset²
                let dz = (z - s.z) * cam.scale;
                let d2 = dx * dx + dy * dy + dz * dz;
                if d2 <= r2 {
                    f((py * w + px) as usize, z, d2 / r2);
                }
            }
        }
    };
    for s in &splats {
        visit(s, &mut |k, z, _| {
            if z > depth[k] {
                depth[k] = z;
                facing[k] = s.back;
            }
        });
    }
    // blend the splats within the tolerance of the nearest one and oriented as it is (so
    // that the two sheets of a thin shell, oriented oppositely, do not mix)
    let tol = rmean;
    let mut acc = vec![[0.0f64; 7]; (w * h) as usize];
    for s in &splats {
        visit(s, &mut |k, z, q| {
            if z >= depth[k] - tol && s.back == facing[k] {
                let wgt = (-2.5 * q).exp();
                let a = &mut acc[k];
                for c in 0..3 {
                    a[c] += wgt * s.n[c];
                    a[3 + c] += wgt * s.color[c];
                }
                a[6] += wgt;
            }
        });
    }
    let light = normalize([-0.4, 0.6, 1.0]); // screen axes: left, up, toward the viewer
    let half = normalize(add(light, [0.0, 0.0, 1.0], 1.0));
    let has_normals = cloud.normals.is_some();
    for py in 0..h {
        for px in 0..w {
            let a = acc[(py * w + px) as usize];
            if a[6] <= 0.0 {
                continue;
            }
            let base = [a[3] / a[6], a[4] / a[6], a[5] / a[6]];
            let (diffuse, spec) = if has_normals {
                let n = normalize([a[0], a[1], a[2]]);
                (
                    0.22 + 0.78 * dot(n, light).max(0.0),
                    0.25 * dot(n, half).max(0.0).powi(40),
                )
            } else {
                (1.0, 0.0)
            };
            img.set(
                px,
                py,
                base.map(|c| ((c * diffuse + spec).min(1.0) * 255.0).round() as u8),
            );
        }
    }
    // outlines where depth jumps by more than a few splat radii
    let jump = 4.0 * rmean;
    let mut dark = Vec::new();
    for py in 1..h - 1 {
        for px in 1..w - 1 {
            let k = (py * w + px) as usize;
            let d = depth[k];
            if d == f64::NEG_INFINITY {
                continue;
            }
            let nb = [k - 1, k + 1, k - w as usize, k + w as usize];
            if nb
                .iter()
                .any(|&j| depth[j] == f64::NEG_INFINITY || d - depth[j] > jump)
            {
                dark.push((px, py));
            }
        }
    }
    for (px, py) in dark {
        let c = img.get(px, py);
        img.set(px, py, c.map(|v| (v as f64 * 0.45) as u8));
    }
    img.downsample(ss)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sizes_and_views() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert!(parse_size("640").is_err());
        assert!(parse_size("0x10").is_err());
        assert_eq!(parse_view("-y"), Ok([0.0, -1.0, 0.0]));
        assert_eq!(parse_view("1, 2,3"), Ok([1.0, 2.0, 3.0]));
        assert!(parse_view("0,0,0").is_err());
        assert!(parse_view("up").is_err());
    }

    #[test]
    fn camera_fits_the_box() {
        let cam = Camera::fit([0.0, -1.0, 0.0], [0.0; 3], [2.0, 1.0, 1.0], 200, 100);
        // looking along +y: x to the right, z up
        let (x0, _, _) = cam.project([0.0, 0.0, 0.5], 200, 100);
        let (x1, _, _) = cam.project([2.0, 0.0, 0.5], 200, 100);
        assert!(x0 > 0.0 && x1 < 200.0 && x1 > x0);
        assert!((x1 - x0 - 0.94 * 200.0).abs() < 1e-9);
        let (_, ytop, _) = cam.project([1.0, 0.0, 1.0], 200, 100);
        assert!(ytop < 50.0, "z up is screen up");
        let (_, _, near) = cam.project([1.0, 0.0, 0.5], 200, 100);
        let (_, _, far) = cam.project([1.0, 1.0, 0.5], 200, 100);
        assert!(near > far, "smaller y is nearer the viewer at -y");
    }

    #[test]
    fn viridis_runs_dark_to_bright() {
        let l = |c: V3| 0.3 * c[0] + 0.6 * c[1] + 0.1 * c[2];
        let mut prev = -1.0;
        for i in 0..=10 {
            let b = l(viridis(i as f64 / 10.0));
            assert!(b > prev);
            prev = b;
        }
    }
}
