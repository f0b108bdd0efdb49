//! Fuzz target: the NumPy `.npy` reader on arbitrary bytes, as the command reads a
//! file. Any input must give points or an `InputError`, never a panic, and a table whose
//! columns agree.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    isoscatter_cli::fuzz::check(isoscatter::io::Format::Npy, data);
});
