//! Fuzz target: the VTK reader on arbitrary bytes, as the command reads a file (byte order
//! mark skipped, lines bounded). Any input must give points or an `InputError`, never a panic,
//! and a table whose columns agree. The 2D reader of the same format runs too where it exists.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    isoscatter_cli::fuzz::check(isoscatter::io::Format::Vtk, data);
});
