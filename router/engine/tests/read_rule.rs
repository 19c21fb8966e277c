//! A snapshot whose values break its published summaries (NaN, infinities, zero, negative,
//! below the arc's minimum, a last slot that is not the published last value) is routed on
//! under the read rule: every answer equals an exhaustive search on the snapshot of the values
//! as read (each bad value replaced by the arc's minimum, the last slot by the published last
//! value), in every search configuration, so the potentials built from the minima stay
//! admissible for the values actually used. The same snapshot fails the full validation.

mod common;

use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::snapshot::{Expected, SnapshotError};
use tdroute_common::{NodeId, Snapshot};
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};

/// `bad`'s values as the read rule gives them, written out, with `bad`'s summaries.
fn as_read(bad: &Snapshot) -> Snapshot {
    let (n, k) = (bad.header.n_arcs as usize, bad.header.n_slots as usize);
    let mut s = bad.clone();
    for a in 0..n {
        let (min, last) = (bad.summary[a], bad.summary[n + a]);
        for j in 0..k {
            let v = &mut s.tt[a * k + j];
            // The rule of docs/WIRE.md, transcribed (not the library's `read`).
            let ok = !v.is_nan() && *v >= min && *v != f32::INFINITY;
            *v = if j + 1 >= k {
                last
            } else if ok {
                *v
            } else {
                min
            };
        }
    }
    // Checksums of these values, the summaries kept: a snapshot that passes every check.
    s.seal_keeping_summaries();
    s
}

#[test]
fn values_breaking_the_minima_are_read_clamped_and_routes_stay_exact() {
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let (mut checked, mut spoiled_cases) = (0, 0);
    for case in 0..300 {
        let n = rng.gen_range(2..=7);
        let m = rng.gen_range(1..=3 * n);
        let net = random_network(&mut rng, n, m, case % 4 != 0);
        let mut bad = random_snapshot(&mut rng, &net, 0.5, 3.0);
        let k = bad.header.n_slots as usize;
        // Some published minima lower than the values' (still a lower bound: looser potentials).
        for a in 0..net.n_arcs() {
            if rng.gen_bool(0.2) {
                bad.summary[a] *= rng.gen_range(0.3..1.0f32);
            }
        }
        // Spoil values, the last slot included, keeping the summaries.
        let spoil = [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.0,
            -3.0,
            1e-6,
            1e30,
        ];
        for x in bad.tt.iter_mut() {
            if rng.gen_bool(0.25) {
                *x = spoil[rng.gen_range(0..spoil.len())];
            }
        }
        bad.seal_keeping_summaries();
        let reference = as_read(&bad);
        // Some spoils are legal values (1e30 before the last slot): broken is what reads
        // differently.
        let spoiled = bad
            .tt
            .iter()
            .zip(&reference.tt)
            .any(|(a, b)| a.to_bits() != b.to_bits());
        let exp = Expected::of(&net);
        let usable = bad
            .view()
            .validate_usable(&exp)
            .expect("summaries are intact");
        if spoiled {
            spoiled_cases += 1;
            let e = bad.view().validate(&exp).map(|_| ()).unwrap_err();
            assert!(
                matches!(
                    e,
                    SnapshotError::NonFinite { .. }
                        | SnapshotError::NonPositive { .. }
                        | SnapshotError::BelowMinimum { .. }
                        | SnapshotError::LastMismatch { .. }
                ),
                "case {case}: the bulk check finds the spoiled values: {e:?}"
            );
        }
        assert!(reference.tt.iter().all(|v| v.is_finite() && *v > 0.0));
        // Every other case without the CCH (the free-flow hierarchy), the others with the
        // default CCH potential (customized on the published minima).
        let rn = if case % 2 == 1 {
            RoutingNetwork::with_potential(net.clone(), tdroute_engine::CorePotential::Landmarks)
        } else {
            RoutingNetwork::new(net.clone())
        };
        let prep = PreparedSnapshot::from_valid(&rn, usable).unwrap();
        let mut routers = every_searcher(&rn);
        let mut r = Route::default();
        for _ in 0..4 {
            let from = rng.gen_range(0..n) as NodeId;
            let to = rng.gen_range(0..n) as NodeId;
            let depart = bad.header.t0_s + rng.gen_range(-40.0..(k as f64 + 2.0) * 60.0);
            let want = brute_fifo(&net, &reference, from, to, depart);
            for (c, router) in routers.iter_mut().enumerate() {
                match router.route(&prep, &TdQuery::new(from, to, depart, Mode::Fifo), &mut r) {
                    Ok(()) => {
                        assert!(
                            close(r.arrival, want),
                            "case {case}, config {c}: {} vs reference {want}",
                            r.arrival
                        );
                        checked += 1;
                    }
                    Err(e) => {
                        assert_eq!(e, tdroute_engine::RouteError::Unreachable);
                        assert!(
                            want.is_infinite(),
                            "case {case}: unreachable, reference {want}"
                        );
                    }
                }
            }
            // The paper's step evaluation reads the same values.
            let q = TdQuery::new(from, to, depart, Mode::Paper);
            paper_reads_the_same(&rn, &prep, &reference, &q);
        }
    }
    assert!(checked > 1500, "too few reachable pairs: {checked}");
    assert!(spoiled_cases > 250, "{spoiled_cases}");
}

/// Paper mode on `prep` equals paper mode on the snapshot of the values as read (both on the
/// engine: the step evaluation reads each arc's value at its entry slot).
fn paper_reads_the_same(
    rn: &RoutingNetwork,
    prep: &PreparedSnapshot,
    reference: &Snapshot,
    q: &TdQuery,
) {
    let clean = PreparedSnapshot::new(rn, reference.view()).expect("the values as read are valid");
    let (mut a, mut b) = (Route::default(), Route::default());
    let mut s = Searcher::new(rn);
    let x = s.route(prep, q, &mut a).map(|_| a.arrival);
    let y = s.route(&clean, q, &mut b).map(|_| b.arrival);
    assert_eq!(x, y, "paper mode reads the values as read");
}
