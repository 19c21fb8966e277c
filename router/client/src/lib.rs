//! tdroute-client: what another process needs to use a running router (`tdroute-router run`):
//! connect, ask for a route, track it (keep it active), receive its replan updates, cancel it,
//! read the router's status. The CLI's `ask`, `status` and `cancel` are thin layers over it.
//!
//! It is the wire types and iceoryx2 (both from `tdroute-common` with its `ipc` feature) and
//! nothing else: it must not depend on the routing engine, the service, a command-line parser,
//! plotting or progress bars, so that an in-vehicle program that only asks for routes compiles
//! little. Its normal dependency tree is **66 crates in all** (itself, `tdroute-common`, the
//! `iceoryx2` family, `thiserror`, and what those need: `serde`, `toml`, `flate2`, `crc32fast`,
//! `libc`, ...), counted with
//!
//! ```text
//! cargo tree -p tdroute-client -e normal --prefix none | sed 's/ (\*)$//' | sort -u | wc -l
//! ```
//!
//! A test (`tests/dependencies.rs`) fails if clap, plotters, indicatif or the engine enter that
//! tree, and if the count above is no longer true.
//!
//! Without the network's name, [`RouterClient::discover`] connects to the one router running
//! under a prefix ([`running_routers`] lists them). A router with admission control may refuse
//! to track one more route (status `capacity`, [`Answer::refused_for_capacity`]); how many it
//! takes is [`RouterClient::capacity`].
//!
//! ```no_run
//! use tdroute_client::{Query, RouterClient};
//! let mut c = RouterClient::connect("tdroute", "city").unwrap();
//! let a = c.ask(&Query::new(0, 42)).unwrap();
//! println!("arrive {} via {:?}", a.response.arrival_s, a.response.path.as_slice());
//! ```

#![forbid(unsafe_code)]

mod capacity;
mod connection;
mod error;
mod query;

pub use capacity::Capacity;
pub use connection::{Answer, CancelOutcome, RouterClient, Update, DEFAULT_TIMEOUT};
pub use error::ClientError;
pub use query::Query;
/// The networks of the routers running under a prefix (re-exported from the transport).
pub use tdroute_common::ipc::names::running_routers;
