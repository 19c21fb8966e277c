//! The answer to one query, and why there may be none.

use std::fmt;

use tdroute_common::{ArcId, NodeId};

use crate::Mode;

/// A route. The vectors are reused across calls to [`crate::Router::route`], so a caller that
/// keeps one `Route` per thread allocates nothing after warm-up.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Route {
    pub mode: Mode,
    pub from: NodeId,
    pub to: NodeId,
    /// Departure time (s, simulation clock of the snapshot).
    pub depart: f64,
    /// Arrival time (s). For `static` the realized one: the path driven under fifo evaluation.
    pub arrival: f64,
    /// `arrival - depart`.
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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RouteError {
    /// The node id is not in the network.
    UnknownNode(NodeId),
    /// No path leads from the source to the target.
    Unreachable,
}

impl fmt::Display for RouteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RouteError::UnknownNode(u) => write!(f, "unknown node {u}"),
            RouteError::Unreachable => write!(f, "target unreachable from source"),
        }
    }
}

impl std::error::Error for RouteError {}
