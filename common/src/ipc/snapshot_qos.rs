//! The snapshot service's QoS, shared by publisher and subscriber so that whichever starts
//! first creates the service the other one expects, and its worst-case memory size.
#![warn(missing_docs)]

use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use super::names::service_name;
use super::{IpcError, IpcNode};
use crate::snapshot::SnapshotHeader;

/// Latest-wins settings of the snapshot service (docs/WIRE.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SnapshotQos {
    /// Routers (and tools) that may subscribe at once. Every subscriber costs
    /// `buffer + borrowed` samples of full snapshot size in the worst case.
    pub max_subscribers: usize,
    /// Samples a subscriber may hold at once; 3 so a router keeps the last verified snapshot
    /// (its fallback while the blocks of the one in use are checked), the one in use, and a
    /// newer one pending.
    pub subscriber_max_borrowed: usize,
    /// Samples the publisher may have on loan at once.
    pub publisher_max_loaned: usize,
    /// Nodes that may open the service.
    pub max_nodes: usize,
}

impl Default for SnapshotQos {
    fn default() -> Self {
        SnapshotQos {
            max_subscribers: 4,
            subscriber_max_borrowed: 3,
            publisher_max_loaned: 2,
            max_nodes: 16,
        }
    }
}

/// History of one sample: a late subscriber gets the latest snapshot at once.
pub const HISTORY: usize = 1;
/// One buffered sample per subscriber with safe overflow: a newer snapshot replaces an unread
/// older one (latest wins), the publisher never blocks on a slow router.
pub const BUFFER: usize = 1;
/// Bytes per sample besides the payload allowed for iceoryx2's own header, the 128-byte user
/// header and alignment (the real figure is well below; this only feeds the /dev/shm check).
const SAMPLE_OVERHEAD: u64 = 4096;
/// Management segments, connections, event services (generous).
const SERVICE_OVERHEAD: u64 = 4 << 20;

impl SnapshotQos {
    /// Samples in the publisher's data segment, iceoryx2's formula:
    /// `max_subscribers * (buffer + borrowed) + history + max_loaned`.
    pub fn samples(&self) -> u64 {
        (self.max_subscribers * (BUFFER + self.subscriber_max_borrowed)
            + HISTORY
            + self.publisher_max_loaned) as u64
    }

    /// Upper bound of the shared memory one publisher of `n_values` floats needs.
    pub fn worst_case_bytes(&self, n_values: usize) -> u64 {
        let sample = (n_values as u64)
            .saturating_mul(4)
            .saturating_add(SAMPLE_OVERHEAD);
        sample
            .saturating_mul(self.samples())
            .saturating_add(SERVICE_OVERHEAD)
    }

    pub(crate) fn open_or_create(
        &self,
        node: &IpcNode,
        name: &str,
    ) -> Result<PortFactory<ipc::Service, [f32], SnapshotHeader>, IpcError> {
        node.service_builder(&service_name(name)?)
            .publish_subscribe::<[f32]>()
            .user_header::<SnapshotHeader>()
            .history_size(HISTORY)
            .subscriber_max_buffer_size(BUFFER)
            .enable_safe_overflow(true)
            .subscriber_max_borrowed_samples(self.subscriber_max_borrowed)
            .max_publishers(1)
            .max_subscribers(self.max_subscribers)
            .max_nodes(self.max_nodes)
            .open_or_create()
            .map_err(|e| IpcError::service(name, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_case_follows_the_sample_formula() {
        let q = SnapshotQos::default();
        assert_eq!(q.samples(), 4 * (1 + 3) + 1 + 2);
        let b = q.worst_case_bytes(10_000_000);
        assert!((19 * 40_000_000..19 * 40_000_000 + (64 << 20)).contains(&b));
        assert_eq!(q.worst_case_bytes(usize::MAX), u64::MAX);
    }
}
