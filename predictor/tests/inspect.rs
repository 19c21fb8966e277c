//! `tdroute-predictor inspect`: the delay it reports is over true free-flow times when a network
//! is given (checked against the snapshot), and says plainly when it is only over the snapshot's
//! own per-arc minimum.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use tdroute_common::{NetworkSpec, Snapshot};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tdroute-predictor"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "tdroute-predictor-inspect-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A loaded snapshot of `builtin:small`: enough vehicles that some arcs are slowed.
fn predict(out: &Path) {
    let o = run(&[
        "predict",
        "--network",
        "builtin:small",
        "--vehicles",
        "3000",
        "--slots",
        "5",
        "--slot-seconds",
        "30",
        "--warmup",
        "60",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

fn inspect_json(args: &[&str]) -> Value {
    let mut all = vec!["inspect", "--json", "--top", "1000000"];
    all.extend_from_slice(args);
    let o = run(&all);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn close(x: f64, y: f64) -> bool {
    (x - y).abs() <= 1e-4 * (1.0 + x.abs().max(y.abs()))
}

/// Mean over arcs of `tt - base[arc]`, per slot, computed here from the file.
fn mean_delay(snap: &Snapshot, base: &[f32]) -> Vec<f64> {
    let k_n = snap.header.n_slots as usize;
    (0..k_n)
        .map(|k| {
            let s: f64 = (0..base.len())
                .map(|a| (snap.tt[a * k_n + k] - base[a]) as f64)
                .sum();
            s / base.len() as f64
        })
        .collect()
}

fn delays(v: &Value) -> Vec<f64> {
    v["mean_delay_s_per_slot"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_f64().unwrap())
        .collect()
}

#[test]
fn with_a_network_the_delay_is_over_free_flow_and_without_it_over_the_slot_minimum() {
    let d = tmp_dir("baseline");
    let snap_path = d.join("s.snap");
    predict(&snap_path);
    let s = snap_path.to_str().unwrap();
    let snap = Snapshot::read_file(&snap_path).unwrap();
    let net = support::builtin("small");
    let k_n = snap.header.n_slots as usize;
    let free: Vec<f32> = (0..net.n_arcs()).map(|a| net.free_flow_time_s(a)).collect();
    let min: Vec<f32> = (0..net.n_arcs())
        .map(|a| {
            snap.tt[a * k_n..(a + 1) * k_n]
                .iter()
                .copied()
                .fold(f32::INFINITY, f32::min)
        })
        .collect();
    // The two baselines differ on this snapshot (some arc is slower than free flow in every
    // slot), so the test below can tell which one inspect used.
    assert!(free.iter().zip(&min).any(|(f, m)| m > &(f * 1.01)));

    let v = inspect_json(&[s, "--network", "builtin:small"]);
    assert_eq!(v["baseline"], "free-flow time");
    let arcs = v["slowest_arcs"].as_array().unwrap();
    assert_eq!(arcs.len(), net.n_arcs());
    for a in arcs {
        let arc = a["arc"].as_u64().unwrap() as usize;
        assert_eq!(a["baseline_s"].as_f64().unwrap() as f32, free[arc]);
    }
    let want = mean_delay(&snap, &free);
    let got = delays(&v);
    assert_eq!(got.len(), k_n);
    assert!(
        got.iter().zip(&want).all(|(g, w)| close(*g, *w)),
        "{got:?} vs {want:?}"
    );
    // Predicted times are never below free flow, so no slot has a negative mean delay, and this
    // loaded snapshot has a positive one.
    assert!(got.iter().all(|&g| g >= 0.0) && got.iter().any(|&g| g > 0.0));

    let v = inspect_json(&[s]);
    assert!(
        v["baseline"]
            .as_str()
            .unwrap()
            .contains("minimum over the slots"),
        "{}",
        v["baseline"]
    );
    let want = mean_delay(&snap, &min);
    let got = delays(&v);
    assert!(
        got.iter().zip(&want).all(|(g, w)| close(*g, *w)),
        "{got:?} vs {want:?}"
    );

    // The text says which baseline it used.
    let o = run(&["inspect", s, "--network", "builtin:small"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("mean delay over free flow per slot"),
        "{text}"
    );
    let o = run(&["inspect", s]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("no --network given") && !text.contains("over free flow"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_config_s_road_categories_set_the_free_flow_times() {
    let d = tmp_dir("config");
    let snap_path = d.join("s.snap");
    predict(&snap_path);
    let s = snap_path.to_str().unwrap();
    // Twice the default free-flow speeds (docs/CONFIG.md): half the free-flow times.
    let cfg = d.join("fast.toml");
    std::fs::write(
        &cfg,
        "[[category]]\nname = 'highway'\nfree_flow_kmh = 200\njam_kmh = 10\nlanes = 2\n\
         [[category]]\nname = 'arterial'\nfree_flow_kmh = 120\njam_kmh = 7\nlanes = 2\n\
         [[category]]\nname = 'local'\nfree_flow_kmh = 80\njam_kmh = 5\n",
    )
    .unwrap();
    let toml = std::fs::read_to_string(&cfg).unwrap();
    let fast = tdroute_predictor::ModelConfig::from_toml_str(&toml, &cfg).unwrap();
    let net = NetworkSpec::Builtin("small".into())
        .load(fast.categories())
        .unwrap();
    let default = support::builtin("small");
    let v = inspect_json(&[
        s,
        "--network",
        "builtin:small",
        "--config",
        cfg.to_str().unwrap(),
    ]);
    for a in v["slowest_arcs"].as_array().unwrap() {
        let arc = a["arc"].as_u64().unwrap() as usize;
        let base = a["baseline_s"].as_f64().unwrap() as f32;
        assert_eq!(base, net.free_flow_time_s(arc));
        assert!(close(
            base as f64,
            default.free_flow_time_s(arc) as f64 / 2.0
        ));
    }
    let snap = Snapshot::read_file(&snap_path).unwrap();
    let free: Vec<f32> = (0..net.n_arcs()).map(|a| net.free_flow_time_s(a)).collect();
    let want = mean_delay(&snap, &free);
    assert!(delays(&v).iter().zip(&want).all(|(g, w)| close(*g, *w)));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn mismatches_and_bad_arguments_exit_2_and_name_the_problem() {
    let d = tmp_dir("bad");
    let snap_path = d.join("s.snap");
    predict(&snap_path);
    let s = snap_path.to_str().unwrap();
    let bytes = std::fs::read(&snap_path).unwrap();
    let cut = d.join("cut.snap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let flipped = d.join("flipped.snap");
    let mut b = bytes.clone();
    let last = b.len() - 1;
    b[last] ^= 0x40;
    std::fs::write(&flipped, &b).unwrap();
    let unknown = d.join("unknown.toml");
    std::fs::write(&unknown, "bogus = 1\n").unwrap();
    let open = d.join("open.toml");
    std::fs::write(&open, "open_nodes = [999999]\n").unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        // Only checkable against the network, yet named like every other config error.
        (
            vec![
                s,
                "--network",
                "builtin:small",
                "--config",
                open.to_str().unwrap(),
            ],
            vec!["open.toml: open_nodes: node 999999 does not exist"],
        ),
        // A snapshot of another network: the fingerprint check refuses it.
        (
            vec![s, "--network", "builtin:city"],
            vec!["s.snap", "another network"],
        ),
        (
            vec![cut.to_str().unwrap(), "--network", "builtin:small"],
            vec!["cut.snap", "wrong size", "(truncated)"],
        ),
        (
            vec![flipped.to_str().unwrap(), "--network", "builtin:small"],
            vec!["flipped.snap"],
        ),
        (vec![flipped.to_str().unwrap()], vec!["flipped.snap"]),
        (
            vec![
                s,
                "--network",
                "builtin:small",
                "--config",
                unknown.to_str().unwrap(),
            ],
            vec!["unknown.toml", "bogus"],
        ),
        (
            vec![
                s,
                "--network",
                "builtin:small",
                "--config",
                "/nonexistent.toml",
            ],
            vec!["/nonexistent.toml"],
        ),
        (vec![s, "--network", "nowhere:x"], vec!["expected builtin"]),
        // --config without --network would be silently ignored: refused instead.
        (
            vec![s, "--config", unknown.to_str().unwrap()],
            vec!["--network"],
        ),
        (vec![s, "--top", "lots"], vec!["--top", "invalid value"]),
    ];
    for (args, wants) in cases {
        let mut all = vec!["inspect"];
        all.extend_from_slice(&args);
        let o = run(&all);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(o.stdout.is_empty(), "{args:?} printed a partial summary");
        for w in wants {
            assert!(e.contains(w), "{args:?}: want '{w}' in: {e}");
        }
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// `inspect FILE | head`: with stdout a pipe whose reader is gone, inspect still exits 0 and
/// does not panic ("failed printing to stdout").
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let d = tmp_dir("pipe");
    let snap_path = d.join("s.snap");
    predict(&snap_path);
    for extra in [&[][..], &["--json"][..]] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = Command::new(env!("CARGO_BIN_EXE_tdroute-predictor"))
            .arg("inspect")
            .arg(&snap_path)
            .args(extra)
            .stdout(std::process::Stdio::from(writer))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{extra:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(&d);
}
