//! tdroute-router: the route service (`tdroute-router run`) and the `tdroute-router` commands.
//!
//! The service ([`service`]) receives the predictor's snapshots over iceoryx2, validates and
//! prepares each one for the engine (`tdroute-engine`), answers route requests and replans the
//! tracked routes on every new snapshot. The commands ([`cli`]) are the offline router (`route`
//! on a snapshot file), the daemon (`run`) and thin layers over the client library
//! (`tdroute-client`: `ask`, `status`, `cancel`).
//!
//! The tools only some users want (`measure`, `plot`, `eval`, and the paper's comparison behind
//! `eval`) are behind the `tools` feature, on by default; `cargo build -p tdroute-router
//! --no-default-features` builds the slim service and CLI without plotters, indicatif or rand.
//! This crate must not hold routing algorithms (they are the engine's) nor wire types (common's).

// Unsafe code only in `service::pool::scoped` (running the engine's borrowed preparation
// closures on the worker pool), which allows it for itself.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod cli;
#[cfg(feature = "tools")]
pub mod compare;
#[cfg(feature = "tools")]
pub mod measure;
#[cfg(feature = "tools")]
pub mod plot;
pub mod service;
#[cfg(feature = "tools")]
pub mod view;
