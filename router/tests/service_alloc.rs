//! The router's steady-state work allocates nothing: accepting a snapshot (validate,
//! prepare, replan every active route on all workers, build the updates) and answering route
//! and status requests, also while a replanning pass runs (every other round stalls the pass
//! by holding a slot's lock and answers the requests meanwhile), counted with a global
//! counting allocator over every thread.
//!
//! Warm-up first: the search buffers of each worker grow to the network once. The iceoryx2
//! loans around these calls (one small Arc each) are measured by `common/tests/ipc_alloc.rs`.

use std::sync::Arc;

use tdroute_common::alloc_count::{self, CountingAllocator};
use tdroute_common::wire::request::flags;
use tdroute_common::wire::{ReplanUpdate, RouteRequest, RouteResponse, RouterStatus};
use tdroute_common::{CategoryTable, NetworkSpec, Snapshot};
use tdroute_engine::RoutingNetwork;
use tdroute_router::service::{
    OwnedSnapshot, RouterCore, ServiceConfig, SnapshotOffer, SnapshotOutcome,
};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn snapshot(net: &tdroute_common::RoadNetwork, seq: u64) -> OwnedSnapshot {
    let mut s = Snapshot::free_flow(net, 12, 300.0);
    for (i, v) in s.tt.iter_mut().enumerate() {
        *v *= 1.0 + (((i as u64 * 2654435761) ^ (seq * 40503)) % 1000) as f32 / 500.0;
    }
    s.header.sequence = seq;
    s.header.t0_s = 0.0; // routes depart at t0 + ...: none finishes, all stay active
    s.seal();
    OwnedSnapshot::new(s, tdroute_common::clock::now_ns())
}

#[test]
fn snapshot_and_request_handling_allocate_nothing_after_warm_up() {
    let spec: NetworkSpec = "builtin:city".parse().unwrap();
    let net = spec.load(&CategoryTable::default()).unwrap();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let cfg = ServiceConfig {
        capacity: 64,
        threads: 2,
        ..ServiceConfig::default()
    };
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg);
    let snaps: Vec<OwnedSnapshot> = (1..=30).map(|s| snapshot(&net, s)).collect();
    let mut snaps = snaps.into_iter();
    let mut resp = tdroute_common::wire::boxed_zeroed::<RouteResponse>();
    let mut status = RouterStatus::default();
    let mut update = tdroute_common::wire::boxed_zeroed::<ReplanUpdate>();
    let n = net.n_nodes() as u32;
    let mut updates = 0u64;
    let mut during_pass = 0u64;
    let mut run = |core: &mut RouterCore<OwnedSnapshot>, round: u64| {
        let s = snaps.next().unwrap();
        let mut publish = |src: &tdroute_router::service::UpdateSource| {
            src.fill(&mut update);
            updates += 1;
            true
        };
        // Odd rounds: the pass is stalled at slot 0 (a tracked route's) while we answer.
        let locks = core.slot_locks();
        let stall = round % 2 == 1 && core.active_routes() > 0;
        let gate = stall.then(|| locks[0].lock().unwrap());
        if stall {
            assert_eq!(core.offer_snapshot(s), SnapshotOffer::Preparing);
            core.wait_prepared();
            assert!(core.replanning());
        } else {
            let out = core.handle_snapshot(s, &mut publish);
            assert!(matches!(out, SnapshotOutcome::Accepted { .. }), "{out:?}");
        }
        for i in 0..20u64 {
            let mut req = RouteRequest::new(
                round * 100 + i,
                7,
                ((i * 37) % n as u64) as u32,
                ((i * 101 + 5) % n as u64) as u32,
            );
            req.departure_s = 600.0 + i as f64;
            req.flags = if round == 0 && i < 32 {
                flags::KEEP_ACTIVE
            } else {
                0
            };
            core.handle_request(&req, tdroute_common::clock::now_ns(), &mut resp);
            assert_eq!(resp.status, 0, "{req:?}");
            during_pass += core.replanning() as u64;
        }
        core.status(round, tdroute_common::clock::now_ns(), &mut status);
        drop(gate);
        if stall {
            assert!(core.finish_pass(&mut publish).is_some());
        }
    };
    for round in 0..10 {
        run(&mut core, round);
    }
    assert_eq!(core.active_routes(), 20, "tracked routes stay active");
    let before = alloc_count::all_threads();
    for round in 10..30 {
        run(&mut core, round);
    }
    let after = alloc_count::all_threads();
    let allocs = after - before;
    // The counter does see allocations, on any thread.
    std::thread::spawn(|| drop(std::hint::black_box(vec![1u8; 64])))
        .join()
        .unwrap();
    assert!(alloc_count::all_threads() > after, "counter works");
    assert!(updates > 0, "replanning produced updates");
    assert!(
        during_pass >= 200,
        "requests answered during a pass: {during_pass}"
    );
    assert_eq!(allocs, 0, "allocations in 20 steady-state rounds");
    assert_eq!(core.active_routes(), 20);
}
