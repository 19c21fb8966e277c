//! Client library of a running router (`tdroute-router run`): connect, ask, track (keep a route
//! active), receive replan updates, cancel a tracked route, status. The CLI's `ask` and `status` are thin layers over it.
//!
//! ```no_run
//! use tdroute_router::client::{Query, RouterClient};
//! let mut c = RouterClient::connect("tdroute", "city").unwrap();
//! let a = c.ask(&Query::new(0, 42)).unwrap();
//! println!("arrive {} via {:?}", a.response.arrival_s, a.response.path.as_slice());
//! ```

mod connection;
mod error;
mod query;

pub use connection::{Answer, CancelOutcome, RouterClient, Update, DEFAULT_TIMEOUT};
pub use error::ClientError;
pub use query::Query;
