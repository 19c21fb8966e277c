//! `tdroute-router measure` end to end with real processes: a short run on `builtin:city` with
//! the hand-off bench at a few rounds, checking every output file and that nothing is left.

use std::process::Command;

use tdroute_tests::{assert_no_services_left, bin, prefix};

#[test]
fn measure_writes_every_stage_json_csv_png_and_leaves_nothing() {
    let p = prefix("measure");
    let out = std::env::temp_dir().join(format!("tdroute-measure-{}", std::process::id()));
    let run = Command::new(bin("td-router"))
        .args([
            "measure",
            "--network",
            "builtin:city",
            "--duration",
            "3",
            "--track",
            "20",
        ])
        .args([
            "--rate",
            "200",
            "--publish-period",
            "0.5",
            "--vehicles",
            "2000",
        ])
        .args(["--bench", "--handoff-rounds", "3", "--prefix", &p])
        .arg("--predictor")
        .arg(bin("td-predictor"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "measure failed:\n{stdout}\n{stderr}");
    println!("{stdout}");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("latency.json")).unwrap()).unwrap();
    let stages = j["stages"].as_array().unwrap();
    let stage = |n: &str| {
        stages
            .iter()
            .find(|s| s["stage"] == n)
            .unwrap_or_else(|| panic!("stage {n} missing"))
    };
    // Every stage docs/CLI.md lists for `measure` was measured, with samples and ordered percentiles.
    for n in [
        "snapshot_transport",
        "snapshot_validate",
        "snapshot_usable",
        "replan_search",
        "replan",
        "request_transport",
        "request_service",
        "c_answer_transport",
        "c_round_trip",
        "c_compute",
        "c_update_delivery",
        "predictor_rollout",
    ] {
        let s = stage(n);
        assert!(s["count"].as_u64().unwrap() > 0, "{s}");
        let (p50, p99, max) = (
            s["p50_us"].as_f64().unwrap(),
            s["p99_us"].as_f64().unwrap(),
            s["max_us"].as_f64().unwrap(),
        );
        assert!(0.0 < p50 && p50 <= p99 && p99 <= max * 1.001, "{s}");
    }
    // The client's round trip covers its parts.
    let rt = stage("c_round_trip")["p50_us"].as_f64().unwrap();
    assert!(rt >= stage("c_compute")["p50_us"].as_f64().unwrap(), "{j}");
    let c = &j["counters"];
    assert!(c["asked"].as_u64().unwrap() > 100, "{c}");
    assert_eq!(
        c["asked"], c["answered_ok"],
        "city is connected: every ask is ok: {c}"
    );
    assert_eq!(c["timeouts"], 0, "{c}");
    assert_eq!(c["active_routes_max"], 20, "{c}");
    // 20 routes on city fit the deadline: none refused for capacity (a subset of the refusals).
    assert_eq!(c["track_refused_capacity"], 0, "{c}");
    assert!(c["track_refused"].as_u64().is_some(), "{c}");
    assert_eq!(c["leftover_services"].as_array().unwrap().len(), 0, "{c}");
    assert_eq!(
        (c["predictor_exit"].as_i64(), c["router_exit"].as_i64()),
        (Some(0), Some(0))
    );
    // Hand-off cases with both ratios.
    let h = &j["handoff"];
    assert_eq!(h["cases"].as_array().unwrap().len(), 5, "{h}");
    assert!(h["transport_ratio_40MB_over_4KB_paced"].as_f64().unwrap() > 0.0);
    assert!(h["uds_over_transport_40MB"].as_f64().unwrap() > 1.0, "{h}");
    // CSV: header plus one line per stage; the PNG is a PNG.
    let csv = std::fs::read_to_string(out.join("latency.csv")).unwrap();
    assert_eq!(csv.lines().count(), stages.len() + 1);
    assert!(csv.starts_with("stage,source,count,p50_us"));
    assert_eq!(
        std::fs::read_to_string(out.join("handoff.csv"))
            .unwrap()
            .lines()
            .count(),
        6
    );
    let png = std::fs::read(out.join("latency.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(
        png.len() > 10_000,
        "an image with curves, not an empty frame"
    );
    // The steady-state replanning row comes from the router's per-pass log: a part of the
    // passes its own histogram counts.
    let stage = |name: &str| {
        let st = j["stages"].as_array().unwrap().iter();
        st.clone()
            .find(|s| s["stage"] == name)
            .unwrap_or_else(|| panic!("{name}: {j}"))
            .clone()
    };
    let (steady, all) = (stage("replan_steady"), stage("replan"));
    assert_eq!(steady["source"], "router_log", "{j}");
    let (n_steady, n_all) = (
        steady["count"].as_u64().unwrap(),
        all["count"].as_u64().unwrap(),
    );
    assert!(
        n_steady >= 1 && n_steady <= n_all,
        "{n_steady} of {n_all} passes: {j}"
    );
    assert!(steady["max_us"].as_f64().unwrap() <= all["max_us"].as_f64().unwrap() * 1.01);
    assert!(
        j["counters"]["replan_steady_deadline_misses"]
            .as_u64()
            .unwrap()
            <= n_steady
    );
    // The predictor ran at the default niceness 10, below the router, leaving the cores to it
    // for the default 50 ms after each publish.
    assert_eq!(j["predictor_nice"], 10, "{j}");
    assert_eq!(j["predictor_window_ms"], 50.0, "{j}");
    let plog = std::fs::read_to_string(out.join("predictor.log")).unwrap();
    assert!(plog.contains("\"nice\":10"), "{plog}");
    assert!(plog.contains("\"router_window_ms\":50"), "{plog}");
    assert_no_services_left(&p, "city");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn measure_refuses_bad_arguments_before_starting_anything() {
    let out = std::env::temp_dir().join(format!("tdroute-measure-bad-{}", std::process::id()));
    for (args, needle) in [
        (vec!["--duration", "0"], "--duration"),
        (vec!["--rate", "0"], "--rate"),
        (vec!["--track", "5000", "--capacity", "100"], "--track"),
        // Ranges of single flags are their parsers' (the value echoed as typed).
        (
            vec!["--predictor-nice", "25"],
            "invalid value '25' for '--predictor-nice <N>'",
        ),
        (
            vec!["--predictor-window", "-1"],
            "invalid value '-1' for '--predictor-window <MS>'",
        ),
        (
            vec!["--predictor-window", "1000", "--publish-period", "1"],
            "--predictor-window 1000",
        ),
        (
            vec!["--predictor", "/nonexistent/tdroute-predictor"],
            "not found",
        ),
    ] {
        let mut cmd = Command::new(bin("td-router"));
        cmd.arg("measure").args(&args).arg("--out").arg(&out);
        if !args.contains(&"--predictor") {
            cmd.arg("--predictor").arg(bin("td-predictor"));
        }
        let r = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.join("latency.json").exists());
    }
}
