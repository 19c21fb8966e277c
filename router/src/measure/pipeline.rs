//! Runs the whole pipeline for a set time and collects every stage: starts `tdroute-predictor
//! run` and `tdroute-router run` as processes under this run's own service prefix, drives them
//! with [`super::load`], reads the router's histograms through its status service and the
//! predictor's from its exit summary, stops both with SIGTERM and checks that no service of the
//! prefix is left in shared memory.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tdroute_common::ipc::{existing_services, ServiceNames};
use tdroute_common::wire::status::stage;
use tdroute_common::wire::RouterStatus;
use tdroute_common::NetworkSpec;

use super::load::{self, LoadConfig, LoadOutcome};
use super::procs::Child;
use super::report::{predictor_rows, replan_passes, Source, StageRow};
use tdroute_client::RouterClient;

/// Everything one measurement run needs.
#[derive(Debug, Clone)]
pub struct PipelineConfig {
    /// The network predictor and router run on.
    pub network: NetworkSpec,
    /// Service-name prefix of the run's own services (keeps it apart from other pipelines).
    pub prefix: String,
    /// How long the load runs.
    pub duration: Duration,
    /// Paced asks per second.
    pub rate_hz: f64,
    /// Routes kept tracked during the load.
    pub track: usize,
    /// Seed of the load's random endpoints.
    pub seed: u64,
    /// Wall seconds between snapshots (predictor `--publish-period`, router `--period`).
    pub publish_period: f64,
    /// Predictor `--vehicles` / `--slots` (None: its defaults).
    pub vehicles: Option<usize>,
    /// See `vehicles`.
    pub slots: Option<usize>,
    /// Predictor `--nice` (0: as inherited).
    pub predictor_nice: i32,
    /// Predictor `--router-window` in ms (0: none).
    pub predictor_window_ms: f64,
    /// Router `--threads` and `--capacity`.
    pub router_threads: usize,
    /// See `router_threads`.
    pub capacity: usize,
    /// The `tdroute-predictor` executable to start.
    pub predictor_bin: PathBuf,
    /// The `tdroute-router` executable to start.
    pub router_bin: PathBuf,
    /// Where the children's logs go.
    pub out_dir: PathBuf,
    /// How long to wait for the first snapshot to reach the router.
    pub startup_timeout: Duration,
    /// More arguments for `tdroute-router run` (e.g. `--realtime`).
    pub router_extra: Vec<String>,
    /// More arguments for `tdroute-predictor run` (e.g. `--realtime`).
    pub predictor_extra: Vec<String>,
    /// `SCHED_FIFO` priority of the load client (this thread) while the load runs (`None`: as
    /// inherited): the client of a real-time router runs in the same class.
    pub client_priority: Option<u8>,
}

/// What a run produced.
pub struct PipelineResult {
    /// One row per measured stage, in pipeline order.
    pub rows: Vec<StageRow>,
    /// What the client load saw.
    pub load: LoadOutcome,
    /// The router's last status before it was stopped.
    pub status: RouterStatus,
    /// Exit status of the predictor (None: killed by a signal).
    pub predictor_exit: Option<i32>,
    /// Exit status of the router (None: killed by a signal).
    pub router_exit: Option<i32>,
    /// Services of the prefix still in shared memory after both stopped (should be empty).
    pub leftover: Vec<String>,
    /// Nodes of the network.
    pub n_nodes: u32,
    /// Arcs of the network.
    pub n_arcs: usize,
    /// Passes of the `replan_steady` row over the deadline.
    pub steady_misses: u64,
    /// Predictor cycles longer than its period (its exit summary; `None`: no summary).
    pub predictor_overruns: Option<u64>,
    /// Snapshots the predictor published (its exit summary).
    pub predictor_published: Option<u64>,
    /// The predictor's publish period (s).
    pub publish_period_s: f64,
}

