//! What the view knows, shared between its IPC thread (the only writer of pipeline data) and
//! the HTTP threads (readers): the latest snapshots (copied out of shared memory), the
//! router's status, the tracked routes seen on `replan`, and the timing of each snapshot from
//! the router's receipt to the page showing it.
//!
//! Every change bumps a version and wakes the push channel's threads ([`Shared::wait_change`]),
//! which always send the newest state: a slow browser misses intermediate states, it never
//! holds up a writer. Writers keep the lock for a copy or an insert, never for I/O.

use std::collections::VecDeque;
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::time::Duration;

use serde_json::{json, Value};
use tdroute_common::clock::now_ns;
use tdroute_common::wire::response::flags;
use tdroute_common::wire::{ReplanUpdate, RouterStatus};
use tdroute_common::{RoadNetwork, Snapshot};

use super::delays;

/// Tracked routes shown at most (the most recently updated); older ones are forgotten.
pub const MAX_ROUTES: usize = 64;
/// Path nodes of one route sent to the page at most (a longer one is cut; wire paths are at
/// most 2048 nodes anyway).
const MAX_PATH_SENT: usize = 4096;
/// A finished route stays on the map this long (ns).
const FINISHED_KEPT_NS: u64 = 10_000_000_000;
/// A route without an update for this long (ns) is dropped: its client has gone (the router
/// expires such routes without telling anyone) or the pipeline restarted. A live route is
/// replanned, with a new arrival, on nearly every snapshot.
const SILENT_KEPT_NS: u64 = 30_000_000_000;
/// Delay-byte slots kept ready (per snapshot and slot).
const DELAY_CACHE: usize = 8;
/// Snapshots whose timing is kept for `/api/latency`.
const TIMING_KEPT: usize = 512;

/// A snapshot the view received, copied out of shared memory after its summary half passed
/// validation against the network (so every value reads under the read rule), and the moment
/// (CLOCK_MONOTONIC ns) it was taken off the subscriber.
#[derive(Debug)]
pub struct Held {
    /// Header, values and summaries, as the predictor published them.
    pub snap: Snapshot,
    /// When the view received it.
    pub received_ns: u64,
}

impl Held {
    /// Its sequence number.
    pub fn sequence(&self) -> u64 {
        self.snap.header.sequence
    }
}

/// One tracked route as the view last saw it (from a `replan` update or, for a route the
/// view itself tracks, from the router's answer).
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    /// The tracking client (any client of the router, not only the view).
    pub client_id: u64,
    /// Its id for that client (the track request's id).
    pub route_id: u64,
    /// Whether the view tracks it (a "track" click).
    pub own: bool,
    /// The snapshot of the latest plan.
    pub snapshot_sequence: u64,
    /// Predicted arrival (s, simulation clock).
    pub arrival_s: f64,
    /// The remaining path (node ids).
    pub path: Vec<u32>,
    /// The route reached its target (it is shown a while longer, then dropped).
    pub finished: bool,
    /// When the view last heard of it (CLOCK_MONOTONIC ns).
    pub updated_ns: u64,
}

impl Tracked {
    /// The route as replan update `u` describes it, heard of at `now_ns`; `own` if the
    /// update is for `own_client` (the view's own client id).
    pub fn of_update(u: &ReplanUpdate, own_client: u64, now_ns: u64) -> Self {
        Tracked {
            client_id: u.client_id,
            route_id: u.route_id,
            own: u.client_id == own_client,
            snapshot_sequence: u.snapshot_sequence,
            arrival_s: u.new_arrival_s,
            path: u.path.as_slice().to_vec(),
            finished: u.flags & flags::FINISHED != 0,
            updated_ns: now_ns,
        }
    }
}

