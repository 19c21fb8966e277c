//! The paper's Table 4 network (examples/profiles/table4.csv): `paper` mode reproduces the
//! paper's walk 0-1-3-7-9 arriving at 36; `fifo` and `static` are checked against brute force
//! over every simple path (this graph is a DAG from 0 to 9).

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use common::{close, fifo_reference, slot};
use tdroute_common::{load::profile, NodeId, RoadNetwork, Snapshot};
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};

fn table4() -> (Arc<RoadNetwork>, Snapshot) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/profiles/table4.csv");
    let (net, snap) = profile::load(&path).expect("table4.csv loads");
    (Arc::new(net), snap)
}

/// Every simple path from `u` to `to` as arc lists.
fn paths(net: &RoadNetwork, u: NodeId, to: NodeId, cur: &mut Vec<u32>, all: &mut Vec<Vec<u32>>) {
    if u == to {
        all.push(cur.clone());
        return;
    }
    for a in net.out_arcs(u) {
        let v = net.head(a);
        if v != u && !cur.iter().any(|&b| net.tail(b as usize) == v) {
            cur.push(a as u32);
            paths(net, v, to, cur, all);
            cur.pop();
        }
    }
}

#[test]
fn paper_mode_reproduces_the_papers_walk_and_fifo_static_match_brute_force() {
    let (net, snap) = table4();
    assert_eq!(net.n_nodes(), 10);
    let rn = RoutingNetwork::new(net.clone());
    let prep = PreparedSnapshot::new(&rn, snap.view()).expect("valid snapshot");
    let mut router = Searcher::new(&rn);
    let mut r = Route::default();

    router
        .route(&prep, &TdQuery::new(0, 9, 0.0, Mode::Paper), &mut r)
        .unwrap();
    assert_eq!(r.path, vec![0, 1, 3, 7, 9]);
    assert_eq!(r.arrival, 36.0);
    assert_eq!(r.travel_time, 36.0);
    // The highlighted cells of Table 4: E0-1 at t=0, E1-3 at t=8, E3-7 at t=20, E7-9 at t=32.
    assert_eq!(r.entry_times, vec![0.0, 8.0, 20.0, 32.0]);

    let mut all = Vec::new();
    paths(&net, 0, 9, &mut Vec::new(), &mut all);
    assert!(all.len() >= 4, "{} paths", all.len());
    let traverse = |p: &[u32]| {
        p.iter()
            .fold(0.0, |t, &a| fifo_reference(&snap, a as usize, t))
    };
    let k0 = slot(&snap, 0.0);
    let ns = snap.header.n_slots as usize;
    let planned = |p: &[u32]| {
        p.iter()
            .map(|&a| snap.tt[a as usize * ns + k0] as f64)
            .sum::<f64>()
    };

    let best_fifo = all
        .iter()
        .map(|p| traverse(p))
        .fold(f64::INFINITY, f64::min);
    router
        .route(&prep, &TdQuery::new(0, 9, 0.0, Mode::Fifo), &mut r)
        .unwrap();
    assert!(close(r.arrival, best_fifo), "{} vs {best_fifo}", r.arrival);
    assert!(close(traverse(&r.arcs), r.arrival));
    // Integrated speeds beat the paper's walk here (hand-checked: 0-1-4-6-9, about 25.75 s).
    assert!(r.arrival < 36.0);

    let best_planned = all.iter().map(|p| planned(p)).fold(f64::INFINITY, f64::min);
    router
        .route(&prep, &TdQuery::new(0, 9, 0.0, Mode::Static), &mut r)
        .unwrap();
    let p = r.planned_travel_time.unwrap();
    assert!(close(p, best_planned));
    assert_eq!(
        p, 43.0,
        "t=0 column: 0-2-4-6-9 and 0-1-4-6-9 both sum to 43"
    );
    assert!(close(planned(&r.arcs), p));
    assert!(close(traverse(&r.arcs), r.arrival));
    assert!(r.arrival >= best_fifo - 1e-9);
}
