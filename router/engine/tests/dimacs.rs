//! On the networks ten times the paper's (DIMACS Vermont and Maine, via `data::require`): their
//! cores are large enough that `RoutingNetwork::new` builds the CCH potential, and TD-A* with it
//! returns exactly the answers of plain TD-Dijkstra (no potential, no chains) on sampled pairs,
//! fifo and static, on a congested snapshot that also dips below free flow, with departures
//! before and past the horizon; a replanning query (`TdQuery::replan`) answers the same. On
//! Vermont the network is built twice with an order cache folder, and the test runs on the
//! second, whose order came from the file the first wrote.

mod common;

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::{data, CategoryTable, NetworkSpec, RoadNetwork, Snapshot};
use tdroute_engine::order_cache::CacheDir;
use tdroute_engine::{
    CorePotential, Mode, OrderCacheUse, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery,
};

/// The network built twice with the order cache in a fresh folder: the first computes the
/// order and writes it, the second reads it, and both are the same hierarchy.
fn from_order_cache(net: &Arc<RoadNetwork>, name: &str) -> RoutingNetwork {
    let dir = std::env::temp_dir().join(format!(
        "tdroute-dimacs-order-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let cache = CacheDir::Dir(dir.clone());
    let (first, used) = RoutingNetwork::with_order_cache(net.clone(), CorePotential::Auto, &cache);
    assert!(
        matches!(used, OrderCacheUse::Written { why: "missing", .. }),
        "{name}: {used:?}"
    );
    let (second, used) = RoutingNetwork::with_order_cache(net.clone(), CorePotential::Auto, &cache);
    assert!(matches!(used, OrderCacheUse::Hit(_)), "{name}: {used:?}");
    assert_eq!(first.cch_size(), second.cch_size(), "{name}");
    std::fs::remove_dir_all(&dir).unwrap();
    second
}

fn check(name: &str, seed: u64, cached: bool) {
    let relative = format!("dimacs9-tiger-states/USA-road-d.{name}");
    let Some(prefix) = data::require(&relative, ".gr.gz") else {
        return;
    };
    let net = Arc::new(
        NetworkSpec::Dimacs(prefix)
            .load(&CategoryTable::default())
            .unwrap(),
    );
    let rn = if cached {
        from_order_cache(&net, name)
    } else {
        RoutingNetwork::new(net.clone())
    };
    assert!(rn.has_cch(), "{name}: a core this large gets the CCH");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // 12 slots of 5 minutes: a one-hour horizon, so long routes run mostly past it.
    let n_slots = 12;
    let mut s = Snapshot::free_flow(&net, n_slots, 300.0);
    for x in s.tt.iter_mut() {
        *x *= rng.gen_range(0.8..2.5);
    }
    s.seal();
    let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
    let mut slow = Searcher::new(&rn);
    slow.set_astar(false);
    slow.set_chains(false);
    let (mut fast, mut bounded) = (Searcher::new(&rn), Searcher::new(&rn));
    let (mut a, mut b, mut c, mut plan) = (
        Route::default(),
        Route::default(),
        Route::default(),
        Route::default(),
    );
    let n = net.n_nodes() as u32;
    let mut checked = 0;
    for _ in 0..30 {
        let (from, to) = (rng.gen_range(0..n), rng.gen_range(0..n));
        let depart = rng.gen_range(-600.0..5400.0);
        for mode in [Mode::Fifo, Mode::Static] {
            let q = TdQuery::new(from, to, depart, mode);
            let x = slow.route(&prep, &q, &mut a);
            let y = fast.route(&prep, &q, &mut b);
            assert_eq!(x, y, "{name} {mode} {from}->{to}");
            if x.is_err() {
                continue;
            }
            let what = format!("{name} {mode} {from}->{to} at {depart}");
            assert!(common::close(a.arrival, b.arrival), "{what}");
            if let (Some(p), Some(q)) = (a.planned_travel_time, b.planned_travel_time) {
                assert!(common::close(p, q), "{what}: planned {p} vs {q}");
            }
            assert!(
                fast.last_popped() < slow.last_popped(),
                "{what}: no pruning"
            );
            if mode == Mode::Fifo {
                prep.replay(&b.path, &b.arcs, depart, &mut plan).unwrap();
                bounded
                    .route(&prep, &TdQuery::replan(&plan), &mut c)
                    .unwrap();
                assert_eq!(c, b, "{what}: replanned");
            }
            checked += 1;
        }
    }
    assert!(checked >= 40, "{name}: {checked} pairs reachable");
}

#[test]
fn cch_astar_equals_dijkstra_on_vermont() {
    check("VT", 31, true);
}

#[test]
fn cch_astar_equals_dijkstra_on_maine() {
    check("ME", 37, false);
}
