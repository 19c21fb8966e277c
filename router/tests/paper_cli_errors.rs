//! Bad input to `eval`, `subset` and `plot`: a clear message and exit code 2 (1 for an
//! unreachable fixed pair), nothing written.

use std::path::Path;
use std::process::{Command, Output};

fn router(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tdroute-router"))
        .args(args)
        .output()
        .unwrap()
}

fn table4() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/profiles/table4.csv")
        .display()
        .to_string()
}

fn fails(out: &Output, code: i32, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{err}");
    assert!(err.contains(needle), "expected '{needle}' in: {err}");
}

#[test]
fn eval_refuses_bad_input() {
    let t4 = table4();
    fails(
        &router(&["eval", "--profile", &t4, "--pairs", "0"]),
        2,
        "--pairs",
    );
    fails(
        &router(&["eval", "--profile", &t4, "--pair", "0:99"]),
        2,
        "unknown node 99",
    );
    fails(
        &router(&["eval", "--profile", &t4, "--pair", "0-9"]),
        2,
        "FROM:TO",
    );
    // Table 4 arcs only lead towards node 9: 9 -> 0 is unreachable.
    fails(
        &router(&["eval", "--profile", &t4, "--pair", "9:0"]),
        1,
        "unreachable",
    );
    fails(
        &router(&["eval", "--profile", &t4, "--tag", "a,b=1"]),
        2,
        "without commas",
    );
    // A snapshot of another network.
    let dir = std::env::temp_dir().join(format!("tdroute-paper-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let net = tdroute_common::load::builtin::load("small", &Default::default()).unwrap();
    let snap = dir.join("small.tdsnap");
    tdroute_common::Snapshot::free_flow(&net, 3, 60.0)
        .write_file(&snap)
        .unwrap();
    let csv = dir.join("never.csv");
    let out = router(&[
        "eval",
        "--network",
        "builtin:city",
        "--snapshot",
        snap.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    fails(&out, 2, "another network");
    assert!(!csv.exists(), "nothing written on bad input");
    // A summary CSV whose header does not match is refused, and left as it was.
    let summary = dir.join("summary.csv");
    std::fs::write(&summary, "x,y\n1,2\n").unwrap();
    let out = router(&[
        "eval",
        "--profile",
        &t4,
        "--pair",
        "0:9",
        "--summary-csv",
        summary.to_str().unwrap(),
    ]);
    fails(&out, 2, "differs from this run's");
    assert_eq!(std::fs::read_to_string(&summary).unwrap(), "x,y\n1,2\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn subset_and_plot_refuse_bad_input() {
    let dir = std::env::temp_dir().join(format!("tdroute-paper-cli2-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("sub");
    let o = out.to_str().unwrap();
    fails(
        &router(&[
            "subset",
            "--network",
            "builtin:small",
            "--nodes",
            "1000",
            "--out",
            o,
        ]),
        2,
        "fewer than the 1000 requested",
    );
    fails(
        &router(&[
            "subset",
            "--network",
            "builtin:small",
            "--growth",
            "wide",
            "--out",
            o,
        ]),
        2,
        "expected bfs or dense",
    );
    assert!(!dir.join("sub.cnode").exists());
    let ok = router(&[
        "subset",
        "--network",
        "builtin:small",
        "--nodes",
        "10",
        "--out",
        o,
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("10 nodes"));
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "alpha,beta\n0.1,0.3\n").unwrap();
    fails(
        &router(&[
            "plot",
            "lambda-grid",
            "--summary",
            bad.to_str().unwrap(),
            "--out",
            o,
        ]),
        2,
        "no column 'lambda_fifo'",
    );
    fails(
        &router(&[
            "plot",
            "savings",
            "--pairs-csv",
            bad.to_str().unwrap(),
            "--out",
            o,
        ]),
        2,
        "header",
    );
    assert!(!dir.join("sub.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
