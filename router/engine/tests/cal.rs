//! On the paper's real network (cal, via `data::require`): TD-A* with chains returns exactly the
//! TD-Dijkstra answers, static agrees with itself across variants, for a realistic snapshot and
//! for one that dips below free flow (potential scaled below 1); a search told a known arrival
//! (`TdQuery::with_known_arrival`, `TdQuery::replan`) answers the same.

mod common;

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::{data, CategoryTable, NetworkSpec, Snapshot};
use tdroute_engine::{
    CorePotential, LowerBoundSource, Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher,
    TargetDistances, TdQuery,
};

#[test]
fn astar_with_chains_equals_dijkstra_on_cal() {
    let Some(prefix) = data::require("tpq-road-networks/cal", ".cnode") else {
        return;
    };
    let net = Arc::new(
        NetworkSpec::Sstd(prefix)
            .load(&CategoryTable::default())
            .unwrap(),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let n_slots = 30;
    // The engine before the CCH (cal's core is small: the free-flow hierarchy) and the
    // default, the CCH.
    let nets = [CorePotential::Landmarks, CorePotential::Auto]
        .map(|p| RoutingNetwork::with_potential(net.clone(), p));
    assert!(nets[0].has_hierarchy() && !nets[0].has_cch() && nets[1].has_cch());
    for (lo, hi, rn) in [
        (1.0f32, 2.5f32, 0),
        (0.7, 2.0, 0),
        (1.0, 2.5, 1),
        (0.7, 2.0, 1),
    ] {
        let rn = &nets[rn];
        assert_eq!(rn.lower_bound_source(), LowerBoundSource::FreeFlow);
        let mut s = Snapshot::free_flow(&net, n_slots, 60.0);
        for x in s.tt.iter_mut() {
            *x *= rng.gen_range(lo..hi);
        }
        s.seal();
        let prep = PreparedSnapshot::new(rn, s.view()).expect("valid snapshot");
        if lo < 1.0 {
            assert!(prep.potential_scale() < 1.0);
        }
        let mut slow = Searcher::new(rn);
        slow.set_astar(false);
        slow.set_chains(false);
        let (mut fast, mut bounded) = (Searcher::new(rn), Searcher::new(rn));
        let (mut a, mut b, mut c) = (Route::default(), Route::default(), Route::default());
        let (mut plan, mut kept) = (Route::default(), TargetDistances::default());
        let n = net.n_nodes() as u32;
        for _ in 0..25 {
            let (from, to) = (rng.gen_range(0..n), rng.gen_range(0..n));
            let depart = rng.gen_range(0.0..1200.0);
            for mode in [Mode::Fifo, Mode::Static] {
                slow.route(&prep, &TdQuery::new(from, to, depart, mode), &mut a)
                    .unwrap();
                fast.route(&prep, &TdQuery::new(from, to, depart, mode), &mut b)
                    .unwrap();
                assert!(
                    common::close(a.arrival, b.arrival) || mode == Mode::Static,
                    "{mode} {from}->{to}"
                );
                assert_eq!(a.planned_travel_time.is_some(), mode == Mode::Static);
                if let (Some(x), Some(y)) = (a.planned_travel_time, b.planned_travel_time) {
                    assert!(common::close(x, y), "{from}->{to}: {x} vs {y}");
                }
                assert!(fast.last_popped() <= slow.last_popped());
                if mode == Mode::Fifo {
                    // Told the answer's arrival (exactly, or a little late), the same answer.
                    for known in [b.arrival, b.arrival + 60.0] {
                        bounded
                            .route(
                                &prep,
                                &TdQuery::new(from, to, depart, mode).with_known_arrival(known),
                                &mut c,
                            )
                            .unwrap();
                        assert_eq!(c, b, "{from}->{to} known {known}");
                    }
                    // Replanned with the target's exact free-flow distances: the same answer.
                    bounded.target_distances(rn, to, &mut kept);
                    let hierarchy = !rn.has_cch();
                    assert_eq!(
                        kept.target(),
                        hierarchy.then_some(to),
                        "cal's core is small"
                    );
                    prep.replay(&b.path, &b.arcs, depart, &mut plan).unwrap();
                    bounded
                        .route(&prep, &TdQuery::replan(&plan).with_distances(&kept), &mut c)
                        .unwrap();
                    assert_eq!(c, b, "{from}->{to} with target distances");
                }
            }
        }
    }
}
