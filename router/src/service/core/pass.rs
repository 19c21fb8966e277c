//! The replanning pass and the block check, as the router core drives them from the
//! event-loop thread: start a pass on the snapshot just installed (its routes most urgent
//! first, cut at the deadline if configured), publish the updates of every chunk the workers
//! finish, end it (counters, admission, the next snapshot or the block check), and withdraw a
//! snapshot whose block check failed (`core.rs` module doc).

use std::sync::atomic::Ordering;
use std::sync::Arc;

use tdroute_common::clock::{elapsed_ns, now_ns};
use tdroute_common::wire::status::stage;

use super::super::active::Outcome;
use super::super::holder::SnapshotHolder;
use super::super::pool::Job;
use super::jobs::{order_chunk, Running, CHUNK};
use super::{PassEnd, RouterCore, UpdateSource, Withdrawal};

impl<H: SnapshotHolder> RouterCore<H> {
    /// Starts the current snapshot's pass (called right after an install).
    pub(super) fn start_pass(&mut self) {
        let Some(meta) = self.current.meta() else {
            return;
        };
        debug_assert!(!self.replanning() && self.pool.is_idle());
        self.active.epoch += 1;
        let p = &self.pass;
        p.epoch.store(self.active.epoch, Ordering::Relaxed);
        p.t0_bits.store(meta.t0_s.to_bits(), Ordering::Relaxed);
        p.next.store(0, Ordering::Relaxed);
        p.replanned.store(0, Ordering::Relaxed);
        p.finished_ns.store(0, Ordering::Relaxed);
        p.began_ns.store(u64::MAX, Ordering::Relaxed);
        for d in p.done.iter() {
            d.store(false, Ordering::Relaxed);
        }
        // Cut at the deadline, a pass takes the most urgent routes first; otherwise every slot
        // in slot order (the order written at start), as every route is replanned anyway.
        let routes = if self.cfg.cut_late_passes {
            self.order_by_urgency(meta.t0_s)
        } else {
            self.pass.order.len()
        };
        let p = &self.pass;
        p.n_routes.store(routes, Ordering::Relaxed);
        let cutoff = if self.cfg.cut_late_passes {
            self.admission.cutoff_ns(
                meta.received_ns,
                self.cfg.deadline.as_nanos() as u64,
                self.cfg.threads,
                CHUNK,
            )
        } else {
            0
        };
        p.cutoff_ns.store(cutoff, Ordering::Relaxed);
        *p.prepared() = self.current.get().cloned();
        let started = !self.active.is_empty();
        if started {
            // The pool's start is a lock release: the stores above happen before the workers
            // read them. A clone of an existing `Arc`: no allocation.
            let job: Arc<dyn Job> = self.pass.clone();
            self.pool.start(job);
        }
        self.running = Some(Running {
            sequence: meta.sequence,
            received_ns: meta.received_ns,
            cursor: 0,
            updates: 0,
            started,
            started_ns: now_ns(),
            routes,
        });
    }

    /// Writes the pass's order: every tracked route not planned in this pass, the nearest next
    /// decision point first (`Slot::next_decision_s`), so a pass cut at the deadline has done
    /// the most urgent ones. Returns how many. Between passes only (the workers are idle); no
    /// allocation (`urgency` has room for every slot).
    pub(super) fn order_by_urgency(&mut self, t0: f64) -> usize {
        let epoch = self.active.epoch;
        self.urgency.clear();
        for (i, s) in self.active.slots.iter().enumerate() {
            if !self.active.is_live(i) {
                continue; // free, or cancelled and waiting to be freed
            }
            // Nobody holds a slot between passes but a test (`slot_locks`): such a slot goes
            // last rather than block the loop (the worker checks it under its lock anyway).
            match s.try_lock() {
                Ok(s) if s.used && s.planned_in != epoch => {
                    self.urgency.push((s.next_decision_s(t0), i as u32));
                }
                Ok(_) => {}
                Err(std::sync::TryLockError::Poisoned(p)) => {
                    let s = p.into_inner();
                    if s.used && s.planned_in != epoch {
                        self.urgency.push((s.next_decision_s(t0), i as u32));
                    }
                }
                Err(std::sync::TryLockError::WouldBlock) => {
                    self.urgency.push((f64::INFINITY, i as u32));
                }
            }
        }
        self.urgency
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (k, &(_, i)) in self.urgency.iter().enumerate() {
            self.pass.order[k].store(i, Ordering::Relaxed);
        }
        self.urgency.len()
    }

