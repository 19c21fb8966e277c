//! `tdroute-predictor probe` end to end on the built-in network: it re-creates the snapshot of a
//! `predict` run, refuses settings that do not, and is deterministic.

use std::path::Path;
use std::process::{Command, Output};

use tdroute_common::pair_csv::{to_csv, PairRecord};
use tdroute_common::CategoryTable;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tdroute-predictor"))
}

const SETTINGS: [&str; 10] = [
    "--vehicles",
    "400",
    "--slots",
    "12",
    "--slot-seconds",
    "30",
    "--warmup",
    "60",
    "--network",
    "builtin:small",
];

fn probe(dir: &Path, seed: &str, extra: &[&str]) -> Output {
    exe()
        .arg("probe")
        .args(SETTINGS)
        .args(["--seed", seed, "--runs", "4", "--json", "--pairs-csv"])
        .arg(dir.join("pairs.csv"))
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn probe_recreates_the_prediction_and_reports_a_confidence_interval() {
    let dir = std::env::temp_dir().join(format!("tdroute-probe-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let snap = dir.join("s.tdsnap");
    let out = exe()
        .arg("predict")
        .args(SETTINGS)
        .args(["--seed", "3", "--out"])
        .arg(&snap)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Two routes from grid node 0 to node 6 (5 x 5 grid, id = row * 5 + col): via 1 and via 5.
    let net = tdroute_common::load::builtin::load("small", &CategoryTable::default()).unwrap();
    let arc = |u: u32, v: u32| net.out_arcs(u).find(|&a| net.head(a) == v).unwrap() as u32;
    let via1 = vec![arc(0, 1), arc(1, 6)];
    let via5 = vec![arc(0, 5), arc(5, 6)];
    let rec = PairRecord {
        from: 0,
        to: 6,
        depart: 60.0,
        static_arcs: via1.clone(),
        paper_arcs: via1.clone(),
        fifo_arcs: via5,
        static_path: vec![0, 1, 6],
        paper_path: vec![0, 1, 6],
        fifo_path: vec![0, 5, 6],
        ..PairRecord::default()
    };
    std::fs::write(dir.join("pairs.csv"), to_csv(&[rec])).unwrap();

    let snap_arg = ["--snapshot", snap.to_str().unwrap()];
    let a = probe(&dir, "3", &snap_arg);
    assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(v["runs"], 4);
    assert_eq!(v["pairs"], 1);
    assert!(v["snapshot_checked"].is_string());
    assert_eq!(v["per_run"].as_array().unwrap().len(), 4);
    let ci = v["realized"]["lambda_fifo"]["ci95"].as_f64().unwrap();
    assert!(ci.is_finite() && ci >= 0.0);
    // The paper route is the static route here: its saving is 0 in every run.
    assert_eq!(v["realized"]["lambda_paper"]["mean"].as_f64(), Some(0.0));
    // Deterministic.
    let b = probe(&dir, "3", &snap_arg);
    assert_eq!(a.stdout, b.stdout);
    // Another seed does not re-create the snapshot: refused with exit code 2.
    let wrong = probe(&dir, "4", &snap_arg);
    assert_eq!(wrong.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("do not re-create"));
    // A CSV naming arcs the network does not have is refused too.
    let mut bad = std::fs::read_to_string(dir.join("pairs.csv")).unwrap();
    bad = bad.replace(&format!(",{}-{},", arc(0, 1), arc(1, 6)), ",99999-1,");
    std::fs::write(dir.join("pairs.csv"), bad).unwrap();
    let e = probe(&dir, "3", &[]);
    assert_eq!(e.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&e.stderr).contains("beyond the network"));
    std::fs::remove_dir_all(&dir).unwrap();
}
