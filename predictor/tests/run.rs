//! `tdroute-predictor run` as a real process: snapshots reach a subscriber and validate, late
//! subscribers get one at once, kill -9 and restart need no cleanup, a second predictor is
//! refused, SIGTERM/SIGINT exit 0 leaving no shared memory, bad arguments exit 2.
//!
//! Every test uses its own service prefix `tdptest/<pid>/<test>`; every child is killed when
//! its guard drops, even if the test fails.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tdroute_common::ipc::{
    create_node, existing_services, now_ns, set_log_level_warn, IpcNode, ServiceNames, SnapshotQos,
    SnapshotSample, SnapshotSubscriber,
};
use tdroute_common::snapshot::Expected;
use tdroute_common::{NetworkSpec, RoadNetwork};
use tdroute_predictor::ModelConfig;

const BIN: &str = env!("CARGO_BIN_EXE_tdroute-predictor");
const WAIT: Duration = Duration::from_secs(20);

fn prefix(test: &str) -> String {
    format!("tdptest/{}/{test}", std::process::id())
}

fn names(prefix: &str) -> ServiceNames {
    ServiceNames::new(prefix, "city").unwrap()
}

fn city() -> RoadNetwork {
    NetworkSpec::Builtin("city".into())
        .load(ModelConfig::default().categories())
        .unwrap()
}

fn node(test: &str) -> IpcNode {
    set_log_level_warn();
    create_node(&format!("tdptest-{}-{test}", std::process::id())).unwrap()
}

/// A running predictor; its stderr lines are collected; killed (SIGKILL) on drop.
struct Predictor {
    child: Child,
    lines: Arc<Mutex<Vec<String>>>,
}

impl Predictor {
    fn start(prefix: &str, extra: &[&str]) -> Self {
        Self::start_every(prefix, "0.2", extra)
    }

