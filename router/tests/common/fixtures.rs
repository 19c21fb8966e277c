//! Fixtures of the route-service tests, shared by the unit tests of `service/core.rs`
//! (`core_tests.rs`, which include this file by path) and `tests/service_core.rs`; only
//! `tdroute_common` is used, so the file compiles inside and outside the crate.

use tdroute_common::{CategoryTable, NetworkSpec, RoadNetwork, Snapshot};

/// The built-in `city` network.
pub fn city() -> RoadNetwork {
    "builtin:city"
        .parse::<NetworkSpec>()
        .unwrap()
        .load(&CategoryTable::default())
        .unwrap()
}

/// 12 slots of 300 s starting at `t0`, travel times that differ per arc, slot and `seq` (so
/// every route's arrival changes from one snapshot to the next), sealed.
pub fn snap(net: &RoadNetwork, seq: u64, t0: f64) -> Snapshot {
    let mut s = Snapshot::free_flow(net, 12, 300.0);
    for (i, v) in s.tt.iter_mut().enumerate() {
        *v *= 1.0 + (((i as u64 * 2654435761) ^ (seq * 97)) % 1000) as f32 / 400.0;
    }
    s.header.sequence = seq;
    s.header.t0_s = t0;
    s.seal();
    s
}
