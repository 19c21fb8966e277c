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
//!
//! # Unsafe code
//!
//! The crate denies `unsafe_code`; these modules allow it for themselves, each block with a
//! `SAFETY:` comment, and each exports only safe functions:
//!
//! | module | what | invariant (where it is upheld) |
//! | --- | --- | --- |
//! | `clock` | `clock_gettime` | a valid out-pointer to a local `timespec` |
//! | `alloc_count` | `GlobalAlloc` for the counting allocator | every call forwarded unchanged to `System` |
//! | `snapshot::bytes` | byte views of the header and payload, header from bytes | `repr(C)` plain data without padding (size asserted at compile time, offsets by a test); any bit pattern is a valid header |
//! | `wire::zeroable` | `Zeroable` (all-zero bytes are a valid value), `boxed_zeroed` | implemented only for the padding-free integer/float wire structs |
//! | `wire::layout` | iceoryx2's `ZeroCopySend::type_name` | calling it has no precondition (only implementing it has) |
//! | `ipc::snapshot_pub` | the loaned snapshot sample: header and payload borrowed apart, payload `assume_init` | disjoint regions of one sample; every payload value written by this publisher before it is read (zeroed once per sample, tracked by address) |
//! | `ipc::snapshot_sub` | `SnapshotSample` is `Send + Sync` | only shared reads of the sample's fixed bytes cross threads; off its receiving thread a drop leaks the sample instead of touching iceoryx2's single-threaded state |
//! | `ipc::rpc`, `ipc::replan` | zeroed response/update loans, `assume_init` | the payload types are all-zero-valid plain data, zeroed before use |
//! | `ipc::wait` | the WaitSet's attachment guards borrow the WaitSet they live beside | the WaitSet sits behind a raw pointer from `Box::leak` that never moves and is freed after every guard |
//! | `ipc::shm` | `statvfs` | a NUL-terminated path and a zeroed out-struct |
//! | `process` | `kill(SIGTERM)` of a child, `kill(SIGKILL)` of a child's group, `setpriority` | integers only; each `kill` refuses ids that would name the caller's group or every process |
//! | `realtime` | `mlockall`, `mallopt`, `sched_{set,get}scheduler`, `sched_{set,get}affinity`, `getrusage`, `getrlimit` | integers, or valid out-pointers to zeroed locals; CPU numbers checked below `CPU_SETSIZE` before `CPU_SET`; every call acts on the calling thread or process |
//!
//! Everything else, and the crates above this one (the engine, the service, the client, the
//! predictor), builds on these safe interfaces; see docs/ARCHITECTURE.md.

#![deny(unsafe_code)]
#![warn(missing_docs)]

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
pub mod output;
pub mod pair_csv;
pub mod process;
pub mod realtime;
pub mod realtime_profile;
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
