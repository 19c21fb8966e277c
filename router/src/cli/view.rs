//! `tdroute-router view`: serve a web view of a running predictor + router (docs/VIEW.md).

use std::io::Write;
use std::net::SocketAddr;
use std::time::Duration;

use clap::Args;
use tdroute_common::ipc::{resolve_prefix, set_log_level_warn, ServiceNames};
use tdroute_common::NetworkSpec;

use super::source::load_network;
use super::{EXIT_BAD_INPUT, EXIT_NO_ROUTER, EXIT_OK};

/// The arguments of `view` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct ViewArgs {
    /// The network the router runs on (loaded here: the page draws it).
    #[arg(long, value_name = "SPEC")]
    pub network: NetworkSpec,
    /// The config the router was started with, if any (road categories, `[osm]` rules).
    #[arg(long, value_name = "FILE")]
    pub config: Option<std::path::PathBuf>,
    /// Service-name prefix (default $TDROUTE_PREFIX or `tdroute`).
    #[arg(long, value_name = "P")]
    pub prefix: Option<String>,
    /// Address to serve the page on (port 0: any free port, printed).
    #[arg(long, value_name = "ADDR:PORT", default_value = "127.0.0.1:8080", value_parser = listen_addr)]
    pub listen: SocketAddr,
    /// Allow a --listen address other than loopback (the view has no authentication: anyone
    /// who reaches it can ask and track routes).
    #[arg(long)]
    pub allow_remote: bool,
    /// How often the router's status is asked (ms, 10 to 60000).
    #[arg(long, value_name = "MS", default_value_t = 500, value_parser = status_period_ms)]
    pub status_period_ms: u64,
    /// The view's niceness (0..=19). The default 19 and the normal class (`SCHED_OTHER`, set
    /// even if started from a real-time parent) keep it out of the router's way: a busy view
    /// gets what the router leaves over, and a real-time router never waits for it.
    #[arg(long, value_name = "N", default_value_t = 19, value_parser = super::bounds::nice)]
    pub nice: i32,
    /// How long one call to the router may take (ms).
    #[arg(long, value_name = "MS", default_value_t = 2000, value_parser = super::bounds::timeout_ms)]
    pub timeout_ms: u64,
}

/// `--listen`: an IP address (v4, or v6 in brackets) and a port; a host name is refused (the
/// view binds exactly what it is given, and `localhost` may resolve to more than loopback).
fn listen_addr(text: &str) -> Result<SocketAddr, String> {
    text.parse::<SocketAddr>().map_err(|_| {
        "expected an IP address and a port 0..=65535, e.g. 127.0.0.1:8080 or [::1]:8080 \
         (no host name)"
            .to_string()
    })
}

/// `--status-period-ms`: 10 ms to a minute (faster would only load the router).
fn status_period_ms(text: &str) -> Result<u64, String> {
    tdroute_common::bounded::parse_count(text, 10..=60_000, "milliseconds")
}

/// Runs `view` until SIGINT/SIGTERM; returns the exit code (0, 2 bad input, 3 the pipeline's
/// services cannot be opened).
pub fn run(args: &ViewArgs) -> i32 {
    if !args.listen.ip().is_loopback() && !args.allow_remote {
        eprintln!(
            "error: --listen {}: not a loopback address; add --allow-remote to serve other hosts",
            args.listen
        );
        return EXIT_BAD_INPUT;
    }
    let net = match load_network(&args.network, args.config.as_deref()) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    // Before any thread starts: they inherit both.
    if let Err(e) = tdroute_common::realtime::set_thread_fifo(0)
        .and_then(|()| tdroute_common::process::set_niceness(args.nice))
    {
        eprintln!(
            "view: warning: cannot run at niceness {} in SCHED_OTHER: {e}",
            args.nice
        );
    }
    set_log_level_warn();
    let prefix = resolve_prefix(args.prefix.as_deref());
    let names = match ServiceNames::for_spec(&prefix, &args.network) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let cfg = crate::view::ViewConfig {
        listen: args.listen,
        names,
        status_period: Duration::from_millis(args.status_period_ms),
        timeout: Duration::from_millis(args.timeout_ms),
    };
    let name = args.network.name();
    let r = crate::view::serve(net, &cfg, |addr| {
        let mut out = std::io::stdout().lock();
        let _ = writeln!(
            out,
            "view: http://{addr}/ (network {name}, prefix {prefix})"
        );
        let _ = out.flush();
    });
    match r {
        Ok(()) => EXIT_OK,
        Err(e) => {
            eprintln!("error: {e}");
            if e.starts_with("cannot listen") {
                EXIT_BAD_INPUT
            } else {
                EXIT_NO_ROUTER
            }
        }
    }
}
