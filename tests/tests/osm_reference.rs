//! The OpenStreetMap import against an independent one: `tests/osm_reference.py` parses the
//! same extracts with pyosmium, applies the car rules of docs/NETWORKS.md in its own code and
//! computes shortest distances with networkx. The largest strongly connected component must
//! have the same nodes and arcs, and `td-router route` (given the pairs in a batch file as OSM
//! ids and again as positions, and one pair by `--from-osm` / `--to-osm`, on a snapshot whose
//! travel time is the arc length in metres) must find the same shortest distances.
//!
//! The test installs what it needs: a virtual environment under `target/py-osm/` with
//! `osmium` and `networkx` from PyPI, created on first use and reused afterwards
//! (`TDROUTE_PYTHON` chooses the interpreter, default `python3`). A missing interpreter or a
//! failed install fails the test with the command that failed; nothing is skipped.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use tdroute_common::load::osm::{load_with, CacheDir};
use tdroute_common::{data, CategoryTable, Snapshot};
use tdroute_tests::{python_venv, Scratch};

const PACKAGES: &[&str] = &["osmium==4.3.2", "networkx==3.6.1"];
const PAIRS: usize = 25;

/// The venv's python with pyosmium and networkx (created if missing).
fn python() -> PathBuf {
    python_venv("py-osm", "osmium, networkx", PACKAGES)
}

/// The reference's answer for `pairs` (OSM ids) on `pbf`.
fn reference(pbf: &Path, pairs: &[(i64, i64)]) -> serde_json::Value {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("osm_reference.py");
    let mut child = Command::new(python())
        .arg(script)
        .arg(pbf)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = String::new();
    for (a, b) in pairs {
        input += &format!("{a} {b}\n");
    }
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "osm_reference.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn the_import_and_its_shortest_paths_match_an_independent_one() {
    let router = tdroute_tests::bin("td-router");
    for file in [
        "monaco-latest.osm.pbf",
        "helsinki.osm.pbf",
        "andorra-latest.osm.pbf",
    ] {
        let Some(pbf) = data::require(&format!("osm/{file}"), "") else {
            continue;
        };
        let (net, report) = load_with(&pbf, &CategoryTable::default(), &CacheDir::Off).unwrap();
        // Pairs spread over the network by a fixed stride (deterministic, no RNG needed).
        let n = net.n_nodes() as u64;
        let pairs: Vec<(i64, i64)> = (0..PAIRS as u64)
            .map(|i| {
                let a = (i * 7919 + 13) % n;
                let b = (i * 104_729 + n / 2) % n;
                (net.osm_id(a as u32).unwrap(), net.osm_id(b as u32).unwrap())
            })
            .collect();
        let want = reference(&pbf, &pairs);
        assert_eq!(want["nodes"], net.n_nodes(), "{file}: nodes ({report})");
        assert_eq!(want["arcs"], net.n_arcs(), "{file}: arcs ({report})");

        // One slot whose travel time is the arc's length: a route's time is its length.
        let scratch = Scratch::new("osm-ref");
        let mut snap = Snapshot::free_flow(&net, 1, 60.0);
        for a in 0..net.n_arcs() {
            snap.tt[a] = net.length_m(a);
        }
        snap.seal();
        let snap_file = scratch.path("len.snap");
        snap.write_file(&snap_file).unwrap();
        let route = |args: &[String]| {
            let out = Command::new(&router)
                .env("TDROUTE_CACHE_DIR", scratch.dir())
                .args(["route", "--network"])
                .arg(format!("osm:{}", pbf.display()))
                .arg("--snapshot")
                .arg(&snap_file)
                .args(args)
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{file}: route {args:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let text = String::from_utf8(out.stdout).unwrap();
            text.lines()
                .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
                .collect::<Vec<_>>()
        };
        // All pairs in one batch, ends as OSM ids; then as positions (each node's own
        // coordinates, so the nearest node is at that very position); the first pair also
        // through the single query's flags.
        let mut by_osm = String::from("from_osm,to_osm,depart\n");
        let mut by_pos = String::from("depart,from_lat,from_lon,to_lat,to_lon\n");
        for &(a, b) in &pairs {
            let [pa, pb] = [a, b].map(|x| net.coord(net.node_of_osm_id(x).unwrap()));
            by_osm += &format!("{a},{b},0\n");
            by_pos += &format!("0,{},{},{},{}\n", pa.y, pa.x, pb.y, pb.x);
        }
        let batch = |name: &str, text: &str| {
            let path = scratch.path(name);
            std::fs::write(&path, text).unwrap();
            route(&["--queries".into(), path.display().to_string()])
        };
        let (osm, pos) = (batch("osm.csv", &by_osm), batch("pos.csv", &by_pos));
        let single = route(&[
            "--from-osm".into(),
            pairs[0].0.to_string(),
            "--to-osm".into(),
            pairs[0].1.to_string(),
            "--json".into(),
        ]);
        assert_eq!((osm.len(), pos.len()), (PAIRS, PAIRS), "{file}");
        assert_eq!(single[0]["path"], osm[0]["path"], "{file}: flags and batch");
        for (i, &(a, b)) in pairs.iter().enumerate() {
            let expected = want["distances_m"][i]
                .as_f64()
                .expect("both in the component");
            for (form, v) in [("osm ids", &osm[i]), ("positions", &pos[i])] {
                let got = v["travel_time"].as_f64().unwrap();
                let ids = v["path_osm_ids"].as_array().expect("path_osm_ids");
                assert_eq!(ids.len(), v["path"].as_array().unwrap().len(), "{file}");
                let ends = (
                    ids[0].as_i64().unwrap(),
                    ids.last().unwrap().as_i64().unwrap(),
                );
                if ends != (a, b) {
                    // Only a position shared by two nodes may resolve to the other one.
                    assert_eq!(form, "positions", "{file}: {a} -> {b} resolved to {ends:?}");
                    let at = |x: i64| net.coord(net.node_of_osm_id(x).unwrap());
                    assert_eq!((at(ends.0), at(ends.1)), (at(a), at(b)), "{file}: {ends:?}");
                    continue;
                }
                assert!(
                    (got - expected).abs() <= 1e-4 * expected + 0.01,
                    "{file}: {a} -> {b} by {form}: tdroute {got} m, networkx {expected} m"
                );
            }
        }
    }
}
