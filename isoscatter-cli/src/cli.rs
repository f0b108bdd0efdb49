//! The command line's entry points: [`run`] and [`run_with`] parse the arguments (clap), run
//! the subcommand (each in its own file under `commands/`, with its own arguments) and turn
//! the outcome into an exit code.

use std::ffi::OsString;
use std::io::Write;

use clap::{Parser, Subcommand};

use crate::commands::demo::DemoArgs;
use crate::commands::extract::ExtractArgs;
use crate::commands::info::InfoArgs;
use crate::commands::render::RenderArgs;
use crate::commands::{demo, extract, info, render};
use crate::error::CliError;
use crate::out::Out;

/// Isosurfaces from large 3D scattered data (Co, Hamann, Joy et al. 2005): local
/// tetrahedrizations that cover the domain, point-based contouring of MPU-blended Hardy RBFs.
#[derive(Debug, Parser)]
#[command(name = "isoscatter", version, about, long_about = None)]
pub struct Cli {
    /// Print nothing but errors.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// Print more: -v the timings (the paper's Table 1 row) and the counts of each stage;
    /// -vv also the parameters, the local fits, the contouring's drops by reason and the
    /// lattice.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once per process
pub enum Command {
    /// Extract the isosurface of each isovalue into a PLY or VTP file of points with normals,
    /// and the welded mesh (for 2D `x,y,value` data: the isolines into CSV, and contour maps).
    Extract(ExtractArgs),
    /// Generate the buckyball data set, extract its surface, render it, print the Table 1 row.
    Demo(DemoArgs),
    /// Render a point-based surface (PLY with normals) into a PNG picture.
    Render(RenderArgs),
    /// Describe a data file: points, extent, values, duplicates, binning grid.
    Info(InfoArgs),
}

/// Runs the command line `args` (the first item is the program name) with the process's
/// stdout and stderr; returns the exit code (0 done, 1 failure, 2 usage). Usage messages are
/// coloured only when the stream they go to is a terminal and `NO_COLOR` is not set.
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    use std::io::IsTerminal;
    let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    let color = [
        !no_color && std::io::stdout().is_terminal(),
        !no_color && std::io::stderr().is_terminal(),
    ];
    let (mut o, mut e) = (std::io::stdout(), std::io::stderr());
    run_colored(args, &mut o, &mut e, color)
}

/// [`run`] with the messages written to `out` and `err` (never coloured).
pub fn run_with<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    run_colored(args, out, err, [false, false])
}

/// [`run_with`], colouring the usage messages on `out` and `err` as `color` says.
fn run_colored<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write, color: [bool; 2]) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let styled = e.render();
            let text = if color[usize::from(code != 0)] {
                styled.ansi().to_string()
            } else {
                styled.to_string()
            };
            let _ = if code == 0 {
                write!(out, "{text}")
            } else {
                write!(err, "{text}")
            };
            return code;
        }
    };
    let mut o = Out {
        out,
        err,
        quiet: cli.quiet,
        verbose: cli.verbose,
        stdout_taken: false,
    };
    match dispatch(cli.command, &mut o) {
        Ok(()) => 0,
        Err(e) => {
            let _ = writeln!(o.err, "isoscatter: error: {e}");
            // the whole cause chain, skipping causes already spelled out by the line before
            let mut last = e.to_string();
            let mut src = std::error::Error::source(&e);
            while let Some(s) = src {
                let text = s.to_string();
                if !last.contains(&text) {
                    let _ = writeln!(o.err, "  caused by: {text}");
                }
                last = text;
                src = s.source();
            }
            e.exit_code()
        }
    }
}

fn dispatch(cmd: Command, o: &mut Out<'_>) -> Result<(), CliError> {
    match cmd {
        Command::Info(a) => info::run(a, o),
        Command::Render(a) => render::run(a, o),
        Command::Extract(a) => extract::run(a, o),
        Command::Demo(a) => demo::run(a, o),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::args::params;
    use isoscatter::core::{HardyConstant, Normalization, Params};

    #[test]
    fn every_param_reaches_params() {
        let cli = Cli::try_parse_from([
            "isoscatter",
            "extract",
            "a.csv",
            "--iso",
            "-0.5",
            "-o",
            "o.ply",
            "--alpha",
            "0.8",
            "--hardy-nn",
            "0.815",
            "--max-rbf-points",
            "60",
            "--min-rbf-points",
            "10",
            "--newton-tol",
            "0.001",
            "--newton-max-iterations",
            "30",
            "--binning-level",
            "5",
            "--stencil-width",
            "4",
            "--spacing",
            "2",
        ])
        .unwrap();
        let Command::Extract(a) = cli.command else {
            panic!("extract expected")
        };
        assert_eq!(a.iso, vec![-0.5]);
        let norm = Normalization {
            origin: isoscatter::core::Point3::origin(),
            scale: 0.25,
        };
        let p = params(&a.params, &norm).unwrap();
        assert_eq!(p.alpha, 0.8);
        assert_eq!(p.hardy_c, HardyConstant::NearestNeighbour(0.815));
        assert_eq!(p.max_rbf_points, 60);
        assert_eq!(p.min_rbf_points, 10);
        assert_eq!(p.newton_tol, 0.001);
        assert_eq!(p.newton_max_iterations, 30);
        assert_eq!(p.binning.level, Some(5));
        assert_eq!(p.stencil_width, 4);
        assert_eq!(p.spacing, Some(0.5), "2 input units at scale 0.25");
        let d = Cli::try_parse_from([
            "isoscatter",
            "extract",
            "a.csv",
            "--iso",
            "1",
            "-o",
            "o.ply",
        ])
        .unwrap();
        let Command::Extract(d) = d.command else {
            panic!("extract expected")
        };
        assert_eq!(params(&d.params, &norm).unwrap(), Params::default());
        let d = Cli::try_parse_from([
            "isoscatter",
            "extract",
            "a.csv",
            "--iso",
            "1",
            "-o",
            "o.ply",
            "--paper",
        ])
        .unwrap();
        let Command::Extract(d) = d.command else {
            panic!("extract expected")
        };
        assert_eq!(params(&d.params, &norm).unwrap(), Params::paper());
    }
}
