//! The real-time profile of `tdroute-router run` applied to the router's threads (docs/CLI.md,
//! "Real-time profile"): each replanning worker binds and schedules itself (through
//! [`RouterCore::run_on_workers`]), so does the snapshot preparer (with the workers' plan,
//! through [`RouterCore::run_on_preparer`]), then the event-loop thread does, and memory is locked once
//! everything the steady state uses is allocated (the core's slots, search buffers and
//! histograms, the ports). The system calls are `tdroute_common::realtime`'s.

use tdroute_common::realtime::ThreadState;
use tdroute_common::realtime_profile::{self as rt, Part, Refusal, ThreadPlan};
use tdroute_common::wire::status_rt::{rt_flags, thread_role, MAX_STATUS_THREADS};
use tdroute_common::wire::{RealtimeStatus, ThreadSched};

use super::core::RouterCore;
use super::holder::SnapshotHolder;
use std::sync::{Arc, Mutex};

/// What `tdroute-router run` asks for (options merged over the config's `[realtime]` table).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RouterProfile {
    /// Lock all memory once the router is set up.
    pub lock_memory: bool,
    /// Run without what is refused (reported as degraded) instead of refusing to start.
    pub best_effort: bool,
    /// The event-loop thread (ports, requests, publishing).
    pub event_loop: ThreadPlan,
    /// Every replanning worker.
    pub workers: ThreadPlan,
}

impl RouterProfile {
    /// Asks for nothing: the router runs as before.
    pub fn is_empty(&self) -> bool {
        !self.lock_memory && self.event_loop.is_empty() && self.workers.is_empty()
    }

    /// Applies the profile to `core`'s workers and the calling (event-loop) thread, then locks
    /// memory. Returns the status block (flags and what the kernel reports per thread) and
    /// every refusal; whether to go on is the caller's decision (`best_effort`).
    pub fn apply<H: SnapshotHolder>(&self, core: &RouterCore<H>) -> (RealtimeStatus, Vec<Refusal>) {
        let n = core.workers();
        let per_worker: Vec<Mutex<(ThreadState, Vec<Refusal>)>> =
            (0..n).map(|_| Mutex::default()).collect();
        core.run_on_workers(&|w| {
            let r = rt::apply_thread(&format!("replan-{w}"), &self.workers);
            if let Some(slot) = per_worker.get(w) {
                *slot.lock().unwrap_or_else(|e| e.into_inner()) = r;
            }
        });
        // The preparer does the bulk work the workers did before it: their plan.
        let prep: Arc<Mutex<(ThreadState, Vec<Refusal>)>> = Arc::default();
        let (plan, slot) = (self.workers.clone(), prep.clone());
        core.run_on_preparer(Box::new(move || {
            let r = rt::apply_thread("prepare", &plan);
            *slot.lock().unwrap_or_else(|e| e.into_inner()) = r;
        }));
        // The loop's CPU first, its priority after locking: faulting everything in is start-up
        // work, not worth running ahead of everyone else.
        let cpus_only = ThreadPlan {
            priority: None,
            cpus: self.event_loop.cpus.clone(),
        };
        let (_, mut refused) = rt::apply_thread("event loop", &cpus_only);
        let mut out = RealtimeStatus::default();
        if self.lock_memory {
            out.flags |= rt_flags::LOCK_ASKED;
            match rt::lock_memory() {
                Ok(()) => out.flags |= rt_flags::LOCKED,
                Err(e) => refused.push(e),
            }
        }
        let prio_only = ThreadPlan {
            priority: self.event_loop.priority,
            cpus: None,
        };
        let (loop_state, r) = rt::apply_thread("event loop", &prio_only);
        refused.extend(r);
        let mut threads = vec![ThreadSched::of(thread_role::EVENT_LOOP, 0, &loop_state)];
        for (w, m) in per_worker.into_iter().enumerate() {
            let (state, r) = m.into_inner().unwrap_or_else(|e| e.into_inner());
            threads.push(ThreadSched::of(thread_role::WORKER, w as u32, &state));
            refused.extend(r);
        }
        let (state, r) = std::mem::take(&mut *prep.lock().unwrap_or_else(|e| e.into_inner()));
        threads.push(ThreadSched::of(thread_role::PREPARE, 0, &state));
        refused.extend(r);
        out.n_threads = threads.len().min(MAX_STATUS_THREADS) as u32;
        for (dst, t) in out.threads.iter_mut().zip(&threads) {
            *dst = *t;
        }
        if !self.is_empty() {
            out.flags |= rt_flags::REQUESTED;
        }
        for r in &refused {
            out.flags |= rt_flags::DEGRADED
                | match r.part {
                    Part::Memory => rt_flags::MEMORY_REFUSED,
                    Part::Priority => rt_flags::PRIORITY_REFUSED,
                    Part::Affinity => rt_flags::AFFINITY_REFUSED,
                };
        }
        (out, refused)
    }
}
