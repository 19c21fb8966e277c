//! Differential tests: every mode against a slow, obvious implementation on random small graphs.

mod common;

use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::{NodeId, RoadNetwork, Snapshot};
use tdroute_engine::{
    CorePotential, LowerBoundSource, Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher,
    TdQuery,
};

/// The network's routing data: every other case without the CCH (the free-flow hierarchy and
/// the landmarks, the engine before it), the others with the default CCH potential, so both
/// exact potentials are checked.
fn routing(net: &std::sync::Arc<RoadNetwork>, i: usize) -> RoutingNetwork {
    if i % 2 == 1 {
        RoutingNetwork::with_potential(net.clone(), CorePotential::Landmarks)
    } else {
        RoutingNetwork::new(net.clone())
    }
}

/// Checks the route is a real path from `from` to `to` and returns its fifo arrival.
fn traverse(net: &RoadNetwork, s: &Snapshot, r: &Route) -> f64 {
    assert_eq!(r.path.len(), r.arcs.len() + 1);
    assert_eq!(r.entry_times.len(), r.arcs.len());
    assert_eq!(*r.path.first().unwrap(), r.from);
    assert_eq!(*r.path.last().unwrap(), r.to);
    let mut t = r.depart;
    for (i, &a) in r.arcs.iter().enumerate() {
        assert_eq!(net.tail(a as usize), r.path[i]);
        assert_eq!(net.head(a as usize), r.path[i + 1]);
        t = fifo_reference(s, a as usize, t);
    }
    t
}

fn cases(seed: u64, count: usize, mut f: impl FnMut(&mut ChaCha8Rng, usize)) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in 0..count {
        f(&mut rng, i);
    }
}

#[test]
fn fifo_dijkstra_and_astar_equal_exhaustive_search() {
    let mut checked = 0;
    cases(1, 400, |rng, i| {
        let n = rng.gen_range(2..=7);
        let m = rng.gen_range(0..=3 * n);
        let geometry = i % 5 != 0;
        let net = random_network(rng, n, m, geometry);
        // Mostly above free flow, sometimes below (hand-made snapshots may be).
        let (lo, hi) = if i % 3 == 0 { (0.2, 3.0) } else { (1.0, 4.0) };
        let s = random_snapshot(rng, &net, lo, hi);
        let rn = routing(&net, i);
        assert_eq!(rn.has_cch(), geometry && i % 2 == 0, "case {i}");
        assert_eq!(
            rn.lower_bound_source(),
            if geometry {
                LowerBoundSource::FreeFlow
            } else {
                LowerBoundSource::PerSnapshot
            }
        );
        let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
        // Every combination of TD-A* and chain pass-through must give the exact answer.
        let mut routers = every_searcher(&rn);
        let mut r = Route::default();
        for _ in 0..4 {
            let from = rng.gen_range(0..n) as NodeId;
            let to = rng.gen_range(0..n) as NodeId;
            let depart = rng.gen_range(-40.0..200.0);
            let want = brute_fifo(&net, &s, from, to, depart);
            for router in routers.iter_mut() {
                match router.route(&prep, &TdQuery::new(from, to, depart, Mode::Fifo), &mut r) {
                    Ok(()) => {
                        assert!(
                            close(r.arrival, want),
                            "case {i}: {} vs brute {want}",
                            r.arrival
                        );
                        assert!(close(traverse(&net, &s, &r), r.arrival));
                        assert!(close(r.travel_time, r.arrival - depart));
                        assert_eq!(r.planned_travel_time, None);
                        checked += 1;
                    }
                    Err(e) => {
                        assert_eq!(e, tdroute_engine::RouteError::Unreachable);
                        assert!(want.is_infinite(), "case {i}: unreachable but brute {want}");
                    }
                }
            }
        }
    });
    assert!(checked > 2000, "too few reachable pairs: {checked}");
}

/// Floyd-Warshall on the weights of one slot (min over parallel arcs).
fn floyd(net: &RoadNetwork, s: &Snapshot, k: usize) -> Vec<Vec<f64>> {
    let n = net.n_nodes();
    let ns = s.header.n_slots as usize;
    let mut d = vec![vec![f64::INFINITY; n]; n];
    for (u, row) in d.iter_mut().enumerate() {
        row[u] = 0.0;
    }
    for a in 0..net.n_arcs() {
        let (u, v) = (net.tail(a) as usize, net.head(a) as usize);
        d[u][v] = d[u][v].min(s.tt[a * ns + k] as f64);
    }
    for w in 0..n {
        for u in 0..n {
            for v in 0..n {
                let via = d[u][w] + d[w][v];
                if via < d[u][v] {
                    d[u][v] = via;
                }
            }
        }
    }
    d
}

