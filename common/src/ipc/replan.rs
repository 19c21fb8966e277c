//! Replan updates: the router publishes one [`ReplanUpdate`] per tracked route whose path or
//! arrival changed; clients subscribe and filter on their `client_id`.
//!
//! One of the crate's unsafe modules (see the crate docs): zeroed update loans.
#![warn(missing_docs)]
#![allow(unsafe_code)]

use std::mem::MaybeUninit;
use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::sample_mut::SampleMut;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use super::clients::{EventQos, Side, DEFAULT_MAX_CLIENTS, SPARE_NODES};
use super::events::{answer_event, EventPair};
use super::names::{service_name, ServiceNames};
use super::{shm, IpcError, IpcNode};
use crate::clock::now_ns;
use crate::wire::ReplanUpdate;

/// QoS of the `replan` service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReplanQos {
    /// Clients that may track routes at once (one subscriber each).
    pub max_subscribers: usize,
    /// Updates a subscriber buffers; with safe overflow the oldest are dropped when a client
    /// falls further behind (the router never blocks on a client).
    pub subscriber_buffer: usize,
    /// Nodes (processes) that may open the service.
    pub max_nodes: usize,
    /// Limits of `answer-event` (shared with the route and status services).
    pub events: EventQos,
}

impl ReplanQos {
    /// Room for `clients` tracking clients (`tdroute-router run --max-clients`).
    pub fn for_clients(clients: usize) -> Self {
        ReplanQos {
            max_subscribers: clients,
            subscriber_buffer: 1024,
            max_nodes: clients + SPARE_NODES,
            events: EventQos::for_clients(clients),
        }
    }
}

impl Default for ReplanQos {
    fn default() -> Self {
        Self::for_clients(DEFAULT_MAX_CLIENTS)
    }
}

const BORROWED: usize = 2;
const LOANED: usize = 2;

impl ReplanQos {
    /// Upper bound of the publisher's shared memory: every subscriber's buffer and borrowed
    /// samples (1026 updates of 8264 bytes plus iceoryx2's header, about 8.7 MB per
    /// subscriber) plus the loans and 1 MiB of management data.
    pub fn worst_case_bytes(&self) -> u64 {
        let samples = self.max_subscribers * (self.subscriber_buffer + BORROWED) + LOANED;
        samples as u64 * (std::mem::size_of::<ReplanUpdate>() as u64 + 256) + (1 << 20)
    }

    fn open_or_create(
        &self,
        node: &IpcNode,
        name: &str,
        side: Side,
    ) -> Result<PortFactory<ipc::Service, ReplanUpdate, ()>, IpcError> {
        let sname = service_name(name)?;
        if side == Side::Client {
            // As the router created it (no limits checked); see `super::clients`.
            use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError as E;
            match node
                .service_builder(&sname)
                .publish_subscribe::<ReplanUpdate>()
                .open()
            {
                Ok(f) => return Ok(f),
                Err(E::DoesNotExist) => {}
                Err(e) => return Err(IpcError::service(name, e)),
            }
        }
        node.service_builder(&sname)
            .publish_subscribe::<ReplanUpdate>()
            .history_size(0)
            .subscriber_max_buffer_size(self.subscriber_buffer)
            .subscriber_max_borrowed_samples(BORROWED)
            .enable_safe_overflow(true)
            .max_publishers(1)
            .max_subscribers(self.max_subscribers)
            .max_nodes(self.max_nodes)
            .open_or_create()
            .map_err(|e| IpcError::service(name, e))
    }
}

/// The router's replan-update publisher.
pub struct ReplanPublisher {
    service: String,
    publisher: Publisher<ipc::Service, ReplanUpdate, ()>,
    answers: EventPair,
    _factory: PortFactory<ipc::Service, ReplanUpdate, ()>,
}

/// A loaned update, cleared to zeros, written in place.
pub struct ReplanLoan {
    sample: SampleMut<ipc::Service, ReplanUpdate, ()>,
}

impl ReplanLoan {
    /// The update to fill (zeroed at loan).
    pub fn update_mut(&mut self) -> &mut ReplanUpdate {
        self.sample.payload_mut()
    }
}

impl ReplanPublisher {
    /// The router's publisher of `names.replan()`, sized by `qos` (its /dev/shm need checked
    /// first).
    pub fn create(node: &IpcNode, names: &ServiceNames, qos: &ReplanQos) -> Result<Self, IpcError> {
        let service = names.replan();
        shm::check_space(shm::SHM_PATH, &service, qos.worst_case_bytes())?;
        let factory = qos.open_or_create(node, &service, Side::Router)?;
        let publisher = factory
            .publisher_builder()
            .max_loaned_samples(LOANED)
            .create()
            .map_err(|e| IpcError::publisher(&service, e))?;
        Ok(ReplanPublisher {
            answers: EventPair::open_sized(
                node,
                &names.answer_event(),
                false,
                true,
                &qos.events,
                Side::Router,
            )?,
            service,
            publisher,
            _factory: factory,
        })
    }

