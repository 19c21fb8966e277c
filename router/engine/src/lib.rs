//! tdroute-engine: time-dependent routing on one predicted travel-time snapshot.
//!
//! Build a [`RoutingNetwork`] once per network, a [`PreparedSnapshot`] once per snapshot, and
//! one [`Router`] per thread; [`Router::route`] answers a query in one of the three [`Mode`]s
//! (docs/ROUTING.md) into a reusable [`Route`]. The crate is the network-side and snapshot-side
//! routing structures (chains, landmarks, the core graph's hierarchy) and the one search loop.
//!
//! It must not depend on IPC (iceoryx2), a command line, plotting, or threads of its own: a
//! caller that wants per-snapshot preparation in parallel passes its own workers in
//! ([`Parallel`]). It is usable as a library on a snapshot file (`tdroute_common::save`).

// Unsafe code only in `prefetch` (a cache hint), which allows it for itself.
#![deny(unsafe_code)]

mod chains;
pub mod drive;
pub mod eval;
pub mod heap;
mod hierarchy;
mod horizon;
pub mod landmarks;
mod prefetch;
mod prepared;
mod route;
mod routing_network;
mod search;
#[cfg(test)]
mod test_networks;

pub use prepared::{Parallel, PreparedBuffers, PreparedSnapshot, Serial, MAX_WORKERS};
pub use route::{Route, RouteError};
pub use routing_network::{LowerBoundSource, RoutingNetwork};
pub use search::{Router, TargetDistances};
pub use tdroute_common::Mode;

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
