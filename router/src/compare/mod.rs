//! The paper's comparison (Section IV): conventional Dijkstra against time-dependent routing over
//! many source/destination pairs, as `tdroute-router eval` runs it.
//!
//! For each pair three routes are computed on the same prediction, leaving at the same time:
//! - **static**: conventional Dijkstra on the departure slot's weights. Its *planned* time is the
//!   sum of those weights (what the paper calls `T_i`); its *realized* time is the same path
//!   traversed under fifo evaluation of the prediction.
//! - **paper**: Algorithm 1 as written. Its *own* time is the one the algorithm reports (step
//!   lookups, the paper's `tau_i`); it is also traversed under fifo evaluation.
//! - **fifo**: the exact earliest-arrival route under fifo evaluation.
//!
//! Traversing every route under the same fifo evaluation puts them on equal terms; the paper's own
//! `lambda` compares a planned static time with Algorithm 1's own number. [`summary`] reports both.

pub mod summary;

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tdroute_common::pair_csv::PairRecord;
use tdroute_common::NodeId;

use tdroute_engine::traverse::traverse_fifo;
use tdroute_engine::{
    relative_departure, Mode, PreparedSnapshot, Route, RouteError, Searcher, TdQuery,
};

/// Which pairs to evaluate and when to leave.
#[derive(Debug, Clone)]
pub struct EvalOptions {
    /// Number of random reachable pairs (ignored when `fixed` is not empty).
    pub pairs: usize,
    /// Seed of the random pair draws: the same seed draws the same pairs on the same network.
    pub seed: u64,
    /// Departure time (s); `None` leaves at the snapshot's `t0`.
    pub depart: Option<f64>,
    /// Pairs given explicitly; evaluated in this order instead of random ones.
    pub fixed: Vec<(NodeId, NodeId)>,
}

/// Why an evaluation stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EvalError {
    /// A pair whose route failed for a reason other than being unreachable.
    #[error("pair {from} -> {to}: {err}")]
    Route {
        /// The pair's origin.
        from: NodeId,
        /// The pair's destination.
        to: NodeId,
        /// What the engine answered.
        err: RouteError,
    },
    /// The departure is outside the range the engine answers (`tdroute_engine::MAX_DEPARTURE_OFFSET_S`).
    #[error("--depart: {0}")]
    Departure(RouteError),
    /// The network has fewer than two nodes (the count is given), so no pair exists.
    #[error("the network has {0} nodes: a pair needs at least 2")]
    TooFewNodes(usize),
    /// The records of this many pairs do not fit in memory.
    #[error("--pairs {0}: the records of that many pairs do not fit in memory")]
    TooManyPairs(usize),
    #[error("found only {found} reachable pairs in {tries} random draws ({want} wanted)")]
    /// Random draws found too few reachable pairs within the draw budget.
    TooFewReachable {
        /// Pairs asked for.
        want: usize,
        /// Reachable pairs found.
        found: usize,
        /// Random draws made.
        tries: usize,
    },
}

/// The three routes of one pair, kept between pairs so that nothing is allocated per query.
#[derive(Default)]
pub struct Scratch {
    routes: [Route; 3],
}

/// One source/destination pair and its departure: what [`evaluate_pair`] routes in every mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// Source node.
    pub from: NodeId,
    /// Target node.
    pub to: NodeId,
    /// Departure (s, the snapshot's simulation clock).
    pub depart: f64,
}

fn timed(
    searcher: &mut Searcher,
    prepared: &PreparedSnapshot,
    q: Pair,
    mode: Mode,
    out: &mut Route,
) -> Result<f64, RouteError> {
    let start = Instant::now();
    searcher.route(prepared, &TdQuery::new(q.from, q.to, q.depart, mode), out)?;
    Ok(start.elapsed().as_secs_f64() * 1e6)
}

