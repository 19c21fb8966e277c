//! Probe runs: does prediction pay off when the future is not known exactly?
//!
//! `tdroute-router eval` judges every route under the same prediction that chose it. Here the
//! routes it chose (static, paper, fifo; read from its per-pair CSV) are driven through `K`
//! *other* futures: the traffic model restarted from the very state the prediction started from
//! (same network, config, vehicles, seed and warm-up, so the same live state), rolled forward
//! with independent random streams.
//!
//! **Probe model.** Each run is recorded exactly like a prediction (see [`Predictor`]): the travel
//! time of arc `a` in slot `k` is `length / mean speed of the simulated vehicle-steps on a during
//! k` (free-flow time when no vehicle drove there, never below it). A probe vehicle entering `a`
//! at time `t` drives at that speed while in slot `k` and changes speed at slot boundaries: the
//! fifo speed integration of docs/ROUTING.md ([`tdroute_common::traverse::traverse_fifo`]). The
//! probe does not load the road itself (one vehicle among thousands), so one run serves every
//! route and every pair.
//!
//! The run with the prediction's own stream (`prediction_stream_seed`) reproduces the snapshot
//! byte for byte; [`check_prediction`] uses it to prove the starting state is the same.

use tdroute_common::pair_csv::PairRecord;
use tdroute_common::stats::{mean, mean_ci95};
use tdroute_common::traverse::traverse_fifo;
use tdroute_common::Snapshot;

use crate::{Predictor, Simulation};

/// A 64-bit mix (SplitMix64 finaliser) for the runs' stream seeds.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Stream seed of probe run `run` (0-based) for a probe seed.
pub fn run_stream_seed(probe_seed: u64, run: usize) -> u64 {
    mix(probe_seed ^ mix(0x5052_4f42_4500_0000 ^ run as u64))
}

/// The three routes of one pair, driven through one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driven {
    /// Realized travel time (s) of the static route.
    pub static_s: f64,
    /// Realized travel time (s) of the paper route.
    pub paper_s: f64,
    /// Realized travel time (s) of the fifo route.
    pub fifo_s: f64,
}

/// Drives the routes of `records` through one realized run.
pub fn drive_all(run: &Snapshot, records: &[PairRecord]) -> Vec<Driven> {
    let v = run.view();
    records
        .iter()
        .map(|r| Driven {
            static_s: traverse_fifo(&v, &r.static_arcs, r.depart) - r.depart,
            paper_s: traverse_fifo(&v, &r.paper_arcs, r.depart) - r.depart,
            fifo_s: traverse_fifo(&v, &r.fifo_arcs, r.depart) - r.depart,
        })
        .collect()
}

/// What one probe run gave over all pairs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunSummary {
    /// Index of the run (0-based; `usize::MAX` for the prediction itself).
    pub run: usize,
    /// The random stream the run drew from ([`run_stream_seed`]).
    pub stream_seed: u64,
    /// Mean over pairs of `static - fifo` (s): the realized lambda of the fifo route.
    pub lambda_fifo: f64,
    /// Mean over pairs of `static - paper` (s).
    pub lambda_paper: f64,
    /// Share of pairs where the fifo route was faster than the static route in this run.
    pub share_fifo_faster: f64,
    /// Share of pairs where the fifo route was slower than the static route in this run.
    pub share_fifo_slower: f64,
    /// Mean realized travel time (s) of the static routes, the scale the lambdas compare to.
    pub mean_static_s: f64,
}

/// Sums up the driven routes `d` of run `run` (stream `stream_seed`): the per-run row of the
/// probe report, from which the confidence intervals over runs are taken.
pub fn summarize(run: usize, stream_seed: u64, d: &[Driven]) -> RunSummary {
    let n = d.len().max(1) as f64;
    let eps = |x: f64| 1e-9 * x.abs().max(1.0);
    RunSummary {
        run,
        stream_seed,
        lambda_fifo: mean(&d.iter().map(|x| x.static_s - x.fifo_s).collect::<Vec<_>>()),
        lambda_paper: mean(&d.iter().map(|x| x.static_s - x.paper_s).collect::<Vec<_>>()),
        share_fifo_faster: d
            .iter()
            .filter(|x| x.fifo_s < x.static_s - eps(x.static_s))
            .count() as f64
            / n,
        share_fifo_slower: d
            .iter()
            .filter(|x| x.fifo_s > x.static_s + eps(x.static_s))
            .count() as f64
            / n,
        mean_static_s: mean(&d.iter().map(|x| x.static_s).collect::<Vec<_>>()),
    }
}

/// Mean and 95 % confidence half-width over runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Mean over the runs.
    pub mean: f64,
    /// Half-width of the 95 % confidence interval of the mean.
    pub ci95: f64,
}