    /// `extra` flags replace the defaults of the same name.
    fn start_every(prefix: &str, period: &str, extra: &[&str]) -> Self {
        let defaults = [
            ("--network", "builtin:city"),
            ("--vehicles", "1000"),
            ("--slots", "4"),
            ("--slot-seconds", "30"),
            ("--publish-period", period),
            ("--duration", "60"),
            ("--prefix", prefix),
        ];
        let mut args = vec!["run"];
        for (flag, value) in defaults {
            if !extra.contains(&flag) {
                args.extend([flag, value]);
            }
        }
        args.extend_from_slice(extra);
        let mut child = Command::new(BIN)
            .args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn tdroute-predictor");
        let lines = Arc::new(Mutex::new(Vec::new()));
        let sink = lines.clone();
        let stderr = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for l in BufReader::new(stderr).lines().map_while(Result::ok) {
                sink.lock().unwrap().push(l);
            }
        });
        Predictor { child, lines }
    }

    fn pid(&self) -> i32 {
        self.child.id() as i32
    }

    fn signal(&self, sig: i32) {
        // SAFETY: plain kill(2) on our own child's pid.
        assert_eq!(unsafe { libc::kill(self.pid(), sig) }, 0);
    }

    fn stderr(&self) -> String {
        self.lines.lock().unwrap().join("\n")
    }

    /// Waits until a stderr line satisfies `f`.
    fn wait_line(&mut self, f: impl Fn(&str) -> bool) {
        let start = Instant::now();
        while start.elapsed() < WAIT {
            if self.lines.lock().unwrap().iter().any(|l| f(l)) {
                return;
            }
            if let Some(st) = self.child.try_wait().unwrap() {
                panic!("predictor exited ({st}) early:\n{}", self.stderr());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        panic!("line not seen in {WAIT:?}:\n{}", self.stderr());
    }

    fn wait_exit(&mut self) -> ExitStatus {
        let start = Instant::now();
        while start.elapsed() < WAIT {
            if let Some(st) = self.child.try_wait().unwrap() {
                // Let the reader thread take the last lines.
                std::thread::sleep(Duration::from_millis(50));
                return st;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        panic!("predictor did not exit:\n{}", self.stderr());
    }
}

impl Drop for Predictor {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn next(sub: &SnapshotSubscriber) -> SnapshotSample {
    sub.wait_latest(WAIT)
        .unwrap()
        .expect("a snapshot within the wait")
}

#[test]
fn published_snapshots_validate_and_advance_with_the_speed_factor() {
    let p = prefix("publish");
    let net = city();
    let expected = Expected::of(&net);
    let mut pred = Predictor::start(&p, &["--speed-factor", "60"]);
    let node = node("publish");
    let sub = SnapshotSubscriber::open(&node, &names(&p), &SnapshotQos::default()).unwrap();
    let mut got: Vec<(u64, f64, u64)> = Vec::new();
    while got.len() < 6 {
        let s = next(&sub);
        s.view()
            .validate(&expected)
            .unwrap_or_else(|e| panic!("snapshot {} invalid: {e}", s.header().sequence));
        let h = s.header();
        assert_eq!(h.n_slots, 4);
        assert_eq!(h.slot_s, 30.0);
        assert!(h.producer_timestamp_ns <= s.received_ns());
        got.push((h.sequence, h.t0_s, h.producer_timestamp_ns));
    }
    assert!(got[0].0 >= 1);
    for w in got.windows(2) {
        assert!(w[1].0 > w[0].0, "sequences not increasing: {got:?}");
        assert!(w[1].1 > w[0].1, "t0 not advancing: {got:?}");
        assert!(
            w[1].2 > w[0].2,
            "producer timestamps not increasing: {got:?}"
        );
    }
    // Simulated seconds per wall second, over the whole span (loose: pacing, not a benchmark).
    let (a, b) = (got[0], got[got.len() - 1]);
    let rate = (b.1 - a.1) / ((b.2 - a.2) as f64 / 1e9);
    assert!(
        (15.0..=120.0).contains(&rate),
        "t0 advanced at {rate}x: {got:?}"
    );
    pred.signal(libc::SIGINT);
    let st = pred.wait_exit();
    assert_eq!(st.code(), Some(0), "{}", pred.stderr());
    let err = pred.stderr();
    assert!(err.contains("seq 1 t0 0 s"), "{err}");
    assert!(
        err.contains("stopped (signal)") && err.contains("rollout"),
        "{err}"
    );
}

#[test]
fn a_late_subscriber_gets_the_latest_snapshot_at_once() {
    let p = prefix("late");
    // One publish, then nothing for 30 s: what the subscriber gets must come from the history.
    let mut pred = Predictor::start_every(&p, "30", &[]);
    pred.wait_line(|l| l.starts_with("seq 1 "));
    let node = node("late");
    let start = Instant::now();
    let sub = SnapshotSubscriber::open(&node, &names(&p), &SnapshotQos::default()).unwrap();
    let s = sub
        .wait_latest(Duration::from_secs(5))
        .unwrap()
        .expect("the history sample");
    assert_eq!(s.header().sequence, 1);
    assert!(start.elapsed() < Duration::from_secs(5));
    s.view().validate(&Expected::of(&city())).unwrap();
}

#[test]
fn kill_9_then_a_new_predictor_takes_over_without_cleanup() {
    let p = prefix("kill9");
    let expected = Expected::of(&city());
    let mut first = Predictor::start(&p, &[]);
    let node = node("kill9");
    let sub = SnapshotSubscriber::open(&node, &names(&p), &SnapshotQos::default()).unwrap();
    next(&sub).view().validate(&expected).unwrap();
    first.signal(libc::SIGKILL);
    assert_eq!(first.wait_exit().code(), None, "killed by a signal");
    let killed_at = now_ns();
    let mut second = Predictor::start(&p, &[]);
    // Snapshots of the new process: produced after the kill, numbered from 1 again.
    let start = Instant::now();
    let mut seqs = Vec::new();
    while seqs.len() < 3 {
        assert!(start.elapsed() < WAIT, "{}", second.stderr());
        let s = next(&sub);
        if s.header().producer_timestamp_ns > killed_at {
            s.view().validate(&expected).unwrap();
            seqs.push(s.header().sequence);
        }
    }
    assert!(
        seqs[0] <= 3 && seqs.windows(2).all(|w| w[1] > w[0]),
        "{seqs:?}"
    );
    second.signal(libc::SIGTERM);
    assert_eq!(second.wait_exit().code(), Some(0), "{}", second.stderr());
}

#[test]
fn a_second_predictor_is_refused_and_the_first_keeps_publishing() {
    let p = prefix("second");
    let mut first = Predictor::start(&p, &[]);
    let node = node("second");
    let sub = SnapshotSubscriber::open(&node, &names(&p), &SnapshotQos::default()).unwrap();
    let before = next(&sub).header().sequence;
    let mut second = Predictor::start(&p, &[]);
    let st = second.wait_exit();
    assert_eq!(st.code(), Some(3), "{}", second.stderr());
    let err = second.stderr();
    assert!(
        err.contains("already has a publisher") && err.contains(&format!("{p}/city/snapshot")),
        "{err}"
    );
    // The first one is unharmed.
    let start = Instant::now();
    loop {
        let s = next(&sub);
        if s.header().sequence > before + 2 {
            break;
        }
        assert!(start.elapsed() < WAIT);
    }
    assert!(first.child.try_wait().unwrap().is_none());
    first.signal(libc::SIGTERM);
    assert_eq!(first.wait_exit().code(), Some(0), "{}", first.stderr());
}

const IOX_ROOT: &str = "/tmp/iceoryx2";

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.push(p.clone());
                files_under(&p, out);
            } else {
                out.push(p);
            }
        }
    }
}