#[test]
fn static_equals_floyd_warshall_and_realizes_under_fifo() {
    let mut checked = 0;
    cases(2, 300, |rng, i| {
        let n = rng.gen_range(2..=8);
        let m = rng.gen_range(0..=3 * n);
        let net = random_network(rng, n, m, i % 4 != 0);
        let s = random_snapshot(rng, &net, 0.3, 3.0);
        let rn = routing(&net, i);
        let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
        let mut router = Searcher::new(&rn);
        let mut r = Route::default();
        for q in 0..4 {
            router.set_astar(q % 2 == 0);
            router.set_chains(q / 2 == 0);
            let from = rng.gen_range(0..n) as NodeId;
            let to = rng.gen_range(0..n) as NodeId;
            let depart = rng.gen_range(-40.0..200.0);
            let k = slot(&s, depart);
            let d = floyd(&net, &s, k);
            match router.route(&prep, &TdQuery::new(from, to, depart, Mode::Static), &mut r) {
                Ok(()) => {
                    let planned = r.planned_travel_time.expect("static reports planned time");
                    assert!(close(planned, d[from as usize][to as usize]), "case {i}");
                    let sum: f64 = r
                        .arcs
                        .iter()
                        .map(|&a| s.tt[a as usize * s.header.n_slots as usize + k] as f64)
                        .sum();
                    assert!(close(planned, sum));
                    assert!(close(traverse(&net, &s, &r), r.arrival));
                    assert!(close(r.travel_time, r.arrival - depart));
                    // The realized time of the static path can never beat the fifo optimum.
                    let want = brute_fifo(&net, &s, from, to, depart);
                    assert!(r.arrival >= want - 1e-9 * want.abs().max(1.0));
                    checked += 1;
                }
                Err(_) => assert!(d[from as usize][to as usize].is_infinite()),
            }
        }
    });
    assert!(checked > 500, "{checked}");
}

/// Algorithm 1 transcribed literally: Q is a list of (time, node) pairs; take the pair with the
/// smallest time out of Q, relax every neighbour with the weight looked up at `time[u]`.
fn algorithm1(
    net: &RoadNetwork,
    s: &Snapshot,
    source: NodeId,
    dest: NodeId,
    t: f64,
) -> (Vec<f64>, Vec<Option<usize>>) {
    let n = net.n_nodes();
    let ns = s.header.n_slots as usize;
    let mut time = vec![f64::INFINITY; n];
    let mut parent: Vec<Option<usize>> = vec![None; n];
    time[source as usize] = t;
    let mut q: Vec<(f64, NodeId)> = vec![(t, source)];
    while !q.is_empty() {
        let i = (0..q.len())
            .min_by(|&a, &b| q[a].0.total_cmp(&q[b].0))
            .unwrap();
        let (_, u) = q.remove(i);
        for a in net.out_arcs(u) {
            let v = net.head(a) as usize;
            let alt = time[u as usize] + s.tt[a * ns + slot(s, time[u as usize])] as f64;
            if alt < time[v] {
                time[v] = alt;
                parent[v] = Some(a);
                if v as NodeId != dest {
                    q.push((alt, v as NodeId));
                }
            }
        }
    }
    (time, parent)
}

#[test]
fn paper_mode_equals_literal_algorithm_1() {
    let mut checked = 0;
    cases(3, 400, |rng, i| {
        let n = rng.gen_range(2..=8);
        let m = rng.gen_range(0..=3 * n);
        let net = random_network(rng, n, m, true);
        let s = random_snapshot(rng, &net, 0.2, 4.0);
        let rn = RoutingNetwork::new(net.clone());
        let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
        let mut router = Searcher::new(&rn);
        let mut r = Route::default();
        for _ in 0..4 {
            let from = rng.gen_range(0..n) as NodeId;
            let to = rng.gen_range(0..n) as NodeId;
            let depart = rng.gen_range(-40.0..200.0);
            let (time, parent) = algorithm1(&net, &s, from, to, depart);
            // The same on the snapshot's relative clock (its start moved to 0), which is the
            // clock the engine computes on: there the labels are equal bit for bit.
            let t0 = s.header.t0_s;
            let mut s0 = s.clone();
            s0.header.t0_s = 0.0;
            let (time0, _) = algorithm1(&net, &s0, from, to, depart - t0);
            match router.route(&prep, &TdQuery::new(from, to, depart, Mode::Paper), &mut r) {
                Ok(()) => {
                    assert!(close(r.arrival, time[to as usize]), "case {i}");
                    assert_eq!(r.arrival, t0 + time0[to as usize], "case {i}");
                    // Same parent chain (random real weights: ties have probability ~0).
                    let mut want = Vec::new();
                    let mut v = to as usize;
                    while let Some(a) = parent[v] {
                        if v == from as usize {
                            break;
                        }
                        want.push(a as u32);
                        v = net.tail(a) as usize;
                    }
                    want.reverse();
                    assert_eq!(r.arcs, want, "case {i}");
                    for (k, &u) in r.path[..r.path.len() - 1].iter().enumerate() {
                        assert!(close(r.entry_times[k], time[u as usize]), "case {i}");
                        assert_eq!(r.entry_times[k], t0 + time0[u as usize], "case {i}");
                    }
                    checked += 1;
                }
                Err(_) => assert!(time[to as usize].is_infinite()),
            }
        }
    });
    assert!(checked > 600, "{checked}");
}

