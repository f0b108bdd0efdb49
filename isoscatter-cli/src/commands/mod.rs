//! The subcommands, one file each with its own arguments: `extract`, `demo`, `render` and
//! `info`.

pub(crate) mod demo;
pub(crate) mod extract;
pub(crate) mod info;
pub(crate) mod render;
