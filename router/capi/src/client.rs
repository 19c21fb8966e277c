//! The client calls in safe Rust: what `api.rs` runs once it has turned C's pointers into
//! references. Nothing here allocates on the steady-state path (ask, track, updates, status)
//! except to describe a failure.

use std::time::Duration;

use tdroute_client::{CancelOutcome, ClientError, Query, RouterClient};
use tdroute_common::wire::response::status;
use tdroute_common::wire::{PathList, RouterStatus};
use tdroute_common::Mode;

use crate::error::Failure;
use crate::types::tdr_error::{self, *};
use crate::types::{
    tdr_query, tdr_route, tdr_router_status, tdr_update, TDR_MODE_FIFO, TDR_MODE_PAPER,
    TDR_MODE_STATIC,
};

impl From<ClientError> for Failure {
    fn from(e: ClientError) -> Self {
        let code = match &e {
            ClientError::NoRouter { .. } | ClientError::NoRouterRunning { .. } => TDR_ERR_NO_ROUTER,
            ClientError::SeveralRouters { .. } => TDR_ERR_SEVERAL_ROUTERS,
            ClientError::Interrupted => TDR_ERR_INTERRUPTED,
            ClientError::Ipc(_) => TDR_ERR_IPC,
        };
        Failure::new(code, e.to_string())
    }
}

/// Milliseconds from C as a duration.
pub fn millis(ms: u32) -> Duration {
    Duration::from_millis(u64::from(ms))
}

/// Opens a client of the router on `network` under `prefix`, or of the one router running
/// under `prefix` when `network` is `None` (waiting up to `timeout` for it to appear).
pub fn open(
    prefix: &str,
    network: Option<&str>,
    timeout: Duration,
) -> Result<RouterClient, Failure> {
    tdroute_common::ipc::set_log_level_warn();
    let mut c = match network {
        Some(n) => RouterClient::connect(prefix, n)?,
        None => RouterClient::discover(prefix, timeout)?,
    };
    c.set_timeout(timeout);
    Ok(c)
}

fn query(q: &tdr_query) -> Result<Query, Failure> {
    let mode = match q.mode {
        TDR_MODE_FIFO => Mode::Fifo,
        TDR_MODE_PAPER => Mode::Paper,
        TDR_MODE_STATIC => Mode::Static,
        m => {
            return Err(Failure::new(
                TDR_ERR_INVALID_ARGUMENT,
                format!("query mode {m}: expected TDR_MODE_FIFO (0), TDR_MODE_PAPER (1) or TDR_MODE_STATIC (2)"),
            ))
        }
    };
    let depart = if q.depart_now != 0 {
        None
    } else if q.depart_s.is_finite() {
        Some(q.depart_s)
    } else {
        return Err(Failure::new(
            TDR_ERR_INVALID_ARGUMENT,
            format!(
                "query depart_s {}: expected a finite time in seconds, or depart_now",
                q.depart_s
            ),
        ));
    };
    Ok(Query {
        from: q.from,
        to: q.to,
        depart,
        mode,
    })
}

/// The error a router status stands for (`TDR_OK` for ok).
pub fn from_status(s: u32) -> tdr_error {
    match s {
        status::OK => TDR_OK,
        status::UNKNOWN_NODE => TDR_ERR_UNKNOWN_NODE,
        status::UNREACHABLE => TDR_ERR_UNREACHABLE,
        status::NO_SNAPSHOT => TDR_ERR_NO_SNAPSHOT,
        status::CAPACITY_FULL => TDR_ERR_CAPACITY,
        status::BAD_REQUEST => TDR_ERR_BAD_REQUEST,
        status::INTERNAL_ERROR => TDR_ERR_ROUTER_INTERNAL,
        status::PATH_TOO_LONG => TDR_ERR_PATH_TOO_LONG,
        status::NOT_FOUND => TDR_ERR_NOT_FOUND,
        status::NOT_OWNER => TDR_ERR_NOT_OWNER,
        _ => TDR_ERR_ROUTER_STATUS,
    }
}

