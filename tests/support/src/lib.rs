//! tdroute-test-support: what the tests that run tdroute's binaries share, so each test file
//! states only what it tests. A dev-dependency of the crates whose tests start processes
//! (`router/tests/cli.rs`, `predictor/tests/cli.rs`, the cross-process tests in `tests/`).
//!
//! - [`run`] / [`run_with_timeout`]: run a binary to the end, killed and reported if it hangs;
//!   [`code`], [`stdout`], [`stderr`] read the result.
//! - [`run_with_limits`] / [`run_limited`]: the same under a memory or file-size limit, with
//!   an [`Outcome`] that tells a clean exit from a crash.
//! - [`Scratch`]: a directory of files for one test, removed when the test ends.
//! - [`Proc`]: a long-running child (router, predictor), killed and reaped when dropped;
//!   [`Watched`]: one whose stderr lines a test waits for.
//! - [`small_snapshot`]: a valid snapshot of `builtin:small` made by the predictor.
//! - [`bin`]: where cargo put a binary of the package under test; [`prefix`]: an iceoryx2
//!   service-name prefix no other test or demo uses; [`eventually`]: poll until a condition
//!   holds or a timeout passes.
//!
//! Signals go through `tdroute_common::process`, so this crate has no unsafe code.
#![forbid(unsafe_code)]

mod bins;
mod fixture;
mod limited;
mod pipeline;
mod proc;
mod python;
mod run;
mod scratch;
mod wait;
mod watched;

pub use bins::{bin, prefix};
pub use fixture::small_snapshot;
pub use limited::{run_limited, run_with_limits, Limits, Outcome, MEMORY_LIMIT};
pub use pipeline::start_builtin_pipeline;
pub use proc::Proc;
pub use python::{checked, python_venv};
pub use run::{code, run, run_with_timeout, stderr, stdout, DEFAULT_TIMEOUT};
pub use scratch::Scratch;
pub use wait::eventually;
pub use watched::Watched;