/// The stages one snapshot went through on its way to the page, CLOCK_MONOTONIC ns (one
/// clock for every process of the host).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// The snapshot's sequence number.
    pub sequence: u64,
    /// The predictor finished writing it (its header's stamp).
    pub produced_ns: u64,
    /// The router received it (from its status: `router_timestamp_ns - snapshot_age_ns`, read
    /// while it was the router's current snapshot); 0 if never seen there.
    pub router_received_ns: u64,
    /// The view received it.
    pub view_received_ns: u64,
    /// A page reported it drawn (`POST /api/shown`); 0 if none did.
    pub shown_ns: u64,
    /// What that page measured itself (the first report's): its network layer's draw time.
    pub page: Option<PageTiming>,
}

/// A page's own timing of one snapshot (`POST /api/shown`), ms of its `performance.now()`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PageTiming {
    /// Drawing the network layer (rasterising the visible arcs).
    pub draw_ms: f64,
    /// From the push frame that announced the snapshot to its pixels (fetching the delay bytes
    /// included); `None` if the page learned of it otherwise (e.g. it loaded meanwhile).
    pub page_ms: Option<f64>,
}

/// Everything behind the lock.
#[derive(Debug, Default)]
pub struct State {
    /// Bumped on every change.
    pub version: u64,
    /// The newest snapshot.
    pub current: Option<Arc<Held>>,
    /// The one before (still served by `/api/snapshot?seq=`, for a route answered on it).
    pub previous: Option<Arc<Held>>,
    /// Snapshots received and accepted.
    pub snapshots_received: u64,
    /// Snapshots refused by validation (wrong network, bad summaries, ...).
    pub snapshots_refused: u64,
    /// Why the last one was refused.
    pub last_refusal: Option<String>,
    /// The router's latest status, if it answered the last poll.
    pub status: Option<RouterStatus>,
    /// Tracked routes, most recently updated last.
    pub routes: VecDeque<Tracked>,
    delay_cache: VecDeque<(u64, u32, Arc<Vec<u8>>)>,
    timing: VecDeque<Timing>,
    /// The IPC thread has stopped (signal or error): the server shuts down.
    pub stopped: bool,
}

/// Why a snapshot-dependent request cannot be answered.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Unavailable {
    /// No snapshot has arrived yet.
    NoSnapshot,
    /// The snapshot asked for is no longer (or not yet) held: the sequences held.
    NotHeld(u64, Vec<u64>),
    /// Slot past the snapshot's slots.
    BadSlot(usize, usize),
}

impl std::fmt::Display for Unavailable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unavailable::NoSnapshot => write!(f, "no snapshot has arrived yet"),
            Unavailable::NotHeld(s, held) => {
                write!(f, "snapshot {s} is not held (held: {held:?})")
            }
            Unavailable::BadSlot(k, n) => {
                write!(
                    f,
                    "slot {k} is past the snapshot's {n} slots (0..={})",
                    n.saturating_sub(1)
                )
            }
        }
    }
}

/// The state, its change signal, and what never changes (network, geometry bytes).
pub struct Shared {
    state: Mutex<State>,
    changed: Condvar,
    /// The network the view draws (the router's).
    pub net: Arc<RoadNetwork>,
    /// [`super::geometry::encode`] of it, made once.
    pub geometry: Vec<u8>,
}

impl Shared {
    /// The shared state of a view of `net`.
    pub fn new(net: Arc<RoadNetwork>) -> Self {
        let geometry = super::geometry::encode(&net);
        Shared {
            state: Mutex::new(State::default()),
            changed: Condvar::new(),
            net,
            geometry,
        }
    }

    /// The lock; a thread that panicked while holding it left the state consistent (every
    /// change is one assignment or insert), so poisoning is ignored rather than spread.
    pub fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Applies `f`, bumps the version and wakes every waiter.
    pub fn update<T>(&self, f: impl FnOnce(&mut State) -> T) -> T {
        let mut s = self.lock();
        let r = f(&mut s);
        s.version += 1;
        drop(s);
        self.changed.notify_all();
        r
    }

    /// Waits until the version differs from `seen` (or `timeout` passes, or the view stops);
    /// returns the version then.
    pub fn wait_change(&self, seen: u64, timeout: Duration) -> u64 {
        let s = self.lock();
        let (s, _) = self
            .changed
            .wait_timeout_while(s, timeout, |s| s.version == seen && !s.stopped)
            .unwrap_or_else(|e| e.into_inner());
        s.version
    }

