//! Request-response wrappers (route and status services): typed server and client, each paired
//! with the wake-up events (`request-event` clients -> router, `answer-event` router -> clients).
//!
//! One of the crate's unsafe modules (see the crate docs): zeroed response loans.
#![warn(missing_docs)]
#![allow(unsafe_code)]

use std::fmt::Debug;
use std::mem::MaybeUninit;
use std::time::{Duration, Instant};

use iceoryx2::active_request::ActiveRequest;
use iceoryx2::pending_response::PendingResponse;
use iceoryx2::port::client::Client;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;
use iceoryx2::response::Response;
use iceoryx2::service::port_factory::request_response::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;

use super::clients::{EventQos, Side, DEFAULT_MAX_CLIENTS, SPARE_NODES};
use super::events::{answer_event, request_event, EventPair};
use super::names::service_name;
use super::{IpcError, IpcNode};
use crate::clock::now_ns;
use crate::wire::{RouteRequest, RouteResponse, RouterStatus, StatusRequest};

/// Wire types whose all-zero bit pattern is a valid value (integers, floats, arrays of them),
/// so a response can be cleared in shared memory and handed out as `&mut T`.
///
/// # Safety
/// Implement only for `repr(C)` plain-data types for which all-zero bytes are a valid value.
pub unsafe trait ZeroValid: Debug + ZeroCopySend + Copy + 'static {}
// SAFETY (the four impls): repr(C) structs of integers, floats and arrays of them, without
// padding (common/src/wire/layout.rs checks), so all-zero bytes are a valid value.
unsafe impl ZeroValid for RouteResponse {}
unsafe impl ZeroValid for RouterStatus {}
unsafe impl ZeroValid for RouteRequest {}
unsafe impl ZeroValid for StatusRequest {}

/// QoS of the request-response services (and of their event services).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RpcQos {
    /// Clients at once (CLI invocations, load-test processes, ...).
    pub max_clients: usize,
    /// Requests one client may have in flight (a `Pending` counts until it is dropped). The
    /// server's buffer per client has this size, so requests are never dropped for lack of room.
    pub max_active_requests_per_client: usize,
    /// Nodes (processes) that may open the service.
    pub max_nodes: usize,
    /// Limits of `request-event` and `answer-event`.
    pub events: EventQos,
}

impl RpcQos {
    /// Room for `clients` clients at once (`tdroute-router run --max-clients`).
    pub fn for_clients(clients: usize) -> Self {
        RpcQos {
            max_clients: clients,
            max_active_requests_per_client: 16,
            max_nodes: clients + SPARE_NODES,
            events: EventQos::for_clients(clients),
        }
    }
}

impl Default for RpcQos {
    fn default() -> Self {
        Self::for_clients(DEFAULT_MAX_CLIENTS)
    }
}

type Factory<Req, Resp> = PortFactory<ipc::Service, Req, (), Resp, ()>;

fn open_service<Req: ZeroValid, Resp: ZeroValid>(
    node: &IpcNode,
    name: &str,
    qos: &RpcQos,
    side: Side,
) -> Result<Factory<Req, Resp>, IpcError> {
    let sname = service_name(name)?;
    if side == Side::Client {
        // As the router created it (no limits checked); see `super::clients`.
        use iceoryx2::service::builder::request_response::RequestResponseOpenError as E;
        match node
            .service_builder(&sname)
            .request_response::<Req, Resp>()
            .open()
        {
            Ok(f) => return Ok(f),
            Err(E::DoesNotExist) => {}
            Err(e) => return Err(IpcError::service(name, e)),
        }
    }
    node.service_builder(&sname)
        .request_response::<Req, Resp>()
        // Exactly one server: a request goes to every server, so two routers would answer twice.
        .max_servers(1)
        .max_clients(qos.max_clients)
        .max_nodes(qos.max_nodes)
        .max_active_requests_per_client(qos.max_active_requests_per_client)
        // No request is ever discarded (the per-client limit bounds the buffer) ...
        .enable_safe_overflow_for_requests(false)
        // ... and the server never blocks on a client that stopped reading.
        .enable_safe_overflow_for_responses(true)
        .max_response_buffer_size(2)
        .open_or_create()
        .map_err(|e| IpcError::service(name, e))
}