/// `overruns` and `published` of the predictor's JSON `stop` line.
pub fn predictor_stop(log: &str) -> (Option<u64>, Option<u64>) {
    log.lines()
        .rev()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .find(|v| v["event"] == "stop")
        .map_or((None, None), |v| {
            (v["overruns"].as_u64(), v["published"].as_u64())
        })
}

/// The router-side stages in report order with their span descriptions.
const ROUTER_STAGES: [(usize, &str, &str); 8] = [
    (
        stage::SNAPSHOT_TRANSPORT,
        "snapshot_transport",
        "snapshot published (producer timestamp) -> router received",
    ),
    (
        stage::SNAPSHOT_VALIDATE,
        "snapshot_validate",
        "the summary check, on the router's preparer thread",
    ),
    (
        stage::SNAPSHOT_USABLE,
        "snapshot_usable",
        "router received -> checked, prepared and in use for requests",
    ),
    (
        stage::REPLAN_SEARCH,
        "replan_search",
        "router received -> workers finished the last route (validation included)",
    ),
    (
        stage::REPLAN,
        "replan",
        "router received -> last replan update published (validation included)",
    ),
    (
        stage::REQUEST_TRANSPORT,
        "request_transport",
        "request sent -> router received",
    ),
    (
        stage::ROUTE_COMPUTE,
        "route_compute",
        "route computation alone",
    ),
    (
        stage::REQUEST_SERVICE,
        "request_service",
        "router received -> answered",
    ),
];

/// Every stage row of a finished run: router (status, then `steady` from its log), client
/// (load), predictor (log).
pub fn rows(
    status: &RouterStatus,
    l: &LoadOutcome,
    predictor_log: &str,
    steady: StageRow,
) -> Vec<StageRow> {
    let mut rows: Vec<StageRow> = predictor_rows(predictor_log);
    for (i, name, span) in ROUTER_STAGES {
        rows.push(StageRow::from_summary(
            name,
            span,
            Source::Router,
            &status.latency[i],
        ));
    }
    rows.push(steady);
    let h = &l.hists;
    rows.extend([
        StageRow::from_hist(
            "c_request_transport",
            "request sent -> router received",
            &h.request_transport,
        ),
        StageRow::from_hist(
            "c_request_service",
            "router received -> answered",
            &h.request_service,
        ),
        StageRow::from_hist(
            "c_compute",
            "route computation (compute_ns of each answer)",
            &h.compute,
        ),
        StageRow::from_hist(
            "c_answer_transport",
            "router answered -> answer received",
            &h.answer_transport,
        ),
        StageRow::from_hist(
            "c_round_trip",
            "request sent -> answer received",
            &h.round_trip,
        ),
        StageRow::from_hist(
            "c_update_delivery",
            "replan update published -> client received (one notify per batch the router publishes)",
            &h.update_delivery,
        ),
    ]);
    rows
}

/// The `replan` stage of the passes whose snapshot arrived during the load's paced phase: after
/// the client had tracked all its routes, before it stopped. The router's own `replan`
/// histogram also holds the first passes, which run while its loop thread is computing those
/// (up to `--track`) tracking requests with fewer routes active, and a last one that may run
/// into the shutdown. Also returns how many of them took longer than `deadline_ns`.
fn steady_replans(router_log: &str, l: &LoadOutcome, deadline_ns: u64) -> (StageRow, u64) {
    let mut h = hdrhistogram::Histogram::<u64>::new_with_bounds(1, 3_600_000_000_000, 3)
        .expect("valid histogram bounds");
    let mut missed = 0;
    for (received, took) in replan_passes(router_log) {
        if (l.steady_from_ns..l.steady_until_ns).contains(&received) {
            h.saturating_record(took.max(1));
            missed += u64::from(took > deadline_ns);
        }
    }
    let mut row = StageRow::from_hist(
        "replan_steady",
        "replan of the passes on snapshots received during the paced load (all routes tracked)",
        &h,
    );
    row.source = Source::RouterLog;
    (row, missed)
}

