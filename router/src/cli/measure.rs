//! `tdroute-router measure`: run predictor + router under load for `--duration`, print every
//! stage's p50/p90/p99/p99.9/max, write `latency.json`, `latency.csv`, `latency.png` (and with
//! `--bench` the snapshot hand-off figures) into `--out`. The library is `crate::measure`.

use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::Args;
use serde_json::{json, Value};
use tdroute_common::ipc::handoff::{self, Case};
use tdroute_common::ipc::set_log_level_warn;
use tdroute_common::NetworkSpec;

use super::bounds;
use super::{EXIT_BAD_INPUT, EXIT_NO_ROUTER as EXIT_RUN_FAILED, EXIT_OK};
use crate::measure::pipeline::{self, PipelineConfig, PipelineResult};
use crate::measure::procs::sibling_binary;
use crate::measure::report;
use crate::measure::{handoff_bench, plot, stress};

/// Exit code of a run cut short by SIGINT/SIGTERM (the report was still written).
pub const EXIT_INTERRUPTED: i32 = 130;

/// Arguments of `tdroute-router measure` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct MeasureArgs {
    /// Network (default builtin:city; with --bench the paper's `cal` from the data folder).
    #[arg(long, value_name = "SPEC")]
    pub network: Option<NetworkSpec>,
    /// Seconds of load after the first snapshot reached the router.
    #[arg(long, value_name = "S", default_value_t = 30.0, allow_negative_numbers = true,
          value_parser = bounds::run_s)]
    pub duration: f64,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR", default_value = "target/latency")]
    pub out: PathBuf,
    /// Service-name prefix of this run (default `tdmeasure/<pid>`, so it never meets a demo).
    #[arg(long, value_name = "P")]
    pub prefix: Option<String>,
    /// Paced route requests per second.
    #[arg(long, value_name = "HZ", default_value_t = 100.0, allow_negative_numbers = true,
          value_parser = bounds::rate)]
    pub rate: f64,
    /// Routes kept active for replanning during the run.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = bounds::track)]
    pub track: usize,
    /// Wall seconds between snapshots (predictor publish period, router expected period).
    #[arg(long, value_name = "S", default_value_t = 2.0, allow_negative_numbers = true,
          value_parser = bounds::period_s)]
    pub publish_period: f64,
    /// Predictor vehicles (default: the predictor's).
    #[arg(long, value_name = "N", value_parser = bounds::vehicles)]
    pub vehicles: Option<usize>,
    /// Predictor slots per snapshot (default: the predictor's).
    #[arg(long, value_name = "N", value_parser = bounds::slots)]
    pub slots: Option<usize>,
    /// Predictor niceness (`tdroute-predictor run --nice`, 0..=19). The default 10 runs the
    /// rollout, a batch job that takes most of a core, below the router, as an ECU scheduler
    /// would: replanning then gets both cores the moment a snapshot lands. 0 runs both at the
    /// same priority.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 10,
        allow_negative_numbers = true,
        value_parser = bounds::nice
    )]
    pub predictor_nice: i32,
    /// The predictor's `--router-window` (ms): it stays idle this long after each publish, so
    /// the router's replanning pass has both cores (time partitioning, as an ECU schedule
    /// reserves a deadline task's slot). Default: the router's 50 ms replanning deadline, or
    /// half the publish period if that is shorter; 0: no window.
    #[arg(long, value_name = "MS", allow_negative_numbers = true, value_parser = bounds::window_ms)]
    pub predictor_window: Option<f64>,
    /// Router replanning threads.
    #[arg(long, value_name = "T", default_value_t = 2, value_parser = bounds::threads)]
    pub threads: usize,
    /// Router active-route capacity.
    #[arg(long, value_name = "N", default_value_t = 2048, value_parser = bounds::capacity)]
    pub capacity: usize,
    /// The predictor executable (default: `tdroute-predictor` beside this one).
    #[arg(long, value_name = "PATH")]
    pub predictor: Option<PathBuf>,
    /// Also measure the snapshot hand-off (4 KB, 40 MB, controls, Unix-socket baseline).
    #[arg(long)]
    pub bench: bool,
    /// Snapshots per hand-off case.
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = bounds::handoff_rounds)]
    pub handoff_rounds: usize,
    /// TrueType font for the image's text (default: $TDROUTE_FONT or a system DejaVu/Liberation).
    #[arg(long, value_name = "TTF")]
    pub font: Option<PathBuf>,
    /// Seed of the load's random endpoints.
    #[arg(long, default_value_t = 1, value_parser = bounds::seed)]
    pub seed: u64,
    /// Seconds to wait for the first snapshot to reach the router.
    #[arg(long, value_name = "S", default_value_t = 120.0, allow_negative_numbers = true,
          value_parser = bounds::startup_s)]
    pub startup_timeout: f64,
    /// Run the pipeline twice, `--duration` each: without, then with the real-time profile
    /// (router and predictor `--realtime`, the load client at SCHED_FIFO 75), and compare
    /// them (stress.json, stress.txt, latency-stress.png and .svg). Meant next to a competing
    /// load (`--burn`, or `launch_scripts/latency.sh --stress` with stress-ng).
    #[arg(long)]
    pub stress: bool,
    /// Built-in competing load during the runs: N threads that spin and sweep 64 MB each, in
    /// the normal class (0: none), at most 256.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub burn: usize,
}

