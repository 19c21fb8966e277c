//! The running router: iceoryx2 ports around a [`RouterCore`], one WaitSet, one thread (plus
//! the replanning workers).
//!
//! The loop thread owns every port and never replans, checks or prepares a snapshot: a
//! received one goes to the preparer thread, an accepted one starts a pass on the workers,
//! and the loop goes back to waiting, answering requests meanwhile. It publishes
//! the updates of finished chunks each time it wakes, and all remaining ones when the workers
//! signal the end of the pass through a wake-up socket attached to the same WaitSet (no
//! polling, no timeout while a pass runs; `tdroute_common::ipc::wakeup`).
//!
//! Allocation in the loop: none of tdroute's own (see `core.rs`); iceoryx2 0.10 makes one small
//! `Arc` per loan (each response, each replan update) and per request taken, and the WaitSet one
//! `Vec` per wake-up with events (measured by `common/tests/ipc_alloc.rs`). Those are the only
//! exceptions.

use std::sync::Arc;
use std::time::{Duration, Instant};

use tdroute_common::clock::now_ns;
use tdroute_common::ipc::{
    cleanup_dead_nodes, create_node, IpcError, IpcNode, ReplanPublisher, ReplanQos, RouteServer,
    RpcQos, ServiceNames, SnapshotQos, SnapshotSample, SnapshotSubscriber, StatusServer, Waiter,
    Wake, WakeReceiver,
};

use super::config::ServiceConfig;
use super::core::{RouterCore, UpdateSource};
use super::log::Log;
use tdroute_engine::RoutingNetwork;

/// The ports of a router.
pub struct RouterPorts {
    // Ports before the node (drop order).
    /// The predictor's snapshots.
    pub snapshots: SnapshotSubscriber,
    /// Route requests (and cancels).
    pub route: RouteServer,
    /// Status requests.
    pub status: StatusServer,
    /// Replan updates of tracked routes.
    pub replan: ReplanPublisher,
    /// The node all ports belong to (dropped last).
    pub node: IpcNode,
}

/// How often the router looks for tracked routes whose client is gone (and first removes what
/// dead processes left, so a killed client's port disappears).
pub const CLIENT_SWEEP: Duration = Duration::from_secs(2);

/// A client sweep that took this long or more is logged (with `--verbose`).
pub const SLOW_SWEEP: Duration = Duration::from_millis(1);

impl RouterPorts {
    /// Creates the node and every port, sized for `max_clients` clients at once; refuses if
    /// another router serves `names`.
    pub fn open(names: &ServiceNames, max_clients: usize) -> Result<Self, IpcError> {
        let node = create_node(&tdroute_common::ipc::names::router_node_name(
            std::process::id(),
        ))?;
        let rpc = RpcQos::for_clients(max_clients);
        Ok(RouterPorts {
            route: RouteServer::create_route(&node, names, &rpc)?,
            status: StatusServer::create_status(&node, names, &rpc)?,
            replan: ReplanPublisher::create(&node, names, &ReplanQos::for_clients(max_clients))?,
            snapshots: SnapshotSubscriber::open(&node, names, &SnapshotQos::default())?,
            node,
        })
    }
}

/// Runs until SIGINT/SIGTERM. Returns the error that stopped it, if any.
pub fn run(
    rn: Arc<RoutingNetwork>,
    names: &ServiceNames,
    cfg: ServiceConfig,
    log: &Log,
) -> Result<(), IpcError> {
    run_with(rn, names, cfg, log, &mut |_| true).map(|_| ())
}