/// Every iceoryx2 file and directory that belongs to the services of `prefix` or to the node
/// of process `pid`. iceoryx2 names them by: service hash (static configs), unique service id
/// (dynamic configs, `(unique_value << 64) | payload_value` of the static config), and port id
/// (data segments, connections; the node directory holds one `port_tag` per port).
fn owned_files(prefix: &str, pid: i32) -> Vec<PathBuf> {
    let mut all = Vec::new();
    files_under(Path::new(IOX_ROOT), &mut all);
    files_under(Path::new("/dev/shm"), &mut all);
    let name_of = |f: &PathBuf| f.file_name().unwrap().to_string_lossy().to_string();
    let value = |text: &str, key: &str| -> Option<String> {
        text.lines()
            .find_map(|l| l.strip_prefix(key))
            .map(|v| v.trim().trim_matches('"').to_string())
    };
    let mut ids = Vec::new();
    let mut owned = Vec::new();
    for f in &all {
        let name = name_of(f);
        if name.ends_with(".service") {
            let text = std::fs::read_to_string(f).unwrap_or_default();
            if text.contains(&format!("service_name = \"{prefix}/")) {
                ids.extend(value(&text, "service_hash = "));
                let payload = value(&text, "payload_value = ").and_then(|v| v.parse::<u128>().ok());
                let unique = value(&text, "unique_value = ").and_then(|v| v.parse::<u128>().ok());
                if let (Some(p), Some(u)) = (payload, unique) {
                    ids.push(((u << 64) | p).to_string());
                }
            }
        }
        if name == "iox2_node.details" {
            let text = std::fs::read_to_string(f).unwrap_or_default();
            if text.lines().any(|l| l == format!("process = {pid}")) {
                let dir = f.parent().unwrap().to_path_buf();
                for e in std::fs::read_dir(&dir).unwrap().flatten() {
                    let n = e.file_name().to_string_lossy().to_string();
                    if let Some(id) = n
                        .strip_prefix("iox2_")
                        .and_then(|n| n.strip_suffix(".port_tag"))
                    {
                        ids.push(id.to_string());
                    }
                }
                owned.push(dir);
            }
        }
    }
    for f in &all {
        let name = name_of(f);
        if ids.iter().any(|id| name.contains(id.as_str())) {
            owned.push(f.clone());
        }
    }
    owned.sort();
    owned.dedup();
    owned
}

