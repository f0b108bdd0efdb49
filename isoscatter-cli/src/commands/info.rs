//! `isoscatter info`: what a data file holds (points, extent, values, duplicates) and what the
//! method will make of it (the binning grid, suggested isovalues).

use clap::Args;

use isoscatter::core::Params;
use isoscatter::io::Source;

use crate::args::{load, InputArgs};
use crate::data_info::DataInfo;
use crate::error::CliError;
use crate::out::Out;

/// `info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// Input.
    #[command(flatten)]
    pub input: InputArgs,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn run(a: InfoArgs, o: &mut Out<'_>) -> Result<(), CliError> {
    let mut src = Source::open(&a.input.input)?;
    if crate::plane::wants_2d(&a.input, &mut src)? {
        return crate::plane::info(&a.input, &mut src, a.json, o);
    }
    let data = load(&a.input, &mut src, o)?;
    let i = DataInfo::new(&data, &Params::default()).map_err(CliError::Params)?;
    if a.json {
        let s = serde_json::to_string_pretty(&i).expect("plain data serializes");
        let _ = writeln!(o.out, "{s}");
    } else {
        let _ = write!(o.out, "{}", i.to_text());
    }
    Ok(())
}
