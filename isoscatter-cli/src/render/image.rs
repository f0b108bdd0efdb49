//! [`Image`]: an RGB8 raster written as PNG with the `png` crate.

use std::io::{self, BufWriter};
use std::path::Path;

use isoscatter::io::AtomicFile;

/// An RGB image, 8 bits per channel, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Image {
    /// An image filled with `color`.
    pub fn new(width: u32, height: u32, color: [u8; 3]) -> Self {
        let mut data = Vec::with_capacity((width * height * 3) as usize);
        for _ in 0..width * height {
            data.extend_from_slice(&color);
        }
        Self {
            width,
            height,
            data,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The RGB bytes, rows top to bottom.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The colour at `(x, y)` (x right, y down).
    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        let k = ((y * self.width + x) * 3) as usize;
        [self.data[k], self.data[k + 1], self.data[k + 2]]
    }

    /// Sets the colour at `(x, y)`.
    pub fn set(&mut self, x: u32, y: u32, c: [u8; 3]) {
        let k = ((y * self.width + x) * 3) as usize;
        self.data[k..k + 3].copy_from_slice(&c);
    }

    /// The image shrunk by an integer factor, averaging `f × f` blocks.
    pub fn downsample(&self, f: u32) -> Image {
        let (w, h) = (self.width / f, self.height / f);
        let mut out = Image::new(w, h, [0, 0, 0]);
        for y in 0..h {
            for x in 0..w {
                let mut s = [0u32; 3];
                for dy in 0..f {
                    for dx in 0..f {
                        let c = self.get(x * f + dx, y * f + dy);
                        for a in 0..3 {
                            s[a] += c[a] as u32;
                        }
                    }
                }
                out.set(x, y, s.map(|v| ((v + f * f / 2) / (f * f)) as u8));
            }
        }
        out
    }

    /// Writes the image as an 8-bit RGB PNG (to a temporary name, renamed when complete).
    ///
    /// # Errors
    /// When the file cannot be written.
    pub fn write_png(&self, path: &Path) -> io::Result<()> {
        let mut f = AtomicFile::create(path)?;
        {
            let mut enc = png::Encoder::new(BufWriter::new(f.file()), self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::High);
            let mut wr = enc.write_header().map_err(io::Error::other)?;
            wr.write_image_data(&self.data).map_err(io::Error::other)?;
            wr.finish().map_err(io::Error::other)?;
        }
        f.commit()
    }
}
