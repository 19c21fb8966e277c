//! The optimised step (two passes, incrementally rebuilt load, periodic sort, swap-removal)
//! against a slow obvious re-implementation, on random ring roads where every vehicle's path is
//! forced (the only non-U-turn choice at each node), so both must agree vehicle by vehicle.

use std::collections::HashMap;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::{CategoryTable, CoordSystem, NetworkBuilder, RoadNetwork};
use tdroute_predictor::model_tables::MIN_LENGTH_M;
use tdroute_predictor::{InflowConfig, ModelConfig, Simulation, SpeedLaw};

fn ring(rng: &mut ChaCha8Rng, m: usize) -> Arc<RoadNetwork> {
    let mut b = NetworkBuilder::new("ring");
    for i in 0..m {
        b.add_node(i as f64, 0.0);
    }
    for i in 0..m {
        let len = rng.gen_range(20.0f32..300.0);
        b.add_edge(i as u32, ((i + 1) % m) as u32, len, rng.gen_range(0..3u8));
    }
    Arc::new(b.build(
        CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
        CategoryTable::default(),
    ))
}

#[derive(Clone, Copy, Debug)]
struct RefVehicle {
    arc: usize,
    pos: f32,
    cat: usize,
}

/// One step the obvious way: occupancy of each vehicle's arc summed over all vehicles.
fn reference_step(net: &RoadNetwork, cfg: &ModelConfig, vs: &mut HashMap<u32, RefVehicle>) {
    let weight = |c: usize| {
        let v = &cfg.vehicles[c];
        match cfg.speed_law {
            SpeedLaw::Paper => v.thickness_m,
            SpeedLaw::Continuous => v.thickness_m * v.length_m,
        }
    };
    let mut ids: Vec<u32> = vs.keys().copied().collect();
    ids.sort_unstable();
    let snapshot: Vec<RefVehicle> = ids.iter().map(|id| vs[id]).collect();
    for id in ids {
        let me = vs[&id];
        let cat = net.categories().get(net.category_of(me.arc));
        let len = net.length_m(me.arc);
        let load: f32 = snapshot
            .iter()
            .filter(|o| o.arc == me.arc)
            .map(|o| weight(o.cat))
            .sum();
        let l = len.max(MIN_LENGTH_M);
        let w = cat.thickness_m();
        let occ = match cfg.speed_law {
            SpeedLaw::Paper => load * (w / l),
            SpeedLaw::Continuous => load * (1.0 / (l * w)),
        };
        let vmax = cfg.vehicles[me.cat].max_speed_kmh / 3.6;
        let v = cfg
            .speed_law
            .speed(occ, cfg.alpha, cfg.beta, cat.free_flow_mps, cat.jam_mps)
            .min(vmax)
            .max(cat.jam_mps);
        let (mut arc, mut pos) = (me.arc, me.pos + v * cfg.dt_s as f32);
        while pos >= net.length_m(arc) {
            pos -= net.length_m(arc);
            let node = net.head(arc);
            let twin = net.twin(arc);
            arc = net.out_arcs(node).find(|&b| b as u32 != twin).unwrap();
        }
        vs.insert(
            id,
            RefVehicle {
                arc,
                pos,
                cat: me.cat,
            },
        );
    }
}

#[test]
fn optimised_step_matches_the_obvious_one_on_random_rings() {
    for case in 0..24u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(case);
        let m = rng.gen_range(3..40);
        let net = ring(&mut rng, m);
        let cfg = ModelConfig {
            speed_law: if case % 2 == 0 {
                SpeedLaw::Continuous
            } else {
                SpeedLaw::Paper
            },
            alpha: rng.gen_range(0.02..0.3),
            beta: rng.gen_range(0.35..0.9),
            open_nodes: Some(vec![]),
            inflow: InflowConfig {
                initial_mean: 0.0,
                sigma: 0.0,
                ..InflowConfig::default()
            },
            ..ModelConfig::default()
        };
        let n = rng.gen_range(0..400);
        let mut sim = Simulation::new(net.clone(), &cfg, n, case);
        let mut reference: HashMap<u32, RefVehicle> = (0..sim.n_vehicles())
            .map(|i| {
                let v = RefVehicle {
                    arc: sim.vehicle_arcs()[i] as usize,
                    pos: sim.vehicle_positions_m()[i],
                    cat: sim.vehicle_categories()[i] as usize,
                };
                (sim.vehicle_ids()[i], v)
            })
            .collect();
        for step in 0..150 {
            sim.step();
            reference_step(&net, &cfg, &mut reference);
            assert_eq!(sim.n_vehicles(), reference.len());
            for i in 0..sim.n_vehicles() {
                let r = reference[&sim.vehicle_ids()[i]];
                let (a, p) = (sim.vehicle_arcs()[i] as usize, sim.vehicle_positions_m()[i]);
                assert!(
                    a == r.arc && (p - r.pos).abs() < 1e-3,
                    "case {case} step {step} vehicle {}: sim ({a}, {p}) reference ({}, {})",
                    sim.vehicle_ids()[i],
                    r.arc,
                    r.pos
                );
            }
        }
        assert_eq!(sim.counters().u_turns, 0);
    }
}
