//! `tdroute-predictor run`: the live predictor. Publishes a snapshot of the network's predicted
//! travel times over iceoryx2 shared memory every publish period until SIGINT/SIGTERM (or
//! `--duration`), then removes its shared memory and prints its stage timings.

use std::io::{LineWriter, Write};
use std::ops::Bound::{Excluded, Included};
use std::time::{Duration, Instant};

use clap::Args;
use tdroute_common::bounded::{compact, parse_count, parse_in};
use tdroute_common::ipc::{
    create_node, resolve_prefix, set_log_level_warn, IpcError, ServiceNames, SnapshotPublisher,
    SnapshotQos,
};

use super::sim_args::SimArgs;
use super::{CliError, Failure, EXIT_BUSY, EXIT_RUNTIME, EXIT_USAGE};
use crate::publisher::{termination_requested, LivePublisher, LogFormat, Pacing, Stop};
use crate::{Predictor, Simulation};
use tdroute_common::realtime_profile::{self as rtp, Counters, CpuList, RealtimeToml, ThreadPlan};

/// Arguments of `tdroute-predictor run` (docs/CLI.md).
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Network, config, population, snapshot shape, warm-up, seed (as for `predict`). The
    /// network's short name (NAME, or the prefix's last path component) is part of every
    /// service name.
    #[command(flatten)]
    pub sim: SimArgs,
    /// Simulated seconds per wall-clock second, 0.001 to 1000000.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true, value_parser = speed_factor)]
    pub speed_factor: f64,
    /// Wall-clock seconds between publishes, 0.001 to 3600. The default holds the rollout of
    /// the paper's cal network at the default snapshot shape (about 1.4 s on a 2-core VM);
    /// a cycle longer than the period is logged as an overrun.
    #[arg(long, default_value_t = DEFAULT_PUBLISH_PERIOD_S, allow_negative_numbers = true, value_parser = publish_period)]
    pub publish_period: f64,
    /// Service-name prefix (default: $TDROUTE_PREFIX, else `tdroute`).
    #[arg(long)]
    pub prefix: Option<String>,
    /// Stop after this many wall-clock seconds from the start, warm-up included, at most
    /// 31536000 (default: run until SIGINT/SIGTERM).
    #[arg(long, allow_negative_numbers = true, value_parser = duration)]
    pub duration: Option<f64>,
    /// Log one JSON object per line on stderr instead of text lines.
    #[arg(long)]
    pub json_log: bool,
    /// No per-publish log line (start, errors and the summary are still printed).
    #[arg(long, conflicts_with = "json_log")]
    pub quiet: bool,
    /// Lower this process's CPU priority to nice N (0..=19) at start. The rollout is a batch
    /// job that takes most of a core; on a machine it shares with the router, a positive nice
    /// lets the router's replanning pass take the cores the moment a snapshot lands (the
    /// predictor catches up in the router's idle time). 0 leaves the priority as inherited.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 0,
        allow_negative_numbers = true,
        value_parser = nice
    )]
    pub nice: i32,
    /// Stay idle for MS milliseconds after each publish (no live steps, no rollout), whatever
    /// the deadline: the routers' replanning pass on the new snapshot gets the cores to itself.
    /// Matters when the rollout takes about the whole period or longer (it then overruns and
    /// would start the next rollout at once); the publish rate drops by at most MS per period.
    #[arg(
        long,
        value_name = "MS",
        default_value_t = 0.0,
        allow_negative_numbers = true,
        value_parser = router_window
    )]
    pub router_window: f64,
    /// The real-time profile with its defaults: `--lock-memory` and `--rt-priority 60` (below
    /// the router's event loop and workers; each option or `[realtime]` key given overrides).
    #[arg(long)]
    pub realtime: bool,
    /// Lock all memory (mlockall) after start-up, so no rollout faults a page in.
    #[arg(long)]
    pub lock_memory: bool,
    /// SCHED_FIFO priority of the rollout thread, 1 to 99 (0: the normal class); keep it below
    /// the router's, or the rollout delays its replanning.
    #[arg(long, value_name = "P", value_parser = clap::value_parser!(u8).range(0..=99))]
    pub rt_priority: Option<u8>,
    /// CPUs of the rollout thread, e.g. `0` or `0-1`.
    #[arg(long, value_name = "LIST")]
    pub cpus: Option<CpuList>,
    /// Run even if a part of the real-time profile is refused (no privilege), saying so in the
    /// log, instead of refusing to start (exit 5).
    #[arg(long)]
    pub rt_best_effort: bool,
}

