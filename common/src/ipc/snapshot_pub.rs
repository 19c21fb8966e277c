//! The predictor's side of the snapshot service: loan a shared-memory sample, write the
//! snapshot straight into it, publish and notify.
//!
//! One of the crate's unsafe modules (see the crate docs): the payload of a loan is handed out
//! initialised, which this module ensures by writing every value of a sample itself before the
//! first loan of it (not by relying on fresh shared memory being zero).
#![warn(missing_docs)]
#![allow(unsafe_code)]

use std::cell::RefCell;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::sample_mut::SampleMut;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use super::events::{snapshot_event, EventPair};
use super::names::ServiceNames;
use super::shm;
use super::snapshot_qos::SnapshotQos;
use super::{IpcError, IpcNode};
use crate::clock::now_ns;
use crate::snapshot::{seal_payload, SnapshotHeader};

/// The only publisher of a network's snapshots (a second one is refused with
/// [`IpcError::PublisherExists`]).
pub struct SnapshotPublisher {
    service: String,
    // Field order is drop order: ports before the service's port factory.
    publisher: Publisher<ipc::Service, [f32], SnapshotHeader>,
    events: EventPair,
    _factory: PortFactory<ipc::Service, [f32], SnapshotHeader>,
    max_values: usize,
    /// The samples whose payload this publisher has initialised: (address of the payload,
    /// values written). A sample's bytes are only ever written by this publisher (subscribers
    /// read), so once written they stay initialised for every later loan of the same sample.
    /// Sized for every sample of the service at start: no allocation per loan.
    initialised: RefCell<Vec<(usize, usize)>>,
}

/// A loaned shared-memory sample being written. Dropping it without
/// [`SnapshotPublisher::publish`] returns it unpublished.
///
/// The payload slice is handed out as `&mut [f32]`, not `MaybeUninit`, and is **not** cleared
/// per loan (clearing 40 MB is a memset as long as writing the snapshot itself). Its contents
/// are unspecified: zeros, or the values of an older snapshot; the writer must overwrite every
/// element. The header is written in full by [`SnapshotPublisher::loan`]. This is sound
/// because the publisher writes every payload value of a sample itself (zeros) the first time
/// it loans that sample, before handing it out; from then on only `f32` values are written
/// into it, and every bit pattern is a valid `f32`.
pub struct SnapshotLoan {
    sample: SampleMut<ipc::Service, [f32], SnapshotHeader>,
}

impl SnapshotLoan {
    /// Header and payload at once, to write both in place.
    pub fn parts(&mut self) -> (&mut SnapshotHeader, &mut [f32]) {
        let header: *mut SnapshotHeader = self.sample.user_header_mut();
        let payload = self.sample.payload_mut();
        // SAFETY: `header` points at the sample's user header, valid for as long as the sample
        // is loaned (`&mut self`); the payload is a disjoint region of the same chunk (iceoryx2
        // lays the user header out before the payload), so the two mutable borrows returned
        // do not alias, and both are tied to `&mut self`.
        (unsafe { &mut *header }, payload)
    }

    /// The header, to write in place.
    pub fn header_mut(&mut self) -> &mut SnapshotHeader {
        self.sample.user_header_mut()
    }

    /// The payload, to write in place (every value: see the type's doc).
    pub fn payload_mut(&mut self) -> &mut [f32] {
        self.sample.payload_mut()
    }

    /// The header as written so far.
    pub fn header(&self) -> &SnapshotHeader {
        self.sample.user_header()
    }

    /// The payload as written so far.
    pub fn payload(&self) -> &[f32] {
        self.sample.payload()
    }

    /// Payload length in values.
    pub fn len(&self) -> usize {
        self.sample.payload().len()
    }

    /// No payload values (a snapshot of an empty network).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes the summaries after the values (minima, last values, block checksums), the
    /// header's `checksum` and `producer_timestamp_ns` (now) after the values were written.
    pub fn seal(&mut self) {
        let (h, tt) = self.parts();
        seal_payload(h, tt);
        h.producer_timestamp_ns = now_ns();
    }
}

/// What [`SnapshotPublisher::publish`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Published {
    /// `sequence` of the snapshot sent.
    pub sequence: u64,
    /// Subscribers it was delivered to.
    pub receivers: usize,
    /// CLOCK_MONOTONIC (ns) right after the send.
    pub published_ns: u64,
}

impl SnapshotPublisher {
    /// Creates the publisher of `names.snapshot()` for snapshots of up to `max_values` payload
    /// words (`SnapshotHeader::payload_len`: the values and the summaries after them; for a
    /// network and slot count, [`crate::snapshot::PayloadLayout::words`]), after checking that /dev/shm can hold the service's worst case
    /// ([`SnapshotQos::worst_case_bytes`]). Touches every loanable sample once so the first real
    /// snapshot does not pay the page faults (~22 ms for 40 MB here).
    pub fn create(
        node: &IpcNode,
        names: &ServiceNames,
        max_values: usize,
        qos: &SnapshotQos,
    ) -> Result<Self, IpcError> {
        let service = names.snapshot();
        shm::check_space(shm::SHM_PATH, &service, qos.worst_case_bytes(max_values))?;
        let factory = qos.open_or_create(node, &service)?;
        let publisher = factory
            .publisher_builder()
            .initial_max_slice_len(max_values.max(1))
            .allocation_strategy(AllocationStrategy::Static)
            .max_loaned_samples(qos.publisher_max_loaned)
            .create()
            .map_err(|e| IpcError::publisher(&service, e))?;
        let events = EventPair::open(node, &names.snapshot_event(), true, true)?;
        let p = SnapshotPublisher {
            service,
            publisher,
            events,
            _factory: factory,
            max_values,
            initialised: RefCell::new(Vec::with_capacity(
                usize::try_from(qos.samples()).unwrap_or(0).min(1 << 16),
            )),
        };
        p.prefault(qos.publisher_max_loaned)?;
        p.events.notify(snapshot_event::PUBLISHER_CONNECTED)?;
        Ok(p)
    }