/// The load client's SCHED_FIFO priority in the real-time run of `--stress`: below the
/// router's event loop (80), above its workers (70), as a client of the same class.
pub const STRESS_CLIENT_PRIORITY: u8 = 75;

/// Arguments of the hidden `handoff-child` subcommand (see `tdroute_common::ipc::handoff`).
#[derive(Debug, Args)]
pub struct HandoffChildArgs {
    /// The case and the service prefix, as the parent passes them.
    #[arg(num_args = 6, required = true, allow_hyphen_values = true)]
    pub words: Vec<String>,
}

/// Runs the publisher side of one hand-off case (the parent re-runs this executable as its
/// child, so the bench needs no second binary); returns the exit status.
pub fn handoff_child(a: &HandoffChildArgs) -> i32 {
    set_log_level_warn();
    let run = Case::from_args(&a.words)
        .and_then(|(p, c)| handoff::publisher_child(&p, &c).map_err(|e| e.to_string()));
    match run {
        Ok(()) => EXIT_OK,
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_RUN_FAILED
        }
    }
}

fn positive(flag: &str, v: f64) -> Result<Duration, String> {
    Duration::try_from_secs_f64(v)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| {
            format!(
                "{flag} {}: expected a positive number of seconds",
                tdroute_common::bounded::compact(v)
            )
        })
}

fn default_network(bench: bool) -> Result<NetworkSpec, String> {
    if !bench {
        return Ok(NetworkSpec::Builtin("city".into()));
    }
    let cal = tdroute_common::data::data_dir().join("tpq-road-networks/cal");
    if !cal.with_extension("cnode").exists() {
        return Err(format!(
            "--bench runs on cal by default, but {}.cnode does not exist (set TDROUTE_DATA_DIR or pass --network)",
            cal.display()
        ));
    }
    Ok(NetworkSpec::Sstd(
        cal.parent()
            .and_then(|d| d.canonicalize().ok())
            .map_or(cal.clone(), |d| d.join("cal")),
    ))
}

