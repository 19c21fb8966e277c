//! The horizon rollout: determinism, the live state left alone, plausibility, value bounds.

mod support;

use tdroute_common::snapshot::Expected;
use tdroute_common::Snapshot;
use tdroute_predictor::{ModelConfig, Predictor, Simulation, SpeedLaw};

fn snapshot(cfg: &ModelConfig, n: usize, seed: u64, warmup: f64) -> Snapshot {
    let net = support::builtin("city");
    let mut sim = Simulation::new(net, cfg, n, seed);
    sim.advance(warmup);
    Predictor::new(20, 30.0).predict(&sim)
}

/// Every value finite, positive, and at least the free-flow time; the router's checks pass.
fn check_values(snap: &Snapshot, net: &tdroute_common::RoadNetwork) {
    snap.view().validate(&Expected::of(net)).unwrap();
    let k = snap.header.n_slots as usize;
    for arc in 0..net.n_arcs() {
        let ff = net.free_flow_time_s(arc);
        for &t in &snap.tt[arc * k..(arc + 1) * k] {
            assert!(
                t.is_finite() && t > 0.0 && t >= ff,
                "arc {arc}: {t} < ff {ff}"
            );
        }
    }
}

#[test]
fn same_seed_same_bytes_different_seed_different_bytes() {
    for law in [SpeedLaw::Continuous, SpeedLaw::Paper] {
        let cfg = ModelConfig {
            speed_law: law,
            ..ModelConfig::default()
        };
        let a = snapshot(&cfg, 4000, 42, 120.0).to_bytes();
        let b = snapshot(&cfg, 4000, 42, 120.0).to_bytes();
        assert!(a == b, "{law:?}: same seed gave different snapshots");
        let c = snapshot(&cfg, 4000, 43, 120.0).to_bytes();
        assert!(a != c, "{law:?}: different seeds gave the same snapshot");
    }
}

#[test]
fn the_live_state_is_not_disturbed_and_a_reused_predictor_repeats_itself() {
    let net = support::builtin("city");
    let mut live = Simulation::new(net.clone(), &ModelConfig::default(), 3000, 5);
    live.advance(60.0);
    let before = live.clone();
    let mut p = Predictor::new(10, 60.0);
    let first = p.predict(&live);
    assert_eq!(live.time_s(), before.time_s());
    assert_eq!(live.counters(), before.counters());
    assert_eq!(live.vehicle_arcs(), before.vehicle_arcs());
    assert_eq!(live.vehicle_positions_m(), before.vehicle_positions_m());
    assert_eq!(live.vehicle_ids(), before.vehicle_ids());
    // The live state still evolves exactly as an untouched copy does.
    let mut twin = before.clone();
    live.advance(100.0);
    twin.advance(100.0);
    assert_eq!(live.vehicle_positions_m(), twin.vehicle_positions_m());
    // A second prediction of the same state with the same (reused) predictor is identical.
    let again = p.predict(&before);
    assert_eq!(first.to_bytes(), again.to_bytes());
    // Header contents.
    let h = first.header;
    assert_eq!(h.t0_s, 60.0);
    assert_eq!(
        (h.n_slots, h.slot_s, h.n_arcs as usize),
        (10, 60.0, net.n_arcs())
    );
    assert_eq!(h.params.seed, 5);
    assert_eq!(h.params.n_vehicles as usize, before.n_vehicles());
    assert_eq!(
        (h.params.alpha, h.params.beta, h.params.sim_dt_s),
        (0.1, 0.35, 1.0)
    );
    assert_eq!(h.params.speed_law, 0);
    check_values(&first, &net);
}

