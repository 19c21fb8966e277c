//! `eval` (the paper's comparison): the Table 4 walk, exactness of the fifo answer against every
//! simple path, and lambda recomputed from the per-pair CSV the CLI writes.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::traverse::traverse_fifo;
use tdroute_common::{ArcId, CategoryTable, NodeId, RoadNetwork, Snapshot, SnapshotView};
use tdroute_engine::traverse::traverse_paper;
use tdroute_engine::{PreparedSnapshot, RoutingNetwork, Searcher};
use tdroute_router::compare::summary::Summary;
use tdroute_router::compare::{evaluate_pair, run, EvalOptions, Pair, Scratch};

fn table4() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/profiles/table4.csv")
}

/// Every simple path from `s` to `t` as arc lists (small graphs only).
fn simple_paths(net: &RoadNetwork, s: NodeId, t: NodeId) -> Vec<Vec<ArcId>> {
    fn go(
        net: &RoadNetwork,
        u: NodeId,
        t: NodeId,
        seen: &mut Vec<bool>,
        path: &mut Vec<ArcId>,
        out: &mut Vec<Vec<ArcId>>,
    ) {
        if u == t {
            out.push(path.clone());
            return;
        }
        for a in net.out_arcs(u) {
            let v = net.head(a);
            if !seen[v as usize] {
                seen[v as usize] = true;
                path.push(a as ArcId);
                go(net, v, t, seen, path, out);
                path.pop();
                seen[v as usize] = false;
            }
        }
    }
    let mut seen = vec![false; net.n_nodes()];
    seen[s as usize] = true;
    let mut out = Vec::new();
    go(net, s, t, &mut seen, &mut Vec::new(), &mut out);
    out
}

fn best_simple_path(net: &RoadNetwork, v: &SnapshotView, s: NodeId, t: NodeId, depart: f64) -> f64 {
    simple_paths(net, s, t)
        .iter()
        .map(|p| traverse_fifo(v, p, depart) - depart)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn table4_paper_walk_and_exact_fifo() {
    let (net, snap) = tdroute_common::load::profile::load(&table4()).unwrap();
    let rn = RoutingNetwork::new(Arc::new(net));
    let prepared = PreparedSnapshot::new(&rn, snap.view()).expect("valid snapshot");
    let mut router = Searcher::new(&rn);
    let q = Pair {
        from: 0,
        to: 9,
        depart: 0.0,
    };
    let r = evaluate_pair(&mut router, &prepared, q, &mut Scratch::default()).unwrap();
    assert_eq!(r.paper_path, vec![0, 1, 3, 7, 9]);
    assert_eq!(r.paper_own, 36.0);
    let net = rn.network();
    let best = best_simple_path(net, &snap.view(), 0, 9, 0.0);
    assert!(
        r.fifo <= best + 1e-9,
        "fifo {} worse than a simple path {best}",
        r.fifo
    );
    assert!((r.fifo - (traverse_fifo(&snap.view(), &r.fifo_arcs, 0.0))).abs() < 1e-9);
    // Conventional Dijkstra on the t = 0 column: 43 (0-1-4-6-9 or 0-2-4-6-9), not the paper's 46.
    assert_eq!(r.static_planned, 43.0);
    assert!(r.paper_fifo >= r.fifo - 1e-9 && r.static_realized >= r.fifo - 1e-9);
    // Algorithm 1 is not exact under its own step evaluation: 0-1-3-6-9 takes 31 < 36 (node 6 is
    // better reached at 24 than at 18, since E6-9 drops from 23 to 7 at t = 20), and Dijkstra's
    // own route 0-2-4-6-9 takes 33. No simple path plans 46 on the t = 0 weights.
    let step: Vec<(Vec<NodeId>, f64, f64)> = simple_paths(net, 0, 9)
        .iter()
        .map(|p| {
            let mut nodes: Vec<NodeId> = p.iter().map(|&a| net.tail(a as usize)).collect();
            nodes.push(9);
            let planned: f64 = p
                .iter()
                .map(|&a| snap.view().profile(a as usize)[0] as f64)
                .sum();
            (nodes, traverse_paper(&snap.view(), p, 0.0), planned)
        })
        .collect();
    let best = step.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert_eq!((best.0.clone(), best.1), (vec![0, 1, 3, 6, 9], 31.0));
    let dijkstra = step.iter().find(|s| s.0 == r.static_path).unwrap();
    assert_eq!(dijkstra.1, 33.0);
    assert!(step.iter().all(|s| s.2 != 46.0));
}

/// A network with random, strongly time-varying slot weights (up and down: not FIFO-friendly for
/// the paper's step lookup), written as a snapshot file.
fn random_snapshot(net: &RoadNetwork, seed: u64, path: &Path) -> Snapshot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = 12;
    let mut s = Snapshot::free_flow(net, k, 30.0);
    for a in 0..net.n_arcs() {
        for j in 0..k {
            s.tt[a * k + j] *= rng.gen_range(1.0..4.0f32);
        }
    }
    s.seal();
    s.write_file(path).unwrap();
    s
}

