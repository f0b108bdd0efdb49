//! [`OutputFormat`]: the surface files the writers make, chosen by the output's extension;
//! an extension they do not make is an error ([`UnknownExtension`]), never PLY bytes under a
//! foreign name.

use std::path::{Path, PathBuf};

/// A surface file format the writers make.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum OutputFormat {
    /// Binary little-endian PLY (`.ply`): read by MeshLab, CloudCompare, Blender, ParaView
    /// (which keeps only the normals of its vertex properties).
    Ply,
    /// VTK XML PolyData (`.vtp`): ParaView and VTK, with every array and vertex cells.
    Vtp,
}

/// The extensions the writers make, for messages.
pub const OUTPUT_EXTENSIONS: &str = ".ply or .vtp";

/// An output path whose extension names a format the writers do not make.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "{}: isoscatter writes surfaces as {OUTPUT_EXTENSIONS}, not .{ext}{hint}",
    path.display()
)]
pub struct UnknownExtension {
    /// The path.
    pub path: PathBuf,
    /// Its extension.
    pub ext: String,
    /// What to do instead, when there is something to say.
    pub hint: &'static str,
}

impl OutputFormat {
    /// The format of an output path: `.ply` or `.vtp` (case-insensitive); PLY for `-`
    /// (standard output), for a path without extension and for special files (`/dev/null`,
    /// a FIFO).
    ///
    /// # Errors
    /// [`UnknownExtension`] for any other extension.
    ///
    /// # Examples
    /// ```
    /// use isoscatter::io::OutputFormat;
    /// assert_eq!(OutputFormat::for_path("s.vtp".as_ref()), Ok(OutputFormat::Vtp));
    /// assert_eq!(OutputFormat::for_path("-".as_ref()), Ok(OutputFormat::Ply));
    /// assert!(OutputFormat::for_path("s.obj".as_ref()).is_err());
    /// ```
    pub fn for_path(path: &Path) -> Result<Self, UnknownExtension> {
        if path.as_os_str() == "-" || path.starts_with("/dev") {
            return Ok(OutputFormat::Ply);
        }
        // a FIFO, a device: never replaced, written as PLY whatever its name
        if std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
            return Ok(OutputFormat::Ply);
        }
        let Some(ext) = path.extension().and_then(|e| e.to_str()) else {
            return Ok(OutputFormat::Ply);
        };
        match ext.to_ascii_lowercase().as_str() {
            "ply" => Ok(OutputFormat::Ply),
            "vtp" => Ok(OutputFormat::Vtp),
            e => Err(UnknownExtension {
                path: path.to_path_buf(),
                ext: ext.to_string(),
                hint: match e {
                    "vtk" | "vtu" => ": ParaView reads the .vtp file (XML PolyData)",
                    "obj" | "stl" | "off" | "gltf" | "glb" => {
                        ": MeshLab or Blender convert the .ply mesh"
                    }
                    "csv" | "txt" | "xyz" => ": 2D data (x,y,value) give isolines as CSV",
                    _ => "",
                },
            }),
        }
    }
}