    /// A zeroed update in shared memory.
    pub fn loan(&self) -> Result<ReplanLoan, IpcError> {
        let mut s = self
            .publisher
            .loan_uninit()
            .map_err(|e| IpcError::port(&self.service, "loan", e))?;
        let slot: &mut MaybeUninit<ReplanUpdate> = s.payload_mut();
        // SAFETY: `slot` is the loan's payload, valid for writing one `ReplanUpdate`.
        unsafe { std::ptr::write_bytes(slot.as_mut_ptr(), 0, 1) };
        // SAFETY: every byte of the payload was just written, and all-zero bytes are a valid
        // `ReplanUpdate` (it is `wire::Zeroable`: integers, floats and arrays, no padding).
        let sample = unsafe { s.assume_init() };
        Ok(ReplanLoan { sample })
    }

    /// Sends one update (stamping `published_ns`); call [`Self::notify`] after a batch.
    pub fn publish(&self, mut loan: ReplanLoan) -> Result<usize, IpcError> {
        loan.update_mut().published_ns = now_ns();
        loan.sample
            .send()
            .map_err(|e| IpcError::port(&self.service, "send", e))
    }

    /// Wakes the subscribers (once per batch of updates; events coalesce anyway).
    pub fn notify(&self) -> Result<(), IpcError> {
        self.answers.notify(answer_event::REPLAN)
    }
}

/// A received update, in shared memory (derefs to [`ReplanUpdate`]).
pub struct ReplanSample {
    sample: Sample<ipc::Service, ReplanUpdate, ()>,
    /// CLOCK_MONOTONIC (ns) when this process took it.
    pub received_ns: u64,
}

impl std::ops::Deref for ReplanSample {
    type Target = ReplanUpdate;
    fn deref(&self) -> &ReplanUpdate {
        self.sample.payload()
    }
}

/// A client's subscription to replan updates (of every client; filter on `client_id`).
pub struct ReplanSubscriber {
    service: String,
    subscriber: Subscriber<ipc::Service, ReplanUpdate, ()>,
    answers: EventPair,
    _factory: PortFactory<ipc::Service, ReplanUpdate, ()>,
}

impl ReplanSubscriber {
    /// A client's subscription to `names.replan()` (opened as it is, or created with `qos`).
    pub fn open(node: &IpcNode, names: &ServiceNames, qos: &ReplanQos) -> Result<Self, IpcError> {
        let service = names.replan();
        let factory = qos.open_or_create(node, &service, Side::Client)?;
        let subscriber = factory
            .subscriber_builder()
            .create()
            .map_err(|e| IpcError::port(&service, "create subscriber", e))?;
        Ok(ReplanSubscriber {
            answers: EventPair::open_sized(
                node,
                &names.answer_event(),
                true,
                false,
                &qos.events,
                Side::Client,
            )?,
            service,
            subscriber,
            _factory: factory,
        })
    }

    /// Fires on replan updates (and on route answers: both use `answer-event`).
    pub fn listener(&self) -> &Listener<ipc::Service> {
        self.answers.listener()
    }

    /// Drains pending notifications (events coalesce; call this on every wake-up).
    pub fn drain_events(&self) -> Result<u64, IpcError> {
        self.answers.drain(|_| {})
    }

    /// The listener's file descriptor, for a foreign event loop's `poll`/`epoll` (the C API's
    /// `tdr_update_fd`): readable when a notification is pending. Valid while `self` lives; the
    /// caller must not close it or read from it (drain with [`Self::wait`] or
    /// [`Self::drain_events`]).
    pub fn raw_fd(&self) -> i32 {
        use iceoryx2_bb_posix::file_descriptor::FileDescriptorBased;
        // SAFETY: `native_handle` is unsafe only because the number outlives nothing by itself:
        // the descriptor stays open as long as the listener, which `self` owns, and the
        // documented contract above forbids closing it. Nothing here closes or stores it.
        unsafe { self.listener().file_descriptor().native_handle() }
    }

    /// The next buffered update, if any.
    pub fn receive(&self) -> Result<Option<ReplanSample>, IpcError> {
        let s = self
            .subscriber
            .receive()
            .map_err(|e| IpcError::port(&self.service, "receive", e))?;
        Ok(s.map(|sample| ReplanSample {
            sample,
            received_ns: now_ns(),
        }))
    }

    /// Blocks on the event (no polling) until an update arrives or `timeout` passes.
    pub fn wait(&self, timeout: Duration) -> Result<Option<ReplanSample>, IpcError> {
        let deadline = Instant::now() + timeout;
        loop {
            self.drain_events()?;
            if let Some(s) = self.receive()? {
                return Ok(Some(s));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.answers.wait(left, |_| {})?;
        }
    }
}