/// Default `--publish-period` (s).
pub const DEFAULT_PUBLISH_PERIOD_S: f64 = 2.0;
/// Default SCHED_FIFO priority of `--realtime`: below the router's (80 and 70).
pub const REALTIME_PRIORITY: u8 = 60;
/// Exit code: the real-time profile was refused and `--rt-best-effort` not given.
pub use tdroute_common::realtime_profile::EXIT_PROFILE_REFUSED;

/// What `run` asks of the real-time profile: options over the `[realtime]` table of
/// `--config` over `--realtime`'s defaults.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PredictorProfile {
    /// Lock all memory before the live loop.
    pub lock_memory: bool,
    /// Go on without what is refused.
    pub best_effort: bool,
    /// The rollout (main) thread.
    pub rollout: ThreadPlan,
}

fn predictor_profile(a: &RunArgs) -> Result<PredictorProfile, CliError> {
    let t = match &a.sim.config {
        Some(p) => RealtimeToml::from_config_file(p)
            .map_err(|e| CliError(e.to_string()))?
            .unwrap_or_default(),
        None => RealtimeToml::default(),
    };
    let on = a.realtime;
    let p = PredictorProfile {
        lock_memory: a.lock_memory || t.lock_memory.unwrap_or(on),
        best_effort: a.rt_best_effort || t.best_effort.unwrap_or(false),
        rollout: ThreadPlan {
            priority: a
                .rt_priority
                .or(t.rollout_priority)
                .or(on.then_some(REALTIME_PRIORITY)),
            cpus: a
                .cpus
                .clone()
                .or_else(|| RealtimeToml::cpus(&t.rollout_cpus)),
        },
    };
    if let Some(c) = &p.rollout.cpus {
        c.check_online(tdroute_common::realtime::online_cpus())
            .map_err(|e| CliError(format!("--cpus (or rollout_cpus) {c}: {e}")))?;
    }
    Ok(p)
}

/// The first part of `p`, before anything else is set up: this thread's CPUs, the memory
/// lock (later mappings, the publisher's samples included, are locked as they are made) and a
/// probe of the priority, so that a refusal stops the start before any long work. Refusals are
/// printed; without `best_effort` they stop the start (exit 5). Returns whether memory is
/// locked and whether anything was refused.
fn apply_early(p: &PredictorProfile) -> Result<(bool, bool), Failure> {
    let cpus_only = ThreadPlan {
        priority: None,
        cpus: p.rollout.cpus.clone(),
    };
    let (_, mut refused) = rtp::apply_thread("rollout", &cpus_only);
    let locked = p.lock_memory
        && match rtp::lock_memory() {
            Ok(()) => true,
            Err(e) => {
                refused.push(e);
                false
            }
        };
    if let Some(prio) = p.rollout.priority.filter(|&x| x > 0) {
        if let Err(e) = rtp::probe_priority("rollout", prio) {
            refused.push(e);
        }
    }
    report_refusals(p, &refused)?;
    Ok((locked, !refused.is_empty()))
}

fn report_refusals(p: &PredictorProfile, refused: &[rtp::Refusal]) -> Result<(), Failure> {
    let go_on = refused.is_empty() || p.best_effort;
    for r in refused {
        eprintln!("{}: {r}", if go_on { "warning" } else { "error" });
    }
    if go_on {
        Ok(())
    } else {
        Err(Failure {
            code: EXIT_PROFILE_REFUSED,
            message: rtp::refusing_to_start("--rt-best-effort"),
        })
    }
}

/// The rest of `p` once the warm-up is done (it is start-up work, not worth a real-time
/// class): the rollout thread's priority. Returns the log text of what is in force.
fn apply_priority(p: &PredictorProfile, early: (bool, bool)) -> Result<String, Failure> {
    let (locked, mut degraded) = early;
    let prio_only = ThreadPlan {
        priority: p.rollout.priority,
        cpus: None,
    };
    let (state, refused) = rtp::apply_thread("rollout", &prio_only);
    report_refusals(p, &refused)?;
    degraded |= !refused.is_empty();
    let asked = p.lock_memory || !p.rollout.is_empty();
    Ok(format!(
        "{} (memory {}, rollout {} {} on CPUs {})",
        match (asked, degraded) {
            (false, _) => "off",
            (true, false) => "on",
            (true, true) => "degraded",
        },
        if locked { "locked" } else { "not locked" },
        tdroute_common::realtime::policy_name(state.policy),
        state.priority,
        rtp::cpu_ranges(&state.cpus)
    ))
}

/// `--speed-factor` range: a thousandth of real time to 1,000,000 simulated seconds (11.6
/// days) per wall second.
pub const SPEED_FACTOR: (f64, f64) = (1e-3, 1e6);
/// `--publish-period` range (s): 1 ms to one hour.
pub const PUBLISH_PERIOD_S: (f64, f64) = (1e-3, 3600.0);
/// Longest `--duration` (s): 365 days.
pub const MAX_DURATION_S: f64 = 31_536_000.0;

