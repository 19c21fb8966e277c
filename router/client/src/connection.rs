//! A connection to one router (prefix + network), named or found.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use tdroute_common::clock::{elapsed_ns, now_ns};
use tdroute_common::ipc::names::running_routers;
use tdroute_common::ipc::{
    create_node, IpcError, IpcNode, ReplanQos, ReplanSubscriber, RouteClient, RpcQos, ServiceNames,
    StatusClient,
};
use tdroute_common::wire::response::status;
use tdroute_common::wire::{
    ReplanUpdate, RouteRequest, RouteResponse, RouterStatus, StatusRequest,
};

use crate::{ClientError, Query};

/// How long a call waits for the router by default.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(2);
/// How often [`RouterClient::discover`] looks again while no router runs.
const DISCOVER_STEP: Duration = Duration::from_millis(20);

/// A router's answer, copied out of shared memory, with the client-side round trip.
#[derive(Debug, Clone, Copy)]
pub struct Answer {
    /// The router's answer as it was in shared memory (status, path, arrival, flags, ...).
    pub response: RouteResponse,
    /// CLOCK_MONOTONIC ns: request sent -> answer received, measured here.
    pub round_trip_ns: u64,
}

/// A replan update for one of this client's tracked routes.
#[derive(Debug, Clone, Copy)]
pub struct Update {
    /// The update as the router published it (route id, new path and arrival, flags).
    pub update: ReplanUpdate,
    /// CLOCK_MONOTONIC ns when this process received it.
    pub received_ns: u64,
}

/// A client of one router. Not `Send`: iceoryx2 ports stay on their thread.
pub struct RouterClient {
    // Ports before the node.
    route: RouteClient,
    status: StatusClient,
    replan: Option<ReplanSubscriber>,
    node: IpcNode,
    names: ServiceNames,
    client_id: u64,
    next_id: u64,
    timeout: Duration,
    /// Updates taken off the subscriber by [`RouterClient::cancel`] that belong to routes still
    /// tracked; [`RouterClient::next_update`] returns them first.
    held: VecDeque<Update>,
}

/// How a cancel request ended (the router answered; transport failures are errors).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CancelOutcome {
    /// The route is no longer tracked; no update for it follows.
    Cancelled,
    /// No route with that id is tracked (never, finished, cancelled or expired already).
    NotFound,
    /// The route is tracked for another client id; nothing changed.
    NotOwner,
    /// Another status (e.g. `bad_request`); the raw value.
    Other(u32),
}

impl RouterClient {
    /// Opens the route and status services of `network` under `prefix`. Succeeds even if no
    /// router runs yet (calls then fail with [`ClientError::NoRouter`]).
    pub fn connect(prefix: &str, network: &str) -> Result<Self, ClientError> {
        Self::with_names(ServiceNames::new(prefix, network)?)
    }

    /// Connects to the router running under `prefix` without being told its network, for a
    /// client that only knows the prefix (`tdroute-router ask` without `--network`).
    ///
    /// Exactly one router running: connects to it. Several: [`ClientError::SeveralRouters`] with
    /// their networks, at once (the caller must choose). None: looks again every 20 ms and gives
    /// up with [`ClientError::NoRouterRunning`] once `wait` has passed (`Duration::ZERO`: look
    /// once). A killed router's leftover services do not count ([`running_routers`]), and they
    /// are removed here, since creating this client's node cleans up after dead nodes. SIGINT or
    /// SIGTERM during the wait ends it with [`ClientError::Interrupted`].
    pub fn discover(prefix: &str, wait: Duration) -> Result<Self, ClientError> {
        let node = Self::node_for_this_process()?;
        let deadline = Instant::now() + wait;
        loop {
            let mut found = running_routers(prefix)?;
            match found.len() {
                0 => {}
                1 => {
                    let network = found.pop().unwrap_or_default();
                    return Self::with_node(node, ServiceNames::new(prefix, &network)?);
                }
                _ => {
                    return Err(ClientError::SeveralRouters {
                        prefix: prefix.to_string(),
                        networks: found,
                    })
                }
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(ClientError::NoRouterRunning {
                    prefix: prefix.to_string(),
                    waited_ms: wait.as_millis(),
                });
            }
            // A node wait, not a sleep: it turns SIGINT/SIGTERM into an error to return.
            if node.wait(left.min(DISCOVER_STEP)).is_err() {
                return Err(ClientError::Interrupted);
            }
        }
    }