impl Estimate {
    /// The estimate from one value per run, so a realized lambda is reported with its spread.
    pub fn of(xs: &[f64]) -> Self {
        let (mean, ci95) = mean_ci95(xs);
        Estimate { mean, ci95 }
    }
}

/// The live state a `predict` run with these settings starts its prediction from: a fresh
/// simulation, then `round(warmup / dt)` steps (what `tdroute-predictor predict` does, see
/// `SimArgs::warmup_steps`).
pub fn start_state(
    net: std::sync::Arc<tdroute_common::RoadNetwork>,
    cfg: &crate::ModelConfig,
    vehicles: usize,
    seed: u64,
    warmup_s: f64,
) -> Simulation {
    let mut sim = Simulation::new(net, cfg, vehicles, seed);
    let steps = (warmup_s / cfg.dt_s).round() as u64;
    for _ in 0..steps {
        sim.step();
    }
    sim
}

/// Rolls `live` forward with the random stream `stream_seed` and records the run like a
/// prediction.
pub fn realize(predictor: &mut Predictor, live: &Simulation, stream_seed: u64) -> Snapshot {
    predictor.rollout(live, stream_seed)
}

/// Whether the prediction re-made from `live` is the given snapshot (same payload checksum and
/// fingerprint): then `live` is the state the snapshot was predicted from.
pub fn check_prediction(predictor: &mut Predictor, live: &Simulation, snap: &Snapshot) -> bool {
    let again = predictor.predict(live);
    again.header.checksum == snap.header.checksum
        && again.header.fingerprint == snap.header.fingerprint
        && again.tt == snap.tt
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use tdroute_common::CategoryTable;

    fn live() -> (Simulation, crate::ModelConfig) {
        let cfg = crate::ModelConfig::default();
        let net = tdroute_common::load::builtin::load("small", &CategoryTable::default()).unwrap();
        (start_state(Arc::new(net), &cfg, 300, 7, 60.0), cfg)
    }

    #[test]
    fn prediction_stream_reproduces_the_snapshot_and_other_streams_differ() {
        let (sim, _) = live();
        let mut p = Predictor::new(10, 30.0);
        let snap = p.predict(&sim);
        assert!(check_prediction(&mut p, &sim, &snap));
        let own = realize(&mut p, &sim, Predictor::prediction_stream_seed(&sim));
        assert_eq!(
            own.tt, snap.tt,
            "the prediction's own stream is the prediction"
        );
        let a = realize(&mut p, &sim, run_stream_seed(1, 0));
        let b = realize(&mut p, &sim, run_stream_seed(1, 1));
        let a2 = realize(&mut p, &sim, run_stream_seed(1, 0));
        assert_eq!(a.tt, a2.tt, "a run is deterministic for its stream");
        assert_ne!(a.tt, b.tt, "independent runs differ");
        assert_ne!(a.tt, snap.tt);
        // Another start state (other warm-up) is refused by the check.
        let (mut other, _) = live();
        other.step();
        assert!(!check_prediction(&mut p, &other, &snap));
    }

    #[test]
    fn driving_matches_the_route_times_on_the_prediction() {
        let (sim, _) = live();
        let mut p = Predictor::new(10, 30.0);
        let snap = p.predict(&sim);
        let net = sim.net().clone();
        // A two-arc route out of node 0 and its time under fifo evaluation of the prediction.
        let a0 = net.out_arcs(0).start;
        let v1 = net.head(a0);
        let a1 = net.out_arcs(v1).start;
        let depart = snap.header.t0_s;
        let t = traverse_fifo(&snap.view(), &[a0 as u32, a1 as u32], depart) - depart;
        let rec = PairRecord {
            depart,
            static_arcs: vec![a0 as u32, a1 as u32],
            paper_arcs: vec![a0 as u32],
            fifo_arcs: vec![a0 as u32, a1 as u32],
            ..PairRecord::default()
        };
        let d = drive_all(&snap, &[rec]);
        assert_eq!(d[0].static_s, t);
        assert_eq!(d[0].fifo_s, t);
        assert!(d[0].paper_s < t);
        let s = summarize(0, 1, &d);
        assert_eq!(s.lambda_fifo, 0.0);
        assert!(s.lambda_paper > 0.0);
        assert_eq!(s.share_fifo_faster, 0.0);
    }

    #[test]
    fn estimate_has_a_confidence_interval() {
        let e = Estimate::of(&[1.0, 2.0, 3.0]);
        assert_eq!(e.mean, 2.0);
        assert!((e.ci95 - 4.303 / 3f64.sqrt()).abs() < 1e-9);
    }
}
