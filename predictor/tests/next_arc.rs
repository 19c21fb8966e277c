//! Algorithm 4: next-arc frequencies match the normalised weights; exits only at open nodes;
//! U-turns only at dead ends.

mod support;

use std::collections::HashMap;
use std::sync::Arc;

use tdroute_common::network::NO_ARC;
use tdroute_common::{CategoryTable, CoordSystem, NetworkBuilder, RoadNetwork};
use tdroute_predictor::{ModelConfig, NextArc, Simulation, TurnTransform};

/// Upper 0.1 % points of the chi-square distribution, df = 1..=6.
const CHI2_999: [f64; 6] = [10.83, 13.82, 16.27, 18.47, 20.52, 22.46];

#[test]
fn drawn_frequencies_match_the_normalised_weights() {
    let net = support::builtin("city");
    let mut sim = Simulation::new(net.clone(), &support::no_inflow(), 0, 11);
    // An interior crossing with four neighbours: 8th row, 8th column.
    let node = 8 * 17 + 8;
    let outs: Vec<usize> = net.out_arcs(node).collect();
    assert_eq!(outs.len(), 4);
    let from = net.twin(outs[0]);
    assert_ne!(from, NO_ARC);
    // Load two of the other out-arcs differently, so the weights are unequal: one into the
    // normal state, one jammed.
    let len1 = net.length_m(outs[1]);
    for i in 0..12 {
        sim.add_vehicle(outs[1] as u32, len1 * i as f32 / 12.0, 0);
    }
    let len2 = net.length_m(outs[2]);
    for i in 0..200 {
        sim.add_vehicle(outs[2] as u32, len2 * i as f32 / 200.0, 0);
    }
    sim.refresh_load();
    let probs = sim.choice_probabilities(node, Some(from));
    assert_eq!(probs.len(), 3, "the U-turn is no choice here: {probs:?}");
    assert!(probs
        .iter()
        .all(|(c, _)| *c != NextArc::Arc(outs[0] as u32)));
    let p: HashMap<NextArc, f64> = probs.iter().copied().collect();
    let (p1, p2, p3) = (
        p[&NextArc::Arc(outs[1] as u32)],
        p[&NextArc::Arc(outs[2] as u32)],
        p[&NextArc::Arc(outs[3] as u32)],
    );
    assert!(p3 > p1 && p1 > p2, "weights must differ: {p1} {p2} {p3}");
    let draws = 60_000;
    let mut seen: HashMap<NextArc, u64> = HashMap::new();
    for _ in 0..draws {
        *seen.entry(sim.draw_next(node, Some(from))).or_default() += 1;
    }
    assert!(
        seen.keys().all(|c| p.contains_key(c)),
        "drew a non-choice: {seen:?}"
    );
    let chi2: f64 = probs
        .iter()
        .map(|(c, pr)| {
            let e = pr * draws as f64;
            let o = *seen.get(c).unwrap_or(&0) as f64;
            (o - e).powi(2) / e
        })
        .sum();
    assert!(
        chi2 < CHI2_999[probs.len() - 2],
        "chi2 {chi2}: {seen:?} vs {probs:?}"
    );
}

#[test]
fn exit_frequency_at_an_open_node_matches_its_weight() {
    let net = support::builtin("city");
    let cfg = ModelConfig {
        exit_weight: 0.5,
        turn_transform: TurnTransform::Uniform,
        open_nodes: Some(vec![144]),
        ..support::no_inflow()
    };
    let mut sim = Simulation::new(net.clone(), &cfg, 0, 5);
    let from = net.twin(net.out_arcs(144).next().unwrap());
    let probs = sim.choice_probabilities(144, Some(from));
    // Three arcs of weight 1 and the exit of weight 0.5.
    assert_eq!(probs.len(), 4);
    let p_exit = probs.iter().find(|c| c.0 == NextArc::Exit).unwrap().1;
    assert!((p_exit - 0.5 / 3.5).abs() < 1e-9);
    let draws = 50_000;
    let exits = (0..draws)
        .filter(|_| sim.draw_next(144, Some(from)) == NextArc::Exit)
        .count();
    let (e, o) = (p_exit * draws as f64, exits as f64);
    let chi2 = (o - e).powi(2) / e + (o - e).powi(2) / (draws as f64 - e);
    assert!(chi2 < CHI2_999[0], "exits {exits} of {draws}, expected {e}");
}