    /// [`Self::connect`] with names built already (e.g. [`ServiceNames::for_spec`]).
    pub fn with_names(names: ServiceNames) -> Result<Self, ClientError> {
        Self::with_node(Self::node_for_this_process()?, names)
    }

    fn node_for_this_process() -> Result<IpcNode, ClientError> {
        Ok(create_node(&format!(
            "tdroute-client-{}",
            std::process::id()
        ))?)
    }

    fn with_node(node: IpcNode, names: ServiceNames) -> Result<Self, ClientError> {
        let pid = std::process::id() as u64;
        let rpc = RpcQos::default();
        Ok(RouterClient {
            route: RouteClient::open_route(&node, &names, &rpc)?,
            status: StatusClient::open_status(&node, &names, &rpc)?,
            replan: None,
            node,
            names,
            // Unique per process and connection: pid in the high half, clock in the low half.
            client_id: (pid << 32) ^ (now_ns() & 0xFFFF_FFFF),
            next_id: 1,
            timeout: DEFAULT_TIMEOUT,
            held: VecDeque::new(),
        })
    }

    /// This client's id (in every request; updates for its routes carry it).
    pub fn client_id(&self) -> u64 {
        self.client_id
    }

    /// Uses `id` as client id from now on, e.g. to cancel a route another process tracked
    /// under that id (the id is a label, not a credential: see docs/WIRE.md).
    pub fn set_client_id(&mut self, id: u64) {
        self.client_id = id;
    }

    /// How long each call waits for the router's answer from now on (default
    /// [`DEFAULT_TIMEOUT`]); a call to a router that is not running fails at once instead.
    pub fn set_timeout(&mut self, t: Duration) {
        self.timeout = t;
    }

    /// The network part of the service names this client uses (as in
    /// [`ServiceNames::network`]): the one found by [`Self::discover`], for example.
    pub fn network(&self) -> &str {
        self.names.network()
    }

    /// The id the next request will get.
    pub fn next_request_id(&self) -> u64 {
        self.next_id
    }

    /// The node (e.g. to check for termination signals with `node.wait`).
    pub fn node(&self) -> &IpcNode {
        &self.node
    }

    fn no_router(&self, service: String) -> ClientError {
        ClientError::NoRouter {
            service,
            timeout_ms: self.timeout.as_millis(),
        }
    }

    /// Asks one route.
    pub fn ask(&mut self, q: &Query) -> Result<Answer, ClientError> {
        self.call(q, false)
    }

    /// Asks a route and asks the router to keep it active; updates then arrive through
    /// [`Self::next_update`] (subscribed before the request is sent, so none is missed).
    pub fn track(&mut self, q: &Query) -> Result<Answer, ClientError> {
        self.subscribe()?;
        self.call(q, true)
    }

    /// Subscribes to replan updates (done by `track`).
    pub fn subscribe(&mut self) -> Result<(), ClientError> {
        if self.replan.is_none() {
            self.replan = Some(ReplanSubscriber::open(
                &self.node,
                &self.names,
                &ReplanQos::default(),
            )?);
        }
        Ok(())
    }

    fn call(&mut self, q: &Query, keep: bool) -> Result<Answer, ClientError> {
        let id = self.next_id;
        self.next_id += 1;
        let mut req = q.to_request(id, self.client_id, keep);
        req.client_send_ns = now_ns();
        let reply = self.route.call(req, self.timeout)?;
        let reply = reply.ok_or_else(|| self.no_router(self.route.service().to_string()))?;
        Ok(Answer {
            response: *reply,
            round_trip_ns: elapsed_ns(req.client_send_ns, reply.received_ns),
        })
    }

    /// Sends a request without waiting (load tests pipeline several); collect with
    /// [`Self::wait`].
    pub fn send(
        &mut self,
        q: &Query,
    ) -> Result<
        tdroute_common::ipc::Pending<tdroute_common::wire::RouteRequest, RouteResponse>,
        ClientError,
    > {
        let id = self.next_id;
        self.next_id += 1;
        let mut req = q.to_request(id, self.client_id, false);
        req.client_send_ns = now_ns();
        Ok(self.route.send(req)?)
    }

