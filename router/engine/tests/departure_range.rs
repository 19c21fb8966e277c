//! Departures far from the snapshot's start: precision does not depend on the absolute clock
//! (the search runs relative to `t0_s`), departures within `MAX_DEPARTURE_OFFSET_S` of it are
//! answered like the reference, and farther or non-numeric ones are refused
//! (docs/ROUTING.md, "Departure range").

use std::sync::Arc;

use petgraph::graph::{DiGraph, NodeIndex};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::{load::builtin, CategoryTable, RoadNetwork, Snapshot};
use tdroute_engine::{
    Mode, PreparedSnapshot, Route, RouteError, RoutingNetwork, Searcher, TdQuery,
    MAX_DEPARTURE_OFFSET_S,
};

const N_SLOTS: usize = 6;
const SLOT_S: f64 = 60.0;

fn city() -> Arc<RoadNetwork> {
    Arc::new(builtin::load("city", &CategoryTable::default()).unwrap())
}

/// Random travel times (1 to 3 times free flow) per arc and slot, starting at `t0`; the same
/// values for every `t0` with the same seed.
fn snapshot(net: &RoadNetwork, t0: f64, seed: u64) -> Snapshot {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut s = Snapshot::filled(net.fingerprint(), net.n_arcs(), N_SLOTS, t0, SLOT_S, 1.0);
    for a in 0..net.n_arcs() {
        for k in 0..N_SLOTS {
            s.tt[a * N_SLOTS + k] = net.free_flow_time_s(a) * rng.gen_range(1.0..3.0f32);
        }
    }
    s.seal();
    s
}

/// Static shortest travel time from `from` to `to` on slot `k`'s values (petgraph).
fn slot_dijkstra(net: &RoadNetwork, s: &Snapshot, k: usize, from: u32, to: u32) -> f64 {
    let mut g = DiGraph::<(), f64>::with_capacity(net.n_nodes(), net.n_arcs());
    for _ in 0..net.n_nodes() {
        g.add_node(());
    }
    for a in 0..net.n_arcs() {
        let (u, v) = (net.tail(a) as usize, net.head(a) as usize);
        g.add_edge(
            NodeIndex::new(u),
            NodeIndex::new(v),
            s.tt[a * N_SLOTS + k] as f64,
        );
    }
    let d = petgraph::algo::dijkstra(&g, NodeIndex::new(from as usize), None, |e| *e.weight());
    d.get(&NodeIndex::new(to as usize))
        .copied()
        .unwrap_or(f64::INFINITY)
}

/// The adjacent `f64` above (`up`) or below `x`.
fn next(x: f64, up: bool) -> f64 {
    let b = x.to_bits() as i64;
    let step = if (x >= 0.0) == up { 1 } else { -1 };
    f64::from_bits((b + step) as u64)
}