fn startup_error(what: &str, c: &mut Child) -> String {
    format!(
        "{what}; last lines of {} ({}):\n{}",
        c.name,
        c.log.display(),
        c.log_tail(15)
    )
}

/// Runs the pipeline; `progress` gets one line per step (printed on stderr by the CLI).
pub fn run(cfg: &PipelineConfig, progress: &mut dyn FnMut(&str)) -> Result<PipelineResult, String> {
    let names = ServiceNames::for_spec(&cfg.prefix, &cfg.network).map_err(|e| e.to_string())?;
    let net = cfg
        .network
        .load(&tdroute_common::CategoryTable::default())
        .map_err(|e| format!("network {}: {e}", cfg.network))?;
    let spec = cfg.network.to_string();
    let period = cfg.publish_period.to_string();
    let mut pred_args: Vec<String> = [
        "run",
        "--network",
        &spec,
        "--prefix",
        &cfg.prefix,
        "--publish-period",
        &period,
        "--json-log",
        "--seed",
        &cfg.seed.to_string(),
    ]
    .map(String::from)
    .to_vec();
    if let Some(v) = cfg.vehicles {
        pred_args.extend(["--vehicles".into(), v.to_string()]);
    }
    if let Some(s) = cfg.slots {
        pred_args.extend(["--slots".into(), s.to_string()]);
    }
    if cfg.predictor_nice != 0 {
        pred_args.extend(["--nice".into(), cfg.predictor_nice.to_string()]);
    }
    if cfg.predictor_window_ms > 0.0 {
        pred_args.extend([
            "--router-window".into(),
            cfg.predictor_window_ms.to_string(),
        ]);
    }
    pred_args.extend(cfg.predictor_extra.iter().cloned());
    let mut router_args: Vec<String> = [
        "run",
        "--network",
        &spec,
        "--prefix",
        &cfg.prefix,
        "--period",
        &period,
        "--threads",
        &cfg.router_threads.to_string(),
        "--capacity",
        &cfg.capacity.to_string(),
        "--json-log",
        // One line per pass, for the steady-state replanning row.
        "--verbose",
    ]
    .map(String::from)
    .to_vec();
    router_args.extend(cfg.router_extra.iter().cloned());
    progress(&format!(
        "starting router and predictor on {} (prefix {})",
        spec, cfg.prefix
    ));
    let mut router = Child::spawn(
        "router",
        &cfg.router_bin,
        &router_args,
        &cfg.out_dir.join("router.log"),
    )?;
    let mut predictor = Child::spawn(
        "predictor",
        &cfg.predictor_bin,
        &pred_args,
        &cfg.out_dir.join("predictor.log"),
    )?;
    let mut client = RouterClient::with_names(names.clone()).map_err(|e| e.to_string())?;
    client.set_timeout(Duration::from_secs(5));
    // Wait for the first snapshot to be accepted.
    let until = Instant::now() + cfg.startup_timeout;
    loop {
        if router.exited().is_some() {
            return Err(startup_error(
                "the router exited during start-up",
                &mut router,
            ));
        }
        if predictor.exited().is_some() {
            return Err(startup_error(
                "the predictor exited during start-up",
                &mut predictor,
            ));
        }
        if let Ok(s) = client.status() {
            if s.has_snapshot != 0 {
                break;
            }
        }
        if Instant::now() >= until {
            return Err(startup_error(
                &format!(
                    "no snapshot reached the router within {:?}",
                    cfg.startup_timeout
                ),
                &mut predictor,
            ));
        }
        if client.node().wait(Duration::from_millis(100)).is_err() {
            return Err("interrupted during start-up".into());
        }
    }
    progress(&format!(
        "first snapshot in use; tracking {} routes, asking {} routes/s for {:.0} s",
        cfg.track,
        cfg.rate_hz,
        cfg.duration.as_secs_f64()
    ));
    let lc = LoadConfig {
        duration: cfg.duration,
        rate_hz: cfg.rate_hz,
        track: cfg.track,
        n_nodes: net.n_nodes() as u32,
        seed: cfg.seed,
        status_every: Duration::from_secs(1),
    };
    if let Some(p) = cfg.client_priority {
        if let Err(e) = tdroute_common::realtime::set_thread_fifo(p) {
            progress(&format!(
                "the load client stays in the normal class (SCHED_FIFO {p} refused: {e})"
            ));
        }
    }
    let outcome = load::run(&mut client, &lc, |_| {}).map_err(|e| e.to_string());
    if cfg.client_priority.is_some() {
        let _ = tdroute_common::realtime::set_thread_fifo(0);
    }
    // Let the pass in flight finish undisturbed by the shutdown, so every pass on a snapshot
    // received during the load is logged and counted (`replan_steady`).
    let _ = client.node().wait(Duration::from_millis(500));
    let status = client.status().map_err(|e| e.to_string());
    progress("stopping predictor and router (SIGTERM)");
    let predictor_exit = predictor.terminate(Duration::from_secs(10));
    let router_exit = router.terminate(Duration::from_secs(10));
    drop(client);
    let outcome = outcome?;
    let status = status?;
    // iceoryx2 removes a service when its last port goes; give the children's exits a moment.
    let mut leftover = existing_services(&names).map_err(|e| e.to_string())?;
    let until = Instant::now() + Duration::from_secs(3);
    while !leftover.is_empty() && Instant::now() < until {
        std::thread::sleep(Duration::from_millis(50));
        leftover = existing_services(&names).map_err(|e| e.to_string())?;
    }
    let plog = std::fs::read_to_string(&predictor.log).unwrap_or_default();
    let rlog = std::fs::read_to_string(&router.log).unwrap_or_default();
    let (steady, steady_misses) = steady_replans(&rlog, &outcome, status.deadline_ns);
    let (predictor_overruns, predictor_published) = predictor_stop(&plog);
    Ok(PipelineResult {
        predictor_overruns,
        predictor_published,
        publish_period_s: cfg.publish_period,
        rows: rows(&status, &outcome, &plog, steady),
        steady_misses,
        load: outcome,
        status,
        predictor_exit,
        router_exit,
        leftover,
        n_nodes: net.n_nodes() as u32,
        n_arcs: net.n_arcs(),
    })
}

