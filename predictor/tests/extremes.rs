//! Numbers at their extremes, special output files and signals, against the real binary: every
//! extreme value is refused at once (exit 2, the flag or config field and the value as typed),
//! long work stops on SIGTERM and on `--duration`, and `--out` never replaces a special file.
//!
//! Every `run` uses its own service prefix (`tdroute_test_support::prefix`).

use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use tdroute_test_support::{prefix, Scratch, Watched};

const BIN: &str = env!("CARGO_BIN_EXE_tdroute-predictor");

/// The predictor with `args`, its stderr lines collected.
fn start(args: &[&str]) -> Watched {
    Watched::start(BIN, args)
}

/// Runs the binary to its end (at most 10 s): exit code and stderr.
fn run(args: &[&str]) -> (Option<i32>, String) {
    let mut cmd = Command::new(BIN);
    cmd.args(args);
    let out = tdroute_test_support::run_with_timeout(&mut cmd, Duration::from_secs(10));
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn predict_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "predict",
        "--network",
        "builtin:small",
        "--vehicles",
        "100",
        "--out",
        out,
    ];
    if !extra.contains(&"--slots") {
        args.extend(["--slots", "2"]);
    }
    args.extend_from_slice(extra);
    args
}

#[test]
fn predict_refuses_extreme_numbers_at_once_echoing_them() {
    let scratch = Scratch::new("pext-flags");
    let d = scratch.dir();
    let out = d.join("never.snap");
    let o = out.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--slot-seconds", "1e300"],
            "invalid value '1e300' for '--slot-seconds <SLOT_SECONDS>': expected a number of \
             seconds in (0, 86400]",
        ),
        (&["--slot-seconds", "NaN"], "'NaN' for '--slot-seconds"),
        (&["--slot-seconds", "inf"], "'inf' for '--slot-seconds"),
        (&["--slot-seconds", "-0"], "'-0' for '--slot-seconds"),
        (&["--slot-seconds", "86400.001"], "'86400.001'"),
        (
            &["--warmup", "1e300"],
            "invalid value '1e300' for '--warmup <WARMUP>': expected a number of seconds in \
             [0, 604800]",
        ),
        (&["--warmup=-1e-300"], "'-1e-300' for '--warmup"),
        (
            &["--slots", "18446744073709551616"],
            "'18446744073709551616'",
        ),
        (
            &["--slots", "4294967296"],
            "invalid value '4294967296' for '--slots <SLOTS>': expected a number of slots in \
             1..=4294967295",
        ),
        (&["--vehicles", "-1"], "'-1'"),
        (
            &["--seed", "18446744073709551616"],
            "'18446744073709551616'",
        ),
    ];
    for (extra, needle) in cases {
        let t = Instant::now();
        let (code, err) = run(&predict_args(o, extra));
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert!(
            err.contains(needle),
            "{extra:?}: expected {needle:?} in {err}"
        );
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "{extra:?} took {:?}",
            t.elapsed()
        );
        assert!(!out.exists());
    }
    // The bounds themselves are accepted (a short horizon keeps this quick).
    let (code, err) = run(&predict_args(
        o,
        &["--slot-seconds", "86400", "--slots", "1"],
    ));
    assert_eq!(code, Some(0), "{err}");
}