fn config(a: &MeasureArgs) -> Result<PipelineConfig, String> {
    if a.track > a.capacity {
        return Err(format!(
            "--track {} is more than --capacity {}",
            a.track, a.capacity
        ));
    }
    // The flags' parsers bound each value; these are the checks between flags, and of a
    // `MeasureArgs` built in code.
    positive("--publish-period", a.publish_period)?;
    if a.burn > 256 {
        return Err(format!("--burn {}: expected 0 to 256 threads", a.burn));
    }
    let period_ms = a.publish_period * 1e3;
    let predictor_window = a.predictor_window.unwrap_or((period_ms / 2.0).min(50.0));
    if !(predictor_window.is_finite() && predictor_window >= 0.0 && predictor_window < period_ms) {
        return Err(format!(
            "--predictor-window {predictor_window}: expected milliseconds from 0 to below the \
             publish period ({period_ms} ms)"
        ));
    }
    let predictor_bin = a
        .predictor
        .clone()
        .unwrap_or_else(|| sibling_binary("tdroute-predictor"));
    if !predictor_bin.exists() {
        return Err(format!(
            "predictor executable {} not found (build it: cargo build --release -p tdroute-predictor, or pass --predictor)",
            predictor_bin.display()
        ));
    }
    Ok(PipelineConfig {
        network: match &a.network {
            Some(n) => n.clone(),
            None => default_network(a.bench)?,
        },
        prefix: a
            .prefix
            .clone()
            .unwrap_or_else(|| format!("tdmeasure/{}", std::process::id())),
        duration: positive("--duration", a.duration)?,
        rate_hz: a.rate,
        track: a.track,
        seed: a.seed,
        publish_period: a.publish_period,
        vehicles: a.vehicles,
        slots: a.slots,
        predictor_nice: a.predictor_nice,
        predictor_window_ms: predictor_window,
        router_threads: a.threads,
        capacity: a.capacity,
        predictor_bin,
        router_bin: std::env::current_exe().map_err(|e| format!("own executable: {e}"))?,
        out_dir: a.out.clone(),
        startup_timeout: positive("--startup-timeout", a.startup_timeout)?,
        router_extra: Vec::new(),
        predictor_extra: Vec::new(),
        client_priority: None,
    })
}

/// Cores, CPU model and load average: the machine the figures come from.
fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_default();
    let load = std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default();
    json!({
        "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0),
        "cpu": cpu, "arch": std::env::consts::ARCH, "loadavg_1_5_15": load,
    })
}

/// Runs `measure`: the pipeline under load, then the report files; returns the exit status
/// (0, 2 for bad input, 3 when the pipeline failed, 130 when interrupted).
pub fn run(a: &MeasureArgs) -> i32 {
    let cfg = match config(a) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    if let Err(e) = std::fs::create_dir_all(&cfg.out_dir) {
        eprintln!("error: --out {}: {e}", cfg.out_dir.display());
        return EXIT_BAD_INPUT;
    }
    // The report's files are checked before the run, so a bad one does not waste it.
    for name in ["latency.json", "latency.csv", "latency.png", "handoff.csv"] {
        if let Err(e) = tdroute_common::output::check_target(&cfg.out_dir.join(name)) {
            eprintln!("error: --out {e}");
            return EXIT_BAD_INPUT;
        }
    }
    set_log_level_warn();
    if a.stress {
        return match stress(a, &cfg) {
            Ok(code) => code,
            Err(e) => {
                eprintln!("error: {e}");
                EXIT_RUN_FAILED
            }
        };
    }
    match measure(a, &cfg) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_RUN_FAILED
        }
    }
}

