//! The pictures of the paper reproduction (docs/RESULTS.md), each written as PNG and SVG, and
//! the scaffold they share with the latency histogram of `measure`.
//!
//! One file per kind of picture; each builds a [`Figure`] from files other commands wrote (the
//! per-pair CSV and the summary CSV of `eval`, a network and a snapshot) and draws it with the
//! helpers of [`chart`] (fonts, text sizes, axes, legend, colours, output), so the plotters
//! set-up is written once; [`render`] draws it on both backends.

pub mod chart;
pub mod font;
pub mod lambda_grid;
pub mod latency;
pub mod network_map;
pub mod savings;
pub mod table;

pub use chart::{render, viridis, DrawResult, Figure};
