//! Why a client call failed.

use tdroute_common::ipc::IpcError;

#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// No router answered within the timeout (none running for this prefix and network, or
    /// it is stuck).
    #[error("no router answered on {service} within {timeout_ms} ms (is `tdroute-router run` running with the same --prefix and --network?)")]
    NoRouter { service: String, timeout_ms: u128 },
    #[error(transparent)]
    Ipc(#[from] IpcError),
}