    /// Publishes (through `publish`, as in [`Self::handle_snapshot`]) the updates of every
    /// chunk the workers have finished. If the pass has ended, records its REPLAN time and
    /// deadline, returns it, and starts the pending snapshot's pass if there is one (so call
    /// this again while it returns `Some`). Never blocks.
    pub fn poll_pass(&mut self, publish: &mut dyn FnMut(&UpdateSource) -> bool) -> Option<PassEnd> {
        if self.preparing.is_some() {
            let ready = self.preparer.try_take()?;
            self.take_prepared(ready);
            // Its pass may have started (and, with no routes, may have ended already).
            return self.poll_pass(publish);
        }
        if self.verifying {
            if !self.pool.is_idle() {
                return None;
            }
            self.end_verify();
            // A pass on the reinstated or pending snapshot may have started (and, with no
            // routes, may have ended already).
            return self.poll_pass(publish);
        }
        let mut run = self.running?;
        // Decided before publishing: once idle, no worker touches any slot of this pass.
        let ended = !run.started || self.pool.is_idle();
        let n_chunks = run.routes.div_ceil(CHUNK);
        let mut carried = 0;
        while run.cursor < n_chunks && (ended || self.pass.done[run.cursor].load(Ordering::Acquire))
        {
            if self.pass.done[run.cursor].load(Ordering::Acquire) {
                run.updates += self.publish_chunk(run.cursor, &run, publish);
            } else if run.started {
                // Ended without it: cut at the deadline, its routes wait for the next pass.
                carried += order_chunk(&self.pass.order[..run.routes], run.cursor).len();
            }
            run.cursor += 1;
        }
        if !ended {
            self.running = Some(run);
            return None;
        }
        self.running = None;
        // The pass's clone goes: the next install may recycle the preparation in place.
        self.pass.prepared().take();
        // No worker holds a slot now: free those cancelled while one did.
        self.active.settle_deferred();
        let now = now_ns();
        let searched = match self.pass.finished_ns.load(Ordering::Relaxed) {
            f if run.started && f > 0 => f,
            _ => now,
        };
        let took = elapsed_ns(run.received_ns, now);
        self.stats
            .record(stage::REPLAN_SEARCH, elapsed_ns(run.received_ns, searched));
        self.stats.record(stage::REPLAN, took);
        let missed = took > self.cfg.deadline.as_nanos() as u64;
        if missed {
            self.stats.deadline_misses += 1;
        }
        self.pass_ended(&run, carried, now);
        if let Some(next) = self.pending.take() {
            // Latest wins: the unchecked current one will be dropped unchecked.
            self.submit(next);
        } else if !self.current.is_verified() && self.current.get().is_some() {
            self.start_verify();
        }
        Some(PassEnd {
            sequence: run.sequence,
            received_ns: run.received_ns,
            replan_ns: took,
            updates: run.updates,
            deadline_missed: missed,
        })
    }

    /// Waits (blocking, no spinning) for the running pass, and any pending snapshot's
    /// preparation and pass after it, to end, publishing their updates; returns the last
    /// pass that ended.
    pub fn finish_pass(
        &mut self,
        publish: &mut dyn FnMut(&UpdateSource) -> bool,
    ) -> Option<PassEnd> {
        let mut last = None;
        while self.replanning() {
            if self.preparing.is_some() {
                self.wait_prepared();
            } else {
                self.pool.wait_idle();
            }
            if let Some(end) = self.poll_pass(publish) {
                last = Some(end);
            }
        }
        last
    }

    /// Starts the block check of the current snapshot on the idle workers.
    pub(super) fn start_verify(&mut self) {
        debug_assert!(!self.replanning() && self.pool.is_idle());
        let v = &self.verify;
        v.next.store(0, Ordering::Relaxed);
        *v.failed.lock().unwrap_or_else(|e| e.into_inner()) = None;
        *v.prepared.lock().unwrap_or_else(|e| e.into_inner()) = self.current.get().cloned();
        self.verifying = true;
        // A lock release: the stores above happen before the workers read them.
        let job: Arc<dyn Job> = self.verify.clone();
        self.pool.start(job);
    }

