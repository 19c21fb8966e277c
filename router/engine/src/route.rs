//! The answer to one query, and why there may be none.

use std::fmt;

use tdroute_common::{ArcId, NodeId};

use crate::departure::MAX_DEPARTURE_OFFSET_S;
use crate::Mode;

/// A route. The vectors are reused across calls to [`crate::Searcher::route`], so a caller
/// that keeps one `Route` per thread allocates nothing after warm-up.
///
/// Times are on the snapshot's clock (s); the search computes them relative to the snapshot's
/// start and adds it back (docs/ROUTING.md, "Departure range").
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Route {
    /// The mode the route was searched in.
    pub mode: Mode,
    /// Source node.
    pub from: NodeId,
    /// Target node.
    pub to: NodeId,
    /// Departure time (s, simulation clock of the snapshot).
    pub depart: f64,
    /// Arrival time (s). For `static` the realized one: the path traversed under fifo
    /// evaluation.
    pub arrival: f64,
    /// `arrival - depart`, computed on the snapshot's relative clock (so it does not lose the
    /// precision that the absolute times may have lost to a large clock value).
    pub travel_time: f64,
    /// `static` only: the sum of the departure slot's weights along the path.
    pub planned_travel_time: Option<f64>,
    /// Nodes from `from` to `to`, both included.
    pub path: Vec<NodeId>,
    /// Arcs driven, `path.len() - 1` of them (parallel arcs are told apart).
    pub arcs: Vec<ArcId>,
    /// Time each arc is entered; `entry_times[i]` belongs to `arcs[i]`.
    pub entry_times: Vec<f64>,
}

impl Route {
    pub(crate) fn clear(&mut self) {
        self.path.clear();
        self.arcs.clear();
        self.entry_times.clear();
        self.planned_travel_time = None;
    }
}

/// Why a query has no route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RouteError {
    /// The node id is not in the network.
    UnknownNode(NodeId),
    /// No path leads from the source to the target.
    Unreachable,
    /// The departure is not within [`MAX_DEPARTURE_OFFSET_S`] of the snapshot's start (or is
    /// not a number): refused, as its times could not be computed precisely.
    DepartureOutOfRange {
        /// The departure asked for (s).
        depart_s: f64,
        /// The snapshot's start (s).
        t0_s: f64,
    },
}

/// A time in seconds as a person reads it: plain below 1e15, else in exponent form (the plain
/// form of 1e300 has 301 digits).
pub(crate) struct Seconds(pub f64);

impl fmt::Display for Seconds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.abs() < 1e15 {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

impl fmt::Display for RouteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RouteError::UnknownNode(u) => write!(f, "unknown node {u}"),
            RouteError::Unreachable => write!(f, "target unreachable from source"),
            RouteError::DepartureOutOfRange { depart_s, t0_s } => write!(
                f,
                "departure {} s is outside the accepted range [{}, {}] s (at most {} s from \
                 the snapshot's start {} s)",
                Seconds(depart_s),
                Seconds(t0_s - MAX_DEPARTURE_OFFSET_S),
                Seconds(t0_s + MAX_DEPARTURE_OFFSET_S),
                Seconds(MAX_DEPARTURE_OFFSET_S),
                Seconds(t0_s),
            ),
        }
    }
}

impl std::error::Error for RouteError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_out_of_range_departure_names_the_value_and_the_range() {
        let e = RouteError::DepartureOutOfRange {
            depart_s: 1e300,
            t0_s: 3600.0,
        };
        assert_eq!(
            e.to_string(),
            "departure 1e300 s is outside the accepted range [-999996400, 1000003600] s \
             (at most 1000000000 s from the snapshot's start 3600 s)"
        );
    }
}
