//! A persistent pool of replanning workers: threads are spawned once at start, and each
//! snapshot's replanning is one job started with [`WorkerPool::start`] (no spawn, no allocation
//! per job).
//!
//! Every worker is a thread of the pool: the thread that starts a job does not take part, so the
//! router's event-loop thread stays free to answer requests while a pass runs. The last worker
//! to finish a job wakes whoever started it: [`WorkerPool::wait_idle`] (a condition variable)
//! and, if the pool was given one, a [`WakeSender`] the event loop's WaitSet watches.

use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

use tdroute_common::ipc::WakeSender;

/// Work a pool runs once on every worker, `work(w)` for `w` in `0..workers()`.
pub trait Job: Sync {
    fn work(&self, w: usize);
}

impl<F: Fn(usize) + Sync> Job for F {
    fn work(&self, w: usize) {
        self(w)
    }
}

#[derive(Clone, Copy)]
struct JobPtr(*const (dyn Job + 'static)); // 'static only nominally: see `start`
                                           // SAFETY: the pointee is `Sync`, and `start`'s caller keeps it alive until the pool is idle.
unsafe impl Send for JobPtr {}

struct State {
    epoch: u64,
    job: Option<JobPtr>,
    busy: usize,
    shutdown: bool,
    waker: Option<WakeSender>,
}

struct Shared {
    state: Mutex<State>,
    start: Condvar,
    done: Condvar,
}

/// `workers()` worker threads.
pub struct WorkerPool {
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
}

impl WorkerPool {
    /// A pool of `workers` (>= 1) threads; `waker` (if any) is woken each time a job ends.
    pub fn new(workers: usize, waker: Option<WakeSender>) -> Self {
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                epoch: 0,
                job: None,
                busy: 0,
                shutdown: false,
                waker,
            }),
            start: Condvar::new(),
            done: Condvar::new(),
        });
        let threads = (0..workers.max(1))
            .map(|w| {
                let sh = shared.clone();
                std::thread::Builder::new()
                    .name(format!("replan-{w}"))
                    .spawn(move || worker(&sh, w))
                    .expect("spawn replanning worker")
            })
            .collect();
        WorkerPool { shared, threads }
    }

    pub fn workers(&self) -> usize {
        self.threads.len()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.shared.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Starts `job.work(w)` on every worker and returns at once. A job still running is waited
    /// for first.
    ///
    /// # Safety
    /// `job` must stay valid, and must not be mutated other than through its own
    /// synchronisation, until the pool is idle again ([`Self::is_idle`] returns true or
    /// [`Self::wait_idle`] returned). Dropping the pool waits for that.
    pub unsafe fn start(&self, job: *const (dyn Job + '_)) {
        // SAFETY: only the lifetime is erased; the caller keeps the job alive (see above).
        let ptr: *const (dyn Job + 'static) = unsafe { std::mem::transmute(job) };
        let mut st = self.lock();
        while st.busy > 0 {
            st = self.shared.done.wait(st).unwrap_or_else(|e| e.into_inner());
        }
        st.job = Some(JobPtr(ptr));
        st.epoch += 1;
        st.busy = self.threads.len();
        self.shared.start.notify_all();
    }

    /// No job running (every worker returned from the last one).
    pub fn is_idle(&self) -> bool {
        self.lock().busy == 0
    }

    /// Blocks (no spinning) until no job is running.
    pub fn wait_idle(&self) {
        let mut st = self.lock();
        while st.busy > 0 {
            st = self.shared.done.wait(st).unwrap_or_else(|e| e.into_inner());
        }
        st.job = None;
    }

    /// Runs `job(w)` once on every worker, in parallel, and returns when all are done.
    pub fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let job: &dyn Job = &job;
        // SAFETY: we wait below, while `job` is borrowed.
        unsafe { self.start(job) };
        self.wait_idle();
    }
}

fn worker(sh: &Shared, w: usize) {
    let mut seen = 0;
    loop {
        let job = {
            let mut st = sh.state.lock().unwrap_or_else(|e| e.into_inner());
            while st.epoch == seen && !st.shutdown {
                st = sh.start.wait(st).unwrap_or_else(|e| e.into_inner());
            }
            if st.shutdown {
                return;
            }
            seen = st.epoch;
            st.job.expect("a job is set with each epoch")
        };
        // SAFETY: `start`'s caller keeps the job alive until `busy` reaches 0, which needs us.
        let r =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*job.0).work(w) }));
        if r.is_err() {
            eprintln!("error: replanning worker {w} panicked (its routes keep their old plan)");
        }
        let mut st = sh.state.lock().unwrap_or_else(|e| e.into_inner());
        st.busy -= 1;
        if st.busy == 0 {
            sh.done.notify_all();
            if let Some(wk) = &st.waker {
                wk.wake();
            }
        }
    }
}

impl Drop for WorkerPool {
    fn drop(&mut self) {
        self.wait_idle();
        {
            let mut st = self.lock();
            st.shutdown = true;
            self.shared.start.notify_all();
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// Snapshot preparation spreads over the workers while no pass runs.
impl tdroute_engine::Parallel for WorkerPool {
    fn workers(&self) -> usize {
        WorkerPool::workers(self)
    }
    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        WorkerPool::run(self, job)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn every_item_is_done_exactly_once_per_run() {
        for workers in [1, 2, 4] {
            let pool = WorkerPool::new(workers, None);
            assert_eq!(pool.workers(), workers);
            for round in 0..50 {
                let hits: Vec<AtomicUsize> = (0..1000).map(|_| AtomicUsize::new(0)).collect();
                let next = AtomicUsize::new(0);
                pool.run(&|_| loop {
                    let i = next.fetch_add(7, Ordering::Relaxed);
                    if i >= hits.len() {
                        break;
                    }
                    for h in &hits[i..(i + 7).min(hits.len())] {
                        h.fetch_add(1, Ordering::Relaxed);
                    }
                });
                assert!(
                    hits.iter().all(|h| h.load(Ordering::Relaxed) == 1),
                    "round {round}"
                );
            }
        }
    }

    /// `start` returns while the job runs (the caller is not a worker), the job runs on every
    /// worker, and its end wakes the waker once.
    #[test]
    fn start_returns_at_once_and_the_end_wakes() {
        let (tx, rx) = tdroute_common::ipc::wake_pair().unwrap();
        let pool = WorkerPool::new(2, Some(tx));
        let gate = Mutex::new(());
        let ran = AtomicUsize::new(0);
        let job = |w: usize| {
            let _g = gate.lock().unwrap();
            ran.fetch_or(1 << w, Ordering::Relaxed);
        };
        let held = gate.lock().unwrap();
        let caller = std::thread::current().id();
        let job2 = |w: usize| {
            assert_ne!(
                std::thread::current().id(),
                caller,
                "the caller is no worker"
            );
            job(w)
        };
        unsafe { pool.start(&job2) };
        // The job cannot finish while we hold the gate, yet `start` returned.
        assert!(!pool.is_idle());
        assert_eq!(rx.drain(), 0, "no wake-up before the end");
        drop(held);
        pool.wait_idle();
        assert_eq!(ran.load(Ordering::Relaxed), 0b11, "both workers ran it");
        assert!(pool.is_idle());
        assert_eq!(rx.drain(), 1, "one wake-up per job");
    }
}