    /// The block check ended (the pool is idle): the snapshot is verified, or withdrawn (the
    /// fallback or a pending newer one takes its place and its pass starts).
    pub(super) fn end_verify(&mut self) {
        self.verifying = false;
        let v = &self.verify;
        // The clone goes: the next install may recycle the preparation in place.
        v.prepared.lock().unwrap_or_else(|e| e.into_inner()).take();
        let failed = v.failed.lock().unwrap_or_else(|e| e.into_inner()).take();
        let Some((_, error)) = failed else {
            self.current.mark_verified();
            if let Some(next) = self.pending.take() {
                self.submit(next);
            }
            return;
        };
        let sequence = self.snapshot_sequence();
        let r = error.reason();
        self.stats.accepted = self.stats.accepted.saturating_sub(1);
        self.stats.reject(r);
        self.stats.withdrawn += 1;
        // The verified fallback takes its place at once (it is still prepared). Latest wins:
        // a newer pending snapshot goes to the preparer and replaces it when ready; else the
        // tracked routes are replanned on the fallback.
        let reinstated = self.current.withdraw();
        match self.pending.take() {
            Some(next) => self.submit(next),
            None if reinstated => self.start_pass(),
            None => {}
        }
        self.withdrawal = Some(Withdrawal {
            sequence,
            error,
            now_in_use: self.current.meta().map(|m| m.sequence),
        });
    }

    /// Publishes the updates of chunk `c` (its workers are done with it) on this thread
    /// (ports are single-threaded) and frees finished slots.
    pub(super) fn publish_chunk(
        &mut self,
        c: usize,
        run: &Running,
        publish: &mut dyn FnMut(&UpdateSource) -> bool,
    ) -> usize {
        let (seq, received) = (run.sequence, run.received_ns);
        let mut updates = 0;
        for k in 0..order_chunk(&self.pass.order[..run.routes], c).len() {
            let i = self.pass.order[c * CHUNK + k].load(Ordering::Relaxed) as usize;
            let outcome = {
                let mut s = self.active.slots[i]
                    .lock()
                    .unwrap_or_else(|e| e.into_inner());
                if !s.used || s.outcome == Outcome::Unchanged {
                    continue;
                }
                if !self.active.is_live(i) {
                    // Cancelled or expired while a worker searched it: nothing to tell.
                    s.outcome = Outcome::Unchanged;
                    continue;
                }
                let src = UpdateSource {
                    slot: &s,
                    snapshot_sequence: seq,
                    snapshot_received_ns: received,
                    stale: false,
                };
                if publish(&src) {
                    self.stats.updates_published += 1;
                    updates += 1;
                } else {
                    self.stats.publish_failures += 1;
                }
                // Published once: a later pass that skips the slot must not send it again.
                std::mem::replace(&mut s.outcome, Outcome::Unchanged)
            };
            if matches!(outcome, Outcome::Finished | Outcome::Failed) {
                self.active.remove(i);
                self.stats.routes_finished += 1;
            }
        }
        updates
    }

    /// The end of a pass, for admission and the counters: its cost per route, whether it was
    /// cut (`carried` routes left for the next pass), and the start of the steady state.
    pub(super) fn pass_ended(&mut self, run: &Running, carried: usize, now: u64) {
        if run.started {
            let replanned = self.pass.replanned.load(Ordering::Relaxed);
            // The routes' part is the workers' time, from the first one's start to the last
            // one's end; waking the threads before it and the event loop after it (to publish)
            // do not grow with the routes: they are part of the fixed cost.
            let began = match self.pass.began_ns.load(Ordering::Relaxed) {
                u64::MAX => run.started_ns,
                b => b.clamp(run.started_ns, now),
            };
            let finished = match self.pass.finished_ns.load(Ordering::Relaxed) {
                0 => now,
                f => f.clamp(began, now),
            };
            self.admission.observe_pass(
                elapsed_ns(run.received_ns, began) + elapsed_ns(finished, now),
                elapsed_ns(began, finished),
                replanned.min(run.routes),
            );
        }
        if carried > 0 {
            self.stats.late_passes += 1;
            self.stats.routes_carried += carried as u64;
        }
        self.stats.mark_steady(now);
    }
}
