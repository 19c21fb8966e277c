//! After warm-up a query allocates nothing: checked with a counting global allocator (its own
//! test binary, so no other test's allocations interfere).

mod common;

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::alloc_count::{self, CountingAllocator};
use tdroute_common::{load::builtin, CategoryTable, Snapshot};
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};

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
    let rn = RoutingNetwork::new(net.clone());
    let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
    let mut router = Searcher::new(&rn);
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
    // The allocator is installed and counting: a zero above is a real zero.
    let probe = alloc_count::all_threads();
    drop(std::hint::black_box(vec![0u8; 16]));
    assert!(
        alloc_count::all_threads() > probe,
        "counting allocator not active"
    );
}