fn speed_factor(text: &str) -> Result<f64, String> {
    parse_in(
        text,
        SPEED_FACTOR.0..=SPEED_FACTOR.1,
        "simulated seconds per wall second",
    )
}

fn publish_period(text: &str) -> Result<f64, String> {
    parse_in(
        text,
        PUBLISH_PERIOD_S.0..=PUBLISH_PERIOD_S.1,
        "a number of seconds",
    )
}

fn duration(text: &str) -> Result<f64, String> {
    parse_in(
        text,
        (Excluded(0.0), Included(MAX_DURATION_S)),
        "a number of seconds",
    )
}

/// `--nice`: a niceness in `0..=19` (raising priority needs privileges).
fn nice(text: &str) -> Result<i32, String> {
    parse_count(text, 0..=19, "a niceness")
}

/// `--router-window`: milliseconds from 0 to below the longest period (checked against the
/// period given in [`check_args`]).
fn router_window(text: &str) -> Result<f64, String> {
    parse_in(
        text,
        0.0..PUBLISH_PERIOD_S.1 * 1e3,
        "milliseconds below the publish period",
    )
}

/// Checks every argument that can be checked without loading anything (the ranges of single
/// flags are checked by their parsers, see docs/CLI.md).
fn check_args(a: &RunArgs) -> Result<(), CliError> {
    let period_ms = a.publish_period * 1e3;
    if a.router_window >= period_ms {
        return Err(CliError(format!(
            "--router-window {}: expected milliseconds from 0 to below the publish period \
             ({} ms)",
            compact(a.router_window),
            compact(period_ms)
        )));
    }
    if !(0..=19).contains(&a.nice) {
        return Err(CliError(format!(
            "--nice {}: expected a niceness from 0 to 19 (raising priority needs privileges)",
            a.nice
        )));
    }
    Ok(())
}

/// `setpriority` for the whole process before any thread starts (on Linux the call sets the
/// calling thread's niceness, which threads started later inherit).
fn lower_priority(nice: i32) -> Result<(), Failure> {
    if nice == 0 {
        return Ok(());
    }
    tdroute_common::process::set_niceness(nice).map_err(|e| Failure {
        code: EXIT_RUNTIME,
        message: format!("--nice {nice}: {e}"),
    })
}

fn transport_failure(e: IpcError) -> Failure {
    let code = match e {
        IpcError::PublisherExists { .. } => EXIT_BUSY,
        IpcError::ShmTooSmall { .. } | IpcError::BadName(_) => EXIT_USAGE,
        _ => EXIT_RUNTIME,
    };
    Failure {
        code,
        message: e.to_string(),
    }
}