    /// Waits for the answer of a request from [`Self::send`].
    pub fn wait(
        &self,
        p: &tdroute_common::ipc::Pending<tdroute_common::wire::RouteRequest, RouteResponse>,
    ) -> Result<Answer, ClientError> {
        let reply = self
            .route
            .wait(p, self.timeout)?
            .ok_or_else(|| self.no_router(self.route.service().to_string()))?;
        Ok(Answer {
            response: *reply,
            round_trip_ns: elapsed_ns(p.request().client_send_ns, reply.received_ns),
        })
    }

    /// Stops tracking `route_id` (the `request_id` of the [`Self::track`] answer, the updates'
    /// `route_id`) of this client id. Once it returns [`CancelOutcome::Cancelled`],
    /// [`Self::next_update`] returns no update of that route: the router publishes none after
    /// answering, and the ones it published before are dropped here.
    pub fn cancel(&mut self, route_id: u64) -> Result<CancelOutcome, ClientError> {
        let mut req = RouteRequest::cancel(route_id, self.client_id);
        req.client_send_ns = now_ns();
        let reply = self.route.call(req, self.timeout)?;
        let reply = reply.ok_or_else(|| self.no_router(self.route.service().to_string()))?;
        let outcome = match reply.status {
            status::OK => CancelOutcome::Cancelled,
            status::NOT_FOUND => CancelOutcome::NotFound,
            status::NOT_OWNER => CancelOutcome::NotOwner,
            s => CancelOutcome::Other(s),
        };
        if outcome == CancelOutcome::Cancelled {
            self.drop_buffered(route_id)?;
        }
        Ok(outcome)
    }

    /// Takes every update already delivered to the subscriber (the router published them
    /// before it answered the cancel), keeping those of other routes of this client.
    fn drop_buffered(&mut self, route_id: u64) -> Result<(), ClientError> {
        self.held.retain(|u| u.update.route_id != route_id);
        let Some(sub) = self.replan.as_ref() else {
            return Ok(());
        };
        while let Some(s) = sub.receive()? {
            if s.client_id == self.client_id && s.route_id != route_id {
                self.held.push_back(Update {
                    update: *s,
                    received_ns: s.received_ns,
                });
            }
        }
        Ok(())
    }

    /// The next update for this client's routes, waiting up to `timeout` (no polling).
    pub fn next_update(&mut self, timeout: Duration) -> Result<Option<Update>, ClientError> {
        if let Some(u) = self.held.pop_front() {
            return Ok(Some(u));
        }
        self.subscribe()?;
        let sub = self.replan.as_ref().expect("subscribed");
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match sub.wait(left)? {
                Some(s) if s.client_id == self.client_id => {
                    return Ok(Some(Update {
                        update: *s,
                        received_ns: s.received_ns,
                    }))
                }
                Some(_) => continue, // another client's route
                None => return Ok(None),
            }
        }
    }

    /// A file descriptor that becomes readable when an update may be waiting, for an
    /// application's own `poll`/`epoll` loop (subscribes first). After it wakes, take updates
    /// with `next_update(Duration::ZERO)` until it returns `None`: one notification can stand
    /// for several updates, and route answers wake it too. Valid while `self` lives; never
    /// close it.
    pub fn update_fd(&mut self) -> Result<i32, ClientError> {
        self.subscribe()?;
        Ok(self.replan.as_ref().map_or(-1, |s| s.raw_fd()))
    }

    /// The router's status.
    pub fn status(&mut self) -> Result<RouterStatus, ClientError> {
        let id = self.next_id;
        self.next_id += 1;
        let req = StatusRequest {
            request_id: id,
            client_send_ns: now_ns(),
        };
        match self.status.call(req, self.timeout)? {
            Some(r) => Ok(*r),
            None => Err(self.no_router(self.status.service().to_string())),
        }
    }

    /// Whether a router currently serves the route service.
    pub fn has_router(&self) -> bool {
        self.route.has_server()
    }
}

impl From<ClientError> for IpcError {
    fn from(e: ClientError) -> Self {
        match e {
            ClientError::Ipc(e) => e,
            other => IpcError::Wait(other.to_string()),
        }
    }
}
