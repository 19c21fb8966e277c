//! The view's IPC thread: it joins the running pipeline as one more client. It subscribes to
//! the snapshots (one more latest-wins subscriber: the predictor never waits for it) and to
//! `replan` (every client's updates, safe overflow: the router never waits for it either), asks
//! the router's status at a fixed period, and answers the page's route requests through
//! `tdroute-client`, one at a time, from a bounded queue. iceoryx2 ports are single-threaded,
//! so all of that happens on this one thread; the HTTP threads reach it through [`Inbox`].

use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use tdroute_client::{Query, RouterClient};
use tdroute_common::clock::now_ns;
use tdroute_common::ipc::{
    IpcError, ReplanQos, ReplanSubscriber, ServiceNames, SnapshotQos, SnapshotSubscriber, Waiter,
    Wake, WakeReceiver, WakeSender,
};
use tdroute_common::snapshot::Expected;
use tdroute_common::wire::response::status;
use tdroute_common::{NodeId, Snapshot};

use super::state::{Held, Shared, Tracked};

/// Route requests waiting for the IPC thread at most; one more is refused (HTTP 503) at once.
pub const QUEUE: usize = 8;

/// Replan updates handed to the state at once at most (a batch keeps only its last
/// [`super::state::MAX_ROUTES`] routes anyway, but holds every update's path meanwhile).
const REPLAN_BATCH: usize = 256;

/// A route the page asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteAsk {
    /// Origin node (checked against the network by the caller).
    pub from: NodeId,
    /// Target node.
    pub to: NodeId,
    /// Departure (s, simulation clock); `None`: the router's now.
    pub depart: Option<f64>,
    /// Ask the router to keep it active (replanned on every snapshot).
    pub track: bool,
}

/// The outcome of a [`RouteAsk`]: the HTTP status and the JSON body (docs/VIEW.md).
pub type RouteReply = (u16, Value);

struct Command {
    ask: RouteAsk,
    reply: SyncSender<RouteReply>,
}

/// The HTTP threads' side of the queue to the IPC thread.
pub struct Inbox {
    tx: SyncSender<Command>,
    wake: Mutex<WakeSender>,
}

/// The IPC thread's side.
pub struct Outbox {
    rx: Receiver<Command>,
    wake: WakeReceiver,
}

/// A connected queue (bounded to [`QUEUE`]).
pub fn queue() -> Result<(Inbox, Outbox), IpcError> {
    let (tx, rx) = std::sync::mpsc::sync_channel(QUEUE);
    let (ws, wr) = tdroute_common::ipc::wake_pair()?;
    Ok((
        Inbox {
            tx,
            wake: Mutex::new(ws),
        },
        Outbox { rx, wake: wr },
    ))
}

impl Inbox {
    /// Queues `ask` and waits up to `timeout` for the answer. A full queue, a stopped IPC
    /// thread or no answer in time is a 503/504 with a message; nothing waits unbounded.
    pub fn ask(&self, ask: RouteAsk, timeout: Duration) -> RouteReply {
        let (reply, answer) = std::sync::mpsc::sync_channel(1);
        match self.tx.try_send(Command { ask, reply }) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) => {
                return (
                    503,
                    json!({"error": format!("{QUEUE} route requests are waiting already; try again")}),
                )
            }
            Err(TrySendError::Disconnected(_)) => {
                return (503, json!({"error": "the view is shutting down"}))
            }
        }
        self.wake.lock().unwrap_or_else(|e| e.into_inner()).wake();
        answer.recv_timeout(timeout).unwrap_or_else(|_| {
            (
                504,
                json!({"error": format!("no answer within {} ms", timeout.as_millis())}),
            )
        })
    }
}

/// Settings of the IPC thread.
#[derive(Debug, Clone)]
pub struct PipelineConfig {
    /// The router's service names (prefix + network).
    pub names: ServiceNames,
    /// How often the router's status is asked.
    pub status_period: Duration,
    /// How long one call to the router may take.
    pub timeout: Duration,
}

/// Runs the IPC thread's loop on the calling thread until SIGINT/SIGTERM (returns `Ok`) or a
/// transport failure it cannot go on after (returns the message). Either way `shared` is
/// marked stopped, so the HTTP side shuts down too.
pub fn run(shared: &Shared, cfg: &PipelineConfig, out: Outbox) -> Result<(), String> {
    let r = run_inner(shared, cfg, out);
    shared.stop();
    r
}

