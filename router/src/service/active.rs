//! Routes kept active for replanning: a fixed number of slots, each with room for a path of
//! [`MAX_PATH_NODES`] nodes (fixed-capacity lists: the wire's limit is the design's), all
//! allocated at start.
//!
//! **How a tracked route moves on** (docs/CLI.md): a route is planned for a vehicle leaving
//! `from` at its departure and driving the planned path. When a snapshot with start `t0`
//! arrives, the vehicle is where that plan puts it at `t0`:
//! - departure still ahead (`depart >= t0`): replan from `from` at the same departure;
//! - on the way: it is on the arc it entered last before `t0` and is committed to it, so replan
//!   from that arc's head, leaving at the planned time of reaching it (if that head is the
//!   target, there is nothing left to choose and the route is unchanged);
//! - arrived (`arrival <= t0`): the route is finished, its slot is freed and a last update
//!   with flag `FINISHED` is sent.
//!
//! An update is published when the remaining path or the arrival changed (by more than
//! [`ARRIVAL_EPS_S`]).

use std::sync::{Arc, Mutex};

use tdroute_common::wire::MAX_PATH_NODES;
use tdroute_common::{ArcId, NodeId};

use tdroute_engine::{
    Mode, PreparedSnapshot, Route, RouteError, RoutingNetwork, Searcher, TargetDistances, TdQuery,
};

/// A fixed-capacity list of one entry per node of a tracked route's path.
pub type PathList<T> = heapless::Vec<T, MAX_PATH_NODES>;

/// Arrival changes smaller than this (s) do not count as a change.
pub const ARRIVAL_EPS_S: f64 = 1e-6;

/// What the last replanning did to a slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Nothing to tell the client (or already told).
    Unchanged,
    /// A new plan: the arrival changed, and maybe the path.
    Changed {
        /// The remaining path differs from the old one.
        path_changed: bool,
    },
    /// Arrived: the slot is freed after its last update.
    Finished,
    /// The search failed (cannot happen with a validated snapshot on a fixed network; kept
    /// so a bug ends the route with a status instead of a crash).
    Failed,
}

/// One tracked route.
#[derive(Debug)]
pub struct Slot {
    /// Holds a tracked route.
    pub used: bool,
    /// The tracking request's `request_id`.
    pub route_id: u64,
    /// The tracking request's `client_id` (only it may cancel).
    pub client_id: u64,
    /// The transport port the tracking request came from (iceoryx2 `UniqueClientId`), 0 if
    /// unknown; the route expires when that port disconnects ([`ActiveRoutes::expire`]).
    pub origin: u128,
    /// The target.
    pub to: NodeId,
    /// The mode the route was asked in (replanned in the same).
    pub mode: Mode,
    /// The remaining plan: `path[i]` is reached at `times[i]`; the last time is the arrival.
    pub path: PathList<NodeId>,
    /// When the plan reaches each node of `path`.
    pub times: PathList<f64>,
    /// The arcs between the path's nodes (`arcs[i]` leaves `path[i]`).
    pub arcs: PathList<ArcId>,
    /// Arrival before the last replanning (what the client was told).
    pub old_arrival: f64,
    /// What the last replanning did.
    pub outcome: Outcome,
    /// The replanning pass ([`ActiveRoutes::epoch`]) during which the route was inserted: it
    /// was planned on that pass's snapshot, so that pass leaves it alone.
    pub planned_in: u64,
    /// The exact free-flow times to `to`, computed when the route was tracked (empty without a
    /// hierarchy): every replanning of this route looks them up (`TdQuery::with_distances`).
    pub targets: TargetDistances,
}

impl Slot {
    fn new(rn: Option<&RoutingNetwork>) -> Self {
        Slot {
            used: false,
            route_id: 0,
            client_id: 0,
            origin: 0,
            to: 0,
            mode: Mode::Fifo,
            path: PathList::new(),
            times: PathList::new(),
            arcs: PathList::new(),
            old_arrival: f64::NAN,
            outcome: Outcome::Unchanged,
            planned_in: 0,
            targets: rn.map_or_else(TargetDistances::default, TargetDistances::with_capacity_for),
        }
    }

    /// The planned arrival (NaN for a slot without a plan).
    pub fn arrival(&self) -> f64 {
        self.times.last().copied().unwrap_or(f64::NAN)
    }