/// Asks (or, with `track`, asks and tracks) a route: the router's answer as C sees it, and
/// its path, whatever the router's status (map it with [`from_status`]). An error only when
/// the query was refused here or the router did not answer.
pub fn route(
    c: &mut RouterClient,
    q: &tdr_query,
    track: bool,
) -> Result<(tdr_route, PathList), Failure> {
    let q = query(q)?;
    let a = if track { c.track(&q)? } else { c.ask(&q)? };
    let r = &a.response;
    let out = tdr_route {
        route_id: r.request_id,
        router_status: r.status,
        flags: r.flags,
        snapshot_sequence: r.snapshot_sequence,
        departure_s: r.departure_s,
        arrival_s: r.arrival_s,
        travel_time_s: r.travel_time_s,
        compute_ns: r.compute_ns,
        round_trip_ns: a.round_trip_ns,
        path_len: r.path.as_slice().len(),
    };
    Ok((out, r.path))
}

/// Cancels a tracked route of this client.
pub fn cancel(c: &mut RouterClient, route_id: u64) -> Result<(), Failure> {
    match c.cancel(route_id)? {
        CancelOutcome::Cancelled => Ok(()),
        CancelOutcome::NotFound => Err(TDR_ERR_NOT_FOUND.into()),
        CancelOutcome::NotOwner => Err(TDR_ERR_NOT_OWNER.into()),
        CancelOutcome::Other(s) => Err(Failure::new(
            from_status(s),
            format!(
                "cancel answered with router status {s} ({})",
                status::name(s)
            ),
        )),
    }
}

/// The next replan update of this client's routes within `timeout` (zero: poll), with its
/// remaining path; `TIMEOUT` when none came.
pub fn next_update(
    c: &mut RouterClient,
    timeout: Duration,
) -> Result<(tdr_update, PathList), Failure> {
    let Some(u) = c.next_update(timeout)? else {
        return Err(TDR_ERR_TIMEOUT.into());
    };
    let up = &u.update;
    let out = tdr_update {
        route_id: up.route_id,
        router_status: up.status,
        flags: up.flags,
        snapshot_sequence: up.snapshot_sequence,
        old_arrival_s: up.old_arrival_s,
        new_arrival_s: up.new_arrival_s,
        published_ns: up.published_ns,
        received_ns: u.received_ns,
        path_len: up.path.as_slice().len(),
    };
    Ok((out, up.path))
}

/// The router's status, as C sees it.
pub fn status(c: &mut RouterClient) -> Result<tdr_router_status, Failure> {
    let s: RouterStatus = c.status()?;
    Ok(tdr_router_status {
        has_snapshot: s.has_snapshot,
        stale: s.stale,
        snapshot_sequence: s.snapshot_sequence,
        snapshot_age_ns: s.snapshot_age_ns,
        snapshots_accepted: s.snapshots_accepted,
        snapshots_rejected: s.snapshots_rejected.iter().sum(),
        active_routes: s.active_routes,
        active_capacity: s.active_capacity,
        requests_answered: s.requests_answered,
        requests_failed: s.requests_failed,
        updates_published: s.updates_published,
        deadline_ns: s.deadline_ns,
        deadline_misses: s.deadline_misses,
        connected_clients: s.connected_clients,
        max_clients: s.max_clients,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(mode: u32, depart_s: f64, now: u32) -> tdr_query {
        tdr_query {
            from: 1,
            to: 2,
            depart_s,
            depart_now: now,
            mode,
        }
    }

    #[test]
    fn queries_are_checked_before_anything_is_sent() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = query(&q(0, bad, 0)).unwrap_err();
            assert_eq!(e.code, TDR_ERR_INVALID_ARGUMENT, "{bad}");
            assert!(e.text().contains("depart_s"), "{}", e.text());
        }
        // depart_now wins over a non-finite depart_s (it is ignored).
        assert_eq!(query(&q(0, f64::NAN, 1)).unwrap().depart, None);
        assert_eq!(query(&q(2, 12.5, 0)).unwrap().depart, Some(12.5));
        assert_eq!(query(&q(1, 0.0, 0)).unwrap().mode, Mode::Paper);
        for m in [3, u32::MAX] {
            assert_eq!(
                query(&q(m, 0.0, 0)).unwrap_err().code,
                TDR_ERR_INVALID_ARGUMENT
            );
        }
    }

    #[test]
    fn every_router_status_maps_to_its_own_code() {
        let mut seen = std::collections::HashSet::new();
        for s in 0..=9 {
            let c = from_status(s);
            assert_ne!(c, TDR_ERR_ROUTER_STATUS, "status {s} ({})", status::name(s));
            assert!(seen.insert(c as i32), "status {s}");
        }
        assert_eq!(from_status(10), TDR_ERR_ROUTER_STATUS);
        assert_eq!(from_status(u32::MAX), TDR_ERR_ROUTER_STATUS);
    }
}
