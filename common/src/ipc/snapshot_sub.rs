//! The router's side of the snapshot service: wake on `snapshot-event`, take the newest
//! sample, read it in place.
//!
//! One of the crate's unsafe modules (see the crate docs): [`SnapshotSample`] is `Send` and
//! `Sync`, so the router's replanning threads can read a sample in place while they hold it.
#![warn(missing_docs)]
#![allow(unsafe_code)]

use std::mem::ManuallyDrop;
use std::thread::ThreadId;

use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use super::events::{snapshot_event, EventPair};
use super::names::ServiceNames;
use super::snapshot_qos::SnapshotQos;
use super::{IpcError, IpcNode};
use crate::clock::now_ns;
use crate::snapshot::{SnapshotHeader, SnapshotSource, SnapshotView};

/// A received snapshot, still in shared memory. Holding it keeps the sample borrowed (at most
/// `subscriber_max_borrowed` at once, 3 by default: the verified fallback, the one in use and the next).
///
/// It can be shared with and sent to other threads (the router's replanning workers hold it in
/// an `Arc` while they read it), although an iceoryx2 `ipc::Service` sample cannot: its
/// bookkeeping (the subscriber's shared state behind a single-threaded `Rc`) must be touched
/// on the thread that received it only. So this wrapper gives other threads nothing but the
/// sample's bytes, and a drop on another thread leaks the sample rather than release it there
/// (the router drops its samples on its event-loop thread; a leak can only happen when a
/// worker outlives the router's core, and costs one sample of the subscriber's budget).
pub struct SnapshotSample {
    sample: ManuallyDrop<Sample<ipc::Service, [f32], SnapshotHeader>>,
    received_ns: u64,
    /// The thread that received it: the only one that may release it.
    owner: ThreadId,
}

// SAFETY: what another thread can do with a `SnapshotSample` it was sent: read the header and
// payload (plain data at fixed addresses of the mapped chunk, which stays mapped and is not
// written by the publisher while the sample is borrowed, i.e. as long as the Sample exists),
// read `received_ns`, and drop it, which off the `owner` thread does not run the Sample's
// drop (see `Drop`), so iceoryx2's single-threaded state is never touched there.
unsafe impl Send for SnapshotSample {}
// SAFETY: `&SnapshotSample` gives only the reads above (`view`, `header`, `payload`,
// `received_ns`, `Debug`), which are shared reads of immutable bytes: safe from any number of
// threads at once.
unsafe impl Sync for SnapshotSample {}

impl Drop for SnapshotSample {
    fn drop(&mut self) {
        if std::thread::current().id() == self.owner {
            // SAFETY: dropped once, here, and `self.sample` is not used afterwards.
            unsafe { ManuallyDrop::drop(&mut self.sample) };
        }
        // Elsewhere: leaked (see the type's doc).
    }
}

impl SnapshotSource for SnapshotSample {
    fn view(&self) -> SnapshotView<'_> {
        SnapshotSample::view(self)
    }
}

impl SnapshotSample {
    /// Zero-copy view of header and payload.
    pub fn view(&self) -> SnapshotView<'_> {
        SnapshotView::new(self.sample.user_header(), self.sample.payload())
    }

    /// The header, in place (unchecked: see [`SnapshotView::validate`]).
    pub fn header(&self) -> &SnapshotHeader {
        self.sample.user_header()
    }

    /// The payload, in place (unchecked).
    pub fn payload(&self) -> &[f32] {
        self.sample.payload()
    }

    /// CLOCK_MONOTONIC (ns) when this process took the sample.
    pub fn received_ns(&self) -> u64 {
        self.received_ns
    }
}

impl std::fmt::Debug for SnapshotSample {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SnapshotSample")
            .field("header", self.header())
            .field("len", &self.payload().len())
            .field("received_ns", &self.received_ns)
            .finish()
    }
}

/// A subscriber of one network's snapshots.
pub struct SnapshotSubscriber {
    service: String,
    subscriber: Subscriber<ipc::Service, [f32], SnapshotHeader>,
    events: EventPair,
    _factory: PortFactory<ipc::Service, [f32], SnapshotHeader>,
}

impl SnapshotSubscriber {
    /// Opens (or creates, if no publisher exists yet) the snapshot service and tells the
    /// publisher, if there is one, to connect this subscriber now so the history sample (the
    /// latest snapshot) arrives at once.
    pub fn open(node: &IpcNode, names: &ServiceNames, qos: &SnapshotQos) -> Result<Self, IpcError> {
        let service = names.snapshot();
        let factory = qos.open_or_create(node, &service)?;
        let subscriber = factory
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::port(&service, "create subscriber", e))?;
        let events = EventPair::open(node, &names.snapshot_event(), true, true)?;
        events.notify(snapshot_event::SUBSCRIBER_CONNECTED)?;
        Ok(SnapshotSubscriber {
            service,
            subscriber,
            events,
            _factory: factory,
        })
    }

    /// The service name.
    pub fn service(&self) -> &str {
        &self.service
    }

    /// The listener to attach to a WaitSet (fires on new snapshots).
    pub fn listener(&self) -> &Listener<ipc::Service> {
        self.events.listener()
    }

    /// Drains pending notifications (events coalesce; call this on every wake-up).
    pub fn drain_events(&self) -> Result<u64, IpcError> {
        self.events.drain(|_| {})
    }

    /// Whether a sample is waiting to be taken (does not take it). A router that holds two
    /// samples (the current one and a pending one) releases one before taking a newer.
    pub fn has_new(&self) -> Result<bool, IpcError> {
        self.subscriber
            .has_samples()
            .map_err(|e| IpcError::port(&self.service, "receive", e))
    }

    /// Drains notifications and receives every pending sample, returning only the newest
    /// (older ones are released at once). `None` if nothing new arrived.
    pub fn latest(&self) -> Result<Option<SnapshotSample>, IpcError> {
        self.drain_events()?;
        let recv = || {
            self.subscriber
                .receive()
                .map_err(|e| IpcError::port(&self.service, "receive", e))
        };
        let mut newest = recv()?;
        // Release the older sample before taking the next one, so that at most the caller's
        // current sample and this one are borrowed (after a publisher restart, samples of the
        // old and the new publisher may both be pending).
        while newest.is_some()
            && self
                .subscriber
                .has_samples()
                .map_err(|e| IpcError::port(&self.service, "receive", e))?
        {
            drop(newest.take());
            newest = recv()?;
        }
        Ok(newest.map(|sample| SnapshotSample {
            sample: ManuallyDrop::new(sample),
            received_ns: now_ns(),
            owner: std::thread::current().id(),
        }))
    }

    /// Blocks (on the event listener, no polling) until a new snapshot arrives or `timeout`
    /// passes.
    pub fn wait_latest(&self, timeout: Duration) -> Result<Option<SnapshotSample>, IpcError> {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(s) = self.latest()? {
                return Ok(Some(s));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.events.wait(left, |_| {})?;
        }
    }
}
