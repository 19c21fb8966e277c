//! Replanning bench (docs/BENCHMARKS.md): 1,000 active routes on `cal`, time from a snapshot's arrival to
//! the last replan update built, with 1 and 2 workers in the same run (the 1-worker run is the
//! baseline of the ratio). The workers are threads of the pool; the calling thread only waits
//! (`RouterCore::handle_snapshot`), as the router's event loop answers requests meanwhile
//! (docs/CLI.md "Replanning beside requests"). The transport's part (loaning and sending ~1,000
//! updates) is not in here; it is a few microseconds per update (common/tests/ipc_*).
//!
//! `cargo bench -p tdroute-router --bench replan`. `TDROUTE_BENCH_NETWORK=SPEC` runs it on
//! another network, `TDROUTE_BENCH_ROUTES=N` changes the route count, `TDROUTE_BENCH_DEPART_S=S`
//! the departure in seconds after the snapshot's start (default 0, as a live fleet's "now" and
//! the pipeline's replanning do, so the whole first hour of each route is inside the horizon,
//! the costly part; 1800 was the default before), `TDROUTE_BENCH_CHANGED_PCT=P` the share of
//! arcs whose values change from one snapshot to the next (default 20; 100 draws every value
//! anew, as the bench did before replanning started from the old plan).
//! `TDROUTE_BENCH_SNAPSHOT=FILE` starts every snapshot from a snapshot file for the network
//! (e.g. the predictor's: `tdroute-predictor predict --network SPEC --out FILE`) instead of
//! made-up values: the changed arcs' values are then scaled by 0.8-1.6 (never below free flow),
//! and departures count from its start.

mod support;

use std::sync::Arc;
use std::time::Instant;

use tdroute_common::clock::now_ns;
use tdroute_common::snapshot::{Expected, Validated};
use tdroute_common::wire::request::flags;
use tdroute_common::wire::{RouteRequest, RouteResponse};
use tdroute_common::{CategoryTable, RoadNetwork, Snapshot};
use tdroute_engine::{Prepared, RoutingNetwork, Serial};
use tdroute_router::service::{OwnedSnapshot, RouterCore, ServiceConfig, SnapshotOutcome};

const N_SLOTS: usize = 60;

/// Free-flow times times a factor in [1, 2.5) per arc and slot: the base values (`seq` 0) on
/// every arc but a `changed_pct` per cent share, picked per `seq`, whose values are drawn anew
/// for `seq`, as traffic changes on some roads from one prediction to the next (100: every
/// value new in every snapshot, the bench's setting before the replanning search used the old
/// plan).
/// With `base`, its values instead, a changed arc's scaled by a factor in [0.8, 1.6) (at least
/// free flow).
fn snapshot(
    net: &RoadNetwork,
    seq: u64,
    changed_pct: u64,
    base: Option<&Snapshot>,
) -> OwnedSnapshot {
    let mix = |i: u64, seq: u64| {
        i.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ seq.wrapping_mul(0xBF58_476D_1CE4_E5B9)
    };
    let mut s = base
        .cloned()
        .unwrap_or_else(|| Snapshot::free_flow(net, N_SLOTS, 60.0));
    let n_slots = s.view().n_slots();
    for (i, v) in s.tt.iter_mut().enumerate() {
        let arc = (i / n_slots) as u64;
        let changed = (mix(arc, seq) >> 32) % 100 < changed_pct;
        if base.is_some() {
            if changed {
                let f = 0.8 + ((mix(i as u64, seq) >> 40) % 800) as f32 / 1000.0;
                *v = (*v * f).max(net.free_flow_time_s(arc as usize));
            }
            continue;
        }
        let h = mix(i as u64, if changed { seq } else { 0 });
        *v *= 1.0 + ((h >> 40) % 1500) as f32 / 1000.0;
    }
    s.header.sequence = seq;
    s.seal();
    OwnedSnapshot::new(s, now_ns())
}

fn pct(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 * q) as usize).min(v.len() - 1)]
}