fn run_inner(shared: &Shared, cfg: &PipelineConfig, out: Outbox) -> Result<(), String> {
    let e = |e: IpcError| e.to_string();
    let mut client = RouterClient::with_names(cfg.names.clone()).map_err(|e| e.to_string())?;
    client.set_timeout(cfg.timeout);
    let snapshots =
        SnapshotSubscriber::open(client.node(), &cfg.names, &SnapshotQos::default()).map_err(e)?;
    let replans =
        ReplanSubscriber::open(client.node(), &cfg.names, &ReplanQos::default()).map_err(e)?;
    let waiter =
        Waiter::with_wakeup(&[snapshots.listener(), replans.listener()], &out.wake).map_err(e)?;
    let expected = Expected::of(&shared.net);
    let own = client.client_id();
    let mut next_status = Instant::now();
    let mut warned = false;
    let mut tracking = false;
    loop {
        let left = next_status.saturating_duration_since(Instant::now());
        if waiter.wait(Some(left)).map_err(e)? == Wake::Shutdown {
            return Ok(());
        }
        out.wake.drain();
        let step = (|| -> Result<(), IpcError> {
            if let Some(sample) = snapshots.latest()? {
                let view = sample.view();
                match view.validate_usable(&expected) {
                    Ok(_) => shared.install(Held {
                        snap: Snapshot {
                            header: *sample.header(),
                            tt: view.tt.to_vec(),
                            summary: view.summary.to_vec(),
                        },
                        received_ns: sample.received_ns(),
                    }),
                    Err(err) => {
                        shared.refuse(format!("snapshot {}: {err}", sample.header().sequence))
                    }
                }
            }
            replans.drain_events()?;
            let mut batch = Vec::new();
            let now = now_ns();
            while let Some(u) = replans.receive()? {
                batch.push(Tracked::of_update(&u, own, now));
                if batch.len() >= REPLAN_BATCH {
                    shared.replans(std::mem::take(&mut batch));
                }
            }
            shared.replans(batch);
            Ok(())
        })();
        if let Err(err) = step {
            // A transport hiccup (the predictor or the router restarting): said once, and
            // the loop goes on; the next wake-up tries again.
            if !warned {
                eprintln!("view: {err}");
                warned = true;
            }
        }
        while let Ok(cmd) = out.rx.try_recv() {
            tracking |= cmd.ask.track;
            let reply = answer(&mut client, shared, cmd.ask);
            let _ = cmd.reply.try_send(reply);
        }
        // The client's own subscription (opened by the first track) sees the same updates as
        // `replans`: empty it so it does not hold samples.
        while tracking && matches!(client.next_update(Duration::ZERO), Ok(Some(_))) {}
        if Instant::now() >= next_status {
            let st = if client.has_router() {
                client.status().ok()
            } else {
                None
            };
            shared.set_status(st);
            next_status = Instant::now() + cfg.status_period;
        }
    }
}

/// Asks the router and turns its answer into the reply (docs/VIEW.md, "POST /api/route").
fn answer(client: &mut RouterClient, shared: &Shared, ask: RouteAsk) -> RouteReply {
    let q = Query {
        depart: ask.depart,
        ..Query::new(ask.from, ask.to)
    };
    let res = if ask.track {
        client.track(&q)
    } else {
        client.ask(&q)
    };
    let a = match res {
        Ok(a) => a,
        Err(err) => return (503, json!({"error": err.to_string()})),
    };
    let r = a.response;
    let path = r.path.as_slice().to_vec();
    let code = match r.status {
        status::OK | status::UNREACHABLE | status::PATH_TOO_LONG => 200,
        status::UNKNOWN_NODE | status::BAD_REQUEST => 400,
        status::NO_SNAPSHOT | status::CAPACITY_FULL => 503,
        _ => 502,
    };
    let tracked = ask.track && r.status == status::OK;
    if tracked {
        shared.track(Tracked {
            client_id: client.client_id(),
            route_id: r.request_id,
            own: true,
            snapshot_sequence: r.snapshot_sequence,
            arrival_s: r.arrival_s,
            path: path.clone(),
            finished: false,
            updated_ns: now_ns(),
        });
    }
    (
        code,
        json!({
            "status": status::name(r.status),
            "from": ask.from,
            "to": ask.to,
            "tracked": tracked,
            "route_id": r.request_id,
            "snapshot_sequence": r.snapshot_sequence,
            "departure_s": r.departure_s,
            "arrival_s": r.arrival_s,
            "travel_time_s": r.travel_time_s,
            "path": path,
            "round_trip_us": a.round_trip_ns as f64 / 1e3,
        }),
    )
}
