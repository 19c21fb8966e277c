//! Output files on bad targets and full disks: a command that writes several files checks
//! every target before it writes any, and every file goes through one atomic writer
//! (`tdroute_common::output`), so a write that fails (simulated with a file-size limit,
//! `ulimit -f`, whose `EFBIG` a full disk gives as `ENOSPC`) exits 2 with the file named,
//! leaves no temporary file behind and an existing output untouched.

use std::time::Duration;

use tdroute_test_support::{run_with_limits, small_snapshot, Limits, Outcome, Scratch};

const ROUTER: &str = env!("CARGO_BIN_EXE_td-router");
const PREDICTOR: &str = env!("CARGO_BIN_EXE_td-predictor");
const WALL: Duration = Duration::from_secs(60);

fn run(bin: &str, args: &[&str], dir: &Scratch, limits: Limits) -> Outcome {
    run_with_limits(bin, args, dir.dir(), limits, WALL)
}

/// Exit 2 with `needle` on stderr, cleanly (no signal: SIGXFSZ is not what ended it).
fn refused(o: &Outcome, needle: &str) {
    o.clean(&[2]).unwrap();
    assert!(o.stderr.starts_with("error: "), "{}", o.stderr);
    assert!(
        o.stderr.contains(needle),
        "expected {needle:?} in {}",
        o.stderr
    );
}

/// The `eval` arguments on the small snapshot `snap`, a few fixed pairs.
fn eval_args<'a>(snap: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "eval",
        "--network",
        "builtin:small",
        "--snapshot",
        snap,
        "--pair",
        "0:12",
        "--pair",
        "3:20",
        "--quiet",
    ];
    v.extend_from_slice(extra);
    v
}

#[test]
fn eval_checks_every_output_before_writing_any() {
    let dir = Scratch::new("out-eval");
    let snap = small_snapshot(PREDICTOR, dir.dir(), "s.snap", 2);
    let snap = snap.to_str().unwrap();
    let summary = dir.path("s.csv");
    std::fs::write(&summary, "other,header\n1,2\n").unwrap();
    let o = run(
        ROUTER,
        &eval_args(snap, &["--csv", "d.csv", "--summary-csv", "s.csv"]),
        &dir,
        Limits::default(),
    );
    refused(
        &o,
        "s.csv:1: its header `other,header` differs from this run's",
    );
    assert!(!dir.path("d.csv").exists(), "d.csv was written");
    assert_eq!(
        std::fs::read_to_string(&summary).unwrap(),
        "other,header\n1,2\n"
    );
    // A second summary that is a directory: refused before the run, nothing written.
    std::fs::create_dir(dir.path("sub")).unwrap();
    let o = run(
        ROUTER,
        &eval_args(
            snap,
            &[
                "--csv",
                "d.csv",
                "--summary-csv",
                "new.csv",
                "--summary-csv",
                "sub",
            ],
        ),
        &dir,
        Limits::default(),
    );
    refused(
        &o,
        "sub: is a directory: expected a regular file or a new path",
    );
    assert_eq!(dir.names(), ["s.csv", "s.snap", "sub"]);
    // And all good: every file written, the summary appended under its header.
    let o = run(
        ROUTER,
        &eval_args(snap, &["--csv", "d.csv", "--summary-csv", "new.csv"]),
        &dir,
        Limits::default(),
    );
    o.clean(&[0]).unwrap();
    let s = std::fs::read_to_string(dir.path("new.csv")).unwrap();
    assert_eq!(s.lines().count(), 2, "{s}");
    assert!(
        std::fs::read_to_string(dir.path("d.csv"))
            .unwrap()
            .lines()
            .count()
            >= 3
    );
}

#[test]
fn subset_checks_its_three_outputs_before_writing_any() {
    let dir = Scratch::new("out-subset");
    std::fs::create_dir(dir.path("cut.nodes.csv")).unwrap();
    let o = run(
        ROUTER,
        &[
            "subset",
            "--network",
            "builtin:small",
            "--nodes",
            "10",
            "--out",
            "cut",
        ],
        &dir,
        Limits::default(),
    );
    refused(&o, "cut.nodes.csv: is a directory");
    assert_eq!(dir.names(), ["cut.nodes.csv"]);
}

/// Runs `args` on a disk that holds `limit` bytes per file, after an earlier good run wrote
/// `outputs`: exit 2 naming one of them, every output as the good run left it, no temporary
/// file.
fn full_disk_keeps_old_outputs(
    bin: &str,
    good: &[&str],
    args: &[&str],
    outputs: &[&str],
    limit: u64,
) {
    let dir = Scratch::new("out-full");
    small_snapshot(PREDICTOR, dir.dir(), "s.snap", 2);
    let o = run(bin, good, &dir, Limits::default());
    o.clean(&[0]).unwrap();
    let before: Vec<Vec<u8>> = outputs
        .iter()
        .map(|f| std::fs::read(dir.path(f)).unwrap_or_else(|e| panic!("{f}: {e}")))
        .collect();
    let names = dir.names();
    let o = run(bin, args, &dir, Limits::full_disk(limit));
    o.clean(&[2]).unwrap();
    assert!(
        outputs
            .iter()
            .any(|f| o.stderr.contains(&format!("{f}: cannot write: "))),
        "{args:?}: {}",
        o.stderr
    );
    assert!(o.stderr.contains("File too large"), "{}", o.stderr);
    for (f, old) in outputs.iter().zip(&before) {
        assert!(std::fs::read(dir.path(f)).unwrap() == *old, "{f} changed");
    }
    assert_eq!(dir.names(), names, "a temporary file was left behind");
}

#[test]
fn plot_map_on_a_full_disk_exits_2_and_keeps_the_old_pictures() {
    let map = [
        "plot",
        "map",
        "--network",
        "builtin:small",
        "--snapshot",
        "s.snap",
        "--out",
        "m",
    ];
    let mut titled = map.to_vec();
    titled.extend(["--title", "another title"]);
    // The PNG of the small map is several kB: 2 kB files fail on it, or on the SVG.
    full_disk_keeps_old_outputs(ROUTER, &map, &titled, &["m.png", "m.svg"], 2048);
}

#[test]
fn predict_and_eval_on_a_full_disk_exit_2_and_keep_the_old_file() {
    let predict = [
        "predict",
        "--network",
        "builtin:small",
        "--vehicles",
        "50",
        "--slots",
        "30",
        "--out",
        "p.snap",
    ];
    let mut other = predict.to_vec();
    other.extend(["--seed", "2"]);
    // 88 arcs x 30 slots x 4 bytes: 10 kB, beyond a 4 kB file.
    full_disk_keeps_old_outputs(PREDICTOR, &predict, &other, &["p.snap"], 4096);
    let eval = eval_args("s.snap", &["--csv", "d.csv"]);
    let mut other = eval.clone();
    other.extend(["--seed", "2", "--pair", "5:17"]);
    full_disk_keeps_old_outputs(ROUTER, &eval, &other, &["d.csv"], 512);
}

#[test]
fn probe_refuses_a_csv_target_it_could_only_replace_before_its_runs() {
    let dir = Scratch::new("out-probe");
    std::fs::create_dir(dir.path("runs.csv")).unwrap();
    let o = run(
        PREDICTOR,
        &[
            "probe",
            "--network",
            "builtin:small",
            "--pairs-csv",
            "/nonexistent.csv",
            "--csv",
            "runs.csv",
        ],
        &dir,
        Limits::default(),
    );
    refused(
        &o,
        "error: --csv runs.csv: is a directory: expected a regular file or a new path",
    );
}