/// Config values at their extremes: `FILE: field ... found VALUE as written`, exit 2.
#[test]
fn configs_out_of_range_name_the_file_the_field_and_the_value() {
    let scratch = Scratch::new("pext-config");
    let d = scratch.dir();
    let out = d.join("never.snap");
    let o = out.to_str().unwrap();
    let three = |last: &str| {
        format!(
            "[[category]]\nname = 'h'\nfree_flow_kmh = 100\njam_kmh = 10\n\
             [[category]]\nname = 'a'\nfree_flow_kmh = 60\njam_kmh = 7\n\
             [[category]]\nname = 'l'\nfree_flow_kmh = 40\njam_kmh = 5\n{last}\n"
        )
    };
    let veh = |field: &str, v: &str| {
        let mut fields = vec![
            ("share", "1"),
            ("thickness_m", "1.8"),
            ("length_m", "5"),
            ("max_speed_kmh", "100"),
        ];
        for f in &mut fields {
            if f.0 == field {
                f.1 = v;
            }
        }
        let body: String = fields.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
        format!("[[vehicle]]\nname = 'v'\n{body}")
    };
    let cases: Vec<(String, &str)> = vec![
        (
            "[[category]]\nname = 'x'\nfree_flow_kmh = 1e-37\njam_kmh = 1e-37\n".into(),
            "category 0 (x): free_flow_kmh must be a positive number: expected km/h in [1, 500], \
             found 1e-37",
        ),
        (
            three("lane_width_m = 1e-45"),
            "category 2 (l): lane_width_m must be a positive number: expected metres in \
             [0.5, 10], found 1e-45",
        ),
        (three("lanes = 4000000000"), "category 2 (l): lanes must be at least 1: expected 1..=16, found 4000000000"),
        (
            "[[category]]\nname = 'x'\nfree_flow_kmh = 3e38\njam_kmh = 5\n".into(),
            "free_flow_kmh must be a positive number: expected km/h in [1, 500], found 3e38",
        ),
        (
            "[[category]]\nname = 'x'\nfree_flow_kmh = 50\njam_kmh = 0.01\n".into(),
            "jam_kmh must be a positive number: expected km/h in [0.1, free_flow_kmh], found 0.01",
        ),
        (
            "[[category]]\nname = 'x'\nfree_flow_kmh = 50\njam_kmh = nan\n".into(),
            "jam_kmh must be a positive number",
        ),
        ("dt_s = 1e-300".into(), "dt_s = 1e-300: expected a positive number of seconds in [0.01, 600]"),
        ("dt_s = 1e300".into(), "dt_s = 1e300"),
        ("alpha = 1e30\nbeta = 2e30".into(), "alpha = 1e30: expected a number >= 0 and at most 1000"),
        ("beta = inf".into(), "beta = inf: expected alpha < beta <= 1000"),
        ("exit_weight = 3e38".into(), "exit_weight = 3e38: expected a number >= 0 and at most 1000000"),
        ("[inflow]\nperiod_s = 1e300".into(), "inflow.period_s = 1e300: expected a number >= dt_s (1) and at most 86400"),
        ("[inflow]\nmax_count = 4294967295".into(), "inflow.max_count = 4294967295: expected at most 10000"),
        ("[inflow]\nmax_count = 4294967296".into(), "max_count"),
        (veh("share", "3e38"), "vehicle 0 (v): share must be a number >= 0 and at most 1000000, found 3e38"),
        (veh("thickness_m", "1e30"), "vehicle 0 (v): thickness_m must be a positive number: expected metres in (0, 10], found 1e30"),
        (veh("length_m", "1e-46"), "length_m must be a positive number"),
        (veh("max_speed_kmh", "1e9"), "max_speed_kmh must be a positive number: expected km/h in (0, 500], found 1e9"),
    ];
    for (i, (text, needle)) in cases.iter().enumerate() {
        let cfg = d.join(format!("c{i}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let (code, err) = run(&predict_args(o, &["--config", cfg.to_str().unwrap()]));
        assert_eq!(code, Some(2), "{text}: {err}");
        let head = format!("error: {}: ", cfg.display());
        assert!(
            err.starts_with(&head),
            "{text}: expected {head:?} first in {err}"
        );
        assert!(err.contains(needle), "{text}: expected {needle:?} in {err}");
        assert!(!err.contains("internal error"), "{text}: {err}");
        assert!(!out.exists());
    }
}

#[test]
fn too_few_categories_for_a_builtin_network_name_the_config_file() {
    let scratch = Scratch::new("pext-builtin-cats");
    let d = scratch.dir();
    let cfg = d.join("one.toml");
    std::fs::write(
        &cfg,
        "[[category]]\nname = 'only'\nfree_flow_kmh = 50\njam_kmh = 5\n",
    )
    .unwrap();
    let out = d.join("never.snap");
    let (code, err) = run(&predict_args(
        out.to_str().unwrap(),
        &["--config", cfg.to_str().unwrap()],
    ));
    assert_eq!(code, Some(2), "{err}");
    let want = format!(
        "error: {}: [[category]]: built-in networks use categories 0 (highway), 1 (arterial) \
         and 2 (local): expected at least 3, found 1",
        cfg.display()
    );
    assert!(err.starts_with(&want), "{err}");
    assert!(!out.exists());
}

/// Makes a FIFO at `p` with the `mkfifo` tool (no unsafe code in the test).
fn mkfifo(p: &Path) {
    let o = tdroute_test_support::run("mkfifo", &[p]);
    assert!(o.status.success(), "mkfifo {}: {o:?}", p.display());
}

fn is_fifo(p: &Path) -> bool {
    std::fs::symlink_metadata(p).unwrap().file_type().is_fifo()
}

#[test]
fn out_never_replaces_a_special_file_and_follows_a_symlink_to_a_regular_one() {
    let scratch = Scratch::new("pext-out");
    let d = scratch.dir();
    let fifo = d.join("pipe");
    mkfifo(&fifo);
    let (code, err) = run(&predict_args(fifo.to_str().unwrap(), &[]));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "--out {}: is a FIFO: expected a regular file or a new path",
            fifo.display()
        )),
        "{err}"
    );
    assert!(is_fifo(&fifo), "the FIFO was replaced");
    // A character device (as root, renaming over /dev/null would replace it).
    let (code, err) = run(&predict_args("/dev/null", &[]));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("/dev/null: is a character device"), "{err}");
    assert!(std::fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    // A directory, and a symlink to the FIFO.
    let (code, err) = run(&predict_args(d.to_str().unwrap(), &[]));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("is a directory"), "{err}");
    let to_fifo = d.join("to-pipe");
    std::os::unix::fs::symlink(&fifo, &to_fifo).unwrap();
    let (code, err) = run(&predict_args(to_fifo.to_str().unwrap(), &[]));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("is a FIFO"), "{err}");
    assert!(is_fifo(&fifo));
    // A regular file is replaced; through a symlink, the target is, and the link stays.
    let file = d.join("s.snap");
    std::fs::write(&file, b"old").unwrap();
    let (code, err) = run(&predict_args(file.to_str().unwrap(), &[]));
    assert_eq!(code, Some(0), "{err}");
    let first = std::fs::read(&file).unwrap();
    assert!(first.len() > 128);
    std::fs::write(&file, b"old").unwrap();
    let link = d.join("link.snap");
    std::os::unix::fs::symlink(&file, &link).unwrap();
    let (code, err) = run(&predict_args(link.to_str().unwrap(), &[]));
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(&file).unwrap(), first);
}

