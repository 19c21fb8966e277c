//! The transport between predictor, router and clients: iceoryx2 0.10 shared memory
//! (docs/ARCHITECTURE.md, docs/WIRE.md).
//!
//! - [`SnapshotPublisher`] / [`SnapshotSubscriber`]: latest-wins `[f32]` snapshots with the
//!   [`crate::SnapshotHeader`] as user header, written and read in place.
//! - [`RouteServer`] / [`RouteClient`], [`StatusServer`] / [`StatusClient`]: request-response.
//! - [`ReplanPublisher`] / [`ReplanSubscriber`]: replan updates of tracked routes.
//! - [`Waiter`]: WaitSet over event listeners with a timeout, optionally plus a [`WakeReceiver`]
//!   that threads of this process wake it with (`wakeup.rs`).
//!
//! Allocation (measured by `tests/ipc_alloc.rs`): receiving, draining events and notifying do
//! not allocate; each loan (snapshot, replan update, request, response) and each request a
//! server takes makes exactly one small `Arc` allocation inside iceoryx2 0.10; a [`Waiter`]
//! wake-up with events allocates one `Vec` inside iceoryx2's WaitSet.
//!
//! Every service name comes from [`ServiceNames`] (prefix + network). All ports are for
//! `ipc::Service` (single-threaded ports: keep them on the thread that created them).

pub mod clients;
pub mod error;
pub mod events;
pub mod handoff;
pub mod log;
pub mod names;
pub mod node;
pub mod replan;
pub mod rpc;
pub mod shm;
pub mod snapshot_pub;
pub mod snapshot_qos;
pub mod snapshot_sub;
pub mod wait;
pub mod wakeup;

pub use crate::clock::now_ns;
pub use clients::{EventQos, Side, DEFAULT_MAX_CLIENTS, MAX_CLIENTS_LIMIT};
pub use error::IpcError;
pub use names::{resolve_prefix, ServiceNames, DEFAULT_PREFIX, PREFIX_ENV};
pub use node::{cleanup_dead_nodes, create_node, existing_services, set_log_level_warn, IpcNode};
pub use replan::{ReplanLoan, ReplanPublisher, ReplanQos, ReplanSample, ReplanSubscriber};
pub use rpc::{
    Pending, Reply, RouteClient, RouteServer, RpcClient, RpcQos, RpcRequest, RpcServer,
    StatusClient, StatusServer, ZeroValid,
};
pub use snapshot_pub::{Published, SnapshotLoan, SnapshotPublisher};
pub use snapshot_qos::SnapshotQos;
pub use snapshot_sub::{SnapshotSample, SnapshotSubscriber};
pub use wait::{Waiter, Wake};
pub use wakeup::{wake_pair, WakeReceiver, WakeSender};
