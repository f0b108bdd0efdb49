//! [`Out`]: where a command's messages go (standard output or error), and how many (`-q`,
//! `-v`, `-vv`).

use std::io::Write;

/// Where messages go, and how many.
pub(crate) struct Out<'a> {
    pub(crate) out: &'a mut dyn Write,
    pub(crate) err: &'a mut dyn Write,
    pub(crate) quiet: bool,
    pub(crate) verbose: u8,
    /// An output goes to standard output: messages go to `err` instead.
    pub(crate) stdout_taken: bool,
}

impl Out<'_> {
    pub(crate) fn say(&mut self, s: &str) {
        if !self.quiet {
            let w = if self.stdout_taken {
                &mut *self.err
            } else {
                &mut *self.out
            };
            let _ = writeln!(w, "{s}");
        }
    }
    pub(crate) fn note(&mut self, s: &str) {
        if !self.quiet && self.verbose > 0 {
            let _ = writeln!(self.err, "{s}");
        }
    }
    /// A message for `-vv`.
    pub(crate) fn detail(&mut self, s: &str) {
        if !self.quiet && self.verbose > 1 {
            let _ = writeln!(self.err, "{s}");
        }
    }
    pub(crate) fn warn(&mut self, s: &str) {
        if !self.quiet {
            let _ = writeln!(self.err, "isoscatter: warning: {s}");
        }
    }
}
