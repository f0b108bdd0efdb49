//! `isoscatter render`: a point-based surface or a mesh (PLY or VTP) to a PNG picture.

use std::path::{Path, PathBuf};

use clap::Args;

use isoscatter::io::{Format, Source, SurfaceCloud};

use crate::error::CliError;
use crate::out::Out;
use crate::paths::{check_outputs, is_special, Output};
use crate::render::{parse_size, parse_view, render, ColorMode, RenderOptions};

/// `render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The surface (PLY with x y z and, for shading, nx ny nz; radius if present; or a VTP
    /// file written by `extract`), or `-` for standard input (PLY).
    pub surface: PathBuf,
    /// The PNG file to write (`-`: standard output).
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    /// Image size (at most 16384 per side, and about 8 GiB of memory without --allow-large).
    #[arg(long, default_value = "800x600", value_name = "WxH")]
    pub size: String,
    /// Allow a picture that needs more than 8 GiB of memory.
    #[arg(long)]
    pub allow_large: bool,
    /// Direction toward the viewer: x, -y, iso, … or X,Y,Z.
    #[arg(
        long,
        default_value = "1,-1.6,0.9",
        value_name = "DIR",
        allow_hyphen_values = true
    )]
    pub view: String,
    /// Colouring.
    #[arg(long, default_value = "normal")]
    pub color: ColorMode,
    /// Multiply the splat radii by this (larger closes gaps between splats).
    #[arg(
        long,
        default_value_t = 1.4,
        value_name = "S",
        allow_hyphen_values = true
    )]
    pub splat_scale: f64,
    /// The vertex property used by --color value.
    #[arg(long, default_value = "value", value_name = "NAME")]
    pub value: String,
}

/// Bytes of memory per output pixel of the renderer: 2×2 supersampling of a depth (8 bytes),
/// a facing flag (1), a blend accumulator (56) and the picture (3).
pub const RENDER_BYTES_PER_PIXEL: u64 = 4 * (8 + 1 + 56 + 3);

/// The memory a picture may take without `--allow-large` (8 GiB).
pub const RENDER_MAX_BYTES: u64 = 8 << 30;

pub(crate) fn run(a: RenderArgs, o: &mut Out<'_>) -> Result<(), CliError> {
    let (width, height) =
        parse_size(&a.size).map_err(|e| CliError::Usage(format!("--size {e}")))?;
    let bytes = width as u64 * height as u64 * RENDER_BYTES_PER_PIXEL;
    if bytes > RENDER_MAX_BYTES && !a.allow_large {
        return Err(CliError::Usage(format!(
            "--size {width}x{height}: the renderer needs about {:.1} GiB of memory (limit {} \
             GiB); choose a smaller size, or --allow-large to go on",
            bytes as f64 / (1u64 << 30) as f64,
            RENDER_MAX_BYTES >> 30
        )));
    }
    let view = parse_view(&a.view).map_err(|e| CliError::Usage(format!("--view {e}")))?;
    let color = a.color;
    if !(a.splat_scale.is_finite() && a.splat_scale > 0.0 && a.splat_scale <= 1000.0) {
        return Err(CliError::Usage(format!(
            "--splat-scale {}: a positive number up to 1000",
            a.splat_scale
        )));
    }
    check_outputs(&[&a.surface], &[Output::new("-o", &a.output)])?;
    check_png(&a.output)?;
    if a.output.as_os_str() == "-" {
        o.stdout_taken = true;
    }
    let mut src = Source::open(&a.surface)?;
    let vtp = Format::of(&mut src, None).ok() == Some(Format::Vtp);
    let cloud = SurfaceCloud::read_from(&mut src, &a.value)?;
    let name = src.name().display().to_string();
    // A mesh's faces (read again from the file; from standard input, points only).
    let faces = if a.surface.as_os_str() == "-" {
        None
    } else if vtp {
        isoscatter::io::read_vtp_faces(&a.surface)?
    } else {
        isoscatter::io::read_ply_faces(&a.surface)?
    };
    if cloud.normals.is_none() && faces.is_none() {
        o.warn(&format!("{name}: no nx ny nz: drawn without shading"));
    }
    if color == ColorMode::Value && cloud.values.is_none() {
        o.warn(&format!(
            "{name}: no vertex property `{}`: one colour for all",
            a.value
        ));
    }
    let ro = RenderOptions {
        width,
        height,
        view,
        color,
        splat_scale: a.splat_scale,
        ..Default::default()
    };
    let img = match &faces {
        Some(f) => crate::render::render_mesh(&cloud, f, &ro),
        None => render(&cloud, &ro),
    };
    img.write_png(&a.output)
        .map_err(|e| CliError::write(&a.output, e))?;
    let what = match &faces {
        Some(f) => format!("{} triangles", f.len()),
        None => format!("{} points", cloud.len()),
    };
    o.say(&format!(
        "{}: {what} rendered, {width}×{height}",
        a.output.display()
    ));
    Ok(())
}

/// Refuses a picture path whose extension is not `.png` (the only format `render` writes);
/// `-`, special files and paths without extension are written as PNG.
///
/// # Errors
/// [`CliError::Usage`] naming the extension.
pub fn check_png(path: &Path) -> Result<(), CliError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if !e.eq_ignore_ascii_case("png") && !is_special(path) => {
            Err(CliError::Usage(format!(
                "-o {}: render writes PNG pictures, not .{e}: name the file .png",
                path.display()
            )))
        }
        _ => Ok(()),
    }
}