/// The service and its two event services: the server listens on requests and notifies
/// answers, a client the other way round.
fn open_ends<Req: ZeroValid, Resp: ZeroValid>(
    node: &IpcNode,
    name: &str,
    request_event: &str,
    answer_event: &str,
    qos: &RpcQos,
    server: bool,
) -> Result<(Factory<Req, Resp>, EventPair, EventPair), IpcError> {
    let side = if server { Side::Router } else { Side::Client };
    let ev = &qos.events;
    Ok((
        open_service::<Req, Resp>(node, name, qos, side)?,
        EventPair::open_sized(node, request_event, server, !server, ev, side)?,
        EventPair::open_sized(node, answer_event, !server, server, ev, side)?,
    ))
}

/// The router's end of one request-response service.
pub struct RpcServer<Req: ZeroValid, Resp: ZeroValid> {
    service: String,
    server: Server<ipc::Service, Req, (), Resp, ()>,
    requests: EventPair,
    answers: EventPair,
    _factory: Factory<Req, Resp>,
}

/// A request taken by the server; answer it with [`RpcServer::respond`]. Dropping it without
/// answering tells the client no answer will come.
pub struct RpcRequest<Req: ZeroValid, Resp: ZeroValid> {
    active: ActiveRequest<ipc::Service, Req, (), Resp, ()>,
    received_ns: u64,
}

impl<Req: ZeroValid, Resp: ZeroValid> RpcRequest<Req, Resp> {
    /// The request, in shared memory.
    pub fn payload(&self) -> &Req {
        self.active.payload()
    }
    /// CLOCK_MONOTONIC (ns) when the server took the request.
    pub fn received_ns(&self) -> u64 {
        self.received_ns
    }
    /// The client port that sent the request (iceoryx2 `UniqueClientId`, never 0); see
    /// [`RpcServer::has_client`].
    pub fn origin(&self) -> u128 {
        self.active.origin().value()
    }
}

impl<Req: ZeroValid, Resp: ZeroValid> RpcServer<Req, Resp> {
    /// Creates the only server of service `name`; events on `request_event` (listened) and
    /// `answer_event` (notified). A second server is refused with [`IpcError::ServerExists`].
    pub fn create(
        node: &IpcNode,
        name: &str,
        request_event: &str,
        answer_event: &str,
        qos: &RpcQos,
    ) -> Result<Self, IpcError> {
        let (factory, requests, answers) =
            open_ends::<Req, Resp>(node, name, request_event, answer_event, qos, true)?;
        let server = factory.server_builder().create().map_err(|e| match e {
            iceoryx2::service::port_factory::server::ServerCreateError::ExceedsMaxSupportedServers => {
                IpcError::ServerExists {
                    service: name.to_string(),
                }
            }
            e => IpcError::port(name, "create server", e),
        })?;
        Ok(RpcServer {
            service: name.to_string(),
            server,
            requests,
            answers,
            _factory: factory,
        })
    }

    /// The service name.
    pub fn service(&self) -> &str {
        &self.service
    }

    /// Most client ports the service takes: what the router asked for, or more if clients
    /// created the service before the router started (see [`super::clients`]).
    pub fn max_clients(&self) -> usize {
        self._factory.static_config().max_clients()
    }

    /// Client ports connected to the service now.
    pub fn connected_clients(&self) -> usize {
        self._factory.dynamic_config().number_of_clients()
    }

    /// Whether client port `origin` ([`RpcRequest::origin`]) is still connected. A client
    /// that dropped its port is gone at once; one whose process died stays listed until dead
    /// nodes are cleaned up ([`super::cleanup_dead_nodes`]). Does not allocate.
    pub fn has_client(&self, origin: u128) -> bool {
        let mut found = false;
        self._factory.dynamic_config().list_clients(|c| {
            if c.client_id.value() == origin {
                found = true;
                CallbackProgression::Stop
            } else {
                CallbackProgression::Continue
            }
        });
        found
    }

    /// Fires when a client sent a request (shared by all services on the same request event).
    pub fn listener(&self) -> &Listener<ipc::Service> {
        self.requests.listener()
    }

