//! The bridge to the isosurface pipeline (`isoscatter::extract`): data and parameters in,
//! streamed PLY files, a report and a Table 1 row out.

use std::path::PathBuf;

use isoscatter::core::{Params, ScatteredData};

use crate::error::CliError;

/// One extraction: the data, the isovalues and where each surface goes.
#[derive(Debug)]
pub struct Job<'a> {
    /// The validated data.
    pub data: &'a ScatteredData,
    /// The isovalues, one output file each.
    pub isovalues: Vec<f64>,
    /// One output path per isovalue.
    pub outputs: Vec<PathBuf>,
    /// Where to write the projected triangle soup, if asked.
    pub mesh: Option<PathBuf>,
    /// The method's parameters.
    pub params: Params,
    /// Draw progress bars.
    pub progress: bool,
}

/// What an extraction produced.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Points written per isovalue.
    pub points: Vec<u64>,
    /// The pipeline's report, machine readable.
    pub report: serde_json::Value,
    /// The paper's Table 1 columns for this run, as one line of text.
    pub table1: String,
}

/// Runs the pipeline.
///
/// # Errors
/// [`CliError::NotAvailable`] until the contouring pipeline (`isoscatter::extract`) exists in
/// this build; afterwards pipeline and write errors.
pub fn run(job: &Job<'_>) -> Result<Outcome, CliError> {
    let _ = job;
    Err(CliError::NotAvailable(
        "isosurface extraction is not available yet in this build: the contouring pipeline \
         (isoscatter::extract) has not landed; `info` and `render` work"
            .into(),
    ))
}