#[test]
fn sigterm_exits_0_and_leaves_no_shared_memory() {
    let p = prefix("sigterm");
    let mut pred = Predictor::start(&p, &[]);
    let mut owned;
    {
        let node = node("sigterm");
        let sub = SnapshotSubscriber::open(&node, &names(&p), &SnapshotQos::default()).unwrap();
        next(&sub);
        owned = owned_files(&p, pred.pid());
        // The test's own subscriber and node go first; what remains is the predictor's.
    }
    let in_shm = |suffix: &str| {
        owned
            .iter()
            .any(|f| f.starts_with("/dev/shm") && f.to_string_lossy().ends_with(suffix))
    };
    assert!(
        in_shm(".data") && in_shm(".dynamic"),
        "the publisher's data segment and the service's dynamic config not found: {owned:?}"
    );
    assert!(
        owned
            .iter()
            .any(|f| f.to_string_lossy().ends_with(".service")),
        "{owned:?}"
    );
    assert!(!existing_services(&names(&p)).unwrap().is_empty());
    pred.signal(libc::SIGTERM);
    let st = pred.wait_exit();
    assert_eq!(st.code(), Some(0), "{}", pred.stderr());
    let err = pred.stderr();
    assert!(
        err.contains("stopped (signal)") && err.contains("p99"),
        "{err}"
    );
    owned.retain(|f| f.exists());
    assert!(owned.is_empty(), "left behind: {owned:?}");
    assert!(existing_services(&names(&p)).unwrap().is_empty());
}