    /// Writes zeros into `n` samples held at once, so their pages exist before the first
    /// snapshot. (The pool hands samples out last-freed-first, so the few samples in steady
    /// rotation are among these; any other one pays its page faults on first use only.)
    fn prefault(&self, n: usize) -> Result<(), IpcError> {
        let mut held = Vec::with_capacity(n);
        for _ in 0..n {
            let mut s = self
                .publisher
                .loan_slice_uninit(self.max_values)
                .map_err(|e| IpcError::port(&self.service, "loan", e))?;
            let payload = s.payload_mut();
            for v in payload.iter_mut() {
                v.write(0.0);
            }
            self.mark_initialised(payload.as_ptr() as usize, payload.len());
            held.push(s);
        }
        Ok(())
    }

    /// The service name.
    pub fn service(&self) -> &str {
        &self.service
    }

    /// Largest payload (values) a loan can have.
    pub fn max_values(&self) -> usize {
        self.max_values
    }

    /// Loans a sample with `header` written and a payload of `header.payload_len()` values.
    pub fn loan(&self, header: SnapshotHeader) -> Result<SnapshotLoan, IpcError> {
        self.loan_len(header, header.payload_len())
    }

    /// Like [`Self::loan`] with an explicit payload length (tests use it to send a snapshot
    /// whose size disagrees with its header).
    pub fn loan_len(&self, header: SnapshotHeader, len: usize) -> Result<SnapshotLoan, IpcError> {
        if len > self.max_values {
            return Err(IpcError::TooLarge {
                len,
                max: self.max_values,
            });
        }
        let mut s = self
            .publisher
            .loan_slice_uninit(len)
            .map_err(|e| IpcError::port(&self.service, "loan", e))?;
        // Every byte of the header (128, no padding) is written here.
        *s.user_header_mut() = header;
        let payload = s.payload_mut();
        let addr = payload.as_ptr() as usize;
        if !self.is_initialised(addr, payload.len()) {
            // First loan of this sample (or a longer payload than before): write it all.
            for v in payload.iter_mut() {
                v.write(0.0);
            }
            self.mark_initialised(addr, payload.len());
        }
        // SAFETY: every value of the payload has been written by this publisher: just above,
        // or on an earlier loan of the same sample (same address in the publisher's static
        // data segment, at least as many values, recorded in `initialised`), and since then
        // only with `f32` values (by loan writers and `prefault`). The header was assigned
        // in full above.
        let sample = unsafe { s.assume_init() };
        Ok(SnapshotLoan { sample })
    }

    /// Whether the first `len` values of the payload at `addr` have been written.
    fn is_initialised(&self, addr: usize, len: usize) -> bool {
        self.initialised
            .borrow()
            .iter()
            .any(|&(a, n)| a == addr && n >= len)
    }

    /// Records that the first `len` values of the payload at `addr` are written.
    fn mark_initialised(&self, addr: usize, len: usize) {
        let mut all = self.initialised.borrow_mut();
        match all.iter_mut().find(|(a, _)| *a == addr) {
            Some((_, n)) => *n = (*n).max(len),
            None => all.push((addr, len)),
        }
    }

    /// Sends the loan to every subscriber (and into the history), then notifies
    /// `snapshot-event`. Does not seal: call [`SnapshotLoan::seal`] first.
    pub fn publish(&self, loan: SnapshotLoan) -> Result<Published, IpcError> {
        let sequence = loan.header().sequence;
        let receivers = loan
            .sample
            .send()
            .map_err(|e| IpcError::port(&self.service, "send", e))?;
        let published_ns = now_ns();
        self.events.notify(snapshot_event::SAMPLE)?;
        Ok(Published {
            sequence,
            receivers,
            published_ns,
        })
    }

    /// The listener to attach to a WaitSet: it fires when a subscriber connects.
    pub fn listener(&self) -> &Listener<ipc::Service> {
        self.events.listener()
    }

    /// Drains `snapshot-event`; if a subscriber connected, connects it now
    /// (`update_connections`), which delivers the history sample at once, and notifies it.
    /// Returns whether a subscriber connected.
    pub fn handle_events(&self) -> Result<bool, IpcError> {
        let mut connected = false;
        self.events.drain(|id| {
            if id == snapshot_event::SUBSCRIBER_CONNECTED {
                connected = true;
            }
        })?;
        if connected {
            self.update_connections()?;
            self.events.notify(snapshot_event::HISTORY)?;
        }
        Ok(connected)
    }

    /// Connects subscribers that appeared since the last send.
    pub fn update_connections(&self) -> Result<(), IpcError> {
        self.publisher
            .update_connections()
            .map_err(|e| IpcError::port(&self.service, "update connections", e))
    }
}
