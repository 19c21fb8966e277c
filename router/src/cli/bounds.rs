//! The ranges of `tdroute-router`'s numeric flags, one clap `value_parser` each, so that every
//! command refuses the same value with the same words while its arguments are parsed (exit 2,
//! clap's message echoing the value as typed: `invalid value 'NaN' for '--depart <SECONDS>':
//! expected seconds on the simulation clock in [-1.001e12, 1.001e12]`). The table of every
//! range is docs/CLI.md, "Limits"; the parsers are `tdroute_common::bounded`'s.

use std::ops::Bound::{Excluded, Included};

use tdroute_common::bounded::{parse_count, parse_id, parse_in};
use tdroute_common::snapshot::MAX_T0_S;
use tdroute_common::NodeId;
use tdroute_engine::MAX_DEPARTURE_OFFSET_S;

/// `text` as a number in (0, `max`]: the shape of every duration, rate and ratio flag here.
fn positive_up_to(text: &str, max: f64, what: &str) -> Result<f64, String> {
    parse_in(text, (Excluded(0.0), Included(max)), what)
}

/// Largest `--depart` magnitude any snapshot can accept: its start is within [`MAX_T0_S`] of
/// 0 and a departure within [`MAX_DEPARTURE_OFFSET_S`] of its start. The exact range depends
/// on the snapshot and is checked against it once it is loaded (by the engine for `route` and
/// `eval`, by the router for `ask`), with the same message everywhere.
pub const MAX_ABS_DEPART_S: f64 = MAX_T0_S + MAX_DEPARTURE_OFFSET_S;

/// `--depart` of `route`, `ask` and `eval` (and a batch line's `depart` field): finite seconds
/// within [`MAX_ABS_DEPART_S`] of 0.
pub fn depart(text: &str) -> Result<f64, String> {
    parse_in(
        text,
        -MAX_ABS_DEPART_S..=MAX_ABS_DEPART_S,
        "seconds on the simulation clock",
    )
}

/// Largest node id a flag takes (`u32::MAX` itself is no node of any network): whether the
/// network has the node is checked once it is loaded.
pub const MAX_NODE_ID: NodeId = NodeId::MAX - 1;

/// `--from`, `--to` (and `--pair FROM:TO`'s parts): a node id in `0..=`[`MAX_NODE_ID`].
pub fn node(text: &str) -> Result<NodeId, String> {
    parse_id(text, 0..=MAX_NODE_ID, "a node id")
}

/// Longest `--timeout-ms` (one hour): a client that waits longer for an answer has no router.
pub const MAX_TIMEOUT_MS: u64 = 3_600_000;

/// `--timeout-ms`: milliseconds in `0..=`[`MAX_TIMEOUT_MS`].
pub fn timeout_ms(text: &str) -> Result<u64, String> {
    parse_count(text, 0..=MAX_TIMEOUT_MS, "milliseconds")
}

/// `--seed`: any `u64`.
pub fn seed(text: &str) -> Result<u64, String> {
    parse_id(text, 0..=u64::MAX, "a seed")
}

/// `--client-id`, `--route`: any `u64` (the ids of the wire).
pub fn id(text: &str) -> Result<u64, String> {
    parse_id(text, 0..=u64::MAX, "an id")
}

/// Most random `eval` pairs: each keeps three routes in memory (about 1 kB on a large
/// network), and the run takes about a millisecond per pair on cal.
pub const MAX_PAIRS: usize = 1_000_000;

/// `eval --pairs`: `1..=`[`MAX_PAIRS`].
pub fn pairs(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=MAX_PAIRS, "a number of pairs")
}

/// Most histogram bins of `plot savings` (a picture is 960 pixels wide).
pub const MAX_BINS: usize = 10_000;

/// `plot savings --bins`: `1..=`[`MAX_BINS`].
pub fn bins(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=MAX_BINS, "a number of bins")
}

/// `plot map --pair` (a row of the per-pair CSV) and `--slot` (a slot of the snapshot): an
/// index in `0..=u32::MAX - 1`, in digits; whether the file has it is checked once it is read.
pub fn index(text: &str) -> Result<usize, String> {
    parse_id(text, 0..=(u32::MAX - 1) as usize, "an index")
}