    /// Drains the request-event notifications (call on every wake-up, then [`Self::receive`]
    /// until `None`).
    pub fn drain_events(&self) -> Result<u64, IpcError> {
        self.requests.drain(|_| {})
    }

    /// The next pending request, if any.
    pub fn receive(&self) -> Result<Option<RpcRequest<Req, Resp>>, IpcError> {
        let r = self
            .server
            .receive()
            .map_err(|e| IpcError::port(&self.service, "receive request", e))?;
        Ok(r.map(|active| RpcRequest {
            active,
            received_ns: now_ns(),
        }))
    }

    /// Loans the answer in shared memory, clears it to zeros, lets `fill` write it in place,
    /// sends it and wakes the clients. Returns the CLOCK_MONOTONIC time just before the send.
    pub fn respond(
        &self,
        request: RpcRequest<Req, Resp>,
        fill: impl FnOnce(&Req, &mut Resp),
    ) -> Result<u64, IpcError> {
        let mut loan = request
            .active
            .loan_uninit()
            .map_err(|e| IpcError::port(&self.service, "loan response", e))?;
        let slot: &mut MaybeUninit<Resp> = loan.payload_mut();
        // SAFETY: `slot` is the loan's payload, valid for writing one `Resp`; after the write
        // every byte is zero, a valid `Resp` since `Resp: ZeroValid`.
        let resp = unsafe {
            std::ptr::write_bytes(slot.as_mut_ptr(), 0, 1);
            slot.assume_init_mut()
        };
        fill(request.active.payload(), resp);
        // SAFETY: the payload was fully initialised above (zeroed, then written by `fill`
        // through `&mut Resp`, which cannot de-initialise it).
        let loan = unsafe { loan.assume_init() };
        let sent_ns = now_ns();
        loan.send()
            .map_err(|e| IpcError::port(&self.service, "send response", e))?;
        drop(request);
        self.answers.notify(answer_event::ANSWER)?;
        Ok(sent_ns)
    }
}

/// A client's end of one request-response service.
pub struct RpcClient<Req: ZeroValid, Resp: ZeroValid> {
    service: String,
    client: Client<ipc::Service, Req, (), Resp, ()>,
    requests: EventPair,
    answers: EventPair,
    _factory: Factory<Req, Resp>,
}

/// A request in flight. Counts against `max_active_requests_per_client` until dropped.
pub struct Pending<Req: ZeroValid, Resp: ZeroValid> {
    pending: PendingResponse<ipc::Service, Req, (), Resp, ()>,
}

/// An answer, read in place from shared memory (derefs to the response type).
pub struct Reply<Resp: ZeroValid> {
    response: Response<ipc::Service, Resp, ()>,
    /// CLOCK_MONOTONIC (ns) when this process took the answer.
    pub received_ns: u64,
}

impl<Resp: ZeroValid> std::ops::Deref for Reply<Resp> {
    type Target = Resp;
    fn deref(&self) -> &Resp {
        self.response.payload()
    }
}

impl<Req: ZeroValid, Resp: ZeroValid> Pending<Req, Resp> {
    /// The answer, if it arrived (non-blocking).
    pub fn try_receive(&self) -> Result<Option<Reply<Resp>>, IpcError> {
        let r = self
            .pending
            .receive()
            .map_err(|e| IpcError::port("response", "receive response", e))?;
        Ok(r.map(|response| Reply {
            response,
            received_ns: now_ns(),
        }))
    }

    /// Whether the server still holds the request (false: no answer will come).
    pub fn is_connected(&self) -> bool {
        self.pending.is_connected()
    }

    /// Servers the request reached when it was sent (0: no router was running).
    pub fn server_connections(&self) -> usize {
        self.pending.number_of_server_connections()
    }

    /// The request as sent.
    pub fn request(&self) -> &Req {
        self.pending.payload()
    }
}

impl<Req: ZeroValid, Resp: ZeroValid> RpcClient<Req, Resp> {
    /// Opens (or creates) service `name` as a client; notifies `request_event` after each send
    /// and listens on `answer_event`.
    pub fn open(
        node: &IpcNode,
        name: &str,
        request_event: &str,
        answer_event: &str,
        qos: &RpcQos,
    ) -> Result<Self, IpcError> {
        let (factory, requests, answers) =
            open_ends::<Req, Resp>(node, name, request_event, answer_event, qos, false)?;
        let client = factory
            .client_builder()
            .create()
            .map_err(|e| IpcError::port(name, "create client", e))?;
        Ok(RpcClient {
            service: name.to_string(),
            client,
            requests,
            answers,
            _factory: factory,
        })
    }

