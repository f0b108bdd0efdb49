//! Triangle meshes, rasterized: a depth buffer over the triangles, the normal interpolated
//! from the vertices' normals (Phong shading) or, without them, each face's own normal (flat
//! shading), lit and outlined as the splats are.

use super::{add, cross, dot, normalize, viridis, Camera, ColorMode, Image, RenderOptions, V3};
use isoscatter::io::SurfaceCloud;
use rayon::prelude::*;

/// Rows of the supersampled picture rasterized together (one parallel job).
const BAND_ROWS: u32 = 32;

/// One face, ready to rasterize: its screen corners, twice its signed screen area, its
/// vertices' normals and colours, and its pixel bounds (inclusive).
struct Raster {
    p: [(f64, f64, f64); 3],
    area: f64,
    n: [V3; 3],
    c: [V3; 3],
    x: (u32, u32),
    y: (u32, u32),
}

/// Renders `cloud` (its positions, normals and values) as the mesh `faces`.
pub fn render_mesh(cloud: &SurfaceCloud, faces: &[[u32; 3]], opts: &RenderOptions) -> Image {
    let ss = 2u32;
    let (w, h) = (opts.width * ss, opts.height * ss);
    let mut img = Image::new(w, h, opts.background);
    let n = cloud.len();
    let faces: Vec<[usize; 3]> = faces
        .iter()
        .map(|f| f.map(|i| i as usize))
        .filter(|f| f.iter().all(|&i| i < n))
        .collect();
    if faces.is_empty() {
        return img.downsample(ss);
    }
    let cam = Camera::fit_points(opts.view, &cloud.positions, w, h);
    let screen: Vec<(f64, f64, f64)> = cloud
        .positions
        .iter()
        .map(|p| cam.project(*p, w, h))
        .collect();
    let (vmin, vmax) = cloud.values.as_ref().map_or((0.0, 1.0), |v| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    });
    let color_of = |i: usize, nrm: V3| -> V3 {
        match opts.color {
            ColorMode::Normal => nrm.map(|c| 0.2 + 0.65 * (c + 1.0) / 2.0),
            ColorMode::Value => {
                let v = cloud.values.as_ref().map_or(0.5, |v| v[i]);
                viridis(if vmax > vmin {
                    (v - vmin) / (vmax - vmin)
                } else {
                    0.5
                })
            }
            ColorMode::Uniform => [0.80, 0.82, 0.88],
        }
    };
    // What the raster needs of each face, in face order (faces that draw nothing: `None`).
    let prep: Vec<Option<Raster>> = faces
        .par_iter()
        .map(|f| {
            let [a, b, c] = *f;
            let (pa, pb, pc) = (screen[a], screen[b], screen[c]);
            let area = (pb.0 - pa.0) * (pc.1 - pa.1) - (pb.1 - pa.1) * (pc.0 - pa.0);
            if area == 0.0 || !area.is_finite() {
                return None;
            }
            let flat = normalize(cross(
                add(cloud.positions[b], cloud.positions[a], -1.0),
                add(cloud.positions[c], cloud.positions[a], -1.0),
            ));
            let nv = |i: usize| cloud.normals.as_ref().map_or(flat, |ns| ns[i]);
            let (na, nb, nc) = (nv(a), nv(b), nv(c));
            let (ca, cb, cc) = (color_of(a, na), color_of(b, nb), color_of(c, nc));
            let x0 = pa.0.min(pb.0).min(pc.0).floor().max(0.0) as u32;
            let x1 = pa.0.max(pb.0).max(pc.0).ceil().min(w as f64 - 1.0);
            let y0 = pa.1.min(pb.1).min(pc.1).floor().max(0.0) as u32;
            let y1 = pa.1.max(pb.1).max(pc.1).ceil().min(h as f64 - 1.0);
            if x1 < 0.0 || y1 < 0.0 || y0 > y1 as u32 {
                return None;
            }
            Some(Raster {
                p: [pa, pb, pc],
                area,
                n: [na, nb, nc],
                c: [ca, cb, cc],
                x: (x0, x1 as u32),
                y: (y0, y1 as u32),
            })
        })
        .collect();
    // Bands of rows, each rasterizing its faces in face order: every pixel sees the faces in
    // the same order as one pass over all of them would, so the picture is the same.
    let band_rows = BAND_ROWS.min(h);
    let bands = h.div_ceil(band_rows) as usize;
    let mut in_band: Vec<Vec<u32>> = vec![Vec::new(); bands];
    for (i, r) in prep.iter().enumerate() {
        if let Some(r) = r {
            for band in &mut in_band[(r.y.0 / band_rows) as usize..=(r.y.1 / band_rows) as usize] {
                band.push(i as u32);
            }
        }
    }
    let mut depth = vec![f64::NEG_INFINITY; (w * h) as usize];
    // Per pixel: the interpolated world normal and colour of the nearest face.
    let mut shade = vec![[0.0f64; 6]; (w * h) as usize];
    let band_len = (band_rows * w) as usize;
    depth
        .par_chunks_mut(band_len)
        .zip(shade.par_chunks_mut(band_len))
        .zip(in_band.par_iter())
        .enumerate()
        .for_each(|(b, ((depth, shade), list))| {
            let r0 = b as u32 * band_rows;
            let r1 = (r0 + band_rows).min(h) - 1;
            for &i in list {
                let Some(r) = &prep[i as usize] else {
                    continue;
                };
                let [pa, pb, pc] = r.p;
                let [na, nb, nc] = r.n;
                let [ca, cb, cc] = r.c;
                let area = r.area;
                for py in r.y.0.max(r0)..=r.y.1.min(r1) {
                    let y = py as f64 + 0.5;
                    for px in r.x.0..=r.x.1 {
                        let x = px as f64 + 0.5;
                        // Barycentric coordinates (either orientation).
                        let l1 = ((pc.0 - pb.0) * (y - pb.1) - (pc.1 - pb.1) * (x - pb.0)) / area;
                        let l2 = ((pa.0 - pc.0) * (y - pc.1) - (pa.1 - pc.1) * (x - pc.0)) / area;
                        let l3 = 1.0 - l1 - l2;
                        if l1 < 0.0 || l2 < 0.0 || l3 < 0.0 {
                            continue;
                        }
                        let z = l1 * pa.2 + l2 * pb.2 + l3 * pc.2;
                        let k = ((py - r0) * w + px) as usize;
                        if z <= depth[k] {
                            continue;
                        }
                        depth[k] = z;
                        let s = &mut shade[k];
                        for q in 0..3 {
                            s[q] = l1 * na[q] + l2 * nb[q] + l3 * nc[q];
                            s[3 + q] = l1 * ca[q] + l2 * cb[q] + l3 * cc[q];
                        }
                    }
                }
            }
        });
    let light = normalize([-0.4, 0.6, 1.0]);
    let half = normalize(add(light, [0.0, 0.0, 1.0], 1.0));
    for py in 0..h {
        for px in 0..w {
            let k = (py * w + px) as usize;
            if depth[k] == f64::NEG_INFINITY {
                continue;
            }
            let s = shade[k];
            let wn = normalize([s[0], s[1], s[2]]);
            let mut sn = [dot(wn, cam.right), dot(wn, cam.up), dot(wn, cam.back)];
            if sn[2] < 0.0 {
                sn = sn.map(|c| -c); // two-sided
            }
            let diffuse = 0.22 + 0.78 * dot(sn, light).max(0.0);
            let spec = 0.25 * dot(sn, half).max(0.0).powi(40);
            img.set(
                px,
                py,
                [s[3], s[4], s[5]].map(|c| ((c * diffuse + spec).min(1.0) * 255.0).round() as u8),
            );
        }
    }
    // Silhouette outlines.
    let mut dark = Vec::new();
    for py in 1..h - 1 {
        for px in 1..w - 1 {
            let k = (py * w + px) as usize;
            if depth[k] == f64::NEG_INFINITY {
                continue;
            }
            let nb = [k - 1, k + 1, k - w as usize, k + w as usize];
            if nb.iter().any(|&j| depth[j] == f64::NEG_INFINITY) {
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
    fn a_lit_triangle_is_drawn_and_shaded() {
        let cloud = SurfaceCloud {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: None,
            radii: None,
            values: None,
        };
        let opts = RenderOptions {
            width: 64,
            height: 64,
            view: [0.0, 0.0, 1.0],
            color: ColorMode::Uniform,
            ..RenderOptions::default()
        };
        let img = render_mesh(&cloud, &[[0, 1, 2]], &opts);
        // The centre of the triangle's projection is drawn, and not in the background.
        let (mut drawn, mut tones) = (0, std::collections::HashSet::new());
        for y in 0..64 {
            for x in 0..64 {
                let c = img.get(x, y);
                if c != [255, 255, 255] {
                    drawn += 1;
                    tones.insert(c);
                }
            }
        }
        assert!(drawn > 64 * 64 / 4, "{drawn} pixels drawn");
        assert!(!tones.is_empty());
    }
}