    /// A new snapshot: it becomes current, the current one previous, and its timing is
    /// recorded.
    pub fn install(&self, held: Held) {
        let t = Timing {
            sequence: held.sequence(),
            produced_ns: held.snap.header.producer_timestamp_ns,
            view_received_ns: held.received_ns,
            ..Timing::default()
        };
        self.update(|s| {
            s.previous = s.current.replace(Arc::new(held));
            s.snapshots_received += 1;
            s.delay_cache.clear();
            push_bounded(&mut s.timing, t, TIMING_KEPT);
        });
    }

    /// A snapshot refused by validation.
    pub fn refuse(&self, why: String) {
        self.update(|s| {
            s.snapshots_refused += 1;
            s.last_refusal = Some(why);
        });
    }

    /// The router's status (or `None`: it did not answer); records when the router received
    /// its current snapshot.
    pub fn set_status(&self, st: Option<RouterStatus>) {
        self.update(|s| {
            if let Some(r) = &st {
                if r.has_snapshot != 0 && r.snapshot_age_ns != u64::MAX {
                    let at = r.router_timestamp_ns.saturating_sub(r.snapshot_age_ns);
                    if let Some(t) = s
                        .timing
                        .iter_mut()
                        .find(|t| t.sequence == r.snapshot_sequence)
                    {
                        if t.router_received_ns == 0 {
                            t.router_received_ns = at;
                        }
                    }
                }
            }
            s.status = st;
            let now = now_ns();
            s.routes.retain(|r| {
                let quiet = now.saturating_sub(r.updated_ns);
                quiet
                    < if r.finished {
                        FINISHED_KEPT_NS
                    } else {
                        SILENT_KEPT_NS
                    }
            });
        });
    }

    /// A replan update of any client's route.
    pub fn replan(&self, u: &ReplanUpdate, own_client: u64) {
        self.replans(vec![Tracked::of_update(u, own_client, now_ns())]);
    }

    /// A batch of replanned routes (every update that was waiting): one change, one wake-up
    /// of the push channel, however many updates a snapshot's replanning pass sent.
    pub fn replans(&self, batch: Vec<Tracked>) {
        if batch.is_empty() {
            return;
        }
        self.update(|s| {
            for t in batch {
                upsert(&mut s.routes, t);
            }
        });
    }

    /// A route the view asked the router to track, with the router's first plan.
    pub fn track(&self, t: Tracked) {
        self.update(|s| upsert(&mut s.routes, t));
    }

    /// The IPC thread has stopped.
    pub fn stop(&self) {
        self.update(|s| s.stopped = true);
    }

    /// Whether the view is shutting down.
    pub fn stopped(&self) -> bool {
        self.lock().stopped
    }

    /// A page drew snapshot `seq` (and timed its own part, `page`): the first report counts.
    pub fn shown(&self, seq: u64, page: Option<PageTiming>) -> bool {
        let now = now_ns();
        let mut s = self.lock();
        match s.timing.iter_mut().find(|t| t.sequence == seq) {
            Some(t) => {
                if t.shown_ns == 0 {
                    t.shown_ns = now;
                    t.page = page;
                }
                true
            }
            None => false,
        }
    }

    /// The newest snapshot's sequence (`None` before the first).
    pub fn current_sequence(&self) -> Option<u64> {
        self.lock().current.as_ref().map(|h| h.sequence())
    }

    /// The timing of the snapshots seen (oldest first).
    pub fn timing(&self) -> Vec<Timing> {
        self.lock().timing.iter().copied().collect()
    }

