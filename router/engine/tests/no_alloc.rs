//! After warm-up a query allocates nothing: checked with a counting global allocator (its own
//! test binary, so no other test's allocations interfere).

mod common;

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::alloc_count::{self, CountingAllocator};
use tdroute_common::{load::builtin, CategoryTable, RoadNetwork, Snapshot};
use tdroute_engine::{
    CorePotential, Mode, Prepared, PreparedSnapshot, Route, RoutingNetwork, Searcher, Serial,
    TdQuery,
};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn queries_allocate_nothing_after_warm_up() {
    let net = Arc::new(builtin::load("city", &CategoryTable::default()).unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut s = Snapshot::free_flow(&net, 12, 30.0);
    for x in s.tt.iter_mut() {
        *x *= rng.gen_range(1.0..2.5);
    }
    s.seal();
    // Both exact potentials: the default CCH, and the free-flow hierarchy without it.
    for potential in [CorePotential::Auto, CorePotential::Landmarks] {
        let rn = RoutingNetwork::with_potential(net.clone(), potential);
        assert_eq!(rn.has_cch(), potential == CorePotential::Auto);
        assert_eq!(rn.has_hierarchy(), potential == CorePotential::Landmarks);
        queries_on(&rn, &s, &mut rng);
        tables_on(&net, potential, &s);
    }
    // The allocator is installed and counting: a zero above is a real zero.
    let probe = alloc_count::all_threads();
    drop(std::hint::black_box(vec![0u8; 16]));
    assert!(
        alloc_count::all_threads() > probe,
        "counting allocator not active"
    );
}

/// A snapshot prepared again in place (`Prepared::replace`, what the router does per
/// snapshot) allocates nothing once its tables have their size: the CCH's customization
/// included.
fn tables_on(net: &Arc<RoadNetwork>, potential: CorePotential, s: &Snapshot) {
    use tdroute_common::snapshot::{Expected, Validated};
    let exp = Expected::of(net);
    let valid = |s: &Snapshot| Validated::new(s.clone(), &exp).unwrap();
    let rn = Arc::new(RoutingNetwork::with_potential(net.clone(), potential));
    let mut p = Prepared::new(rn, valid(s), &Serial).unwrap();
    let (a, b) = (valid(s), valid(s));
    drop(p.replace(a, &Serial).unwrap());
    let before = alloc_count::all_threads();
    let old = p.replace(b, &Serial).unwrap();
    let after = alloc_count::all_threads();
    drop(old);
    assert_eq!(after - before, 0, "allocations preparing a snapshot again");
}

fn queries_on(rn: &RoutingNetwork, s: &Snapshot, rng: &mut ChaCha8Rng) {
    let net = rn.network();
    let prep = PreparedSnapshot::new(rn, s.view()).expect("valid snapshot");
    let mut router = Searcher::new(rn);
    let mut route = Route::default();
    let n = net.n_nodes() as u32;
    let pairs: Vec<(u32, u32, f64)> = (0..300)
        .map(|_| {
            (
                rng.gen_range(0..n),
                rng.gen_range(0..n),
                rng.gen_range(0.0..400.0),
            )
        })
        .collect();
    let run = |router: &mut Searcher, route: &mut Route| {
        for astar in [true, false] {
            router.set_astar(astar);
            for mode in Mode::ALL {
                for &(a, b, t) in &pairs {
                    router
                        .route(&prep, &TdQuery::new(a, b, t, mode), route)
                        .unwrap();
                }
            }
        }
    };
    // Warm-up: buffers grow to their working size.
    run(&mut router, &mut route);
    let before = alloc_count::all_threads();
    run(&mut router, &mut route);
    let after = alloc_count::all_threads();
    assert_eq!(
        after - before,
        0,
        "{} allocations in {} queries",
        after - before,
        pairs.len() * 6
    );
    assert!(!route.path.is_empty());
}
