//! Event services that pair every data service (a pub-sub subscriber or a request-response
//! server cannot sit in a WaitSet; a `Listener` can), and the event ids sent on them.
//!
//! Events coalesce: one wake-up may stand for many notifications, so a woken side always drains
//! its data port completely.
#![warn(missing_docs)]

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

use super::clients::{EventQos, Side};
use super::names::service_name;
use super::{IpcError, IpcNode};

/// Event ids on `snapshot-event`.
pub mod snapshot_event {
    /// The publisher sent a new snapshot.
    pub const SAMPLE: usize = 1;
    /// The publisher connected a new subscriber and delivered the history sample.
    pub const HISTORY: usize = 2;
    /// A subscriber connected: the publisher should run `update_connections()`.
    pub const SUBSCRIBER_CONNECTED: usize = 3;
    /// A (new) publisher appeared.
    pub const PUBLISHER_CONNECTED: usize = 4;
}

/// Event ids on `request-event` (clients -> router).
pub mod request_event {
    /// A route or status request was sent.
    pub const REQUEST: usize = 1;
}

/// Event ids on `answer-event` (router -> clients).
pub mod answer_event {
    /// A route or status answer was sent.
    pub const ANSWER: usize = 1;
    /// Replan updates were published.
    pub const REPLAN: usize = 2;
}

/// A notifier and a listener on one event service.
pub(crate) struct EventPair {
    pub service: String,
    pub listener: Option<Listener<ipc::Service>>,
    pub notifier: Option<Notifier<ipc::Service>>,
}

impl EventPair {
    /// Opens (or creates, with iceoryx2's default limits) event service `name`, with a
    /// listener and/or a notifier.
    pub fn open(
        node: &IpcNode,
        name: &str,
        listener: bool,
        notifier: bool,
    ) -> Result<Self, IpcError> {
        let svc = node
            .service_builder(&service_name(name)?)
            .event()
            .open_or_create()
            .map_err(|e| IpcError::service(name, e))?;
        Self::with_ports(svc, name, listener, notifier)
    }

    /// Opens one of the router's event services: the router creates it with `qos`, a client
    /// opens it with whatever limits it has (creating it with `qos` only if it is missing);
    /// see [`super::clients`].
    pub fn open_sized(
        node: &IpcNode,
        name: &str,
        listener: bool,
        notifier: bool,
        qos: &EventQos,
        side: Side,
    ) -> Result<Self, IpcError> {
        let sname = service_name(name)?;
        if side == Side::Client {
            match node.service_builder(&sname).event().open() {
                Ok(svc) => return Self::with_ports(svc, name, listener, notifier),
                Err(iceoryx2::service::builder::event::EventOpenError::DoesNotExist) => {}
                Err(e) => return Err(IpcError::service(name, e)),
            }
        }
        let svc = node
            .service_builder(&sname)
            .event()
            .max_listeners(qos.max_listeners)
            .max_notifiers(qos.max_notifiers)
            .max_nodes(qos.max_nodes)
            .open_or_create()
            .map_err(|e| IpcError::service(name, e))?;
        Self::with_ports(svc, name, listener, notifier)
    }

    fn with_ports(
        svc: iceoryx2::service::port_factory::event::PortFactory<ipc::Service>,
        name: &str,
        listener: bool,
        notifier: bool,
    ) -> Result<Self, IpcError> {
        let listener = if listener {
            Some(
                svc.listener_builder()
                    .create()
                    .map_err(|e| IpcError::port(name, "create listener", e))?,
            )
        } else {
            None
        };
        let notifier = if notifier {
            Some(
                svc.notifier_builder()
                    .create()
                    .map_err(|e| IpcError::port(name, "create notifier", e))?,
            )
        } else {
            None
        };
        Ok(EventPair {
            service: name.to_string(),
            listener,
            notifier,
        })
    }

    pub fn notify(&self, id: usize) -> Result<(), IpcError> {
        if let Some(n) = &self.notifier {
            n.notify_with_custom_event_id(EventId::new(id))
                .map_err(|e| IpcError::port(&self.service, "notify", e))?;
        }
        Ok(())
    }

    pub fn listener(&self) -> &Listener<ipc::Service> {
        self.listener
            .as_ref()
            .expect("EventPair opened without a listener")
    }

    /// Consumes every pending notification without blocking; calls `f` with each event id.
    pub fn drain(&self, mut f: impl FnMut(usize)) -> Result<u64, IpcError> {
        match &self.listener {
            Some(l) => l
                .try_wait(|a| f(a.id.as_value()))
                .map_err(|e| IpcError::port(&self.service, "drain events", e)),
            None => Ok(0),
        }
    }

    /// Blocks until a notification arrives or `timeout` passes; calls `f` with each event id.
    pub fn wait(
        &self,
        timeout: std::time::Duration,
        mut f: impl FnMut(usize),
    ) -> Result<u64, IpcError> {
        self.listener()
            .timed_wait(|a| f(a.id.as_value()), timeout)
            .map_err(|e| IpcError::port(&self.service, "wait for events", e))
    }
}