/// Runs `run`: the live publisher until SIGINT/SIGTERM or `--duration`; the error carries the
/// exit status (busy service, bad input, transport failure).
pub fn run(a: &RunArgs) -> Result<(), Failure> {
    // `--duration` counts from here: loading and warm-up are part of the run.
    let started = Instant::now();
    check_args(a)?;
    let profile = predictor_profile(a)?;
    lower_priority(a.nice)?;
    let early = apply_early(&profile)?;
    let sim_args = &a.sim;
    let names = ServiceNames::new(
        &resolve_prefix(a.prefix.as_deref()),
        &sim_args.network.name(),
    )
    .map_err(transport_failure)?;
    let (cfg, net) = sim_args.load()?;
    net.n_arcs().checked_mul(sim_args.slots).ok_or_else(|| {
        CliError(format!(
            "--slots {}: {} arcs x {} slots overflows",
            sim_args.slots,
            net.n_arcs(),
            sim_args.slots
        ))
    })?;
    // The sample's words: the values and the summaries after them (docs/WIRE.md).
    let payload_len =
        tdroute_common::snapshot::PayloadLayout::new(net.n_arcs(), sim_args.slots).words();
    // Installs iceoryx2's SIGINT/SIGTERM handler now, so a signal during start-up or warm-up
    // is recorded instead of killing the process with its shared memory in place.
    let mut stop = termination_requested();
    set_log_level_warn();
    let node =
        create_node(&format!("tdroute-predictor-{}", std::process::id())).map_err(|e| Failure {
            code: EXIT_RUNTIME,
            message: e.to_string(),
        })?;
    // Checks /dev/shm space and refuses a second publisher before any long work.
    let publisher = SnapshotPublisher::create(&node, &names, payload_len, &SnapshotQos::default())
        .map_err(transport_failure)?;
    // After the /dev/shm check, whose message (the service, bytes needed and free) says more.
    sim_args.ensure_memory(net.n_arcs())?;
    let mut sim = Simulation::new(net.clone(), &cfg, sim_args.vehicles, sim_args.seed);
    let warm_steps = sim_args.warmup_steps(&cfg);
    let duration = a.duration.map(Duration::from_secs_f64);
    let over = || duration.is_some_and(|d| started.elapsed() >= d);
    let mut done = 0;
    while done < warm_steps && !stop && !over() {
        let n = (warm_steps - done).min(64);
        for _ in 0..n {
            sim.step();
        }
        done += n;
        stop = termination_requested();
    }
    let mut stderr = LineWriter::with_capacity(4096, std::io::stderr());
    let format = if a.quiet {
        LogFormat::Off
    } else if a.json_log {
        LogFormat::Json
    } else {
        LogFormat::Text
    };
    let mut live = LivePublisher::new(
        sim,
        Predictor::new(sim_args.slots, sim_args.slot_seconds),
        sim_args.vehicles.max(1024),
    );
    let period = Duration::from_secs_f64(a.publish_period);
    let mut pacing = Pacing::new(a.speed_factor, period);
    pacing.duration = duration;
    pacing.start = Some(started);
    pacing.router_window = Duration::from_secs_f64(a.router_window / 1e3);
    // Everything the live loop uses is allocated and mapped now (the publisher's samples, the
    // vehicle arrays with their headroom), locked if asked: take the real-time class.
    let realtime = apply_priority(&profile, early)?;
    let live_start = Counters::now();
    let how = if stop {
        Stop::Signal
    } else if over() {
        Stop::Duration
    } else {
        let _ = start_line(&mut stderr, format, &names, &net, a, payload_len, &realtime);
        live.run(&publisher, &pacing, &mut stderr, format)
            .map_err(transport_failure)?
    };
    let faults = Counters::now().since(&live_start);
    let _ = summary(&mut stderr, format, &live, how, &faults);
    // Ports, then the node: iceoryx2 removes the service's shared memory when its last port
    // goes, and the node's own files when the node goes.
    drop(publisher);
    drop(node);
    Ok(())
}

fn start_line(
    w: &mut dyn Write,
    format: LogFormat,
    names: &ServiceNames,
    net: &tdroute_common::RoadNetwork,
    a: &RunArgs,
    payload_len: usize,
    realtime: &str,
) -> std::io::Result<()> {
    let service = names.snapshot();
    match format {
        LogFormat::Json => writeln!(
            w,
            "{{\"event\":\"start\",\"service\":{},\"n_arcs\":{},\"n_slots\":{},\"payload_bytes\":{},\
             \"publish_period_s\":{},\"speed_factor\":{},\"nice\":{},\"router_window_ms\":{},\"pid\":{},\
             \"realtime\":{}}}",
            serde_json::Value::from(service),
            net.n_arcs(),
            a.sim.slots,
            payload_len * 4,
            a.publish_period,
            a.speed_factor,
            a.nice,
            a.router_window,
            std::process::id(),
            serde_json::Value::from(realtime)
        ),
        _ => writeln!(
            w,
            "publishing {service}: {} arcs x {} slots of {} s ({:.1} MB) every {} s at {}x real \
             time (nice {}, router window {} ms, pid {}; real-time profile {realtime})",
            net.n_arcs(),
            a.sim.slots,
            compact(a.sim.slot_seconds),
            (payload_len * 4) as f64 / 1e6,
            compact(a.publish_period),
            compact(a.speed_factor),
            a.nice,
            compact(a.router_window),
            std::process::id()
        ),
    }
}

fn summary(
    w: &mut dyn Write,
    format: LogFormat,
    live: &LivePublisher,
    how: Stop,
    faults: &Counters,
) -> std::io::Result<()> {
    let why = match how {
        Stop::Signal => "signal",
        Stop::Duration => "duration",
    };
    match format {
        LogFormat::Json => writeln!(
            w,
            "{{\"event\":\"stop\",\"reason\":\"{why}\",\"published\":{},\"overruns\":{},\"t_s\":{},\
             \"live_minor_faults\":{},\"live_major_faults\":{}}}",
            live.sequence(),
            live.overruns(),
            live.sim().time_s(),
            faults.minor_faults,
            faults.major_faults
        )?,
        _ => writeln!(
            w,
            "stopped ({why}): published {} snapshots, {} overruns (cycles longer than the \
             period), simulation at {:.0} s; page faults in the live loop: minor {} major {}",
            live.sequence(),
            live.overruns(),
            live.sim().time_s(),
            faults.minor_faults,
            faults.major_faults
        )?,
    }
    let f = if format == LogFormat::Json {
        LogFormat::Json
    } else {
        LogFormat::Text
    };
    live.timings().write_summary(w, f)
}
