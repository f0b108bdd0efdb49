//! The values of the command line's enumerated options, each a [`clap::ValueEnum`] (so that
//! `--help` lists them and a wrong one is a usage error naming the accepted ones), and their
//! translations into the library's types.

use clap::ValueEnum;

use isoscatter::core::DuplicatePolicy;
use isoscatter::interp::Kernel;
use isoscatter::io::{Format, Precision};
use isoscatter::Domain;

/// `--format`: the input's format, overriding its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Comma-separated values with a header line.
    Csv,
    /// Tab-separated values with a header line.
    #[value(alias = "tab")]
    Tsv,
    /// Whitespace-separated numbers, a point a line.
    #[value(alias = "txt", alias = "pts")]
    Xyz,
    /// PLY, ascii or binary.
    Ply,
    /// Legacy VTK.
    Vtk,
    /// VTK XML PolyData.
    Vtp,
    /// VTK XML UnstructuredGrid.
    Vtu,
    /// NumPy array (N×4, or structured with named fields).
    Npy,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Csv => Format::Csv,
            FormatArg::Tsv => Format::Tsv,
            FormatArg::Xyz => Format::Xyz,
            FormatArg::Ply => Format::Ply,
            FormatArg::Vtk => Format::Vtk,
            FormatArg::Vtp => Format::Vtp,
            FormatArg::Vtu => Format::Vtu,
            FormatArg::Npy => Format::Npy,
        }
    }
}

/// `--duplicates`: what to do with points of equal coordinates and different values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum DuplicatesArg {
    /// Merge them into one point with the mean value.
    #[default]
    #[value(alias = "mean")]
    Average,
    /// Keep the first one.
    #[value(alias = "keep-first")]
    First,
    /// Refuse the data.
    Error,
}

impl From<DuplicatesArg> for DuplicatePolicy {
    fn from(d: DuplicatesArg) -> Self {
        match d {
            DuplicatesArg::Average => DuplicatePolicy::Average,
            DuplicatesArg::First => DuplicatePolicy::KeepFirst,
            DuplicatesArg::Error => DuplicatePolicy::Error,
        }
    }
}

/// `--kernel`: the instructions that evaluate the interpolant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum KernelArg {
    /// The fastest this CPU runs.
    #[default]
    Auto,
    /// The same results on every machine.
    Portable,
    /// AVX2 and FMA (or the best one below it that the CPU runs).
    Avx2,
    /// AVX-512 (or the best one below it that the CPU runs).
    Avx512,
}

impl From<KernelArg> for Kernel {
    fn from(k: KernelArg) -> Self {
        match k {
            KernelArg::Auto => Kernel::Auto,
            KernelArg::Portable => Kernel::Portable,
            KernelArg::Avx2 => Kernel::Avx2,
            KernelArg::Avx512 => Kernel::Avx512,
        }
    }
}

/// `--precision`: the number type of the output files, or `auto`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum PrecisionArg {
    /// `double` only where `float` would move the points by a tenth of the tolerance.
    #[default]
    Auto,
    /// Always `float` (VTP: `Float32`).
    Float,
    /// Always `double` (VTP: `Float64`).
    Double,
}

impl PrecisionArg {
    /// The fixed precision asked for, or `None` for `auto`.
    pub fn fixed(self) -> Option<Precision> {
        match self {
            PrecisionArg::Auto => None,
            PrecisionArg::Float => Some(Precision::Float),
            PrecisionArg::Double => Some(Precision::Double),
        }
    }
}

/// `--domain`: where the surface is emitted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum DomainArg {
    /// The data's bounding box.
    #[default]
    Data,
    /// The paper's covered box, half a cell to a cell beyond the data (extrapolated there).
    Covered,
}

impl From<DomainArg> for Domain {
    fn from(d: DomainArg) -> Self {
        match d {
            DomainArg::Data => Domain::DataBox,
            DomainArg::Covered => Domain::CoveredBox,
        }
    }
}

/// `demo --data`: the built-in data sets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum DataSet {
    /// 20,000 samples of a C60 density analog (files bucky.*).
    #[default]
    #[value(alias = "bucky")]
    Buckyball,
    /// 17,532 samples of a silicium lattice analog (silicium.*).
    #[value(alias = "silicon")]
    Silicium,
    /// 345,452 clustered samples of a head analog (head.*).
    Head,
    /// 2D: Franke's function on 20,000 points, isolines and contour maps (franke*.*).
    Franke,
}
