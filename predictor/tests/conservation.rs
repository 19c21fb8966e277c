//! Flow conservation: vehicles after a step = before + entered - exited, for thousands of steps.

mod support;

use std::sync::Arc;

use tdroute_common::RoadNetwork;
use tdroute_predictor::{InflowConfig, ModelConfig, Simulation};

/// Steps `steps` times, checking conservation and the vehicle invariants after every step.
/// Returns (total entered, total exited).
fn check_conservation(
    net: Arc<RoadNetwork>,
    cfg: &ModelConfig,
    n: usize,
    steps: usize,
) -> (u64, u64) {
    let mut sim = Simulation::new(net.clone(), cfg, n, 7);
    assert_eq!(sim.n_vehicles(), n);
    assert_eq!(sim.counters().initial, n as u64);
    for _ in 0..steps {
        let (before, c0) = (sim.n_vehicles() as u64, sim.counters());
        sim.step();
        let c = sim.counters();
        let entered = c.entered - c0.entered;
        let exited = c.exited - c0.exited;
        assert_eq!(
            sim.n_vehicles() as u64,
            before + entered - exited,
            "step {}",
            c.steps
        );
        // Same from the totals since t = 0.
        assert_eq!(sim.n_vehicles() as u64 + c.exited, c.initial + c.entered);
        if !c.steps.is_multiple_of(50) {
            continue;
        }
        for (&a, &p) in sim.vehicle_arcs().iter().zip(sim.vehicle_positions_m()) {
            assert!((a as usize) < net.n_arcs());
            assert!(
                p >= 0.0 && p <= net.length_m(a as usize),
                "pos {p} on arc {a}"
            );
        }
    }
    // The load the step maintains is the load recomputed from scratch.
    let kept: Vec<f32> = (0..net.n_arcs()).map(|a| sim.occupancy(a)).collect();
    sim.refresh_load();
    for (a, &k) in kept.iter().enumerate() {
        let fresh = sim.occupancy(a);
        assert!(
            (k - fresh).abs() <= 1e-4 * fresh.max(1.0),
            "arc {a}: kept {k}, fresh {fresh}"
        );
    }
    let c = sim.counters();
    (c.entered, c.exited)
}

fn busy_inflow() -> ModelConfig {
    ModelConfig {
        inflow: InflowConfig {
            initial_mean: 2.0,
            sigma: 2.0,
            period_s: 5.0,
            max_count: 6,
        },
        ..ModelConfig::default()
    }
}

#[test]
fn conservation_on_builtin_city_for_5000_steps() {
    let (entered, exited) =
        check_conservation(support::builtin("city"), &busy_inflow(), 3000, 5000);
    // Both flows actually happened, so the check had something to balance.
    assert!(entered > 100, "entered {entered}");
    assert!(exited > 100, "exited {exited}");
}

#[test]
fn conservation_on_builtin_small_with_the_paper_law_every_step_inflow() {
    let mut cfg = busy_inflow();
    cfg.speed_law = tdroute_predictor::SpeedLaw::Paper;
    cfg.inflow.period_s = 1.0;
    cfg.inflow.max_count = 2;
    let (entered, exited) = check_conservation(support::builtin("small"), &cfg, 500, 3000);
    assert!(entered > 0 && exited > 0);
}

#[test]
fn conservation_on_cal_for_3000_steps() {
    let Some(net) = support::cal() else { return };
    let (entered, exited) = check_conservation(net, &busy_inflow(), 20_000, 3000);
    assert!(
        entered > 100 && exited > 10,
        "entered {entered} exited {exited}"
    );
}