    /// The simulation time of the route's next decision point for a snapshot starting at
    /// `t0`: when the vehicle reaches the first node of its plan where it still has a choice
    /// (its departure, if still ahead). A route that has arrived by `t0` comes first
    /// (`-inf`: its last update is due), one on its last arc last (`+inf`: nothing to choose).
    /// The replanning pass takes routes in this order (most urgent first).
    pub fn next_decision_s(&self, t0: f64) -> f64 {
        let arrival = self.arrival();
        if arrival.is_nan() || arrival <= t0 {
            return f64::NEG_INFINITY;
        }
        let i = if self.times[0] >= t0 {
            0
        } else {
            self.times.partition_point(|&t| t < t0)
        };
        if i + 1 >= self.path.len() {
            return f64::INFINITY;
        }
        self.times[i]
    }

    /// Stores `r` as the plan; `false` (and no plan) if it is longer than a slot holds
    /// ([`MAX_PATH_NODES`]; the callers check that first).
    fn set_plan(&mut self, r: &Route) -> bool {
        self.path.clear();
        self.times.clear();
        self.arcs.clear();
        let stored = self.path.extend_from_slice(&r.path).is_ok()
            && self.times.extend_from_slice(&r.entry_times).is_ok()
            && self.times.push(r.arrival).is_ok()
            && self.arcs.extend_from_slice(&r.arcs).is_ok();
        if !stored {
            self.path.clear();
            self.times.clear();
            self.arcs.clear();
        }
        debug_assert_eq!(self.times.len(), self.path.len());
        debug_assert!(!stored || self.arcs.len() + 1 == self.path.len());
        stored
    }

    /// Replans for a snapshot starting at `t0` (see the module doc); sets `outcome`. `plan`
    /// and `scratch` are the caller's buffers (kept per worker, so nothing is allocated).
    pub fn replan(
        &mut self,
        prep: &PreparedSnapshot,
        t0: f64,
        searcher: &mut Searcher,
        plan: &mut Route,
        scratch: &mut Route,
    ) {
        self.outcome = Outcome::Unchanged;
        if !self.used {
            return;
        }
        let arrival = self.arrival();
        if arrival <= t0 {
            self.old_arrival = arrival;
            self.outcome = Outcome::Finished;
            return;
        }
        // First node of the remaining plan the vehicle still has a choice at.
        let i = if self.times[0] >= t0 {
            0
        } else {
            // times is increasing; the vehicle is on the arc leaving the last node reached
            // before t0, and continues from the next one.
            self.times.partition_point(|&t| t < t0)
        };
        if i + 1 >= self.path.len() {
            return; // on the last arc: nothing to choose
        }
        let (src, dep) = (self.path[i], self.times[i]);
        // The old plan replayed on this snapshot: the search need not look at anything that
        // cannot arrive earlier, nor traverse the plan again if it is still the best (same
        // answer, less work).
        let found = match self.mode {
            Mode::Fifo => prep
                .replay(&self.path[i..], &self.arcs[i..], dep, plan)
                .and_then(|()| {
                    let q = TdQuery::replan(plan).with_distances(&self.targets);
                    searcher.route(prep, &q, scratch)
                }),
            Mode::Static | Mode::Paper => {
                let q = TdQuery::new(src, self.to, dep, self.mode);
                searcher.route(prep, &q, scratch)
            }
        };
        match found {
            Ok(()) if scratch.path.len() <= MAX_PATH_NODES => {
                let path_changed = scratch.path[..] != self.path[i..];
                if path_changed || (scratch.arrival - arrival).abs() > ARRIVAL_EPS_S {
                    self.old_arrival = arrival;
                    let stored = self.set_plan(scratch);
                    debug_assert!(stored, "the length was checked");
                    self.outcome = Outcome::Changed { path_changed };
                }
            }
            // Longer than a slot holds: keep the old plan (documented).
            Ok(()) => {}
            // A departure out of range: the route has run for decades past its snapshot's
            // start, so it ends like a failed search.
            Err(RouteError::Unreachable)
            | Err(RouteError::UnknownNode(_))
            | Err(RouteError::DepartureOutOfRange { .. }) => {
                self.old_arrival = arrival;
                self.outcome = Outcome::Failed;
            }
        }
    }
}

/// What a cancel request found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cancelled {
    /// The route was tracked for that client and its slot is free now.
    Ok,
    /// No tracked route has that id.
    NotFound,
    /// Routes with that id are tracked, but none for that client; nothing changed.
    NotOwner,
}

