//! What `route` prints for one query: the JSON object of a route or of a failed query, the
//! human summary, the exit code (docs/CLI.md, "`tdroute-router route`"). Shared by the single
//! query and the batch.

use serde_json::{json, Value};
use tdroute_common::NodeId;
use tdroute_engine::{Mode, Route, RouteError};

use super::super::{EXIT_BAD_INPUT, EXIT_UNREACHABLE};

/// The exit code of a query that found no route: 1 unreachable, 2 a bad query.
pub(super) fn exit_code(e: RouteError) -> i32 {
    match e {
        RouteError::Unreachable => EXIT_UNREACHABLE,
        RouteError::UnknownNode(_) | RouteError::DepartureOutOfRange { .. } => EXIT_BAD_INPUT,
    }
}

/// What went wrong, for a person; `depart_name` is how the departure was given (the flag, or
/// the batch field); `n_nodes` is the network's node count, for the range of ids.
pub(super) fn describe(
    e: RouteError,
    from: NodeId,
    to: NodeId,
    depart_name: &str,
    n_nodes: usize,
) -> String {
    match e {
        RouteError::Unreachable => format!("no route: node {to} is unreachable from node {from}"),
        RouteError::UnknownNode(u) => format!(
            "unknown node {u}: the network has nodes 0..={}",
            n_nodes.saturating_sub(1)
        ),
        RouteError::DepartureOutOfRange { .. } => format!("{depart_name}: {e}"),
    }
}

/// The JSON object of a found route. Field names are part of the CLI contract (docs/CLI.md).
pub(super) fn route_json(r: &Route, query_us: f64) -> Value {
    let mut v = json!({
        "mode": r.mode.name(),
        "from": r.from,
        "to": r.to,
        "depart": r.depart,
        "arrival": r.arrival,
        "travel_time": r.travel_time,
        "path": r.path,
        "arcs": r.arcs,
        "entry_times": r.entry_times,
        "query_us": (query_us * 10.0).round() / 10.0,
    });
    if let Some(p) = r.planned_travel_time {
        v["planned_travel_time"] = json!(p);
    }
    v
}

pub(super) fn error_json(mode: Mode, query: Option<(NodeId, NodeId, f64)>, error: &str) -> Value {
    let mut v = json!({ "mode": mode.name(), "error": error });
    if let Some((from, to, depart)) = query {
        v["from"] = json!(from);
        v["to"] = json!(to);
        v["depart"] = json!(depart);
    }
    v
}

/// The short human-readable summary of a route (lines without the final newline). Printed with
/// `say!`: a closed stdout (`... | head`) ends the output quietly instead of panicking.
pub(super) fn human(r: &Route) -> String {
    let mut s = format!(
        "{} route {} -> {}: depart {:.3} s, arrive {:.3} s, travel time {:.3} s, {} arcs\n",
        r.mode,
        r.from,
        r.to,
        r.depart,
        r.arrival,
        r.travel_time,
        r.arcs.len()
    );
    if let Some(p) = r.planned_travel_time {
        s += &format!("planned (departure-slot weights): {p:.3} s\n");
    }
    let path: Vec<String> = r.path.iter().map(|u| u.to_string()).collect();
    s += &format!("path: {}", path.join(" "));
    s
}