/// Most routes a router keeps active (`run --capacity`, `measure --capacity` and `--track`):
/// the slots and their path buffers are allocated at start, a few kB each.
pub const MAX_CAPACITY: usize = 1 << 20;

/// Bytes one active-route slot holds at most, generously, on a network of `n_nodes` nodes:
/// its path, entry times and arcs (fixed lists of `MAX_PATH_NODES` entries of at most 8
/// bytes) and the target distances it keeps (8 bytes per node). `run` checks `--capacity` x
/// this against the memory it can have before it allocates the slots.
pub fn route_slot_bytes(n_nodes: usize) -> usize {
    (3 * tdroute_common::wire::MAX_PATH_NODES * 8).saturating_add(n_nodes.saturating_mul(8))
}

/// `--capacity`: `1..=`[`MAX_CAPACITY`].
pub fn capacity(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=MAX_CAPACITY, "a number of routes")
}

/// `measure --track`: `0..=`[`MAX_CAPACITY`] (and at most `--capacity`, checked after).
pub fn track(text: &str) -> Result<usize, String> {
    parse_count(text, 0..=MAX_CAPACITY, "a number of routes")
}

/// Most replanning threads (the service's own limit, `ServiceConfig::check`).
pub const MAX_THREADS: usize = 64;

/// `--threads`: `1..=`[`MAX_THREADS`].
pub fn threads(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=MAX_THREADS, "a number of threads")
}

/// `run --max-clients`: `1..=`[`tdroute_common::ipc::MAX_CLIENTS_LIMIT`].
pub fn max_clients(text: &str) -> Result<usize, String> {
    parse_count(
        text,
        1..=tdroute_common::ipc::MAX_CLIENTS_LIMIT,
        "a number of clients",
    )
}

/// Most `run --stale-after` periods.
pub const MAX_STALE_AFTER: f64 = 1000.0;

/// `run --stale-after`: periods in (0, [`MAX_STALE_AFTER`]].
pub fn stale_after(text: &str) -> Result<f64, String> {
    positive_up_to(text, MAX_STALE_AFTER, "a number of periods")
}

/// Longest `ask --for` and `measure --duration` (s): 365 days, as the predictor's
/// `--duration`.
pub const MAX_RUN_S: f64 = 31_536_000.0;

/// `ask --for`: seconds in [0, [`MAX_RUN_S`]].
pub fn for_s(text: &str) -> Result<f64, String> {
    parse_in(text, 0.0..=MAX_RUN_S, "a number of seconds")
}

/// `ask --updates`: `1..=u64::MAX`.
pub fn updates(text: &str) -> Result<u64, String> {
    parse_count(text, 1..=u64::MAX, "a number of updates")
}

/// `measure --duration`: seconds in (0, [`MAX_RUN_S`]].
pub fn run_s(text: &str) -> Result<f64, String> {
    positive_up_to(text, MAX_RUN_S, "a number of seconds")
}

/// Longest `measure --startup-timeout` (s): one hour.
pub const MAX_STARTUP_S: f64 = 3600.0;

/// `measure --startup-timeout`: seconds in (0, [`MAX_STARTUP_S`]].
pub fn startup_s(text: &str) -> Result<f64, String> {
    positive_up_to(text, MAX_STARTUP_S, "a number of seconds")
}

/// Fastest `measure --rate` (requests per second).
pub const MAX_RATE_HZ: f64 = 100_000.0;

/// `measure --rate`: requests per second in (0, [`MAX_RATE_HZ`]].
pub fn rate(text: &str) -> Result<f64, String> {
    positive_up_to(text, MAX_RATE_HZ, "requests per second")
}

/// `run --period`, `measure --publish-period` range (s): as the predictor's
/// `--publish-period`.
pub const PERIOD_S: (f64, f64) = (1e-3, 3600.0);

/// `--period`, `--publish-period`: seconds in [`PERIOD_S`].
pub fn period_s(text: &str) -> Result<f64, String> {
    parse_in(text, PERIOD_S.0..=PERIOD_S.1, "a number of seconds")
}

