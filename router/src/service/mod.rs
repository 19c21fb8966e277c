//! `tdroute-router run`: the route service (docs/CLI.md, docs/WIRE.md).
//!
//! - [`RouterCore`]: snapshot validation and hand-over, route answers, active routes and their
//!   replanning on a [`pool::WorkerPool`] (beside the requests, see `core.rs`), status — no
//!   transport, no allocation after warm-up.
//! - [`event_loop::run`]: the iceoryx2 ports and the WaitSet loop around it.
//!
//! Time: a request that departs "now" departs at the current snapshot's `t0` (the predictor's
//! simulation time when it rolled the snapshot out); explicit departures are on the same
//! simulation clock. Tracked routes move on as described in [`active`].

pub mod active;
pub mod config;
pub mod core;
pub mod current;
pub mod event_loop;
pub mod holder;
pub mod log;
pub mod pool;
pub mod stats;

pub use self::core::{PassEnd, RouterCore, SnapshotOffer, SnapshotOutcome, UpdateSource};
pub use config::ServiceConfig;
pub use holder::{OwnedSnapshot, SnapshotHolder};
