//! Why a client call failed.

use tdroute_common::ipc::IpcError;

/// A failed connection or call; `Display` says what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// No router answered within the timeout (none running for this prefix and network, or
    /// it is stuck).
    #[error("no router answered on {service} within {timeout_ms} ms (is `tdroute-router run` running with the same --prefix and --network?)")]
    NoRouter {
        /// The service the request went to.
        service: String,
        /// How long the call waited.
        timeout_ms: u128,
    },
    /// [`crate::RouterClient::discover`] found no router running under the prefix.
    #[error("no router running under prefix {prefix} (looked for {waited_ms} ms; start one with `tdroute-router run --network SPEC --prefix {prefix}`)")]
    NoRouterRunning {
        /// The prefix searched.
        prefix: String,
        /// How long it kept looking.
        waited_ms: u128,
    },
    /// [`crate::RouterClient::discover`] found several routers under the prefix and cannot
    /// choose: the caller must name the network.
    #[error("{} routers run under prefix {prefix}, on the networks {}: say which one with --network", .networks.len(), .networks.join(", "))]
    SeveralRouters {
        /// The prefix searched.
        prefix: String,
        /// Their networks as in the service names, sorted.
        networks: Vec<String>,
    },
    /// SIGINT or SIGTERM arrived while waiting for a router to appear.
    #[error("interrupted (SIGINT/SIGTERM) while looking for a router")]
    Interrupted,
    /// The transport failed (shared memory, a service's limits, a bad name, ...).
    #[error(transparent)]
    Ipc(#[from] IpcError),
}