#[test]
fn fifo_is_never_beaten_by_any_simple_path_on_random_small_cases() {
    let net = tdroute_common::load::builtin::load("small", &CategoryTable::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("tdroute-eval-exact-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let snap = random_snapshot(&net, 3, &dir.join("s.tdsnap"));
    let rn = RoutingNetwork::new(Arc::new(net.clone()));
    let prepared = PreparedSnapshot::new(&rn, snap.view()).expect("valid snapshot");
    let mut router = Searcher::new(&rn);
    let opts = EvalOptions {
        pairs: 25,
        seed: 9,
        depart: None,
        fixed: vec![],
    };
    // The 5 x 5 grid has at most some thousands of simple paths per pair: check them all.
    let records = run(&mut router, &prepared, &opts, || {}).unwrap();
    assert_eq!(records.len(), 25);
    for r in &records {
        let best = best_simple_path(&net, &snap.view(), r.from, r.to, r.depart);
        assert!(
            r.fifo <= best + 1e-6,
            "pair {} -> {}: fifo {} > {best}",
            r.from,
            r.to,
            r.fifo
        );
    }
    for r in &records {
        assert!(r.fifo <= r.static_realized + 1e-6 && r.fifo <= r.paper_fifo + 1e-6);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Column `name` of a CSV text, parsed as f64.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let c = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(c).unwrap().parse().unwrap())
        .collect()
}

fn eval_cli(spec: &str, snap: &Path, csv: &Path, seed: u64) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_tdroute-router"))
        .args(["eval", "--network", spec, "--snapshot"])
        .arg(snap)
        .args([
            "--pairs",
            "200",
            "--seed",
            &seed.to_string(),
            "--json",
            "--quiet",
            "--csv",
        ])
        .arg(csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn cli_lambda_equals_a_recomputation_from_its_csv_and_is_deterministic() {
    let net = tdroute_common::load::builtin::load("city", &CategoryTable::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("tdroute-eval-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let snap = dir.join("city.tdsnap");
    random_snapshot(&net, 5, &snap);
    let (csv1, csv2) = (dir.join("a.csv"), dir.join("b.csv"));
    let v = eval_cli("builtin:city", &snap, &csv1, 4);
    let text = std::fs::read_to_string(&csv1).unwrap();
    let planned = column(&text, "static_planned");
    let realized = column(&text, "static_realized");
    let own = column(&text, "paper_own");
    let paper = column(&text, "paper_fifo");
    let fifo = column(&text, "fifo");
    assert_eq!(fifo.len(), 200);
    let mean = |f: &dyn Fn(usize) -> f64| (0..fifo.len()).map(f).sum::<f64>() / fifo.len() as f64;
    let s = &v["summary"];
    let close = |key: &str, want: f64| {
        let got = s[key].as_f64().unwrap();
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1.0),
            "{key}: {got} vs {want}"
        );
    };
    close("lambda_fifo", mean(&|i| realized[i] - fifo[i]));
    close("lambda_paper", mean(&|i| realized[i] - paper[i]));
    close("lambda_paper_published", mean(&|i| planned[i] - own[i]));
    close("lambda_fifo_planned", mean(&|i| planned[i] - fifo[i]));
    assert!(
        s["lambda_fifo"].as_f64().unwrap() > 0.0,
        "random weights: dynamic routing pays"
    );
    // Same seed, same pairs and routes (latency columns aside).
    eval_cli("builtin:city", &snap, &csv2, 4);
    let strip = |p: &Path| {
        let t = std::fs::read_to_string(p).unwrap();
        t.lines()
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                [&f[..9], &f[12..]].concat().join(",")
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&csv1), strip(&csv2));
    // The records round-trip through the CSV to the same summary.
    let records = tdroute_common::pair_csv::read(&csv1).unwrap();
    let again = Summary::of(&records);
    close("lambda_fifo", again.lambda_fifo);
    std::fs::remove_dir_all(&dir).unwrap();
}
