//! tdroute-common: everything the predictor and the router share.
//!
//! The only thing the two processes exchange is a [`snapshot`]: a predicted travel time for every
//! arc of one [`network::RoadNetwork`] and every future time slot. Both sides load the same network
//! (named by a [`spec::NetworkSpec`]) and agree on it through its fingerprint.

pub mod alloc_count;
pub mod category;
pub mod clock;
pub mod data;
pub mod error;
pub mod ipc;
pub mod load;
pub mod network;
pub mod snapshot;
pub mod spec;
pub mod wire;

pub use category::{Category, CategoryTable};
pub use error::LoadError;
pub use network::{ArcId, CoordSystem, NetworkBuilder, NodeId, RoadNetwork};
pub use snapshot::{Snapshot, SnapshotError, SnapshotHeader, SnapshotView};
pub use spec::NetworkSpec;