    /// The service name.
    pub fn service(&self) -> &str {
        &self.service
    }

    /// Fires when the server answered (any client's request) or published replan updates.
    pub fn listener(&self) -> &Listener<ipc::Service> {
        self.answers.listener()
    }

    /// Whether a server is connected (a router is running).
    pub fn has_server(&self) -> bool {
        self.service_has_servers()
    }

    fn service_has_servers(&self) -> bool {
        self._factory.dynamic_config().number_of_servers() > 0
    }

    /// Sends `request` (a copy into shared memory of a few dozen bytes) and wakes the server.
    pub fn send(&self, request: Req) -> Result<Pending<Req, Resp>, IpcError> {
        let pending = self
            .client
            .send_copy(request)
            .map_err(|e| IpcError::port(&self.service, "send request", e))?;
        self.requests.notify(request_event::REQUEST)?;
        Ok(Pending { pending })
    }

    /// Waits (on the answer event, no polling) until `pending` is answered or `timeout`
    /// passes; `None` on timeout, or at once if no server holds the request (none was running
    /// when it was sent, or the server dropped it unanswered).
    pub fn wait(
        &self,
        pending: &Pending<Req, Resp>,
        timeout: Duration,
    ) -> Result<Option<Reply<Resp>>, IpcError> {
        let deadline = Instant::now() + timeout;
        loop {
            self.answers.drain(|_| {})?;
            if let Some(r) = pending.try_receive()? {
                return Ok(Some(r));
            }
            if !pending.is_connected() {
                // The server let go of the request (or there is none); an answer sent just
                // before that is still buffered.
                return pending.try_receive();
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.answers.wait(left, |_| {})?;
        }
    }

    /// [`Self::send`] then [`Self::wait`].
    pub fn call(&self, request: Req, timeout: Duration) -> Result<Option<Reply<Resp>>, IpcError> {
        let p = self.send(request)?;
        self.wait(&p, timeout)
    }
}

/// Router end of the route service.
pub type RouteServer = RpcServer<RouteRequest, RouteResponse>;
/// Client end of the route service.
pub type RouteClient = RpcClient<RouteRequest, RouteResponse>;
/// Router end of the status service.
pub type StatusServer = RpcServer<StatusRequest, RouterStatus>;
/// Client end of the status service.
pub type StatusClient = RpcClient<StatusRequest, RouterStatus>;

impl RouteServer {
    /// The route service of `names` (events `request-event` / `answer-event`).
    pub fn create_route(
        node: &IpcNode,
        names: &super::ServiceNames,
        qos: &RpcQos,
    ) -> Result<Self, IpcError> {
        Self::create(
            node,
            &names.route(),
            &names.request_event(),
            &names.answer_event(),
            qos,
        )
    }
}

impl StatusServer {
    /// The status service of `names` (same events as the route service).
    pub fn create_status(
        node: &IpcNode,
        names: &super::ServiceNames,
        qos: &RpcQos,
    ) -> Result<Self, IpcError> {
        Self::create(
            node,
            &names.status(),
            &names.request_event(),
            &names.answer_event(),
            qos,
        )
    }
}

impl RouteClient {
    /// A client of the router's route service for `names`.
    pub fn open_route(
        node: &IpcNode,
        names: &super::ServiceNames,
        qos: &RpcQos,
    ) -> Result<Self, IpcError> {
        Self::open(
            node,
            &names.route(),
            &names.request_event(),
            &names.answer_event(),
            qos,
        )
    }
}

impl StatusClient {
    /// A client of the router's status service for `names`.
    pub fn open_status(
        node: &IpcNode,
        names: &super::ServiceNames,
        qos: &RpcQos,
    ) -> Result<Self, IpcError> {
        Self::open(
            node,
            &names.status(),
            &names.request_event(),
            &names.answer_event(),
            qos,
        )
    }
}