/// Runs `run ARGS`, which must exit within a few seconds (a refused argument is refused before
/// anything long starts); killed and reported otherwise.
fn run_bad(args: &[&str]) -> (Option<i32>, String) {
    let mut cmd = Command::new(BIN);
    cmd.arg("run").args(args);
    let out = tdroute_test_support::run_with_timeout(&mut cmd, Duration::from_secs(10));
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

/// `--nice N` lowers the running predictor's priority (field 19 of /proc/PID/stat) and says so
/// in its start line, as it does the `--router-window`.
#[test]
fn nice_lowers_the_predictors_priority() {
    let p = prefix("nice");
    let mut pred = Predictor::start(&p, &["--nice", "7", "--router-window", "30", "--json-log"]);
    pred.wait_line(|l| l.contains("\"event\":\"start\""));
    let stat = std::fs::read_to_string(format!("/proc/{}/stat", pred.pid())).unwrap();
    // Fields after the parenthesised command name: state is field 3, nice field 19.
    let rest = &stat[stat.rfind(')').unwrap() + 2..];
    let nice: i32 = rest.split(' ').nth(16).unwrap().parse().unwrap();
    assert_eq!(nice, 7, "{stat}");
    assert!(pred.stderr().contains("\"nice\":7"), "{}", pred.stderr());
    // The window itself is timed by `tests/router_window.rs`; the start line reports it.
    assert!(
        pred.stderr().contains("\"router_window_ms\":30"),
        "{}",
        pred.stderr()
    );
}

#[test]
fn bad_arguments_exit_2_with_a_clear_message() {
    let p = prefix("bad");
    let base = ["--network", "builtin:city", "--prefix", &p];
    let cases: &[(&[&str], &str)] = &[
        (
            &["--slots", "0"],
            "'0' for '--slots <SLOTS>': expected a number of slots in 1..=4294967295",
        ),
        // Range errors come from the flags' parsers: clap echoes the text as typed.
        (
            &["--slot-seconds", "0"],
            "'0' for '--slot-seconds <SLOT_SECONDS>': expected a number of seconds in (0, 86400]",
        ),
        (&["--slot-seconds", "1e300"], "'1e300' for '--slot-seconds"),
        (
            &["--speed-factor", "-2"],
            "'-2' for '--speed-factor <SPEED_FACTOR>': expected simulated seconds per wall \
             second in [0.001, 1000000]",
        ),
        (&["--speed-factor", "NaN"], "'NaN' for '--speed-factor"),
        (&["--speed-factor", "1e300"], "'1e300' for '--speed-factor"),
        (&["--speed-factor", "inf"], "'inf' for '--speed-factor"),
        (
            &["--publish-period", "0"],
            "'0' for '--publish-period <PUBLISH_PERIOD>': expected a number of seconds in \
             [0.001, 3600]",
        ),
        (&["--publish-period", "1e300"], "'1e300' for '--publish-period"),
        (&["--warmup", "-1"], "'-1' for '--warmup <WARMUP>'"),
        (
            &["--warmup", "1e300"],
            "'1e300' for '--warmup <WARMUP>': expected a number of seconds in [0, 604800]",
        ),
        (&["--duration", "0"], "'0' for '--duration <DURATION>'"),
        (
            &["--duration", "1e300"],
            "'1e300' for '--duration <DURATION>': expected a number of seconds in (0, 31536000]",
        ),
        (
            &["--nice", "20"],
            "'20' for '--nice <N>': expected a niceness in 0..=19",
        ),
        (&["--nice", "-1"], "'-1' for '--nice <N>'"),
        (
            &["--router-window", "2000"],
            "--router-window 2000: expected milliseconds from 0 to below the publish period (2000 ms)",
        ),
        (&["--router-window", "-5"], "'-5' for '--router-window <MS>'"),
        (&["--router-window", "NaN"], "'NaN' for '--router-window <MS>'"),
        (&["--vehicles", "many"], "--vehicles"),
        (&["--bogus"], "--bogus"),
        (
            &["--slot-seconds", "0.1"],
            "shorter than the simulation step",
        ),
        (&["--config", "/no/such/file.toml"], "/no/such/file.toml"),
    ];
    for (extra, needle) in cases {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let (code, err) = run_bad(&args);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(
            err.contains(needle),
            "{extra:?}: expected {needle:?} in {err}"
        );
    }
    let (code, err) = run_bad(&["--network", "builtin:nosuch", "--prefix", &p]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("nosuch"), "{err}");
    let (code, err) = run_bad(&["--network", "builtin:city", "--prefix", "a//b"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("prefix") && err.contains("a//b"), "{err}");
    let (code, err) = run_bad(&["--prefix", &p]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--network"), "{err}");
}

#[test]
fn a_too_small_dev_shm_is_refused_with_sizes() {
    let p = prefix("shm");
    // 1,112 arcs x 10^8 slots x 4 B x 15 samples: terabytes, more than any /dev/shm here.
    let (code, err) = run_bad(&[
        "--network",
        "builtin:city",
        "--prefix",
        &p,
        "--slots",
        "100000000",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("not enough shared memory")
            && err.contains("/dev/shm")
            && err.contains("bytes free")
            && err.contains(&format!("{p}/city/snapshot")),
        "{err}"
    );
    assert!(existing_services(&names(&p)).unwrap().is_empty());
}

#[test]
fn an_overrunning_rollout_publishes_back_to_back_and_reports_it() {
    let p = prefix("overrun");
    // A 1 ms period that no 40-slot rollout on `city` meets.
    let mut pred = Predictor::start_every(
        &p,
        "0.001",
        &["--slots", "40", "--json-log", "--duration", "1.5"],
    );
    let st = pred.wait_exit();
    assert_eq!(st.code(), Some(0), "{}", pred.stderr());
    let events: Vec<serde_json::Value> = pred
        .stderr()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let publishes: Vec<&serde_json::Value> =
        events.iter().filter(|e| e["event"] == "publish").collect();
    assert!(publishes.len() >= 2, "{}", pred.stderr());
    assert!(publishes.iter().skip(1).all(|e| e["overrun"] == true));
    // Sequences 1, 2, 3, ... one per cycle.
    for (i, e) in publishes.iter().enumerate() {
        assert_eq!(e["sequence"].as_u64(), Some(i as u64 + 1));
    }
    // Not piled up: consecutive publishes are at least a rollout apart.
    for w in publishes.windows(2) {
        let gap = w[1]["producer_timestamp_ns"].as_u64().unwrap()
            - w[0]["producer_timestamp_ns"].as_u64().unwrap();
        assert!(gap >= w[1]["rollout_ns"].as_u64().unwrap(), "{w:?}");
    }
    let stop = events
        .iter()
        .find(|e| e["event"] == "stop")
        .expect("stop line");
    assert_eq!(stop["published"].as_u64(), Some(publishes.len() as u64));
    assert!(stop["overruns"].as_u64().unwrap() >= publishes.len() as u64 - 1);
    let summary = events
        .iter()
        .find(|e| e["event"] == "summary")
        .expect("summary line");
    assert_eq!(
        summary["rollout"]["count"].as_u64(),
        Some(publishes.len() as u64)
    );
}
