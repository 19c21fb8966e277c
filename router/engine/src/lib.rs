//! tdroute-engine: time-dependent routing on one predicted travel-time snapshot.
//!
//! Build a [`RoutingNetwork`] once per network, a [`PreparedSnapshot`] once per snapshot, and
//! one [`Searcher`] per thread; [`Searcher::route`] answers a [`TdQuery`] in one of the three
//! [`Mode`]s (docs/ROUTING.md) into a reusable [`Route`]. The crate is the network-side and
//! snapshot-side routing structures (chains, landmarks, the core graph and its hierarchy) and
//! the one search loop.
//!
//! It must not depend on IPC (iceoryx2), a command line, plotting, or threads of its own: a
//! caller that wants per-snapshot preparation in parallel passes its own workers in
//! ([`Parallel`]). It is usable as a library on a snapshot file (read with
//! `tdroute_common::Snapshot::read_file`, validated, then prepared).
//!
//! Departures are accepted within [`MAX_DEPARTURE_OFFSET_S`] of the snapshot's start, and
//! every time is computed relative to that start, so the precision of an answer does not
//! depend on the absolute clock (docs/ROUTING.md, "Departure range").
//!
//! **Capacities.** Where a capacity is fixed by design the structure is fixed-capacity
//! (`heapless`): the core graph's landmark sets (at most 16, `core_graph.rs`), the per-worker
//! pieces and heaps of a preparation (at most [`MAX_WORKERS`], `parallel.rs`), and a query's
//! copy of its target's landmark distances (a fixed array). The rest grows with its input and
//! is sized once, then reused, so a query allocates nothing after warm-up: per-node and
//! per-arc tables have the network's size (known only when it is loaded), the search heap
//! grows to the largest frontier seen (bounded by the arcs, far below them in practice, so a
//! fixed capacity would be either huge or a limit on what can be routed), a route's vectors
//! grow to the longest route seen (a network's routes have no design bound; the service bounds
//! what it keeps per tracked route itself), and per-snapshot tables have the snapshot's size.

// Unsafe code only in `prefetch` (a cache hint), which allows it for itself.
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod cch;
mod cch_potential;
mod chains;
mod core_graph;
pub mod cost;
mod departure;
mod dissection;
mod distances;
mod flow_cut;
pub mod heap;
mod hierarchy;
mod horizon;
pub mod landmarks;
pub mod order_cache;
mod parallel;
mod prefetch;
mod prepared;
mod query;
mod replay;
mod route;
mod routing_network;
mod search;
#[cfg(test)]
mod test_networks;
pub mod traverse;

pub use departure::{relative_departure, MAX_DEPARTURE_OFFSET_S};
pub use distances::TargetDistances;
pub use order_cache::OrderCacheUse;
pub use parallel::{Parallel, Serial, MAX_WORKERS};
pub use prepared::{Prepared, PreparedSnapshot, SpareTables};
pub use query::TdQuery;
pub use route::{Route, RouteError};
pub use routing_network::{CorePotential, LowerBoundSource, RoutingNetwork};
pub use search::Searcher;
pub use tdroute_common::Mode;

#[cfg(test)]
mod tests {
    /// Shared across threads: one per network, one per snapshot; `Searcher` moves into a
    /// thread.
    #[test]
    fn shared_types_are_send_and_sync() {
        fn send_sync<T: Send + Sync>() {}
        fn send<T: Send>() {}
        send_sync::<super::RoutingNetwork>();
        send_sync::<super::PreparedSnapshot<'static>>();
        send_sync::<super::Prepared<tdroute_common::Snapshot>>();
        send::<super::Searcher>();
    }
}
