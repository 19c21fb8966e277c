//! The Python example (docs/WIRE.md, "Joining from Python"): (`examples/python/tdroute_client.py`, iceoryx2 0.10 from
//! PyPI) joins a real predictor + router and reads the snapshot and a route.
//!
//! The test installs what it needs: a virtual environment under `target/py-iceoryx2-0.10/`
//! with `pip install iceoryx2==0.10.0`, created on first use and reused afterwards (set
//! `TDROUTE_PYTHON` to choose the interpreter, default `python3`). A missing interpreter or a
//! failed install fails the test with the command that failed; nothing is skipped.

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

use tdroute_client::{Query, RouterClient};
use tdroute_common::{CategoryTable, NetworkSpec};
use tdroute_tests::{assert_no_services_left, checked, eventually, prefix, python_venv, Proc};

const ICEORYX2_PY: &str = "iceoryx2==0.10.0";

/// The venv's python, with iceoryx2 0.10 installed (created if missing).
fn python_with_iceoryx2() -> PathBuf {
    python_venv("py-iceoryx2-0.10", "iceoryx2", &[ICEORYX2_PY])
}

fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/python/tdroute_client.py")
}

#[test]
fn python_example_reads_the_snapshot_and_asks_a_route() {
    let py = python_with_iceoryx2();
    let p = prefix("python");
    let spec = "builtin:city";
    let net = spec
        .parse::<NetworkSpec>()
        .unwrap()
        .load(&CategoryTable::default())
        .unwrap();
    let mut pred = Proc::start(
        "td-predictor",
        &[
            "run",
            "--network",
            spec,
            "--prefix",
            &p,
            "--publish-period",
            "0.5",
            "--vehicles",
            "2000",
            "--quiet",
        ],
    );
    let mut router = Proc::start(
        "td-router",
        &["run", "--network", spec, "--prefix", &p, "--period", "0.5"],
    );
    tdroute_common::ipc::set_log_level_warn();
    let mut c = RouterClient::connect(&p, "city").unwrap();
    c.set_timeout(Duration::from_secs(2));
    eventually(Duration::from_secs(30), || {
        c.status().ok().filter(|s| s.has_snapshot == 1)
    })
    .expect("router has a snapshot");
    // A pair the Rust client gets a route for (city is connected: the first pair works).
    let (from, to) = (3u32, net.n_nodes() as u32 - 5);
    let rust = c.ask(&Query::new(from, to)).unwrap().response;
    assert_eq!(rust.status, 0, "Rust client: {rust:?}");

    let out = checked(Command::new(&py).arg(example()).args([
        "--network",
        "city",
        "--prefix",
        &p,
        "--from",
        &from.to_string(),
        "--to",
        &to.to_string(),
        "--values",
        "4",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    println!("python example: {v}");
    let s = &v["snapshot"];
    assert!(s["sequence"].as_u64().unwrap() > 0, "{s}");
    assert_eq!(s["magic"], "TDRSNAP", "{s}");
    assert_eq!(
        s["fingerprint"].as_str().unwrap(),
        format!("{:016x}", net.fingerprint()),
        "the header Python read is this network's"
    );
    assert_eq!(s["n_arcs"].as_u64().unwrap(), net.n_arcs() as u64);
    let n_slots = s["n_slots"].as_u64().unwrap();
    // Layout version 2: values, per-arc minimum and last value, one CRC-32 per block.
    let layout = tdroute_common::snapshot::PayloadLayout::new(net.n_arcs(), n_slots as usize);
    assert_eq!(s["version"], 2, "{s}");
    assert_eq!(s["payload_len"].as_u64().unwrap(), layout.words() as u64);
    assert_eq!(s["layout_words"].as_u64().unwrap(), layout.words() as u64);
    assert_eq!(
        s["summary_checksum_ok"], true,
        "Python's zlib.crc32 of the summaries is the header's checksum: {s}"
    );
    let tts: Vec<f64> = s["arc0_tt_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(tts.len(), 4);
    // Arc 0's published minimum is its smallest value, and at most its last value.
    let (min, last) = (
        s["arc0_min_s"].as_f64().unwrap(),
        s["arc0_last_s"].as_f64().unwrap(),
    );
    assert!(min > 0.0 && min <= last, "{s}");
    if n_slots as usize <= tts.len() {
        let smallest = tts.iter().copied().fold(f64::INFINITY, f64::min);
        assert_eq!(min, smallest, "{s}");
    }
    assert!(tts.iter().all(|&t| t >= min), "{s}");
    // Predicted times are never below free flow, and finite.
    let ff = net.free_flow_time_s(0) as f64;
    assert!(
        tts.iter().all(|t| t.is_finite() && *t >= ff * 0.999),
        "arc 0 free flow {ff}, got {tts:?}"
    );
    let r = &v["route"];
    assert_eq!(r["status"], "ok", "{r}");
    let path: Vec<u64> = r["path"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    assert_eq!(path.first(), Some(&(from as u64)), "{r}");
    assert_eq!(path.last(), Some(&(to as u64)), "{r}");
    assert_eq!(r["path_len"].as_u64().unwrap(), path.len() as u64);
    assert!(r["snapshot_sequence"].as_u64().unwrap() > 0);
    assert!(r["arrival_s"].as_f64().unwrap() > r["departure_s"].as_f64().unwrap());
    // Every step of the path is an arc of the network.
    for w in path.windows(2) {
        let (a, b) = (w[0] as u32, w[1] as u32);
        assert!(
            net.out_arcs(a).any(|arc| net.head(arc) == b),
            "{a} -> {b} is not an arc"
        );
    }
    // The status Python read through its RouterStatus mirror (appended fields included).
    let st = &v["router"];
    let rs = c.status().unwrap();
    assert_eq!(st["has_snapshot"], 1, "{st}");
    assert!(st["snapshot_sequence"].as_u64().unwrap() > 0, "{st}");
    assert!(
        st["requests_answered"].as_u64().unwrap() >= 2,
        "the Rust and the Python route requests: {st}"
    );
    assert_eq!(
        st["max_clients"].as_u64().unwrap(),
        rs.max_clients as u64,
        "{st}"
    );
    assert!(rs.max_clients > 0);
    // Route-service clients: the Rust one (Python's route port closed when `ask_route` returned).
    assert!(st["connected_clients"].as_u64().unwrap() >= 1, "{st}");
    assert_eq!(
        st["active_capacity"].as_u64().unwrap(),
        rs.active_capacity as u64
    );
    assert_eq!(st["routes_cancelled"], 0, "{st}");
    assert_eq!(st["snapshots_withdrawn"], 0, "{st}");
    drop(c);
    assert_eq!(router.terminate(Duration::from_secs(10)), Some(0));
    assert_eq!(pred.terminate(Duration::from_secs(10)), Some(0));
    assert_no_services_left(&p, "city");
}
