//! tdroute-router: time-dependent routing on predicted travel-time snapshots.
//!
//! Build a [`RoutingNetwork`] once per network, a [`PreparedSnapshot`] once per snapshot, and
//! one [`Router`] per thread; [`Router::route`] answers a query in one of the three [`Mode`]s
//! (DESIGN.md section 4) into a reusable [`Route`].

mod chains;
pub mod cli;
pub mod client;
pub mod compare;
pub mod drive;
pub mod eval;
pub mod heap;
mod hierarchy;
mod horizon;
pub mod landmarks;
pub mod measure;
mod mode;
pub mod plot;
mod prepared;
mod route;
mod routing_network;
mod search;
pub mod service;
#[cfg(test)]
mod test_networks;

pub use mode::Mode;
pub use prepared::{Parallel, PreparedBuffers, PreparedSnapshot, Serial};
pub use route::{Route, RouteError};
pub use routing_network::{LowerBoundSource, RoutingNetwork};
pub use search::{Router, TargetDistances};

#[cfg(test)]
mod tests {
    /// Shared across threads: one per network, one per snapshot; `Router` moves into a thread.
    #[test]
    fn shared_types_are_send_and_sync() {
        fn send_sync<T: Send + Sync>() {}
        fn send<T: Send>() {}
        send_sync::<super::RoutingNetwork>();
        send_sync::<super::PreparedSnapshot<'static>>();
        send::<super::Router>();
    }
}
