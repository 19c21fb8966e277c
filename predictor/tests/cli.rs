//! The binary: a snapshot the router accepts, and clear errors (exit 2) on bad input.

mod support;

use std::path::Path;
use std::process::Output;

use tdroute_common::snapshot::Expected;
use tdroute_common::Snapshot;
use tdroute_test_support::{stderr, Scratch};

fn run(args: &[&str]) -> Output {
    tdroute_test_support::run(env!("CARGO_BIN_EXE_tdroute-predictor"), args)
}

fn predict(out: &Path, seed: &str) -> Output {
    run(&[
        "predict",
        "--network",
        "builtin:small",
        "--vehicles",
        "500",
        "--slots",
        "6",
        "--slot-seconds",
        "30",
        "--warmup",
        "60",
        "--seed",
        seed,
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn predict_writes_a_snapshot_the_router_accepts_and_inspect_reads_it() {
    let d = Scratch::new("predictor-ok");
    let out = d.path("s.snap");
    let o = predict(&out, "4");
    assert!(o.status.success(), "{}", stderr(&o));
    let snap = Snapshot::read_file(&out).unwrap();
    let net = support::builtin("small");
    snap.view().validate(&Expected::of(&net)).unwrap();
    assert_eq!(
        (snap.header.n_slots, snap.header.slot_s, snap.header.t0_s),
        (6, 30.0, 60.0)
    );
    assert_eq!(snap.header.params.seed, 4);
    // Same seed, byte-identical file; another seed, another file.
    let again = d.path("t.snap");
    assert!(predict(&again, "4").status.success());
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&again).unwrap());
    let other = d.path("u.snap");
    assert!(predict(&other, "5").status.success());
    assert_ne!(std::fs::read(&out).unwrap(), std::fs::read(&other).unwrap());

    let o = run(&[
        "inspect",
        out.to_str().unwrap(),
        "--network",
        "builtin:small",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["n_slots"], 6);
    assert_eq!(v["n_arcs"].as_u64().unwrap() as usize, net.n_arcs());
    assert_eq!(v["mean_delay_s_per_slot"].as_array().unwrap().len(), 6);
    assert!(v["mean_delay_s_per_slot"]
        .as_array()
        .unwrap()
        .iter()
        .all(|d| d.as_f64().unwrap() >= 0.0));
    assert_eq!(v["slowest_arcs"].as_array().unwrap().len(), 10);
    let o = run(&["inspect", out.to_str().unwrap()]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("slowest arcs") && text.contains("mean delay"),
        "{text}"
    );
    // A snapshot for another network is refused.
    let o = run(&[
        "inspect",
        out.to_str().unwrap(),
        "--network",
        "builtin:city",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("another network"), "{}", stderr(&o));
}

#[test]
fn bad_arguments_and_configs_exit_2_with_a_clear_message_and_write_nothing() {
    let d = Scratch::new("predictor-bad");
    let out = d.path("never.snap");
    let o_s = out.to_str().unwrap();
    let unknown = d.path("unknown.toml");
    std::fs::write(&unknown, "alpha = 0.1\nbogus = 3\n").unwrap();
    let order = d.path("order.toml");
    std::fs::write(&order, "alpha = 0.4\nbeta = 0.2\n").unwrap();
    let neg = d.path("neg.toml");
    std::fs::write(
        &neg,
        "[[category]]\nname = 'x'\nfree_flow_kmh = -3\njam_kmh = 1\n",
    )
    .unwrap();
    let u = unknown.to_str().unwrap();
    let r = order.to_str().unwrap();
    let n = neg.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--slots",
                "0",
                "--out",
                o_s,
            ],
            "'0' for '--slots <SLOTS>': expected a number of slots in 1..=4294967295",
        ),
        (
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--slot-seconds",
                "-5",
                "--out",
                o_s,
            ],
            "--slot-seconds",
        ),
        (
            vec!["predict", "--network", "pbf:x", "--out", o_s],
            "expected builtin",
        ),
        (
            vec!["predict", "--network", "builtin:nowhere", "--out", o_s],
            "unknown built-in network",
        ),
        (
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--vehicles",
                "many",
                "--out",
                o_s,
            ],
            "invalid value",
        ),
        (vec!["predict", "--network", "builtin:small"], "--out"),
        (
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--config",
                u,
                "--out",
                o_s,
            ],
            "unknown field `bogus`",
        ),
        (
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--config",
                r,
                "--out",
                o_s,
            ],
            "expected alpha < beta",
        ),
        (
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--config",
                n,
                "--out",
                o_s,
            ],
            "free_flow_kmh must be a positive",
        ),
        (
            vec![
                "predict",
                "--network",
                "builtin:small",
                "--config",
                "/nonexistent.toml",
                "--out",
                o_s,
            ],
            "cannot read config",
        ),
        (vec!["inspect", "/nonexistent.snap"], "/nonexistent.snap"),
    ];
    for (args, want) in cases {
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(want), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
        assert!(!out.exists(), "{args:?} left a file behind");
    }
    // A config error names the file.
    let o = run(&[
        "predict",
        "--network",
        "builtin:small",
        "--config",
        u,
        "--out",
        o_s,
    ]);
    assert!(stderr(&o).contains("unknown.toml"), "{}", stderr(&o));
    // A truncated snapshot is refused by inspect.
    let good = d.path("good.snap");
    assert!(predict(&good, "1").status.success());
    let bytes = std::fs::read(&good).unwrap();
    let cut = d.path("cut.snap");
    std::fs::write(&cut, &bytes[..bytes.len() - 4]).unwrap();
    let o = run(&["inspect", cut.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("wrong size: 2944 bytes where the header announces 2948 (truncated)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_example_in_config_md_is_a_valid_config() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/CONFIG.md"))
            .unwrap();
    let start = doc.find("```toml\n").expect("CONFIG.md has a toml example") + 8;
    let end = start + doc[start..].find("```").unwrap();
    let cfg =
        tdroute_predictor::ModelConfig::from_toml_str(&doc[start..end], Path::new("CONFIG.md"))
            .unwrap();
    assert_eq!(cfg.speed_law, tdroute_predictor::SpeedLaw::Paper);
    cfg.check_network(&support::builtin("city")).unwrap();
}

#[test]
fn an_open_node_beyond_the_network_is_named_with_its_config_file() {
    let d = Scratch::new("predictor-open");
    let cfg = d.path("open.toml");
    std::fs::write(&cfg, "open_nodes = [0, 999999]\n").unwrap();
    let out = d.path("never.snap");
    let o = run(&[
        "predict",
        "--network",
        "builtin:small",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let want = format!("{}: open_nodes: node 999999 does not exist", cfg.display());
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    assert!(!out.exists());
}

/// Sizes the machine cannot hold are refused up front (exit 2) instead of aborting on a failed
/// allocation after the network is loaded.
#[test]
fn oversized_runs_are_refused_before_allocating() {
    let d = Scratch::new("predictor-huge");
    let out = d.path("never.snap");
    let o_s = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--slots", "1000000000"],
            "travel times, expected at most 1073741824",
        ),
        (
            vec!["--vehicles", "2000000000"],
            "expected a number of vehicles in 0..=100000000",
        ),
    ];
    for (extra, want) in cases {
        let mut args = vec!["predict", "--network", "builtin:small", "--out", o_s];
        args.extend_from_slice(&extra);
        let o = run(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
        assert!(!out.exists());
    }
}
