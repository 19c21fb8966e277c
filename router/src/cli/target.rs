//! The flags of every command that talks to a running router, and connecting with them.

use std::time::Duration;

use clap::Args;
use tdroute_common::ipc::{resolve_prefix, set_log_level_warn};
use tdroute_common::NetworkSpec;

use tdroute_client::{ClientError, RouterClient};

/// `--network`, `--prefix`, `--timeout-ms` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct RouterTarget {
    /// Network spec the router runs on (only its name is used: see docs/CLI.md).
    #[arg(long, value_name = "SPEC")]
    pub network: NetworkSpec,
    /// Service-name prefix (default $TDROUTE_PREFIX or `tdroute`).
    #[arg(long, value_name = "P")]
    pub prefix: Option<String>,
    /// How long to wait for the router (ms).
    #[arg(long, value_name = "MS", default_value_t = 2000)]
    pub timeout_ms: u64,
}

impl RouterTarget {
    /// Connects to the router's services (iceoryx2 logging down to warnings), with the timeout.
    pub fn connect(&self) -> Result<RouterClient, ClientError> {
        set_log_level_warn();
        let prefix = resolve_prefix(self.prefix.as_deref());
        let mut c = RouterClient::connect(&prefix, &self.network.name())?;
        c.set_timeout(Duration::from_millis(self.timeout_ms));
        Ok(c)
    }
}