/// Who holds a slot, as the event-loop thread knows it (see [`ActiveRoutes`]).
#[derive(Debug, Clone, Copy, Default)]
struct Owner {
    /// Tracked for its client: false once cancelled or expired, even before the slot is free.
    live: bool,
    route_id: u64,
    client_id: u64,
    origin: u128,
}

/// The slots, a free list and a count.
///
/// The slots are shared (`Arc`) with the replanning workers, which lock one slot at a time
/// while a pass runs, for the whole of that route's search; the free list and the owners
/// belong to the event-loop thread alone. A slot is freed only after the pass is done with it
/// (see `core.rs`), and a route inserted while a pass runs carries that pass's
/// [`Self::epoch`] so the pass skips it.
///
/// **Cancel and expiry never wait for a search.** They find routes by the owners (no slot
/// lock) and free a slot only if its lock is free at once; a slot a worker holds is marked
/// dead for its client (a second cancel finds nothing, no update is published for it) and
/// freed by [`Self::settle_deferred`] once the pass is over. Until then it still counts in
/// [`Self::len`].
pub struct ActiveRoutes {
    pub slots: Arc<[Mutex<Slot>]>,
    free: Vec<u32>,
    owners: Vec<Owner>,
    /// Dead slots a worker held when they were removed, to free when none does.
    deferred: Vec<u32>,
    /// The current (or last) replanning pass; stamped on inserted slots.
    pub epoch: u64,
}

impl ActiveRoutes {
    /// `capacity` slots, with room for `rn`'s target distances if given (so tracking a route
    /// allocates nothing).
    pub fn new(capacity: usize, rn: Option<&RoutingNetwork>) -> Self {
        ActiveRoutes {
            slots: (0..capacity).map(|_| Mutex::new(Slot::new(rn))).collect(),
            free: (0..capacity as u32).rev().collect(),
            owners: vec![Owner::default(); capacity],
            deferred: Vec::with_capacity(capacity),
            epoch: 0,
        }
    }

    pub fn capacity(&self) -> usize {
        self.slots.len()
    }