#[test]
fn errors_for_unknown_nodes_and_unreachable_targets() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    // Two nodes, one arc 0 -> 1 only.
    let mut b = tdroute_common::NetworkBuilder::new("two");
    b.add_node(0.0, 0.0);
    b.add_node(100.0, 0.0);
    b.add_arc(0, 1, 100.0, 2);
    let net = std::sync::Arc::new(b.build(
        tdroute_common::CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
        tdroute_common::CategoryTable::default(),
    ));
    let s = random_snapshot(&mut rng, &net, 1.0, 2.0);
    let rn = RoutingNetwork::new(net.clone());
    let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
    let mut router = Searcher::new(&rn);
    let mut r = Route::default();
    for mode in Mode::ALL {
        assert_eq!(
            router.route(&prep, &TdQuery::new(0, 2, 0.0, mode), &mut r),
            Err(tdroute_engine::RouteError::UnknownNode(2))
        );
        assert_eq!(
            router.route(&prep, &TdQuery::new(7, 0, 0.0, mode), &mut r),
            Err(tdroute_engine::RouteError::UnknownNode(7))
        );
        assert_eq!(
            router.route(&prep, &TdQuery::new(1, 0, 0.0, mode), &mut r),
            Err(tdroute_engine::RouteError::Unreachable)
        );
        router
            .route(&prep, &TdQuery::new(0, 1, 0.0, mode), &mut r)
            .unwrap();
        assert_eq!(r.path, vec![0, 1]);
        router
            .route(&prep, &TdQuery::new(1, 1, 5.0, mode), &mut r)
            .unwrap();
        assert_eq!(
            (r.path.clone(), r.arrival, r.travel_time),
            (vec![1], 5.0, 0.0)
        );
    }
    assert_eq!(
        tdroute_engine::RouteError::UnknownNode(7).to_string(),
        "unknown node 7"
    );
}

/// On the built-in city (hundreds of nodes, arterials and chains) every search variant returns
/// the TD-Dijkstra answer, also for snapshots that go below free flow (potential scaled).
#[test]
fn astar_and_chains_match_dijkstra_on_builtin_city() {
    let net = std::sync::Arc::new(
        tdroute_common::load::builtin::load("city", &tdroute_common::CategoryTable::default())
            .unwrap(),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (i, (lo, hi)) in [(1.0, 3.0), (0.4, 2.0), (1.0, 3.0), (0.4, 2.0)]
        .into_iter()
        .enumerate()
    {
        let s = random_snapshot(&mut rng, &net, lo, hi);
        let rn = routing(&net, i);
        assert_eq!(rn.has_cch(), i % 2 == 0);
        let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
        assert!(prep.potential_scale() > 0.0);
        let mut reference = Searcher::new(&rn);
        reference.set_astar(false);
        reference.set_chains(false);
        let mut fast = Searcher::new(&rn);
        let (mut a, mut b) = (Route::default(), Route::default());
        let n = net.n_nodes() as u32;
        for _ in 0..300 {
            let (from, to) = (rng.gen_range(0..n), rng.gen_range(0..n));
            let depart = rng.gen_range(-50.0..400.0);
            for mode in [Mode::Fifo, Mode::Static] {
                reference
                    .route(&prep, &TdQuery::new(from, to, depart, mode), &mut a)
                    .unwrap();
                fast.route(&prep, &TdQuery::new(from, to, depart, mode), &mut b)
                    .unwrap();
                assert!(
                    close(a.arrival, b.arrival),
                    "{mode} {from}->{to}: {} vs {}",
                    a.arrival,
                    b.arrival
                );
                assert!(close(traverse(&net, &s, &b), b.arrival));
                if mode == Mode::Static {
                    assert!(close(
                        a.planned_travel_time.unwrap(),
                        b.planned_travel_time.unwrap()
                    ));
                }
            }
        }
    }
}
