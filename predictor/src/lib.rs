//! tdroute-predictor: the paper's traffic model and its horizon rollout into snapshots, the
//! producer side of the pipeline (docs/ARCHITECTURE.md). It simulates vehicles on a road
//! network, rolls a copy of the live state forward over the horizon and publishes the result
//! as a snapshot over iceoryx2 (or writes it to a file). It depends on `tdroute-common` (with
//! `ipc`) only, and must not depend on the router, the routing engine or the client: the
//! snapshot is the one contract between the two sides.
//!
//! - [`ModelConfig`]: every parameter (TOML, documented defaults in docs/CONFIG.md).
//! - [`Simulation`]: the live traffic state and its step (docs/MODEL.md).
//! - [`Predictor`]: rolls a copy of the state over the horizon into a snapshot.
//! - [`publisher`]: the live loop of `run`, publishing snapshots over iceoryx2.
//! - [`cli`]: the `tdroute-predictor` subcommands (`main.rs` only dispatches).

#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod cli;
pub mod config;
pub mod model_tables;
pub mod predictor;
pub mod probe;
pub mod publisher;
pub mod simulation;
pub mod speed_law;
pub mod turn;

pub use config::{ConfigError, InflowConfig, ModelConfig, VehicleCategory};
pub use predictor::Predictor;
pub use simulation::{NextArc, Simulation, StepCounters};
pub use speed_law::{SpeedLaw, TrafficState};
pub use turn::TurnTransform;