/// For every arc end: the exit is a choice exactly at open nodes, the U-turn exactly where no
/// other choice exists.
fn check_choice_sets(net: &Arc<RoadNetwork>, cfg: &ModelConfig) {
    let sim = Simulation::new(net.clone(), cfg, 0, 1);
    let open = &sim.tables().open;
    for a in 0..net.n_arcs() {
        let node = net.head(a);
        let choices = sim.choice_probabilities(node, Some(a as u32));
        let has_exit = choices.iter().any(|c| c.0 == NextArc::Exit);
        assert_eq!(has_exit, open[node as usize], "arc {a} into node {node}");
        let twin = net.twin(a);
        let has_uturn = twin != NO_ARC && choices.iter().any(|c| c.0 == NextArc::Arc(twin));
        let others = net.out_arcs(node).filter(|&b| b as u32 != twin).count();
        assert_eq!(
            has_uturn,
            others == 0 && !open[node as usize],
            "arc {a} into node {node}"
        );
        let sum: f64 = choices.iter().map(|c| c.1).sum();
        assert!(choices.is_empty() || (sum - 1.0).abs() < 1e-9);
    }
}

#[test]
fn exits_only_at_open_nodes_and_u_turns_only_at_dead_ends() {
    for name in ["city", "small"] {
        let net = support::builtin(name);
        check_choice_sets(&net, &ModelConfig::default());
        check_choice_sets(
            &net,
            &ModelConfig {
                open_nodes: Some(vec![0, 7, 20]),
                ..ModelConfig::default()
            },
        );
    }
}

#[test]
fn no_open_nodes_means_no_exits_and_the_open_boundary_means_no_u_turns() {
    let net = support::builtin("city");
    // The city's only dead ends are its open entry nodes: vehicles leave there, never turn.
    let mut sim = Simulation::new(net.clone(), &support::no_inflow(), 2000, 9);
    sim.advance(3000.0);
    let c = sim.counters();
    assert!(c.exited > 0 && c.hops > 1000, "{c:?}");
    assert_eq!(c.u_turns, 0);
    // With no open node at all, nobody leaves, and the closed dead ends force U-turns.
    let closed = ModelConfig {
        open_nodes: Some(vec![]),
        ..support::no_inflow()
    };
    let mut sim = Simulation::new(net.clone(), &closed, 2000, 9);
    sim.advance(3000.0);
    let c = sim.counters();
    assert_eq!(c.exited, 0);
    assert_eq!(sim.n_vehicles(), 2000);
    assert!(c.u_turns > 0, "{c:?}");
}

#[test]
fn a_closed_dead_end_turns_vehicles_back() {
    // 0 - 1 - 2, two-way, 2 is a dead end; only 0 is open.
    let mut b = NetworkBuilder::new("line");
    for i in 0..3 {
        b.add_node(i as f64 * 100.0, 0.0);
    }
    b.add_edge(0, 1, 100.0, 2);
    b.add_edge(1, 2, 100.0, 2);
    let net = Arc::new(b.build(
        CoordSystem::Planar {
            metres_per_unit: 1.0,
        },
        CategoryTable::default(),
    ));
    let cfg = ModelConfig {
        open_nodes: Some(vec![0]),
        ..support::no_inflow()
    };
    let mut sim = Simulation::new(net.clone(), &cfg, 0, 2);
    // A vehicle heading for node 2 must come back and leave at node 0.
    let a12 = net.out_arcs(1).find(|&a| net.head(a) == 2).unwrap() as u32;
    sim.add_vehicle(a12, 0.0, 0);
    for _ in 0..200 {
        sim.step();
    }
    let c = sim.counters();
    assert_eq!(c.u_turns, 1, "{c:?}");
    assert_eq!(c.exited, 1);
    assert_eq!(sim.n_vehicles(), 0);
}
