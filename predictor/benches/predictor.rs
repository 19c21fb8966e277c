//! Predictor throughput (docs/BENCHMARKS.md, "Predictor"): vehicle-steps per second of the step function on `cal` with
//! 10k and 100k vehicles, and the wall time of a 60 x 60 s rollout (3,600 steps) with 20k
//! vehicles. Prints SUMO's figures for the same network as the reference.
//!
//! `cargo bench -p tdroute-predictor --bench predictor` (cal from the data folder; without it the
//! bench prints SKIP and measures the built-in city instead; `TDROUTE_BENCH_NETWORK=SPEC` picks
//! another network). Runs on one thread.

use std::sync::Arc;
use std::time::Instant;

use tdroute_common::{data, CategoryTable, NetworkSpec, RoadNetwork};
use tdroute_predictor::{ModelConfig, Predictor, Simulation, SpeedLaw};

/// SUMO 1.28 on cal, same machine kind (quoted, not measured here): vehicle-steps per second.
const SUMO_MICRO: (f64, f64) = (153e3, 162e3);
const SUMO_MESO: (f64, f64) = (0.9e6, 1.7e6);
const TARGET_STEPS_PER_S: f64 = 50e6;
const TARGET_ROLLOUT_S: f64 = 1.0;

fn network() -> Arc<RoadNetwork> {
    if let Ok(s) = std::env::var("TDROUTE_BENCH_NETWORK") {
        let spec: NetworkSpec = s.parse().expect("TDROUTE_BENCH_NETWORK is a network spec");
        return Arc::new(spec.load(&CategoryTable::default()).expect("network loads"));
    }
    let spec = match data::require("tpq-road-networks/cal", ".cnode") {
        Some(prefix) => NetworkSpec::Sstd(prefix),
        None => NetworkSpec::Builtin("city".into()),
    };
    Arc::new(spec.load(&CategoryTable::default()).expect("network loads"))
}

/// Vehicle-steps per second over `steps` steps (best of `reps` runs), counting the vehicles
/// actually present in every step.
fn step_rate(
    net: &Arc<RoadNetwork>,
    cfg: &ModelConfig,
    n: usize,
    steps: usize,
    reps: usize,
) -> f64 {
    let mut best: f64 = 0.0;
    let mut sim = Simulation::new(net.clone(), cfg, n, 1);
    sim.advance(60.0);
    for _ in 0..reps {
        let mut vehicle_steps = 0u64;
        let t = Instant::now();
        for _ in 0..steps {
            vehicle_steps += sim.n_vehicles() as u64;
            sim.step();
        }
        best = best.max(vehicle_steps as f64 / t.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    // `cargo bench` passes `--bench`; ignore arguments.
    let net = network();
    println!(
        "network {}: {} nodes, {} arcs; one thread",
        net.name(),
        net.n_nodes(),
        net.n_arcs()
    );
    println!(
        "reference SUMO 1.28 on cal: {:.2}-{:.2} M vehicle-steps/s microscopic, {:.1}-{:.1} M mesoscopic",
        SUMO_MICRO.0 / 1e6,
        SUMO_MICRO.1 / 1e6,
        SUMO_MESO.0 / 1e6,
        SUMO_MESO.1 / 1e6
    );
    for law in [SpeedLaw::Continuous, SpeedLaw::Paper] {
        let cfg = ModelConfig {
            speed_law: law,
            ..ModelConfig::default()
        };
        for (n, steps) in [(10_000usize, 2_000usize), (100_000, 300)] {
            let r = step_rate(&net, &cfg, n, steps, 5);
            println!(
                "step  {:<10} {:>7} vehicles: {:>7.1} M vehicle-steps/s  ({:.0}x SUMO meso best, {:.0}x SUMO micro best; target {} M: {})",
                law.name(),
                n,
                r / 1e6,
                r / SUMO_MESO.1,
                r / SUMO_MICRO.1,
                TARGET_STEPS_PER_S / 1e6,
                if r >= TARGET_STEPS_PER_S { "met" } else { "MISSED" }
            );
        }
    }
    let cfg = ModelConfig::default();
    let mut live = Simulation::new(net.clone(), &cfg, 20_000, 1);
    live.advance(60.0);
    let mut p = Predictor::new(60, 60.0);
    let mut times = Vec::new();
    for _ in 0..4 {
        let t = Instant::now();
        let snap = p.predict(&live);
        times.push(t.elapsed().as_secs_f64());
        assert_eq!(snap.tt.len(), net.n_arcs() * 60);
    }
    let first = times[0];
    let best = times[1..].iter().copied().fold(f64::INFINITY, f64::min);
    let end = p.rollout_state().expect("a rollout ran");
    let c0 = live.counters();
    let c1 = end.counters();
    println!(
        "rollout 60 x 60 s (3,600 steps), {} -> {} vehicles (entered {}, exited {}): first {:.3} s, best of 3 repeats {:.3} s (target < {} s: {})",
        live.n_vehicles(),
        end.n_vehicles(),
        c1.entered - c0.entered,
        c1.exited - c0.exited,
        first,
        best,
        TARGET_ROLLOUT_S,
        if best < TARGET_ROLLOUT_S { "met" } else { "MISSED" }
    );
}