/// Longest `run --deadline-ms` (one minute; a deadline is a fraction of the period).
pub const MAX_DEADLINE_MS: f64 = 60_000.0;

/// `run --deadline-ms`: milliseconds in (0, [`MAX_DEADLINE_MS`]].
pub fn deadline_ms(text: &str) -> Result<f64, String> {
    positive_up_to(text, MAX_DEADLINE_MS, "a positive number of milliseconds")
}

/// `measure --predictor-window`: milliseconds from 0 to below the longest period (and below
/// the period given, checked after).
pub fn window_ms(text: &str) -> Result<f64, String> {
    parse_in(
        text,
        0.0..PERIOD_S.1 * 1e3,
        "milliseconds below the publish period",
    )
}

/// `measure --predictor-nice`: a niceness in `0..=19`.
pub fn nice(text: &str) -> Result<i32, String> {
    parse_count(text, 0..=19, "a niceness")
}

/// Most vehicles `measure --vehicles` passes on: the predictor's own limit
/// (`tdroute_predictor::cli::sim_args::MAX_VEHICLES`; a test keeps the two equal).
pub const MAX_VEHICLES: usize = 100_000_000;

/// `measure --vehicles`: `0..=`[`MAX_VEHICLES`].
pub fn vehicles(text: &str) -> Result<usize, String> {
    parse_count(text, 0..=MAX_VEHICLES, "a number of vehicles")
}

/// `measure --slots`: `1..=u32::MAX` (the snapshot header's `n_slots` is a `u32`).
pub fn slots(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=u32::MAX as usize, "a number of slots")
}

/// Most `measure --handoff-rounds` (each round sends a 40 MB snapshot).
pub const MAX_HANDOFF_ROUNDS: usize = 100_000;

/// `measure --handoff-rounds`: `2..=`[`MAX_HANDOFF_ROUNDS`].
pub fn handoff_rounds(text: &str) -> Result<usize, String> {
    parse_count(text, 2..=MAX_HANDOFF_ROUNDS, "a number of rounds")
}

/// Most nodes `subset --nodes` asks for (a network's node ids are `u32`); at least 2 for a
/// pair, and at most the network's, checked once it is loaded.
pub fn subset_nodes(text: &str) -> Result<usize, String> {
    parse_count(text, 2..=u32::MAX as usize, "a number of nodes")
}

/// Most seeds `subset --best-of` tries: each is a whole region growing, so a larger count is a
/// typo that would run for hours.
pub const MAX_BEST_OF: u64 = 10_000;

/// `subset --best-of`: `1..=`[`MAX_BEST_OF`].
pub fn best_of(text: &str) -> Result<u64, String> {
    parse_count(text, 1..=MAX_BEST_OF, "a number of seeds to try")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depart_takes_what_some_snapshot_accepts_and_nothing_else() {
        assert_eq!(depart("0"), Ok(0.0));
        assert_eq!(depart("-1"), Ok(-1.0));
        assert_eq!(depart("1.001e12"), Ok(MAX_ABS_DEPART_S));
        for bad in [
            "NaN",
            "inf",
            "-inf",
            "1e300",
            "-1e300",
            "1.0011e12",
            "x",
            "",
        ] {
            assert_eq!(
                depart(bad),
                Err("expected seconds on the simulation clock in [-1.001e12, 1.001e12]".into()),
                "{bad}"
            );
        }
    }

    #[test]
    fn node_ids_and_timeouts_stop_at_their_documented_ends() {
        assert_eq!(node("0"), Ok(0));
        assert_eq!(node("4294967294"), Ok(4_294_967_294));
        for bad in ["-1", "4294967295", "4294967296", "NaN", "1.5"] {
            assert_eq!(
                node(bad),
                Err("expected a node id in 0..=4294967294".into()),
                "{bad}"
            );
        }
        assert_eq!(timeout_ms("3600000"), Ok(3_600_000));
        assert!(timeout_ms("3600001").is_err());
        assert!(timeout_ms("18446744073709551615").is_err());
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
        assert!(seed("18446744073709551616").is_err());
    }
}