#[test]
fn predict_into_writes_into_a_caller_buffer() {
    let net = support::builtin("small");
    let sim = Simulation::new(net.clone(), &ModelConfig::default(), 300, 1);
    let mut p = Predictor::new(5, 60.0);
    let owned = p.predict(&sim);
    let mut header = tdroute_common::SnapshotHeader::new(0, 0, 0, 0.0, 1.0);
    header.sequence = 77;
    let words = tdroute_common::snapshot::PayloadLayout::new(net.n_arcs(), 5).words();
    let mut tt = vec![-1.0f32; words];
    p.predict_into(&sim, &mut header, &mut tt);
    assert_eq!(header.sequence, 77, "the publisher's sequence is kept");
    // The values, then the summaries the seal wrote after them.
    let n = net.n_arcs() * 5;
    assert_eq!(tt[..n], owned.tt[..]);
    assert_eq!(tt[n..], owned.summary[..]);
    assert_eq!(header.checksum, owned.header.checksum);
    assert_eq!(header.fingerprint, net.fingerprint());
}

#[test]
fn no_vehicles_means_free_flow_everywhere() {
    let net = support::builtin("city");
    let sim = Simulation::new(net.clone(), &support::no_inflow(), 0, 1);
    let snap = Predictor::new(30, 60.0).predict(&sim);
    check_values(&snap, &net);
    for arc in 0..net.n_arcs() {
        let ff = net.free_flow_time_s(arc);
        assert!(
            snap.view().profile(arc).iter().all(|&t| t == ff),
            "arc {arc}"
        );
    }
}

#[test]
fn heavy_demand_drives_loaded_arcs_toward_length_over_jam_speed() {
    let net = support::builtin("small");
    for law in [SpeedLaw::Continuous, SpeedLaw::Paper] {
        let cfg = ModelConfig {
            speed_law: law,
            ..support::no_inflow()
        };
        let mut sim = Simulation::new(net.clone(), &cfg, 0, 3);
        // A jam on one arc: 400 cars on ~200 m of street.
        let arc = 5;
        let len = net.length_m(arc);
        for i in 0..400 {
            sim.add_vehicle(arc as u32, len * i as f32 / 400.0, 0);
        }
        let snap = Predictor::new(4, 30.0).predict(&sim);
        check_values(&snap, &net);
        let cat = net.categories().get(net.category_of(arc));
        let jam_time = len / cat.jam_mps;
        let t0 = snap.view().profile(arc)[0];
        assert!(
            t0 > 0.9 * jam_time && t0 <= jam_time * 1.001,
            "{law:?}: {t0} vs jam {jam_time}"
        );
        assert!(t0 > 3.0 * net.free_flow_time_s(arc));
    }
    // Spread demand: the mean predicted time over free flow rises with the number of vehicles.
    let ratio = |n: usize| {
        let sim = Simulation::new(net.clone(), &support::no_inflow(), n, 8);
        let snap = Predictor::new(2, 30.0).predict(&sim);
        check_values(&snap, &net);
        (0..net.n_arcs())
            .map(|a| (snap.view().profile(a)[0] / net.free_flow_time_s(a)) as f64)
            .sum::<f64>()
            / net.n_arcs() as f64
    };
    let (light, heavy) = (ratio(50), ratio(20_000));
    assert!(light < 1.2, "light {light}");
    assert!(heavy > 3.0 * light, "light {light} heavy {heavy}");
}

#[test]
fn values_stay_bounded_with_inflow_over_a_long_horizon() {
    let net = support::builtin("city");
    let sim = Simulation::new(net.clone(), &ModelConfig::default(), 8000, 21);
    let snap = Predictor::new(60, 60.0).predict(&sim);
    check_values(&snap, &net);
}

#[test]
fn same_seed_same_state_different_seed_different_state() {
    let net = support::builtin("city");
    let run = |seed| {
        let mut s = Simulation::new(net.clone(), &ModelConfig::default(), 3000, seed);
        s.advance(500.0);
        s
    };
    let (a, b, c) = (run(9), run(9), run(10));
    assert_eq!(a.vehicle_ids(), b.vehicle_ids());
    assert_eq!(a.vehicle_arcs(), b.vehicle_arcs());
    let bits = |s: &Simulation| {
        s.vehicle_positions_m()
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.counters(), b.counters());
    assert_ne!(a.vehicle_arcs(), c.vehicle_arcs());
}
