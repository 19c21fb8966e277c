//! How many clients the router's services are sized for, and how a client opens them.
//!
//! iceoryx2 0.10 fixes every port and node limit when a service is **created**; opening an
//! existing service with a limit set checks that the service has *at least* that much (e.g.
//! `PublishSubscribeOpenError::DoesNotSupportRequestedAmountOfSubscribers`), and a limit left
//! unset is not checked at all. So the router creates its services (route, status, replan and
//! their events) sized for `--max-clients`, and a client opens them **without** limits, which
//! accepts whatever size the router chose; only when a service does not exist yet (no router
//! running) does the client create it, sized for [`DEFAULT_MAX_CLIENTS`].
//!
//! What one client (a `RouterClient`, the CLI's `ask`/`status`, the Python example) uses: one
//! node; one client port on `route` and one on `status`; one subscriber on `replan` once it
//! tracks; two notifiers on `request-event` and up to three listeners on `answer-event`. The
//! router uses one node, two listeners and three notifiers. [`EventQos::for_clients`] counts
//! those; a client beyond the limit gets [`super::IpcError::Full`] when it connects (or, for
//! the replan subscriber, when it first tracks), never a hang.
#![warn(missing_docs)]

/// Clients at once when `tdroute-router run` is started without `--max-clients`.
pub const DEFAULT_MAX_CLIENTS: usize = 16;
/// Largest `--max-clients` accepted (the replan service alone reserves about 8.7 MB of
/// shared memory per client, see `ReplanQos::worst_case_bytes`).
pub const MAX_CLIENTS_LIMIT: usize = 256;
/// Nodes beyond the clients: the router and short-lived tools (`services`, a second router
/// that is then refused, ...).
pub const SPARE_NODES: usize = 8;
/// Event ports beyond those the clients and the router need.
const SPARE_PORTS: usize = 8;

/// Limits of the `request-event` and `answer-event` services (the router's events).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EventQos {
    /// Listener ports the event service admits.
    pub max_listeners: usize,
    /// Notifier ports the event service admits.
    pub max_notifiers: usize,
    /// Nodes (processes) that may open it.
    pub max_nodes: usize,
}

impl EventQos {
    /// Room for `clients` clients (3 ports each on one event service at most) and the router.
    pub fn for_clients(clients: usize) -> Self {
        EventQos {
            max_listeners: 3 * clients + SPARE_PORTS,
            max_notifiers: 3 * clients + SPARE_PORTS,
            max_nodes: clients + SPARE_NODES,
        }
    }
}

impl Default for EventQos {
    fn default() -> Self {
        Self::for_clients(DEFAULT_MAX_CLIENTS)
    }
}

/// Which end opens a service: the router creates it with its limits, a client opens it as it
/// is (creating it with the defaults only if it does not exist yet).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Creates the service with its limits (refuses one that exists with smaller ones).
    Router,
    /// Opens the service as it is.
    Client,
}
