//! tdroute-common: everything the predictor, the router and their clients share, and the
//! bottom of the crate graph (docs/ARCHITECTURE.md, "Crates"). The only thing the two processes
//! exchange is a [`snapshot`]: a predicted travel time for every arc of one
//! [`network::RoadNetwork`] and every future time slot. Both sides load the same network (named
//! by a [`spec::NetworkSpec`], read by [`load`]) and agree on it through its fingerprint. This
//! crate must not depend on the routing engine, the route service, the predictor or any command
//! line: they all depend on it. iceoryx2 enters only behind the `ipc` feature (off by default),
//! which adds the shared-memory transport (`ipc`) and the request, response, replan and status
//! payloads (`wire`); a user of the network and snapshot types alone (the routing engine, a
//! tool reading snapshot files) leaves it off and does not build iceoryx2.

pub mod alloc_count;
pub mod bounded;
pub mod category;
pub mod clock;
pub mod data;
pub mod error;
#[cfg(feature = "ipc")]
pub mod ipc;
pub mod load;
pub mod mode;
pub mod network;
pub mod pair_csv;
pub mod save;
pub mod snapshot;
pub mod spec;
pub mod stats;
pub mod subset;
pub mod traverse;
#[cfg(feature = "ipc")]
pub mod wire;

pub use category::{Category, CategoryTable};
pub use error::LoadError;
pub use mode::Mode;
pub use network::{ArcId, CoordSystem, NetworkBuilder, NodeId, RoadNetwork};
pub use snapshot::{Snapshot, SnapshotError, SnapshotHeader, SnapshotView};
pub use spec::NetworkSpec;
