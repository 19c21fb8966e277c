//! Property tests of the arc evaluations (docs/ROUTING.md), on the snapshot's relative clock
//! (`RelativeView`: time 0 is the snapshot's start).

use proptest::prelude::*;
use tdroute_common::Snapshot;
use tdroute_engine::cost::{
    fifo_arrival, integrate_from, paper_arrival, slot_near, slot_of, RelativeView,
};

fn snapshot(t0: f64, slot_s: f64, tt: &[f32]) -> Snapshot {
    let mut s = Snapshot::filled(0, 1, tt.len(), t0, slot_s, 1.0);
    s.tt.copy_from_slice(tt);
    s.seal();
    s
}

/// Float rounding in the slot-by-slot integration is the only slack allowed.
fn slack(x: f64) -> f64 {
    1e-9 * x.abs().max(1.0)
}

proptest! {
    #[test]
    fn fifo_arrival_is_monotone(
        tt in prop::collection::vec(0.05f32..200.0, 1..12),
        t0 in -100.0f64..100.0,
        slot_s in 0.5f64..100.0,
        t1 in -200.0f64..1500.0,
        dt in 0.0f64..300.0,
    ) {
        let s = snapshot(t0, slot_s, &tt);
        let v = RelativeView::of(&s.view());
        let (a1, a2) = (fifo_arrival(&v, 0, t1), fifo_arrival(&v, 0, t1 + dt));
        prop_assert!(a2 >= a1 - slack(a2), "arrival({}) = {a2} < arrival({t1}) = {a1}", t1 + dt);
    }

    #[test]
    fn arrival_lies_between_depart_plus_min_and_max_travel_time(
        tt in prop::collection::vec(0.05f32..200.0, 1..12),
        t0 in -100.0f64..100.0,
        slot_s in 0.5f64..100.0,
        t in -200.0f64..1500.0,
    ) {
        let s = snapshot(t0, slot_s, &tt);
        let v = RelativeView::of(&s.view());
        let lo = tt.iter().cloned().fold(f32::INFINITY, f32::min) as f64;
        let hi = tt.iter().cloned().fold(0.0, f32::max) as f64;
        for a in [fifo_arrival(&v, 0, t), paper_arrival(&v, 0, t)] {
            prop_assert!(a >= t + lo - slack(a), "{a} < {t} + {lo}");
            prop_assert!(a <= t + hi + slack(a), "{a} > {t} + {hi}");
        }
    }

    /// The library's floor-free slot lookup of a relative time is exactly the snapshot's of
    /// the same instant.
    #[test]
    fn slot_of_equals_the_snapshot_view(
        n in 1usize..100,
        t0 in -1e4f64..1e4,
        slot_s in 1e-3f64..1e4,
        t in -1e6f64..1e6,
    ) {
        let s = snapshot(t0, slot_s, &vec![1.0; n]);
        let v = s.view();
        let r = RelativeView::of(&v);
        for t in [t, t0, t0 + slot_s, t0 + slot_s * (n as f64), t0 - 1e-12, f64::NAN, f64::INFINITY, -f64::INFINITY] {
            prop_assert_eq!(slot_of(&r, t - t0), v.slot_of(t), "t = {}", t);
        }
    }

    /// On the relative clock the arrival is the reference's (common, on the absolute clock)
    /// shifted by the snapshot's start, up to rounding.
    #[test]
    fn relative_fifo_equals_the_absolute_reference(
        tt in prop::collection::vec(0.05f32..200.0, 1..12),
        t0 in -1e5f64..1e5,
        slot_s in 0.5f64..100.0,
        t in -200.0f64..1500.0,
    ) {
        let s = snapshot(t0, slot_s, &tt);
        let (v, r) = (s.view(), RelativeView::of(&s.view()));
        let want = tdroute_common::traverse::fifo_arrival(&v, 0, t0 + t) - t0;
        let got = fifo_arrival(&r, 0, t);
        prop_assert!((got - want).abs() <= slack(t0.abs() + got), "{got} vs {want}");
    }

    /// The guessed lookup of the chain and path walks is the lookup, whatever the guess, right
    /// at slot boundaries and a few ulps off them included; integrating from it is
    /// `fifo_arrival` bit for bit.
    #[test]
    fn slot_near_equals_slot_of_for_any_guess(
        n in 1usize..80,
        t0 in -1e5f64..1e5,
        slot_s in 1e-3f64..1e4,
        j in 0usize..80,
        ulps in -4i64..5,
        frac in 0.0f64..1.0,
        guess in 0usize..90,
    ) {
        let tt: Vec<f32> = (0..n).map(|k| 1.0 + (k % 7) as f32).collect();
        let s = snapshot(t0, slot_s, &tt);
        let v = RelativeView::of(&s.view());
        let edge = v.slot_end(j.min(n));
        let near = f64::from_bits((edge.to_bits() as i64 + ulps) as u64);
        for t in [near, slot_s * (j as f64 + frac), -1.0, edge + slot_s * 1e3] {
            let right = slot_of(&v, t);
            for g in [guess.min(n), right, right + 1, right.saturating_sub(1)] {
                let k = slot_near(&v, t, g);
                prop_assert_eq!(k, right, "t = {}, guess {}", t, g);
                let (a, _) = integrate_from(&v, t, k, |i| tt[i]);
                prop_assert_eq!(a.to_bits(), fifo_arrival(&v, 0, t).to_bits());
            }
        }
    }

    /// With one slot value everywhere both evaluations are the plain `t + tt`.
    #[test]
    fn constant_profiles_give_t_plus_tt(x in 0.05f32..200.0, n in 1usize..8, t in -50.0f64..500.0) {
        let s = snapshot(0.0, 10.0, &vec![x; n]);
        let v = RelativeView::of(&s.view());
        prop_assert!((fifo_arrival(&v, 0, t) - (t + x as f64)).abs() <= slack(t));
        prop_assert_eq!(paper_arrival(&v, 0, t), t + x as f64);
    }
}

/// A worked example: 10 s slots, 20 s then 5 s per arc. Entering at 0 the vehicle covers half
/// the arc by t = 10, then the other half at 5 s per arc: 2.5 s more.
#[test]
fn speed_changes_at_slot_boundary() {
    // The snapshot's start does not matter on the relative clock.
    let s = snapshot(-12345.0, 10.0, &[20.0, 5.0]);
    let v = RelativeView::of(&s.view());
    assert_eq!(fifo_arrival(&v, 0, 0.0), 12.5);
    assert_eq!(paper_arrival(&v, 0, 0.0), 20.0);
    // Paper mode is not FIFO here: leaving at 10 arrives at 15, before 20.
    assert!(paper_arrival(&v, 0, 10.0) < paper_arrival(&v, 0, 0.0));
}
