//! The view's delay factor is an arc's predicted travel time over the free-flow time the
//! predictor's model uses for that arc (docs/VIEW.md, "What the colour means"). Checked on the
//! networks where the two could part: an OpenStreetMap extract (per-way `maxspeed`, derived
//! categories, degree-2 nodes kept) and `cal` (categories by arc length), each loaded as the
//! view command loads it and as the predictor loads it:
//!
//! - every arc's free-flow time in the view equals length / free-flow speed of the model's
//!   tables (what a simulated vehicle drives on an empty road);
//! - on a real prediction, every arc and slot that no vehicle drove (the predictor writes the
//!   free-flow time) is code 0 in the view, and every code follows the value / free flow.
//!
//! Also what makes Andorra look congested at the demo's 10,000 vehicles: a vehicle alone on a
//! short arc already covers a large share of it (the continuous law's occupancy), so short arcs
//! are slow whenever anyone is on them; the test checks that short arcs carry the high factors.

use clap::Parser;
use tdroute_common::NetworkSpec;
use tdroute_predictor::cli::sim_args::SimArgs;
use tdroute_predictor::model_tables::ModelTables;
use tdroute_predictor::{Predictor, Simulation};
use tdroute_router::view::delays::{encode, factor_of, quantize, DELAYS_HEADER};

#[derive(Parser)]
struct Args {
    #[command(flatten)]
    sim: SimArgs,
}

/// Per arc and slot: (length m, view code, value / model free flow).
struct Prediction {
    rows: Vec<(f32, u8, f32)>,
}

/// Loads `spec` as the view does and as the predictor does, checks the free-flow baselines
/// agree, predicts `slots` minutes with `vehicles` and checks the codes against the values.
fn check(spec: &str, vehicles: usize, slots: usize) -> Prediction {
    let parsed: NetworkSpec = spec.parse().unwrap();
    let view_net = tdroute_router::cli::source::load_network(&parsed, None).unwrap();
    let v = vehicles.to_string();
    let s = slots.to_string();
    let a = Args::parse_from(["t", "--network", spec, "--vehicles", &v, "--slots", &s]);
    let (cfg, net) = a.sim.load().unwrap();
    assert_eq!(
        view_net.fingerprint(),
        net.fingerprint(),
        "{spec}: the same network"
    );
    let tables = ModelTables::new(&net, &cfg);
    let mut worst = 0f32;
    for (arc, c) in tables.arcs.iter().enumerate() {
        let model = c.length_m / c.free_flow_mps;
        let view = view_net.free_flow_time_s(arc);
        worst = worst.max(((view - model) / model).abs());
    }
    assert!(
        worst <= 1e-6,
        "{spec}: the view's free-flow time differs from the model's by up to {worst:e} (relative)"
    );

    let mut sim = Simulation::new(net.clone(), &cfg, vehicles, 1);
    for _ in 0..120 {
        sim.step();
    }
    let snap = Predictor::new(slots, 60.0).predict(&sim);
    let view = snap.view();
    let mut rows = Vec::new();
    let mut empty = 0usize;
    for k in 0..slots {
        let bytes = encode(&view_net, &view, 1, k);
        for (arc, &code) in bytes[DELAYS_HEADER..].iter().enumerate() {
            let c = tables.arcs[arc];
            let ff = c.length_m / c.free_flow_mps;
            let value = snap.tt[arc * slots + k];
            if value == ff.max(tdroute_predictor::predictor::MIN_TRAVEL_TIME_S) {
                empty += 1;
                assert_eq!(
                    code, 0,
                    "{spec}: arc {arc} slot {k} at free flow ({value} s)"
                );
            }
            let factor = value / ff;
            assert_eq!(code, quantize(factor), "{spec}: arc {arc} slot {k}");
            rows.push((c.length_m, code, factor));
        }
    }
    assert!(
        empty > rows.len() / 20,
        "{spec}: only {empty} of {} values at free flow: the check above says little",
        rows.len()
    );
    Prediction { rows }
}

/// Share of the values of arcs with length in `range` whose factor is at least 2.
fn share_at_least_2(p: &Prediction, range: std::ops::Range<f32>) -> (f64, usize) {
    let of: Vec<_> = p.rows.iter().filter(|r| range.contains(&r.0)).collect();
    let slow = of
        .iter()
        .filter(|r| factor_of(r.1).unwrap_or(0.0) >= 2.0)
        .count();
    (slow as f64 / of.len().max(1) as f64, of.len())
}

#[test]
fn andorra_colours_divide_by_the_models_free_flow_and_short_arcs_are_the_slow_ones() {
    let Some(pbf) = tdroute_common::data::require("osm/andorra-latest.osm.pbf", "") else {
        return;
    };
    let p = check(&format!("osm:{}", pbf.display()), 10_000, 3);
    let short = share_at_least_2(&p, 0.0..11.0);
    let long = share_at_least_2(&p, 100.0..f32::INFINITY);
    eprintln!(
        "andorra, 10000 vehicles: factor >= 2 on {:.1} % of {} values of arcs < 11 m, \
         {:.1} % of {} values of arcs >= 100 m",
        100.0 * short.0,
        short.1,
        100.0 * long.0,
        long.1
    );
    assert!(
        short.0 > 2.0 * long.0,
        "short arcs {short:?} are not the slow ones (long {long:?})"
    );
}

#[test]
fn cal_colours_divide_by_the_models_free_flow() {
    let Some(cal) = tdroute_common::data::require("tpq-road-networks/cal", ".cnode") else {
        return;
    };
    check(&format!("sstd:{}", cal.display()), 10_000, 2);
}
