//! Smoke test of `launch_scripts/reproduce_paper.sh --quick`: it runs end to end on the real
//! data and writes every file docs/RESULTS.md lists, with the Table 4 answer inside.
//! The script builds the release binaries itself (its own profile directory, so no lock is shared
//! with the `cargo test` running this).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Every file the quick run must leave in its results folder.
const EXPECTED: &[&str] = &[
    "machine.txt",
    "predict.log",
    "lambda.csv",
    "table4/route_static.json",
    "table4/route_paper.json",
    "table4/route_fifo.json",
    "table4/eval.txt",
    "table4/eval.json",
    "table4/pairs.csv",
    "subset/calsub.cnode",
    "subset/calsub.cedge",
    "subset/calsub.nodes.csv",
    "subset/subset.json",
    "subset/subset.txt",
    "subset/snapshot.tdsnap",
    "subset/pairs.csv",
    "subset/eval.txt",
    "subset/traffic.csv",
    "subset/others.csv",
    "networks/summary.csv",
    "networks/cal.pairs.csv",
    "networks/OL.pairs.csv",
    "networks/TG.pairs.csv",
    "networks/cal.eval.txt",
    "sweep/summary.csv",
    "probe/runs.csv",
    "probe/probe.json",
    "probe/probe.txt",
    "figures/lambda_grid.png",
    "figures/lambda_grid.svg",
    "figures/lambda_grid_published.png",
    "figures/lambda_grid_published.svg",
    "figures/savings_subset.png",
    "figures/savings_subset.svg",
    "figures/savings_cal.png",
    "figures/savings_cal.svg",
    "figures/map_subset.png",
    "figures/map_subset.svg",
    "figures/map_table4.png",
    "figures/map_table4.svg",
    "figures/latency.png",
    "figures/latency.svg",
];

#[test]
fn quick_reproduction_writes_every_listed_file() {
    if tdroute_common::data::require("tpq-road-networks/cal", ".cnode").is_none() {
        return;
    }
    let data = tdroute_common::data::data_dir();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out: PathBuf =
        std::env::temp_dir().join(format!("tdroute-reproduce-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let output = Command::new("bash")
        .arg(root.join("launch_scripts/reproduce_paper.sh"))
        .arg("--quick")
        .arg("--out")
        .arg(&out)
        .arg("--data")
        .arg(&data)
        .output()
        .expect("bash runs");
    assert!(
        output.status.success(),
        "reproduce_paper.sh --quick failed ({}):\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    for f in EXPECTED {
        let p = out.join(f);
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} is missing or empty", p.display());
        if f.ends_with(".png") {
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(&bytes[1..4], b"PNG", "{f} is not a PNG");
        }
    }
    // Table 4: Algorithm 1 takes the paper's walk 0-1-3-7-9 with its own time 36.
    let t4 = std::fs::read_to_string(out.join("table4/eval.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(t4.trim()).unwrap();
    let paper = &v["pairs"][0]["paper"];
    assert_eq!(paper["path"], serde_json::json!([0, 1, 3, 7, 9]), "{t4}");
    assert_eq!(paper["own_travel_time"].as_f64(), Some(36.0), "{t4}");
    // lambda.csv: the subset and the three full networks.
    let lambda = std::fs::read_to_string(out.join("lambda.csv")).unwrap();
    let runs: Vec<&str> = lambda
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(runs, ["subset", "OL", "TG", "cal"], "{lambda}");
    // The sweep has one row per grid cell of the quick grid (2 x 2).
    let sweep = std::fs::read_to_string(out.join("sweep/summary.csv")).unwrap();
    assert_eq!(sweep.lines().count(), 1 + 4, "{sweep}");
    std::fs::remove_dir_all(&out).unwrap();
}