    pub fn len(&self) -> usize {
        self.slots.len() - self.free.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn is_full(&self) -> bool {
        self.free.is_empty()
    }

    /// Keeps `r` active; `false` if every slot is taken or `r` is longer than a slot holds
    /// ([`MAX_PATH_NODES`]).
    #[cfg(test)]
    pub fn insert(&mut self, route_id: u64, client_id: u64, r: &Route) -> bool {
        self.insert_from(route_id, client_id, 0, r, None)
    }

    /// [`Self::insert`] recording the transport port `origin` the request came from, and with
    /// `searcher` (if given) computing the target's distances for the route's replanning.
    pub fn insert_from(
        &mut self,
        route_id: u64,
        client_id: u64,
        origin: u128,
        r: &Route,
        searcher: Option<(&mut Searcher, &RoutingNetwork)>,
    ) -> bool {
        if r.path.len() > MAX_PATH_NODES {
            return false;
        }
        let Some(i) = self.free.pop() else {
            return false;
        };
        let mut s = self.slots[i as usize]
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        self.owners[i as usize] = Owner {
            live: true,
            route_id,
            client_id,
            origin,
        };
        s.used = true;
        s.planned_in = self.epoch;
        s.route_id = route_id;
        s.client_id = client_id;
        s.origin = origin;
        s.to = r.to;
        s.mode = r.mode;
        s.old_arrival = r.arrival;
        s.outcome = Outcome::Unchanged;
        let stored = s.set_plan(r);
        debug_assert!(stored, "the length was checked");
        match searcher {
            Some((searcher, rn)) => searcher.target_distances(rn, r.to, &mut s.targets),
            None => s.targets.clear(),
        }
        true
    }

    /// Stops tracking route `route_id` of `client_id` (every slot with both, should a client
    /// have reused an id). Only the owner may cancel: a route id tracked for other clients
    /// only is [`Cancelled::NotOwner`]. A linear scan: no index to keep, no allocation, a few
    /// microseconds for thousands of slots.
    pub fn cancel(&mut self, route_id: u64, client_id: u64) -> Cancelled {
        let mut outcome = Cancelled::NotFound;
        for i in 0..self.owners.len() {
            let o = self.owners[i];
            if !o.live || o.route_id != route_id {
                continue;
            }
            if o.client_id == client_id {
                self.remove(i);
                outcome = Cancelled::Ok;
            } else if outcome == Cancelled::NotFound {
                outcome = Cancelled::NotOwner;
            }
        }
        outcome
    }

    /// Frees every slot whose `origin` is known (non-zero) and not `connected`; returns how
    /// many were freed.
    pub fn expire(&mut self, mut connected: impl FnMut(u128) -> bool) -> usize {
        let mut n = 0;
        for i in 0..self.owners.len() {
            let o = self.owners[i];
            if o.live && o.origin != 0 && !connected(o.origin) {
                self.remove(i);
                n += 1;
            }
        }
        n
    }

    /// Ends slot `i`'s route: frees the slot now if no worker holds it, else at
    /// [`Self::settle_deferred`]. Never waits for a lock.
    pub fn remove(&mut self, i: usize) {
        if !std::mem::take(&mut self.owners[i].live) {
            return;
        }
        if !self.try_free(i) {
            self.deferred.push(i as u32);
        }
    }

    /// The route in slot `i` is tracked for its client (not cancelled or expired).
    pub fn is_live(&self, i: usize) -> bool {
        self.owners[i].live
    }

    /// Frees the dead slots no worker holds any more (the end of a pass: all of them).
    pub fn settle_deferred(&mut self) {
        let mut k = 0;
        while k < self.deferred.len() {
            if self.try_free(self.deferred[k] as usize) {
                self.deferred.swap_remove(k);
            } else {
                k += 1;
            }
        }
    }

    /// Frees slot `i` if its lock is free at once; false if someone holds it.
    fn try_free(&mut self, i: usize) -> bool {
        let mut s = match self.slots[i].try_lock() {
            Ok(s) => s,
            Err(std::sync::TryLockError::Poisoned(p)) => p.into_inner(),
            Err(std::sync::TryLockError::WouldBlock) => return false,
        };
        if s.used {
            s.used = false;
            self.free.push(i as u32);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn route(to: NodeId) -> Route {
        Route {
            to,
            path: vec![0, to],
            arcs: vec![0],
            entry_times: vec![0.0],
            arrival: 10.0,
            ..Route::default()
        }
    }

    #[test]
    fn only_the_owner_cancels_and_the_slot_is_free_again() {
        let mut a = ActiveRoutes::new(2, None);
        assert!(a.insert(1, 100, &route(3)));
        assert!(a.insert(2, 200, &route(4)));
        assert!(a.is_full());
        assert!(!a.insert(3, 100, &route(5)), "full");
        assert_eq!(a.cancel(1, 200), Cancelled::NotOwner);
        assert_eq!(a.len(), 2, "a refused cancel changes nothing");
        assert_eq!(a.cancel(9, 100), Cancelled::NotFound);
        assert_eq!(a.cancel(1, 100), Cancelled::Ok);
        assert_eq!(a.len(), 1);
        assert_eq!(a.cancel(1, 100), Cancelled::NotFound, "already cancelled");
        assert!(
            a.insert(3, 100, &route(5)),
            "the freed slot takes a new route"
        );
        assert!(a.is_full());
    }

    #[test]
    fn the_same_id_for_two_clients_is_told_apart() {
        let mut a = ActiveRoutes::new(3, None);
        a.insert(1, 100, &route(3));
        a.insert(1, 200, &route(4));
        assert_eq!(a.cancel(1, 200), Cancelled::Ok);
        assert_eq!(a.len(), 1);
        let s = a.slots.iter().find(|s| s.lock().unwrap().used).unwrap();
        assert_eq!(
            s.lock().unwrap().client_id,
            100,
            "the other client's route stays"
        );
    }

    #[test]
    fn expire_frees_routes_of_disconnected_ports_only() {
        let mut a = ActiveRoutes::new(4, None);
        a.insert_from(1, 100, 7, &route(3), None);
        a.insert_from(2, 100, 8, &route(3), None);
        a.insert(3, 100, &route(3)); // origin unknown: never expires
        assert_eq!(a.expire(|o| o == 8), 1);
        assert_eq!(a.len(), 2);
        assert_eq!(a.cancel(1, 100), Cancelled::NotFound, "expired");
        assert_eq!(
            a.expire(|_| false),
            1,
            "only the one with a known origin left"
        );
        assert_eq!(a.len(), 1);
    }
}
