//! `tdroute-router run`: load the network, then serve routes until SIGINT/SIGTERM.

use std::time::Duration;

use clap::Args;
use tdroute_common::bounded::{compact, ensure_memory};
use tdroute_common::ipc::{resolve_prefix, set_log_level_warn, ServiceNames};
use tdroute_common::NetworkSpec;

use super::bounds;
use super::{EXIT_BAD_INPUT, EXIT_NO_ROUTER as EXIT_SERVICE};
use crate::service::event_loop;
use crate::service::log::Log;
use crate::service::ServiceConfig;
use tdroute_engine::RoutingNetwork;

/// Arguments of `tdroute-router run`, the route service daemon; a config file can give the same
/// settings (docs/CONFIG.md), flags win.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Network: builtin, builtin:NAME, sstd:PREFIX or dimacs:PREFIX (its name is part of the
    /// service names, see docs/WIRE.md).
    #[arg(long, value_name = "SPEC")]
    pub network: NetworkSpec,
    /// Config file whose road tables (`[classify]`, `[[category]]`) give the network's
    /// categories: pass the predictor's `--config` so both use the same free-flow speeds.
    #[arg(long, value_name = "FILE")]
    pub config: Option<std::path::PathBuf>,
    /// Service-name prefix (default $TDROUTE_PREFIX or `tdroute`).
    #[arg(long, value_name = "P")]
    pub prefix: Option<String>,
    /// Routes that may be kept active at once (fixed at start).
    #[arg(long, value_name = "N", default_value_t = ServiceConfig::default().capacity,
          value_parser = bounds::capacity)]
    pub capacity: usize,
    /// The snapshot is stale after this many expected periods without a new one.
    #[arg(long, value_name = "K", default_value_t = 3.0, allow_negative_numbers = true,
          value_parser = bounds::stale_after)]
    pub stale_after: f64,
    /// Expected time between snapshots (wall-clock seconds), 0.001 to 3600.
    #[arg(long, value_name = "S", default_value_t = 1.0, allow_negative_numbers = true,
          value_parser = bounds::period_s)]
    pub period: f64,
    /// Replanning deadline, snapshot received -> last update published (ms), at most 60000.
    #[arg(long, value_name = "D", default_value_t = 50.0, allow_negative_numbers = true,
          value_parser = bounds::deadline_ms)]
    pub deadline_ms: f64,
    /// Replanning worker threads (the event-loop thread answers requests meanwhile, it does not
    /// replan).
    #[arg(long, value_name = "T", default_value_t = 2, value_parser = bounds::threads)]
    pub threads: usize,
    /// Clients connected at once, each may track routes (sizes the services; about 8.7 MB of
    /// /dev/shm per client for replan updates).
    #[arg(long, value_name = "N", default_value_t = ServiceConfig::default().max_clients,
          value_parser = bounds::max_clients)]
    pub max_clients: usize,
    /// Log events as JSON lines on stderr.
    #[arg(long)]
    pub json_log: bool,
    /// Log every accepted snapshot (default: only rejections, stale snapshots, misses).
    #[arg(long)]
    pub verbose: bool,
}

/// A value the parsers above accepted (or one set in code) as a `Duration`; `shown` is the
/// flag's value in its own unit, for the message.
fn secs(opt: &str, s: f64, shown: f64) -> Result<Duration, String> {
    Duration::try_from_secs_f64(s)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| format!("{opt} {}: expected a positive number", compact(shown)))
}

/// Runs the service until SIGINT/SIGTERM or `--duration`, and returns the exit code.
pub fn run(args: &RunArgs) -> i32 {
    let cfg = match (|| -> Result<ServiceConfig, String> {
        let cfg = ServiceConfig {
            capacity: args.capacity,
            period: secs("--period", args.period, args.period)?,
            stale_after: args.stale_after,
            deadline: secs("--deadline-ms", args.deadline_ms / 1000.0, args.deadline_ms)?,
            threads: args.threads,
            max_clients: args.max_clients,
        };
        cfg.check()?;
        Ok(cfg)
    })() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let names = match ServiceNames::for_spec(&resolve_prefix(args.prefix.as_deref()), &args.network)
    {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let net = match super::source::load_network(&args.network, args.config.as_deref()) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    // The slots are allocated at start: a capacity memory cannot hold is an error, not an abort.
    let need = cfg
        .capacity
        .saturating_mul(bounds::route_slot_bytes(net.n_nodes()));
    if let Err(e) = ensure_memory(
        need,
        &format!("--capacity {} on {} nodes", cfg.capacity, net.n_nodes()),
    ) {
        eprintln!("error: {e}");
        return EXIT_BAD_INPUT;
    }
    set_log_level_warn();
    let rn = std::sync::Arc::new(RoutingNetwork::new(std::sync::Arc::new(net)));
    let log = Log {
        json: args.json_log,
        verbose: args.verbose,
    };
    match event_loop::run(rn, &names, cfg, &log) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_SERVICE
        }
    }
}