    /// The held snapshot `seq` (`None`: the current one).
    pub fn snapshot(&self, seq: Option<u64>) -> Result<Arc<Held>, Unavailable> {
        let s = self.lock();
        let cur = s.current.clone().ok_or(Unavailable::NoSnapshot)?;
        let Some(want) = seq else { return Ok(cur) };
        let held: Vec<Arc<Held>> = [Some(cur), s.previous.clone()]
            .into_iter()
            .flatten()
            .collect();
        held.iter()
            .find(|h| h.sequence() == want)
            .cloned()
            .ok_or_else(|| Unavailable::NotHeld(want, held.iter().map(|h| h.sequence()).collect()))
    }

    /// The delay bytes of `slot` of snapshot `seq` (`None`: the current one), from the cache
    /// or computed (outside the lock) and cached.
    pub fn delays(&self, seq: Option<u64>, slot: usize) -> Result<Arc<Vec<u8>>, Unavailable> {
        let held = self.snapshot(seq)?;
        let n_slots = held.snap.header.n_slots as usize;
        if slot >= n_slots {
            return Err(Unavailable::BadSlot(slot, n_slots));
        }
        let key = (held.sequence(), slot as u32);
        if let Some((_, _, b)) = self
            .lock()
            .delay_cache
            .iter()
            .find(|(q, k, _)| (*q, *k) == key)
        {
            return Ok(b.clone());
        }
        let bytes = Arc::new(delays::encode(&self.net, &held.snap.view(), key.0, slot));
        let mut s = self.lock();
        if s.current.as_ref().map(|c| c.sequence()) == Some(key.0) {
            push_bounded(
                &mut s.delay_cache,
                (key.0, key.1, bytes.clone()),
                DELAY_CACHE,
            );
        }
        Ok(bytes)
    }

    /// The state the page shows, as JSON (docs/VIEW.md, "State"). Client ids are strings:
    /// they use all 64 bits, past JavaScript's exact integers.
    pub fn state_json(&self) -> Value {
        let s = self.lock();
        let now = now_ns();
        let snapshot = s.current.as_ref().map(|h| {
            let hd = &h.snap.header;
            json!({
                "sequence": hd.sequence,
                "t0_s": hd.t0_s,
                "slot_s": hd.slot_s,
                "n_slots": hd.n_slots,
                "age_ms": now.saturating_sub(hd.producer_timestamp_ns) as f64 / 1e6,
            })
        });
        let routes: Vec<Value> = s
            .routes
            .iter()
            .map(|r| {
                json!({
                    "key": format!("{}:{}", r.client_id, r.route_id),
                    "client_id": r.client_id.to_string(),
                    "route_id": r.route_id,
                    "own": r.own,
                    "snapshot_sequence": r.snapshot_sequence,
                    "arrival_s": r.arrival_s,
                    "finished": r.finished,
                    "path": &r.path[..r.path.len().min(MAX_PATH_SENT)],
                })
            })
            .collect();
        json!({
            "version": s.version,
            "network": self.net.name(),
            "n_nodes": self.net.n_nodes(),
            "n_arcs": self.net.n_arcs(),
            "snapshot": snapshot,
            "snapshots_received": s.snapshots_received,
            "snapshots_refused": s.snapshots_refused,
            "last_refusal": s.last_refusal,
            "router": s.status.as_ref().map(crate::cli::status::status_json),
            "routes": routes,
        })
    }
}

fn push_bounded<T>(q: &mut VecDeque<T>, v: T, cap: usize) {
    while q.len() >= cap {
        q.pop_front();
    }
    q.push_back(v);
}

/// Replaces the route with `t`'s key (moving it to the back) or appends it, forgetting the
/// least recently updated past [`MAX_ROUTES`].
fn upsert(routes: &mut VecDeque<Tracked>, t: Tracked) {
    routes.retain(|r| (r.client_id, r.route_id) != (t.client_id, t.route_id));
    push_bounded(routes, t, MAX_ROUTES);
}

#[cfg(test)]
mod tests {
    use super::*;
    use tdroute_common::{CategoryTable, NetworkSpec};

    fn shared() -> Shared {
        let spec: NetworkSpec = "builtin:small".parse().unwrap();
        Shared::new(Arc::new(spec.load(&CategoryTable::default()).unwrap()))
    }