/// Counters of a run for the JSON report.
pub fn counters_json(r: &PipelineResult) -> Value {
    let l = &r.load;
    let s = &r.status;
    json!({
        "asked": l.asked, "answered_ok": l.answered_ok,
        "answered_other_by_status": l.answered_other.to_vec(), "timeouts": l.timeouts,
        "tracked": l.tracked, "track_refused": l.track_refused,
        "track_refused_capacity": l.track_refused_capacity, "updates_received": l.updates,
        "routes_finished": l.finished, "active_routes_min": l.active_min, "active_routes_max": l.active_max,
        "status_samples": l.status_samples, "interrupted": l.interrupted,
        "load_seconds": l.elapsed.as_secs_f64(),
        "router": {
            "snapshots_accepted": s.snapshots_accepted, "snapshots_rejected": s.snapshots_rejected.to_vec(),
            "requests_answered": s.requests_answered, "requests_failed": s.requests_failed,
            "updates_published": s.updates_published, "deadline_ms": s.deadline_ns as f64 / 1e6,
            "deadline_misses": s.deadline_misses, "active_routes_at_end": s.active_routes,
            "stale_at_end": s.stale != 0,
        },
        "predictor_exit": r.predictor_exit, "router_exit": r.router_exit,
        "leftover_services": r.leftover, "replan_steady_deadline_misses": r.steady_misses,
        "predictor_overruns": r.predictor_overruns, "predictor_published": r.predictor_published,
        "router_realtime": crate::cli::status::realtime_json(&s.realtime),
    })
}