/// At the range's limits every mode answers with the travel time of the slot that holds there
/// (the first slot before the snapshot, the last one after its horizon: a traffic-free
/// reference, static Dijkstra on that slot), to well under a millisecond, and the same route as
/// a departure just past the horizon.
#[test]
fn just_inside_the_range_answers_like_the_slot_reference() {
    let net = city();
    let rn = RoutingNetwork::new(net.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let n = net.n_nodes() as u32;
    let mut searcher = Searcher::new(&rn);
    let (mut got, mut near) = (Route::default(), Route::default());
    let mut checked = 0;
    for t0 in [0.0, 3600.0, -2.5e6] {
        let s = snapshot(&net, t0, 1);
        let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
        let horizon = N_SLOTS as f64 * SLOT_S;
        for _ in 0..20 {
            let (from, to) = (rng.gen_range(0..n), rng.gen_range(0..n));
            for (depart, slot, nearby) in [
                (t0 + MAX_DEPARTURE_OFFSET_S, N_SLOTS - 1, t0 + 2.0 * horizon),
                (t0 - MAX_DEPARTURE_OFFSET_S, 0, t0 - 10.0 * horizon),
            ] {
                let want = slot_dijkstra(&net, &s, slot, from, to);
                for mode in Mode::ALL {
                    let what = format!("t0 {t0} {mode} {from}->{to} at {depart}");
                    let r = searcher.route(&prep, &TdQuery::new(from, to, depart, mode), &mut got);
                    if want.is_infinite() {
                        assert_eq!(r, Err(RouteError::Unreachable), "{what}");
                        continue;
                    }
                    assert_eq!(r, Ok(()), "{what}");
                    assert!(
                        (got.travel_time - want).abs() < 1e-4,
                        "{what}: {} vs {want}",
                        got.travel_time
                    );
                    assert_eq!(got.depart, depart, "{what}");
                    assert!(
                        (got.arrival - got.depart - got.travel_time).abs() < 1e-3,
                        "{what}"
                    );
                    if let Some(p) = got.planned_travel_time {
                        assert!((p - want).abs() < 1e-6, "{what}: planned {p}");
                    }
                    // The same regime closer to the snapshot: the same path and time.
                    let q = TdQuery::new(from, to, nearby, mode);
                    searcher.route(&prep, &q, &mut near).unwrap();
                    assert_eq!(got.path, near.path, "{what}");
                    assert!((got.travel_time - near.travel_time).abs() < 1e-4, "{what}");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 200, "{checked}");
}

/// Just outside the range, far outside it, and not a number: refused in every mode, for plain
/// and replanning queries and for a replay, with the departure and the snapshot's start.
#[test]
fn outside_the_range_and_non_numbers_are_refused() {
    let net = city();
    let rn = RoutingNetwork::new(net.clone());
    let mut searcher = Searcher::new(&rn);
    let mut out = Route::default();
    for t0 in [0.0, 3600.0, 1e12] {
        let s = snapshot(&net, t0, 2);
        let prep = PreparedSnapshot::new(&rn, s.view()).expect("valid snapshot");
        let mut plan = Route::default();
        searcher
            .route(&prep, &TdQuery::new(0, 5, t0, Mode::Fifo), &mut plan)
            .unwrap();
        let (hi, lo) = (t0 + MAX_DEPARTURE_OFFSET_S, t0 - MAX_DEPARTURE_OFFSET_S);
        let bad = [
            next(hi, true),
            next(lo, false),
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e300,
            -1e300,
            t0 + 1e16,
            t0 - 1e16,
        ];
        for depart in bad {
            let refused = |r: Result<(), RouteError>| match r {
                Err(RouteError::DepartureOutOfRange { depart_s, t0_s }) => {
                    t0_s == t0 && (depart_s == depart || depart.is_nan() && depart_s.is_nan())
                }
                _ => false,
            };
            for mode in Mode::ALL {
                let q = TdQuery::new(0, 5, depart, mode).with_known_arrival(depart + 100.0);
                assert!(
                    refused(searcher.route(&prep, &q, &mut out)),
                    "{mode} at {depart}"
                );
            }
            let r = prep.replay(&plan.path, &plan.arcs, depart, &mut out);
            assert!(refused(r), "replay at {depart}");
            let mut moved = plan.clone();
            moved.depart = depart;
            let r = searcher.route(&prep, &TdQuery::replan(&moved), &mut out);
            assert!(refused(r), "replan at {depart}");
        }
        // The limits themselves are inside.
        for depart in [hi, lo] {
            searcher
                .route(&prep, &TdQuery::new(0, 5, depart, Mode::Fifo), &mut out)
                .unwrap();
        }
    }
}

/// The same payload starting at 0 and at the largest clock values a valid snapshot has
/// (`snapshot::MAX_T0_S`, either side of 0; an `f64` time has a resolution of 1.2e-4 s there,
/// so absolute arithmetic would round every arc): the same query at the same offset from the start gets the same path and
/// bit for bit the same travel times, in every mode, as do a replay and a replanning query.
#[test]
fn precision_does_not_depend_on_the_absolute_clock() {
    let net = city();
    let rn = RoutingNetwork::new(net.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let n = net.n_nodes() as u32;
    let base = snapshot(&net, 0.0, 5);
    let p0 = PreparedSnapshot::new(&rn, base.view()).expect("valid snapshot");
    let mut searcher = Searcher::new(&rn);
    let (mut a, mut b) = (Route::default(), Route::default());
    let (mut ra, mut rb) = (Route::default(), Route::default());
    let mut checked = 0;
    for t0 in [
        1.7e9,
        tdroute_common::snapshot::MAX_T0_S,
        -tdroute_common::snapshot::MAX_T0_S,
    ] {
        let far = snapshot(&net, t0, 5);
        let p1 = PreparedSnapshot::new(&rn, far.view()).expect("valid snapshot");
        for _ in 0..30 {
            let (from, to) = (rng.gen_range(0..n), rng.gen_range(0..n));
            // Offsets the clock value represents exactly (multiples of 2 s), across the slots.
            let offset = 2.0 * rng.gen_range(-20..200) as f64;
            for mode in Mode::ALL {
                let what = format!("t0 {t0} {mode} {from}->{to} at +{offset}");
                let x = searcher.route(&p0, &TdQuery::new(from, to, offset, mode), &mut a);
                let y = searcher.route(&p1, &TdQuery::new(from, to, t0 + offset, mode), &mut b);
                assert_eq!(x, y, "{what}");
                if x.is_err() {
                    continue;
                }
                assert_eq!(a.path, b.path, "{what}");
                assert_eq!(a.travel_time.to_bits(), b.travel_time.to_bits(), "{what}");
                assert_eq!(a.planned_travel_time, b.planned_travel_time, "{what}");
                assert_eq!(b.arrival, t0 + a.arrival, "{what}");
                let shifted: Vec<f64> = a.entry_times.iter().map(|&t| t0 + t).collect();
                assert_eq!(b.entry_times, shifted, "{what}");
                assert!(a.travel_time > 0.0 || from == to, "{what}");
                checked += 1;
            }
            // A fifo route replayed, and replanned from its replay: the same on both clocks.
            if searcher
                .route(&p0, &TdQuery::new(from, to, offset, Mode::Fifo), &mut a)
                .is_ok()
            {
                p0.replay(&a.path, &a.arcs, offset, &mut ra).unwrap();
                p1.replay(&a.path, &a.arcs, t0 + offset, &mut rb).unwrap();
                assert_eq!(ra.travel_time.to_bits(), rb.travel_time.to_bits());
                assert_eq!(ra.travel_time.to_bits(), a.travel_time.to_bits());
                searcher.route(&p1, &TdQuery::replan(&rb), &mut b).unwrap();
                assert_eq!(b.path, a.path);
                assert_eq!(b.travel_time.to_bits(), a.travel_time.to_bits());
            }
        }
    }
    assert!(checked > 200, "{checked}");
}