    fn held(net: &RoadNetwork, seq: u64) -> Held {
        let mut snap = Snapshot::free_flow(net, 3, 60.0);
        snap.header.sequence = seq;
        snap.seal();
        Held {
            snap,
            received_ns: now_ns(),
        }
    }

    #[test]
    fn keeps_the_current_and_the_previous_snapshot() {
        let sh = shared();
        assert_eq!(sh.snapshot(None).unwrap_err(), Unavailable::NoSnapshot);
        for seq in 1..=3 {
            sh.install(held(&sh.net, seq));
        }
        assert_eq!(sh.snapshot(None).unwrap().sequence(), 3);
        assert_eq!(sh.snapshot(Some(2)).unwrap().sequence(), 2);
        assert_eq!(
            sh.snapshot(Some(1)).unwrap_err(),
            Unavailable::NotHeld(1, vec![3, 2])
        );
        assert!(matches!(
            sh.delays(None, 3),
            Err(Unavailable::BadSlot(3, 3))
        ));
        assert!(matches!(
            sh.delays(None, usize::MAX),
            Err(Unavailable::BadSlot(..))
        ));
        let d = sh.delays(Some(2), 1).unwrap();
        assert_eq!(u64::from_le_bytes(d[..8].try_into().unwrap()), 2);
        // Free flow everywhere: every factor is 1.
        assert!(d[delays::DELAYS_HEADER..].iter().all(|&c| c == 0));
    }

    #[test]
    fn routes_are_bounded_and_replaced_by_key() {
        let sh = shared();
        let mut u: ReplanUpdate = *tdroute_common::wire::boxed_zeroed();
        for i in 0..(MAX_ROUTES as u64 + 10) {
            u.route_id = i;
            sh.replan(&u, 7);
        }
        u.route_id = MAX_ROUTES as u64 + 9;
        u.new_arrival_s = 99.0;
        sh.replan(&u, 7);
        let s = sh.lock();
        assert_eq!(s.routes.len(), MAX_ROUTES);
        assert_eq!(s.routes.back().unwrap().arrival_s, 99.0);
        assert_eq!(s.routes.front().unwrap().route_id, 10);
        assert!(s.routes.iter().all(|r| r.own == (u.client_id == 7)));
    }

    #[test]
    fn a_batch_of_replans_is_one_change() {
        let sh = shared();
        let mut u: ReplanUpdate = *tdroute_common::wire::boxed_zeroed();
        let batch: Vec<Tracked> = (0..200u64)
            .map(|i| {
                u.route_id = i % 150; // 50 of them update a route of the same batch again
                u.new_arrival_s = i as f64;
                Tracked::of_update(&u, 7, now_ns())
            })
            .collect();
        let v0 = sh.lock().version;
        sh.replans(batch);
        sh.replans(Vec::new());
        let s = sh.lock();
        assert_eq!(s.version, v0 + 1, "one change; an empty batch is none");
        assert_eq!(s.routes.len(), MAX_ROUTES);
        let last = s.routes.back().unwrap();
        assert_eq!((last.route_id, last.arrival_s), (199 % 150, 199.0));
        // Route 49's second update (i = 199) is the newest; the first (i = 49) is gone.
        assert_eq!(s.routes.iter().filter(|r| r.route_id == 49).count(), 1);
    }

    #[test]
    fn a_change_wakes_a_waiter_and_version_moves() {
        let sh = Arc::new(shared());
        let v0 = sh.lock().version;
        let t = {
            let sh = sh.clone();
            std::thread::spawn(move || sh.wait_change(v0, Duration::from_secs(20)))
        };
        std::thread::sleep(Duration::from_millis(20));
        sh.refuse("test".into());
        assert!(t.join().unwrap() > v0);
        assert_eq!(sh.wait_change(v0 + 1, Duration::from_millis(1)), v0 + 1);
        assert!(!sh.shown(5, None), "no timing for an unseen snapshot");
    }
}