fn measure(a: &MeasureArgs, cfg: &PipelineConfig) -> Result<i32, String> {
    let machine_before = machine();
    let handoff = if a.bench {
        Some(handoff_bench::run(&cfg.prefix, a.handoff_rounds)?)
    } else {
        None
    };
    let r = pipeline::run(cfg, &mut |m| eprintln!("measure: {m}"))?;
    let machine_after = machine();
    say!("{}", report::table(&r.rows));
    if let Some(h) = &handoff {
        say!("{}", h.table());
    }
    let summary = summary_lines(&r);
    for l in &summary {
        say!("{l}");
    }
    let unix_time_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut doc = json!({
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "finished_unix_time_s": unix_time_s,
        "network": cfg.network.to_string(), "n_nodes": r.n_nodes, "n_arcs": r.n_arcs,
        "prefix": cfg.prefix, "duration_s": cfg.duration.as_secs_f64(), "rate_hz": cfg.rate_hz,
        "track": cfg.track, "publish_period_s": cfg.publish_period, "router_threads": cfg.router_threads,
        "predictor_nice": cfg.predictor_nice, "predictor_window_ms": cfg.predictor_window_ms,
        "machine": {"before": machine_before, "after": machine_after},
        "stages": r.rows.iter().map(|s| s.to_json()).collect::<Vec<_>>(),
        "counters": pipeline::counters_json(&r),
        "summary": summary,
    });
    let (json_path, csv_path) = (
        cfg.out_dir.join("latency.json"),
        cfg.out_dir.join("latency.csv"),
    );
    let handoff_path = cfg.out_dir.join("handoff.csv");
    let handoff_csv = handoff.as_ref().map(|h| h.csv());
    if let Some(h) = &handoff {
        doc["handoff"] = h.to_json();
    }
    let text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
    let rows_csv = report::csv(&r.rows);
    let mut files: Vec<(&Path, &[u8])> = vec![
        (&json_path, text.as_bytes()),
        (&csv_path, rows_csv.as_bytes()),
    ];
    if let Some(h) = &handoff_csv {
        files.push((&handoff_path, h.as_bytes()));
    }
    tdroute_common::output::write_all(&files).map_err(|e| e.to_string())?;
    let font = plot::register_font(a.font.as_deref());
    if font.is_none() {
        eprintln!(
            "measure: no TrueType font found (--font or TDROUTE_FONT): latency.png has no text"
        );
    }
    let h = &r.load.hists;
    let png = cfg.out_dir.join("latency.png");
    plot::draw(
        &png,
        &format!(
            "tdroute pipeline latency, {} ({} asks, {} tracked, {:.0} s)",
            cfg.network.name(),
            r.load.asked,
            cfg.track,
            r.load.elapsed.as_secs_f64()
        ),
        &[
            ("request sent -> router received", &h.request_transport),
            ("route compute", &h.compute),
            ("router received -> answered", &h.request_service),
            ("answered -> answer received", &h.answer_transport),
            ("round trip", &h.round_trip),
            ("replan update published -> received", &h.update_delivery),
        ],
        font.is_some(),
    )?;
    say!(
        "wrote {}/latency.json, latency.csv, latency.png{}",
        cfg.out_dir.display(),
        if handoff.is_some() {
            ", handoff.csv"
        } else {
            ""
        }
    );
    if !r.leftover.is_empty() {
        eprintln!(
            "error: services left in shared memory after the run: {:?}",
            r.leftover
        );
        return Ok(EXIT_RUN_FAILED);
    }
    if r.load.interrupted {
        eprintln!(
            "measure: interrupted after {:.1} s; the report covers that part",
            r.load.elapsed.as_secs_f64()
        );
        return Ok(EXIT_INTERRUPTED);
    }
    Ok(EXIT_OK)
}

/// `--stress`: both runs next to the competing load, then the comparison.
fn stress(a: &MeasureArgs, cfg: &PipelineConfig) -> Result<i32, String> {
    let machine_before = machine();
    let burner = stress::Burner::start(a.burn);
    if burner.threads() > 0 {
        eprintln!(
            "measure: competing load: {} burner threads",
            burner.threads()
        );
    }
    let run_one = |label: &str, realtime: bool| -> Result<PipelineResult, String> {
        let mut c = cfg.clone();
        c.prefix = format!("{}/{label}", cfg.prefix);
        c.out_dir = cfg.out_dir.join(label);
        std::fs::create_dir_all(&c.out_dir).map_err(|e| format!("{}: {e}", c.out_dir.display()))?;
        if realtime {
            c.router_extra = vec!["--realtime".into()];
            c.predictor_extra = vec!["--realtime".into()];
            c.client_priority = Some(STRESS_CLIENT_PRIORITY);
        }
        eprintln!("measure: run {label} ({:.0} s)", c.duration.as_secs_f64());
        pipeline::run(&c, &mut |m| eprintln!("measure [{label}]: {m}"))
    };
    let normal = run_one("normal", false)?;
    let rt = run_one("realtime", true)?;
    drop(burner);
    let machine_after = machine();
    let runs = [("normal", &normal), ("realtime", &rt)];
    let text = stress::table(&runs);
    say!("{text}");
    let doc = json!({
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "network": cfg.network.to_string(), "duration_s_per_run": cfg.duration.as_secs_f64(),
        "rate_hz": cfg.rate_hz, "track": cfg.track, "publish_period_s": cfg.publish_period,
        "burn_threads": a.burn, "client_priority_realtime": STRESS_CLIENT_PRIORITY,
        "machine": {"before": machine_before, "after": machine_after},
        "runs": stress::to_json(&runs),
    });
    let json_text = serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())?;
    let (json_path, txt_path) = (
        cfg.out_dir.join("stress.json"),
        cfg.out_dir.join("stress.txt"),
    );
    tdroute_common::output::write_all(&[
        (&json_path, json_text.as_bytes()),
        (&txt_path, text.as_bytes()),
    ])
    .map_err(|e| e.to_string())?;
    let font = plot::register_font(a.font.as_deref());
    let (hn, hr) = (&normal.load.hists, &rt.load.hists);
    let files = plot::draw_png_svg(
        &cfg.out_dir.join("latency-stress"),
        &format!(
            "tdroute under a competing load, {}: without vs with the real-time profile",
            cfg.network.name()
        ),
        &[
            ("round trip, normal", &hn.round_trip),
            ("round trip, real-time", &hr.round_trip),
            ("update delivery, normal", &hn.update_delivery),
            ("update delivery, real-time", &hr.update_delivery),
            ("request transport, normal", &hn.request_transport),
            ("request transport, real-time", &hr.request_transport),
        ],
        font.is_some(),
    );
    match files {
        Ok([png, svg]) => say!(
            "wrote {}/stress.json, stress.txt, {}, {}",
            cfg.out_dir.display(),
            png.display(),
            svg.display()
        ),
        Err(e) => eprintln!("measure: no histogram: {e}"),
    }
    let left: Vec<&String> = normal.leftover.iter().chain(&rt.leftover).collect();
    if !left.is_empty() {
        eprintln!("error: services left in shared memory after the runs: {left:?}");
        return Ok(EXIT_RUN_FAILED);
    }
    if normal.load.interrupted || rt.load.interrupted {
        return Ok(EXIT_INTERRUPTED);
    }
    Ok(EXIT_OK)
}

