//! Helpers shared by the process tests (tests/tests/) and the test publisher binary: the
//! snapshots the publisher sends, `ask` argument lists, and shared-memory checks. Running
//! processes, scratch directories and prefixes come from `tdroute-test-support`, re-exported
//! here.

#![forbid(unsafe_code)]

use std::str::FromStr;

use tdroute_common::ipc::{IpcError, SnapshotPublisher};
use tdroute_common::snapshot::seal_payload;
use tdroute_common::{RoadNetwork, SnapshotHeader};
pub use tdroute_test_support::{
    bin, checked, code, eventually, prefix, python_venv, run, run_with_timeout,
    start_builtin_pipeline, stderr, stdout, Proc, Scratch,
};

/// Which snapshot the test publisher sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A valid snapshot (the router accepts it).
    Good,
    /// Checksum does not match the payload.
    Checksum,
    /// Fingerprint of another network.
    Network,
    /// One value fewer than the header announces.
    Size,
    /// A NaN value.
    Nan,
    /// A negative value.
    Negative,
}

impl FromStr for Kind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "good" => Kind::Good,
            "checksum" => Kind::Checksum,
            "network" => Kind::Network,
            "size" => Kind::Size,
            "nan" => Kind::Nan,
            "negative" => Kind::Negative,
            _ => return Err(format!("unknown kind {s}")),
        })
    }
}

/// The offline router's JSON answer on the built-in network (`td-router route --network
/// builtin --snapshot FILE --from A --to B --depart T --json`), to compare a live answer with
/// the route the same snapshot gives offline. Fails the test if the command fails.
pub fn offline_route(
    snapshot: &std::path::Path,
    from: u64,
    to: u64,
    depart: f64,
) -> serde_json::Value {
    let out = checked(
        std::process::Command::new(bin("td-router"))
            .args(["route", "--network", "builtin", "--snapshot"])
            .arg(snapshot)
            .args(["--from", &from.to_string(), "--to", &to.to_string()])
            .args(["--depart", &format!("{depart}"), "--json"]),
    );
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).expect("route --json prints JSON");
    if v.is_array() {
        v[0].clone()
    } else {
        v
    }
}

/// Free-flow times scaled by a factor that changes with the sequence number and the arc, in
/// [1, 3): every new snapshot changes arrivals, and often paths.
pub fn fill_varying(net: &RoadNetwork, n_slots: usize, seq: u64, tt: &mut [f32]) {
    for arc in 0..net.n_arcs() {
        let ff = net.free_flow_time_s(arc);
        for k in 0..n_slots {
            let h = (arc as u64).wrapping_mul(2654435761) ^ seq.wrapping_mul(40503) ^ k as u64;
            let f = 1.0 + (h % 2000) as f32 / 1000.0;
            tt[arc * n_slots + k] = ff * f;
        }
    }
}

/// Loans, writes in place (`fill`), spoils it as `kind` says, seals and publishes.
pub fn publish_one(
    p: &SnapshotPublisher,
    net: &RoadNetwork,
    n_slots: usize,
    seq: u64,
    t0: f64,
    kind: Kind,
    fill: fn(&RoadNetwork, usize, u64, &mut [f32]),
) -> Result<(), IpcError> {
    let mut h = SnapshotHeader::new(
        net.fingerprint(),
        net.n_arcs() as u32,
        n_slots as u32,
        t0,
        300.0,
    );
    h.sequence = seq;
    let len = h.payload_len();
    let mut loan = if kind == Kind::Size {
        p.loan_len(h, len - 1)?
    } else {
        p.loan(h)?
    };
    {
        let (h, tt) = loan.parts();
        let mut full = vec![0.0f32; len];
        fill(net, n_slots, seq, &mut full);
        let n = tt.len();
        tt.copy_from_slice(&full[..n]);
        match kind {
            Kind::Nan => tt[n / 2] = f32::NAN,
            Kind::Negative => tt[n / 2] = -1.0,
            Kind::Network => h.fingerprint ^= 0x5a5a,
            _ => {}
        }
        // The size case is sealed over what is there.
        seal_payload(h, tt);
        h.producer_timestamp_ns = tdroute_common::clock::now_ns();
        if kind == Kind::Checksum {
            h.checksum ^= 1;
        }
    }
    p.publish(loan)?;
    Ok(())
}

/// `ask` arguments for a route from `from` to `to` on the router of `prefix`/`network`, then
/// `extra` (e.g. `--depart`, `--track`, `--json`).
pub fn ask_args<'a>(
    prefix: &'a str,
    network: &'a str,
    from: &'a str,
    to: &'a str,
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut v = vec![
        "ask",
        "--network",
        network,
        "--prefix",
        prefix,
        "--from",
        from,
        "--to",
        to,
    ];
    v.extend_from_slice(extra);
    v
}

/// The status of the router on (`prefix`, `network`), or None if none answers.
pub fn status(
    client: &mut tdroute_client::RouterClient,
) -> Option<tdroute_common::wire::RouterStatus> {
    client.status().ok()
}

/// Asserts no service of (`prefix`, `network`) is left in shared memory.
pub fn assert_no_services_left(prefix: &str, network: &str) {
    let names = tdroute_common::ipc::ServiceNames::new(prefix, network).unwrap();
    let left = eventually(std::time::Duration::from_secs(3), || {
        let left = tdroute_common::ipc::existing_services(&names).unwrap();
        left.is_empty().then_some(())
    });
    assert!(
        left.is_some(),
        "services left behind: {:?}",
        tdroute_common::ipc::existing_services(&names).unwrap()
    );
}
