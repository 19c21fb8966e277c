//! [`WorkerPool::run`]: a borrowed closure (the engine's [`tdroute_engine::Parallel`] parts
//! of a snapshot's validation and preparation) run on the pool's threads. The one `unsafe` of
//! the router: a worker calls the closure through a pointer whose lifetime is erased, which is
//! sound because `run` does not return, so the borrow does not end, before every worker has
//! returned from the call, and no later job can reach the pointer.
#![allow(unsafe_code)]

use std::sync::{Mutex, MutexGuard};

use super::{Job, WorkerPool};

/// The closure of the run in progress, lifetime erased (see the module doc).
type Erased = *const (dyn Fn(usize) + Sync + 'static);

struct Ptr(Erased);

// SAFETY: the pointee is `Sync`, so calling it from any thread is allowed; a `Ptr` only
// exists inside `BorrowedJob::current` while `WorkerPool::run` keeps the pointee alive.
unsafe impl Send for Ptr {}

/// The pool's job for [`WorkerPool::run`], allocated once with the pool.
#[derive(Default)]
pub(super) struct BorrowedJob {
    /// The closure of the run in progress; `None` outside a run.
    current: Mutex<Option<Ptr>>,
    /// Held for a whole run: one run at a time, so `current` is only ever the closure of the
    /// run that is waiting for it.
    runs: Mutex<()>,
}

impl BorrowedJob {
    fn current(&self) -> MutexGuard<'_, Option<Ptr>> {
        self.current.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Job for BorrowedJob {
    fn work(&self, w: usize) {
        let f = self.current().as_ref().map(|p| p.0);
        if let Some(f) = f {
            // SAFETY: `f` was set by the `run` that started this job, which keeps the closure
            // borrowed until every worker has returned from this call (it waits for the pool
            // to be idle before it clears `current` and returns), and the closure is `Sync`.
            unsafe { (*f)(w) }
        }
    }
}

impl WorkerPool {
    /// Runs `job(w)` once on every worker, in parallel, and returns when all are done. Blocks
    /// the calling thread (use it only while no replanning pass runs: it would wait for it).
    pub(crate) fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let b = &self.borrowed;
        let _one_at_a_time = b.runs.lock().unwrap_or_else(|e| e.into_inner());
        // SAFETY: only the lifetime is erased (same pointer, same vtable); the pointer is
        // reachable only through `current` until it is cleared below, after the wait.
        let erased: Erased =
            unsafe { std::mem::transmute::<*const (dyn Fn(usize) + Sync + '_), Erased>(job) };
        *b.current() = Some(Ptr(erased));
        self.start(b.clone());
        // Neither call can unwind (poisoned locks are taken over), so this always runs
        // before the borrow of `job` ends.
        self.wait_idle();
        *b.current() = None;
    }
}
