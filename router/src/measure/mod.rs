//! Pipeline latency measurement: `tdroute-router measure` and `launch_scripts/latency.sh`
//! (docs/CLI.md, docs/BENCHMARKS.md "Pipeline").
//!
//! - [`pipeline`]: predictor + router processes under the run's own service prefix, driven by
//!   [`load`] (tracked routes plus paced asks), every stage collected into [`report::StageRow`]s.
//! - [`handoff_bench`]: snapshot hand-off 4 KB vs 40 MB against a Unix-socket baseline, with the
//!   control cases that explain the difference (`--bench`).
//! - [`report`] (table, JSON, CSV) and [`plot`] (the PNG histogram).
//! - [`stress`]: `--stress`, the pipeline without and with the real-time profile next to a
//!   competing load, compared (with the built-in [`stress::Burner`] as that load if asked).
//!
//! The router crate does not depend on the predictor crate: the predictor is started as a
//! process (`tdroute-predictor` beside this executable unless told otherwise).

pub mod handoff_bench;
pub mod load;
pub mod pipeline;
pub mod plot;
pub mod procs;
pub mod report;
pub mod stress;