/// The lines a reader looks for first: round trip with compute apart, replanning against its
/// deadline, counts, clean shutdown.
fn summary_lines(r: &PipelineResult) -> Vec<String> {
    let find = |n: &str| r.rows.iter().find(|s| s.name == n);
    let ms = |ns: u64| ns as f64 / 1e6;
    let us = |ns: u64| ns as f64 / 1e3;
    let mut v = Vec::new();
    if let (Some(rt), Some(c)) = (find("c_round_trip"), find("c_compute")) {
        v.push(format!(
            "round trip p50 {:.1} us, p99 {:.1} us; of which route compute p50 {:.1} us, p99 {:.1} us ({} asks)",
            us(rt.p50_ns), us(rt.p99_ns), us(c.p50_ns), us(c.p99_ns), rt.count
        ));
    }
    if let Some(rp) = find("replan") {
        let dl = r.status.deadline_ns;
        v.push(format!(
            "replanning {}-{} active routes: p99 {:.1} ms, max {:.1} ms over {} snapshots (deadline {:.0} ms: {}; router counted {} misses)",
            r.load.active_min, r.load.active_max, ms(rp.p99_ns), ms(rp.max_ns), rp.count, ms(dl),
            if rp.p99_ns <= dl { "met" } else { "MISSED" }, r.status.deadline_misses
        ));
    }
    if let Some(st) = find("replan_steady") {
        v.push(format!(
            "  steady (snapshots received during the paced load, all routes tracked): p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms over {} snapshots, {} over the deadline",
            ms(st.p50_ns), ms(st.p99_ns), ms(st.max_ns), st.count, r.steady_misses
        ));
    }
    v.push(format!(
        "asks {} (ok {}, timeouts {}), tracked {} (refused {}, {} of them for capacity), updates received {}, routes finished {}",
        r.load.asked, r.load.answered_ok, r.load.timeouts, r.load.tracked, r.load.track_refused,
        r.load.track_refused_capacity, r.load.updates, r.load.finished
    ));
    if let (Some(pubs), Some(over)) = (r.predictor_published, r.predictor_overruns) {
        v.push(format!(
            "predictor: {pubs} snapshots published, {over} overruns (cycles longer than the \
             {} s period)",
            r.publish_period_s
        ));
    }
    v.push(format!(
        "predictor exit {:?}, router exit {:?}, services left in shared memory: {}",
        r.predictor_exit,
        r.router_exit,
        if r.leftover.is_empty() {
            "none".to_string()
        } else {
            format!("{:?}", r.leftover)
        }
    ));
    v
}
