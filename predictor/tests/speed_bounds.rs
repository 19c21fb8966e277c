//! The speed law inside the simulation: never above a vehicle's max, never below jam speed.

mod support;

use tdroute_predictor::{ModelConfig, Simulation, SpeedLaw, VehicleCategory};

#[test]
fn vehicle_speeds_respect_max_and_jam_speed() {
    let net = support::builtin("city");
    let cats = net.categories().clone();
    let min_jam = cats
        .categories
        .iter()
        .map(|c| c.jam_mps)
        .fold(f32::INFINITY, f32::min);
    for law in [SpeedLaw::Continuous, SpeedLaw::Paper] {
        let cfg = ModelConfig {
            speed_law: law,
            vehicles: vec![
                VehicleCategory {
                    name: "slow".into(),
                    share: 1.0,
                    thickness_m: 1.8,
                    length_m: 7.5,
                    max_speed_kmh: 30.0,
                },
                VehicleCategory {
                    name: "fast".into(),
                    share: 1.0,
                    thickness_m: 1.8,
                    length_m: 7.5,
                    max_speed_kmh: 200.0,
                },
            ],
            ..support::no_inflow()
        };
        // Dense enough that all three regimes occur.
        let mut sim = Simulation::new(net.clone(), &cfg, 15_000, 3);
        let mut seen_capped = false;
        for _ in 0..50 {
            sim.step();
            for (i, &v) in sim.vehicle_speeds_mps().iter().enumerate() {
                let vmax = cfg.vehicles[sim.vehicle_categories()[i] as usize].max_speed_kmh / 3.6;
                assert!(v <= vmax + 1e-4, "{law:?}: speed {v} above max {vmax}");
                assert!(v >= min_jam - 1e-4, "{law:?}: speed {v} below jam");
                seen_capped |= sim.vehicle_categories()[i] == 0 && (v - vmax).abs() < 1e-4;
            }
        }
        assert!(seen_capped, "{law:?}: the 30 km/h cap never bound");
        let states = sim.vehicle_states();
        for s in 0..3u8 {
            assert!(states.contains(&s), "{law:?}: state {s} never occurs");
        }
    }
}