#[test]
fn sigterm_stops_a_long_predict_in_warm_up_and_in_the_rollout() {
    let scratch = Scratch::new("pext-term");
    let d = scratch.dir();
    for (stage, extra) in [
        ("warm-up", ["--warmup", "604800", "--slot-seconds", "60"]),
        ("rollout", ["--warmup", "0", "--slot-seconds", "86400"]),
    ] {
        let out = d.join(format!("{stage}.snap"));
        let mut args = vec![
            "predict",
            "--network",
            "builtin:city",
            "--vehicles",
            "2000",
            "--slots",
            "60",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(&extra);
        let mut p = start(&args);
        std::thread::sleep(Duration::from_millis(1500));
        assert!(
            p.child.try_wait().unwrap().is_none(),
            "{stage}: ended early"
        );
        p.term();
        let code = p.exit_within(Duration::from_secs(5));
        assert_eq!(code, Some(1), "{stage}: {}", p.stderr());
        assert!(
            p.stderr().contains(&format!(
                "stopped by SIGINT/SIGTERM during the {stage}: no snapshot written"
            )),
            "{}",
            p.stderr()
        );
        let left = scratch.names();
        assert!(left.is_empty(), "{stage}: left {left:?}");
    }
}

fn run_args<'a>(prefix: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "run",
        "--network",
        "builtin:city",
        "--vehicles",
        "2000",
        "--prefix",
        prefix,
        "--json-log",
    ];
    args.extend_from_slice(extra);
    args
}

