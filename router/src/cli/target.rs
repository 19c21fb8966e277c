//! The flags of every command that talks to a running router, and connecting with them: to the
//! router of `--network`, or, without it, to the one router running under the prefix
//! (docs/CLI.md, "Finding the router").

use std::time::Duration;

use clap::Args;
use tdroute_common::ipc::{resolve_prefix, set_log_level_warn};
use tdroute_common::NetworkSpec;

use super::{EXIT_BAD_INPUT, EXIT_NO_ROUTER};
use tdroute_client::{ClientError, RouterClient};

/// `--network`, `--prefix`, `--timeout-ms` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct RouterTarget {
    /// Network spec the router runs on (only its name is used: see docs/CLI.md). Without it:
    /// the one router running under the prefix.
    #[arg(long, value_name = "SPEC")]
    pub network: Option<NetworkSpec>,
    /// Service-name prefix (default $TDROUTE_PREFIX or `tdroute`).
    #[arg(long, value_name = "P")]
    pub prefix: Option<String>,
    /// How long to wait for the router (ms): for its answer, and without --network also for
    /// one to be running.
    #[arg(
        long,
        value_name = "MS",
        default_value_t = 2000,
        value_parser = super::bounds::timeout_ms
    )]
    pub timeout_ms: u64,
}

impl RouterTarget {
    /// Connects to the router's services (iceoryx2 logging down to warnings), with the timeout.
    /// With `--network` the connection always succeeds (the calls then fail if no router
    /// answers); without it the router is looked for first ([`RouterClient::discover`]).
    pub fn connect(&self) -> Result<RouterClient, ClientError> {
        set_log_level_warn();
        let prefix = resolve_prefix(self.prefix.as_deref());
        let timeout = Duration::from_millis(self.timeout_ms);
        let mut c = match &self.network {
            Some(spec) => RouterClient::connect(&prefix, &spec.name())?,
            None => RouterClient::discover(&prefix, timeout)?,
        };
        c.set_timeout(timeout);
        Ok(c)
    }
}

/// The exit code of a failed connection or call: several routers and no `--network` is a
/// usage error (2: say which one), a bad prefix too; everything else means no router could be
/// reached (3).
pub fn exit_code(e: &ClientError) -> i32 {
    match e {
        ClientError::SeveralRouters { .. } => EXIT_BAD_INPUT,
        ClientError::Ipc(tdroute_common::ipc::IpcError::BadName(_)) => EXIT_BAD_INPUT,
        _ => EXIT_NO_ROUTER,
    }
}