fn main() {
    let Some(spec) = support::bench_network() else {
        return;
    };
    let n_routes = support::env_count("TDROUTE_BENCH_ROUTES", 1000);
    let depart_s = support::env_count("TDROUTE_BENCH_DEPART_S", 0) as f64;
    let changed = support::env_count("TDROUTE_BENCH_CHANGED_PCT", 20).min(100) as u64;
    let net = spec.load(&CategoryTable::default()).expect("load network");
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let n = net.n_nodes() as u64;
    let base = std::env::var("TDROUTE_BENCH_SNAPSHOT")
        .ok()
        .filter(|f| !f.is_empty());
    let base = base.map(|file| {
        let s = Snapshot::read_file(std::path::Path::new(&file))
            .unwrap_or_else(|e| panic!("TDROUTE_BENCH_SNAPSHOT: {e}"));
        s.view()
            .validate(&Expected::of(&net))
            .unwrap_or_else(|e| panic!("TDROUTE_BENCH_SNAPSHOT {file}: {e}"));
        println!("snapshot values from {file}");
        s
    });
    let base = base.as_ref();
    let t0 = base.map_or(0.0, |b| b.header.t0_s);
    let n_slots = base.map_or(N_SLOTS, |b| b.view().n_slots());
    println!(
        "replan bench: {spec}, {} nodes, {} arcs, {n_slots} slots, {n_routes} tracked routes departing at {depart_s} s, {changed} % of the arcs changed per snapshot",
        net.n_nodes(),
        net.n_arcs()
    );
    let rounds = 12;
    // The serial part of a pass: accepting the snapshot (validation) and preparing it.
    let (mut prep_ms, mut check_ms) = (Vec::new(), Vec::new());
    // One preparation recomputed in place per snapshot, as the router's is.
    let mut prepared: Option<Prepared<OwnedSnapshot>> = None;
    for seq in 2..2 + rounds {
        let s = snapshot(&net, seq, changed, base);
        let t = Instant::now();
        let valid = Validated::new(s, &Expected::of(&net)).expect("valid");
        check_ms.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        match &mut prepared {
            Some(p) => drop(p.replace(valid, &Serial).expect("same network")),
            None => {
                prepared = Some(Prepared::new(rn.clone(), valid, &Serial).expect("same network"))
            }
        }
        prep_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "per snapshot, serial: validation p50 {:.1} ms, preparation (payload scan, chain sums, past-horizon landmarks) p50 {:.1} ms",
        pct(&mut check_ms, 0.5),
        pct(&mut prep_ms, 0.5)
    );
    let mut p50_1 = 0.0;
    for threads in [1, 2] {
        let cfg = ServiceConfig {
            capacity: n_routes,
            threads,
            ..ServiceConfig::default()
        };
        let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg);
        core.handle_snapshot(snapshot(&net, 1, changed, base), |_| true);
        let mut resp: Box<RouteResponse> = tdroute_common::wire::boxed_zeroed();
        let mut x = 12345u64;
        for i in 0..n_routes as u64 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let (from, to) = (((x >> 33) % n) as u32, ((x >> 7) % n) as u32);
            let mut req = RouteRequest::new(i, 1, from, to);
            req.flags = flags::KEEP_ACTIVE;
            // At or ahead of every snapshot's t0 (all equal): the vehicle has not left, all stay
            // active.
            req.departure_s = t0 + depart_s;
            core.handle_request(&req, now_ns(), &mut resp);
        }
        assert_eq!(core.active_routes(), n_routes);
        let snaps: Vec<OwnedSnapshot> = (2..2 + rounds)
            .map(|s| snapshot(&net, s, changed, base))
            .collect();
        let mut ms = Vec::new();
        let mut updates = 0;
        for s in snaps {
            // The snapshot "arrives" now: the measured span starts at its receive stamp.
            let s = s.received_at(now_ns());
            let t = Instant::now();
            match core.handle_snapshot(s, |_| true) {
                SnapshotOutcome::Accepted { updates: u, .. } => updates += u,
                o => panic!("{o:?}"),
            }
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let (p50, p99, max) = (pct(&mut ms, 0.5), pct(&mut ms, 0.99), pct(&mut ms, 1.0));
        if threads == 1 {
            p50_1 = p50;
        }
        println!(
            "threads {threads}: arrival -> last update built p50 {p50:.1} ms, p99 {p99:.1} ms, max {max:.1} ms over {rounds} snapshots ({updates} updates){}",
            if threads > 1 { format!("; speed-up vs 1 thread {:.2}x", p50_1 / p50) } else { String::new() }
        );
    }
}