/// A 60-day horizon: one rollout takes far longer than any test, yet SIGTERM and `--duration`
/// end the run within moments, mid-rollout, exit 0.
#[test]
fn run_honours_sigterm_and_duration_inside_a_long_rollout_and_warm_up() {
    let p = prefix("long-rollout");
    let long = ["--slots", "60", "--slot-seconds", "86400"];
    let mut pred = start(&run_args(&p, &long));
    pred.wait_line("\"event\":\"start\"", Duration::from_secs(20));
    std::thread::sleep(Duration::from_millis(500));
    pred.term();
    assert_eq!(
        pred.exit_within(Duration::from_secs(5)),
        Some(0),
        "{}",
        pred.stderr()
    );
    assert!(
        pred.stderr().contains("\"reason\":\"signal\""),
        "{}",
        pred.stderr()
    );

    let p = prefix("long-duration");
    let mut args = run_args(&p, &long);
    args.extend(["--duration", "1"]);
    let mut pred = start(&args);
    assert_eq!(
        pred.exit_within(Duration::from_secs(10)),
        Some(0),
        "{}",
        pred.stderr()
    );
    assert!(pred.started.elapsed() < Duration::from_secs(8));
    let err = pred.stderr();
    assert!(
        err.contains("\"reason\":\"duration\",\"published\":0"),
        "{err}"
    );

    // `--duration` counts from the start: a week of warm-up does not outlast it.
    let p = prefix("long-warmup");
    let mut pred = start(&run_args(&p, &["--warmup", "604800", "--duration", "1"]));
    assert_eq!(
        pred.exit_within(Duration::from_secs(10)),
        Some(0),
        "{}",
        pred.stderr()
    );
    assert!(pred.started.elapsed() < Duration::from_secs(8));
    assert!(
        pred.stderr().contains("\"reason\":\"duration\""),
        "{}",
        pred.stderr()
    );
}

/// A speed factor no machine follows: each wake-up catches up for at most one period of wall
/// time, so snapshots keep coming (with `lag`) and `--duration` ends the run on time.
#[test]
fn run_at_the_largest_speed_factor_keeps_publishing_and_stops_on_time() {
    let p = prefix("fast");
    let mut pred = start(&run_args(
        &p,
        &[
            "--speed-factor",
            "1000000",
            "--publish-period",
            "0.3",
            "--duration",
            "3",
            "--slots",
            "2",
            "--slot-seconds",
            "10",
        ],
    ));
    assert_eq!(
        pred.exit_within(Duration::from_secs(15)),
        Some(0),
        "{}",
        pred.stderr()
    );
    assert!(pred.started.elapsed() < Duration::from_secs(10));
    let events: Vec<serde_json::Value> = pred
        .stderr()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect();
    let publishes: Vec<_> = events.iter().filter(|e| e["event"] == "publish").collect();
    assert!(publishes.len() >= 3, "{}", pred.stderr());
    assert!(
        publishes
            .iter()
            .skip(1)
            .any(|e| e["lag_s"].as_f64().unwrap() > 0.0),
        "{}",
        pred.stderr()
    );
    assert!(events
        .iter()
        .any(|e| e["event"] == "stop" && e["reason"] == "duration"));
}

#[test]
fn probe_refuses_a_run_count_it_could_not_hold() {
    let (code, err) = run(&[
        "probe",
        "--network",
        "builtin:small",
        "--pairs-csv",
        "/nonexistent.csv",
        "--runs",
        "18446744073709551615",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(
            "invalid value '18446744073709551615' for '--runs <RUNS>': expected a number of \
             runs in 2..=10000"
        ),
        "{err}"
    );
}
