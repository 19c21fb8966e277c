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
use crate::service::profile::RouterProfile;
use crate::service::ServiceConfig;
use tdroute_common::realtime_profile::{self as rtp, CpuList, RealtimeToml, ThreadPlan};
use tdroute_engine::{order_cache, CorePotential, OrderCacheUse, RoutingNetwork};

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
    /// Expected time between snapshots (wall-clock seconds), 0.001 to 3600: the predictor's
    /// default `--publish-period`.
    #[arg(long, value_name = "S", default_value_t = 2.0, allow_negative_numbers = true,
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
    /// Admit every tracked route up to `--capacity` and let late passes run to the end,
    /// instead of refusing routes the deadline cannot hold (status `capacity`) and carrying
    /// what a late pass did not reach to the next one (docs/CLI.md, "Admission control").
    #[arg(long)]
    pub no_admission: bool,
    /// The real-time profile with its defaults: `--lock-memory`, `--rt-priority 80`,
    /// `--worker-priority 70` (each option or `[realtime]` key given overrides its part).
    #[arg(long)]
    pub realtime: bool,
    /// Lock all memory (mlockall) once everything is allocated, so nothing is faulted in later.
    #[arg(long)]
    pub lock_memory: bool,
    /// SCHED_FIFO priority of the event-loop thread, 1 to 99 (0: the normal class).
    #[arg(long, value_name = "P", value_parser = clap::value_parser!(u8).range(0..=99))]
    pub rt_priority: Option<u8>,
    /// SCHED_FIFO priority of the replanning workers, 1 to 99 (0: the normal class).
    #[arg(long, value_name = "P", value_parser = clap::value_parser!(u8).range(0..=99))]
    pub worker_priority: Option<u8>,
    /// CPUs of the event-loop thread, e.g. `1` or `0-1,3`.
    #[arg(long, value_name = "LIST")]
    pub cpus: Option<CpuList>,
    /// CPUs of the replanning workers (each may run on any of them).
    #[arg(long, value_name = "LIST")]
    pub worker_cpus: Option<CpuList>,
    /// Run even if a part of the real-time profile is refused (no privilege): reported as
    /// degraded in `status` and the log, instead of refusing to start (exit 5).
    #[arg(long)]
    pub rt_best_effort: bool,
}

/// Exit code: the real-time profile was refused and `--rt-best-effort` not given.
pub use tdroute_common::realtime_profile::EXIT_PROFILE_REFUSED;

/// Default SCHED_FIFO priorities of `--realtime`: the event loop above the workers (requests
/// and publishing preempt a search), both above the predictor's rollout (its default 60).
pub const REALTIME_PRIORITIES: (u8, u8) = (80, 70);

/// The profile asked for: options over the `[realtime]` table of `--config` over `--realtime`'s
/// defaults. Every CPU must be online; the message names the option or key.
pub fn router_profile(args: &RunArgs) -> Result<RouterProfile, String> {
    let t = match &args.config {
        Some(p) => RealtimeToml::from_config_file(p)
            .map_err(|e| e.to_string())?
            .unwrap_or_default(),
        None => RealtimeToml::default(),
    };
    let on = args.realtime;
    let profile = RouterProfile {
        lock_memory: args.lock_memory || t.lock_memory.unwrap_or(on),
        best_effort: args.rt_best_effort || t.best_effort.unwrap_or(false),
        event_loop: ThreadPlan {
            priority: args
                .rt_priority
                .or(t.event_loop_priority)
                .or(on.then_some(REALTIME_PRIORITIES.0)),
            cpus: args
                .cpus
                .clone()
                .or_else(|| RealtimeToml::cpus(&t.event_loop_cpus)),
        },
        workers: ThreadPlan {
            priority: args
                .worker_priority
                .or(t.worker_priority)
                .or(on.then_some(REALTIME_PRIORITIES.1)),
            cpus: args
                .worker_cpus
                .clone()
                .or_else(|| RealtimeToml::cpus(&t.worker_cpus)),
        },
    };
    let online = tdroute_common::realtime::online_cpus();
    for (what, cpus) in [
        ("--cpus (or event_loop_cpus)", &profile.event_loop.cpus),
        ("--worker-cpus (or worker_cpus)", &profile.workers.cpus),
    ] {
        if let Some(c) = cpus {
            c.check_online(online)
                .map_err(|e| format!("{what} {c}: {e}"))?;
        }
    }
    Ok(profile)
}

/// Applies `profile` to `core`; prints every refusal and says whether to go on.
fn apply_profile(
    profile: &RouterProfile,
    core: &mut crate::service::RouterCore<tdroute_common::ipc::SnapshotSample>,
    log: &Log,
) -> bool {
    let (status, refused) = profile.apply(core);
    core.stats.realtime = status;
    let go_on = refused.is_empty() || profile.best_effort;
    for r in &refused {
        eprintln!("{}: {r}", if go_on { "warning" } else { "error" });
    }
    if !go_on {
        eprintln!("error: {}", rtp::refusing_to_start("--rt-best-effort"));
        return false;
    }
    let threads: Vec<String> = status
        .threads()
        .iter()
        .map(|t| {
            format!(
                "{}{}:{}/{}@{}",
                tdroute_common::wire::status_rt::thread_role::name(t.role),
                if t.role == 0 {
                    String::new()
                } else {
                    t.index.to_string()
                },
                tdroute_common::realtime::policy_name(t.policy),
                t.priority,
                rtp::cpu_ranges(&t.cpus())
            )
        })
        .collect();
    use tdroute_common::wire::status_rt::rt_flags;
    log.event(
        "realtime",
        &[
            (
                "profile",
                if status.flags & rt_flags::DEGRADED != 0 {
                    "degraded"
                } else if status.flags & rt_flags::REQUESTED != 0 {
                    "on"
                } else {
                    "off"
                },
            ),
            (
                "memory_locked",
                if status.flags & rt_flags::LOCKED != 0 {
                    "yes"
                } else {
                    "no"
                },
            ),
            ("threads", &threads.join(",")),
        ],
    );
    true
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
            admission: !args.no_admission,
            cut_late_passes: !args.no_admission,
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
    let profile = match router_profile(args) {
        Ok(p) => p,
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
    // A large core's nested-dissection order comes from the cache folder of the OSM import
    // when it holds a valid one (docs/ROUTING.md, "The CCH potential of large cores").
    let (rn, order) = RoutingNetwork::with_order_cache(
        std::sync::Arc::new(net),
        CorePotential::Auto,
        &order_cache::default_dir(),
    );
    match order {
        OrderCacheUse::NotWritten { .. } => eprintln!("warning: {order}"),
        OrderCacheUse::NotNeeded => {}
        _ if args.verbose => eprintln!("network: {order}"),
        _ => {}
    }
    let rn = std::sync::Arc::new(rn);
    let log = Log {
        json: args.json_log,
        verbose: args.verbose,
    };
    let mut setup = |core: &mut _| apply_profile(&profile, core, &log);
    match event_loop::run_with(rn, &names, cfg, &log, &mut setup) {
        Ok(true) => 0,
        Ok(false) => EXIT_PROFILE_REFUSED,
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_SERVICE
        }
    }
}
