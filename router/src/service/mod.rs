//! `tdroute-router run`: the route service (docs/CLI.md, docs/WIRE.md).
//!
//! - [`RouterCore`]: snapshot validation and hand-over, route answers, active routes and their
//!   replanning on a pool of worker threads (`pool.rs`, beside the requests, see `core.rs`),
//!   status — no transport, no allocation after warm-up.
//! - Memory safety by construction: the workers hold `Arc`s of the network, the snapshot with
//!   its preparation, and the pass state (`current.rs`, `core.rs`); the one `unsafe` block
//!   runs the engine's borrowed preparation closures on the pool and blocks until they are done
//!   (`pool/scoped.rs`).
//! - [`event_loop::run`]: the iceoryx2 ports and the WaitSet loop around it.
//!
//! Time: a request that departs "now" departs at the current snapshot's `t0` (the predictor's
//! simulation time when it rolled the snapshot out); explicit departures are on the same
//! simulation clock. Tracked routes move on as described in [`active`].

#![warn(missing_docs)]

mod active;
pub mod admission;
pub mod config;
pub mod core;
mod current;
pub mod event_loop;
mod holder;
pub mod log;
mod pool;
mod preparer;
pub mod profile;
pub mod stats;

pub use self::core::{
    PassEnd, RouterCore, SnapshotOffer, SnapshotOutcome, UpdateSource, Withdrawal,
};
#[doc(hidden)]
pub use active::{Outcome, Slot};
pub use config::ServiceConfig;
pub use holder::{OwnedSnapshot, SnapshotHolder};