/// Evaluates one pair in all three modes.
pub fn evaluate_pair(
    searcher: &mut Searcher,
    prepared: &PreparedSnapshot,
    q: Pair,
    scratch: &mut Scratch,
) -> Result<PairRecord, RouteError> {
    let view = prepared.view();
    let Pair { from, to, depart } = q;
    let [st, pa, fi] = &mut scratch.routes;
    let static_us = timed(searcher, prepared, q, Mode::Static, st)?;
    let paper_us = timed(searcher, prepared, q, Mode::Paper, pa)?;
    let fifo_us = timed(searcher, prepared, q, Mode::Fifo, fi)?;
    let paper_fifo = traverse_fifo(&view, &pa.arcs, depart) - depart;
    let static_realized = traverse_fifo(&view, &st.arcs, depart) - depart;
    debug_assert!(
        (static_realized - st.travel_time).abs() <= 1e-6 * static_realized.max(1.0),
        "static realized time {} differs from the router's {}",
        static_realized,
        st.travel_time
    );
    debug_assert!(
        fi.travel_time <= paper_fifo + 1e-6 * paper_fifo.max(1.0)
            && fi.travel_time <= static_realized + 1e-6 * static_realized.max(1.0),
        "fifo route is not the earliest under fifo evaluation"
    );
    Ok(PairRecord {
        pair: 0,
        from,
        to,
        depart,
        static_planned: st.planned_travel_time.unwrap_or(f64::NAN),
        static_realized,
        paper_own: pa.travel_time,
        paper_fifo,
        fifo: fi.travel_time,
        static_us,
        paper_us,
        fifo_us,
        static_arcs: st.arcs.clone(),
        paper_arcs: pa.arcs.clone(),
        fifo_arcs: fi.arcs.clone(),
        static_path: st.path.clone(),
        paper_path: pa.path.clone(),
        fifo_path: fi.path.clone(),
    })
}

/// Evaluates the pairs `opts` names; `tick` is called once per evaluated pair (progress bar).
///
/// Random pairs: `from != to` drawn uniformly from a ChaCha8 stream seeded with `opts.seed`;
/// a pair whose target is unreachable is drawn again (at most `100 x pairs` draws). The same
/// seed, snapshot and network give the same pairs and the same routes.
pub fn run(
    searcher: &mut Searcher,
    prepared: &PreparedSnapshot,
    opts: &EvalOptions,
    mut tick: impl FnMut(),
) -> Result<Vec<PairRecord>, EvalError> {
    let view = prepared.view();
    let depart = opts.depart.unwrap_or(view.header.t0_s);
    if relative_departure(depart, view.header.t0_s).is_none() {
        let t0_s = view.header.t0_s;
        let err = RouteError::DepartureOutOfRange {
            depart_s: depart,
            t0_s,
        };
        return Err(EvalError::Departure(err));
    }
    let n = prepared.routing_network().network().n_nodes();
    let mut scratch = Scratch::default();
    let want = if opts.fixed.is_empty() {
        opts.pairs
    } else {
        opts.fixed.len()
    };
    // The count comes from the user: a clear error, not an abort, when it cannot be held.
    let mut out = Vec::new();
    out.try_reserve_exact(want)
        .map_err(|_| EvalError::TooManyPairs(want))?;
    if !opts.fixed.is_empty() {
        for &(from, to) in &opts.fixed {
            let q = Pair { from, to, depart };
            let mut r = evaluate_pair(searcher, prepared, q, &mut scratch)
                .map_err(|err| EvalError::Route { from, to, err })?;
            r.pair = out.len();
            out.push(r);
            tick();
        }
        return Ok(out);
    }
    if n < 2 {
        return Err(EvalError::TooFewNodes(n));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let max_tries = opts.pairs.saturating_mul(100).max(100);
    let mut tries = 0;
    while out.len() < opts.pairs {
        if tries == max_tries {
            return Err(EvalError::TooFewReachable {
                want: opts.pairs,
                found: out.len(),
                tries,
            });
        }
        tries += 1;
        let from = rng.gen_range(0..n as NodeId);
        let to = rng.gen_range(0..n as NodeId - 1);
        let to = if to >= from { to + 1 } else { to };
        match evaluate_pair(searcher, prepared, Pair { from, to, depart }, &mut scratch) {
            Ok(mut r) => {
                r.pair = out.len();
                out.push(r);
                tick();
            }
            Err(RouteError::Unreachable) => continue,
            Err(err) => return Err(EvalError::Route { from, to, err }),
        }
    }
    Ok(out)
}
