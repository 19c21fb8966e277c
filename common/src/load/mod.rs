//! Network loaders. Every error names the file and line and says what was expected.

pub mod builtin;
pub mod dimacs;
pub mod profile;
pub mod sstd;
