//! The marching stencil: windows of binning cells, regularization, local tetrahedrizations.
//!
//! (Work in progress.)