/// [`run`] with `setup` called once the core (its workers, slots and buffers) exists, before
/// the ports are opened: where `tdroute-router run` applies the real-time profile.
/// If `setup` returns false the router stops at once and this returns `Ok(false)`.
pub fn run_with(
    rn: Arc<RoutingNetwork>,
    names: &ServiceNames,
    cfg: ServiceConfig,
    log: &Log,
    setup: &mut dyn FnMut(&mut RouterCore<SnapshotSample>) -> bool,
) -> Result<bool, IpcError> {
    let (wake_tx, wake_rx): (_, WakeReceiver) = tdroute_common::ipc::wake_pair()?;
    let mut core: RouterCore<SnapshotSample> = RouterCore::with_waker(rn, cfg, Some(wake_tx));
    // Before the ports: a profile that is refused stops the router before it touches shared
    // memory (and memory locked now also locks the ports' mappings as they are made).
    if !setup(&mut core) {
        return Ok(false);
    }
    let ports = RouterPorts::open(names, cfg.max_clients)?;
    log.event("started", &[("services", names.route().as_str())]);
    // The status server's listener sits on the same request event as the route server's:
    // one attachment wakes for both. The wake-up (bit 2) is the workers' "pass done".
    let waiter = Waiter::with_wakeup(
        &[ports.snapshots.listener(), ports.route.listener()],
        &wake_rx,
    )?;
    let mut status_buf = tdroute_common::wire::RouterStatus::default();
    let mut last_sweep = Instant::now();
    loop {
        let now = now_ns();
        let timeout = core
            .ns_until_stale(now)
            .map_or(cfg.period, |ns| Duration::from_nanos(ns).min(cfg.period));
        if waiter.wait(Some(timeout))? == Wake::Shutdown {
            log.event("shutdown", &[]);
            return Ok(true); // dropping the core waits for a running pass
        }
        wake_rx.drain();
        // First what the workers and the preparer finished: a preparation that ended frees
        // the room for the next sample.
        publish_ready(&mut core, &ports, log)?;
        // At most three samples may be borrowed: the verified fallback, the current one and
        // one more, pending or being prepared. While one is prepared no sample is taken (its
        // end wakes us, and we look then); while one is pending, a newer one is taken only
        // after the pending one is released (superseded: latest wins). Events are drained
        // before looking, so a sample that arrives after the look leaves its event pending
        // and wakes us again.
        let take = if core.preparing() {
            ports.snapshots.drain_events()?;
            false
        } else {
            !core.has_pending() || {
                ports.snapshots.drain_events()?;
                ports.snapshots.has_new()?
            }
        };
        if take {
            if let Some(seq) = core.release_pending() {
                log.event("snapshot_superseded", &[("sequence", &seq.to_string())]);
            }
        }
        if let Some(sample) = take
            .then(|| ports.snapshots.latest())
            .transpose()?
            .flatten()
        {
            core.offer_snapshot(sample);
        }
        publish_ready(&mut core, &ports, log)?;
        ports.route.drain_events()?;
        ports.status.drain_events()?;
        while let Some(req) = ports.route.receive()? {
            let received = req.received_ns();
            let origin = req.origin();
            let sent = ports.route.respond(req, |r, out| {
                core.handle_request_from(r, origin, received, out)
            })?;
            core.record_answered(received, sent);
        }
        while let Some(req) = ports.status.receive()? {
            core.status(req.payload().request_id, now_ns(), &mut status_buf);
            status_buf.connected_clients = ports.route.connected_clients() as u32;
            status_buf.max_clients = ports.route.max_clients() as u32;
            ports.status.respond(req, |_, out| *out = status_buf)?;
        }
        if core.active_routes() > 0 && last_sweep.elapsed() >= CLIENT_SWEEP {
            // Tracked routes of clients that disconnected (or died: cleaned up first) expire.
            last_sweep = Instant::now();
            cleanup_dead_nodes(&ports.node);
            let expired = core.expire_routes(|origin| ports.route.has_client(origin));
            if expired > 0 {
                log.event("routes_expired", &[("routes", &expired.to_string())]);
            }
            // The sweep lists iceoryx2's nodes on the file system: a slow one holds up every
            // request behind it, so it is reported (with --verbose).
            let took = last_sweep.elapsed();
            if log.verbose && took >= SLOW_SWEEP {
                log.event(
                    "client_sweep_slow",
                    &[("us", &took.as_micros().to_string())],
                );
            }
        }
        if core.tick(now_ns()) {
            // The predictor may have died: free what it left so a new one starts cleanly.
            let cleaned = cleanup_dead_nodes(&ports.node);
            log.event(
                "snapshot_stale",
                &[
                    ("sequence", &core.snapshot_sequence().to_string()),
                    ("dead_nodes_cleaned", &cleaned.to_string()),
                ],
            );
        }
    }
}

/// Publishes the updates the workers have finished and logs each pass that ended (a pass may
/// end at once, e.g. with no routes tracked, and start the pending snapshot's).
fn publish_ready(
    core: &mut RouterCore<SnapshotSample>,
    ports: &RouterPorts,
    log: &Log,
) -> Result<(), IpcError> {
    let replan = &ports.replan;
    let mut sent = false;
    let mut publish = |src: &UpdateSource| {
        let Ok(mut loan) = replan.loan() else {
            return false;
        };
        src.fill(loan.update_mut());
        let ok = replan.publish(loan).is_ok();
        sent |= ok;
        ok
    };
    while core.replanning() {
        let Some(end) = core.poll_pass(&mut publish) else {
            break;
        };
        log.snapshot_accepted(&end);
    }
    if let Some((seq, r)) = core.take_rejection() {
        log.event(
            "snapshot_rejected",
            &[("sequence", &seq.to_string()), ("reason", r.name())],
        );
    }
    if let Some(w) = core.take_withdrawal() {
        let now = w
            .now_in_use
            .map_or_else(|| "none".to_string(), |s| s.to_string());
        log.event(
            "snapshot_withdrawn",
            &[
                ("sequence", &w.sequence.to_string()),
                ("reason", w.error.reason().name()),
                ("error", &w.error.to_string()),
                ("in_use", &now),
            ],
        );
    }
    if sent {
        ports.replan.notify()?;
    }
    Ok(())
}
