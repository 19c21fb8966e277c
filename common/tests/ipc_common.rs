// Shared helpers of the ipc_* integration tests (included with `mod ipc_common;`).
#![allow(dead_code)]

use tdroute_common::ipc::{create_node, IpcNode, ServiceNames};
use tdroute_common::Snapshot;

/// A prefix no other test, test run or demo uses: `tdtest/<pid>/<test>`.
pub fn names(test: &str) -> ServiceNames {
    ServiceNames::new(&format!("tdtest/{}/{test}", std::process::id()), "city").unwrap()
}

pub fn node(test: &str) -> IpcNode {
    tdroute_common::ipc::set_log_level_warn();
    create_node(&format!("tdtest-{}-{test}", std::process::id())).unwrap()
}

/// A snapshot whose every value depends on `seq` and the index, so a stale or mixed-up payload
/// cannot pass for the expected one.
pub fn pattern_snapshot(fingerprint: u64, n_arcs: usize, n_slots: usize, seq: u64) -> Snapshot {
    let mut s = Snapshot::filled(fingerprint, n_arcs, n_slots, 0.0, 300.0, 1.0);
    for (i, v) in s.tt.iter_mut().enumerate() {
        *v = 1.0 + ((i as u64 * 31 + seq * 7) % 1000) as f32 * 0.25;
    }
    s.header.sequence = seq;
    s.seal();
    s
}

/// The payload words of a `n_arcs x n_slots` snapshot (values, then summaries).
#[allow(dead_code)]
pub fn words(n_arcs: usize, n_slots: usize) -> usize {
    tdroute_common::snapshot::PayloadLayout { n_arcs, n_slots }.words()
}

/// `s`'s whole payload as a sample carries it: the values, then the summaries.
#[allow(dead_code)]
pub fn payload(s: &Snapshot) -> Vec<f32> {
    let mut w = s.tt.clone();
    w.extend_from_slice(&s.summary);
    w
}
