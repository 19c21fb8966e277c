//! A persistent pool of replanning workers: threads are spawned once at start, and each
//! snapshot's replanning is one job started with [`WorkerPool::start`] (no spawn, no allocation
//! per job).
//!
//! Every worker is a thread of the pool: the thread that starts a job does not take part, so the
//! router's event-loop thread stays free to answer requests while a pass runs. The last worker
//! to finish a job wakes whoever started it: [`WorkerPool::wait_idle`] (a condition variable)
//! and, if the pool was given one, a [`WakeSender`] the event loop's WaitSet watches.
//!
//! A job is an `Arc<dyn Job>` that owns (through `Arc`s) everything it reads, so a worker can
//! never see freed memory, whatever happens to whoever started it: dropping the pool during a
//! job does not wait for it (the workers finish it and exit on their own), and forgetting the
//! pool only leaks it. The one exception, [`WorkerPool::run`] for the engine's borrowed
//! closures, blocks until the job is done (`scoped.rs`).

use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

use tdroute_common::ipc::WakeSender;

mod scoped;

/// Work a pool runs once on every worker, `work(w)` for `w` in `0..workers()`. `'static` and
/// shared: what it reads, it owns (e.g. `Arc`s of the network and the snapshot).
pub(crate) trait Job: Send + Sync + 'static {
    /// Worker `w`'s part.
    fn work(&self, w: usize);
}

struct State {
    epoch: u64,
    job: Option<Arc<dyn Job>>,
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
pub(crate) struct WorkerPool {
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
    /// The job [`Self::run`] starts (`scoped.rs`), allocated once.
    borrowed: Arc<scoped::BorrowedJob>,
}

impl WorkerPool {
    /// A pool of `workers` (>= 1) threads; `waker` (if any) is woken each time a job ends.
    ///
    /// # Panics
    /// If the operating system refuses to start a thread (at start-up only).
    pub(crate) fn new(workers: usize, waker: Option<WakeSender>) -> Self {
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
        WorkerPool {
            shared,
            threads,
            borrowed: Arc::default(),
        }
    }

    /// Number of worker threads.
    pub(crate) fn workers(&self) -> usize {
        self.threads.len()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.shared.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Starts `job.work(w)` on every worker and returns at once. A job still running is waited
    /// for first. The pool keeps a clone of `job` until the next job starts (cloning an `Arc`
    /// allocates nothing).
    pub(crate) fn start(&self, job: Arc<dyn Job>) {
        let mut st = self.lock();
        while st.busy > 0 {
            st = self.shared.done.wait(st).unwrap_or_else(|e| e.into_inner());
        }
        st.job = Some(job);
        st.epoch += 1;
        st.busy = self.threads.len();
        self.shared.start.notify_all();
    }

    /// Wakes the pool's waker (if it has one) as the end of a job does: for another thread
    /// of the router that hands results to the same event loop (`preparer.rs`).
    pub(crate) fn wake(&self) {
        if let Some(w) = &self.lock().waker {
            w.wake();
        }
    }

    /// No job running (every worker returned from the last one).
    pub(crate) fn is_idle(&self) -> bool {
        self.lock().busy == 0
    }

    /// Blocks (no spinning) until no job is running.
    pub(crate) fn wait_idle(&self) {
        let mut st = self.lock();
        while st.busy > 0 {
            st = self.shared.done.wait(st).unwrap_or_else(|e| e.into_inner());
        }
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
            if st.shutdown && st.epoch == seen {
                return;
            }
            seen = st.epoch;
            st.job.clone()
        };
        if let Some(job) = job {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job.work(w)));
            if r.is_err() {
                eprintln!("error: replanning worker {w} panicked (its routes keep their old plan)");
            }
            // Our clone goes before we report done: once the pool is idle, no worker holds one.
            drop(job);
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
    /// Tells the workers to exit. Idle ones are joined; if a job is running, its workers finish
    /// it and exit on their own (they own what they read), so a drop never waits for a pass.
    fn drop(&mut self) {
        let busy = {
            let mut st = self.lock();
            st.shutdown = true;
            self.shared.start.notify_all();
            st.busy
        };
        if busy == 0 {
            for t in self.threads.drain(..) {
                let _ = t.join();
            }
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

    /// Marks which workers ran it, each after taking the gate.
    struct Gated {
        gate: Mutex<()>,
        ran: AtomicUsize,
        caller: std::thread::ThreadId,
    }
    impl Job for Gated {
        fn work(&self, w: usize) {
            assert_ne!(
                std::thread::current().id(),
                self.caller,
                "the caller is no worker"
            );
            let _g = self.gate.lock().unwrap_or_else(|e| e.into_inner());
            self.ran.fetch_or(1 << w, Ordering::Relaxed);
        }
    }

    /// `start` returns while the job runs (the caller is not a worker), the job runs on every
    /// worker, and its end wakes the waker once.
    #[test]
    fn start_returns_at_once_and_the_end_wakes() {
        let (tx, rx) = tdroute_common::ipc::wake_pair().unwrap();
        let pool = WorkerPool::new(2, Some(tx));
        let job = Arc::new(Gated {
            gate: Mutex::new(()),
            ran: AtomicUsize::new(0),
            caller: std::thread::current().id(),
        });
        let held = job.gate.lock().unwrap();
        pool.start(job.clone());
        // The job cannot finish while we hold the gate, yet `start` returned.
        assert!(!pool.is_idle());
        assert_eq!(rx.drain(), 0, "no wake-up before the end");
        drop(held);
        pool.wait_idle();
        assert_eq!(job.ran.load(Ordering::Relaxed), 0b11, "both workers ran it");
        assert!(pool.is_idle());
        assert_eq!(rx.drain(), 1, "one wake-up per job");
    }

    /// Dropping the pool while a job runs does not wait for it, and the job (which owns what
    /// it reads) still finishes on the workers.
    #[test]
    fn a_drop_during_a_job_neither_waits_nor_cuts_it_short() {
        let pool = WorkerPool::new(2, None);
        let job = Arc::new(Gated {
            gate: Mutex::new(()),
            ran: AtomicUsize::new(0),
            caller: std::thread::current().id(),
        });
        let held = job.gate.lock().unwrap();
        pool.start(job.clone());
        drop(pool); // returns although the job cannot finish yet
        assert_eq!(job.ran.load(Ordering::Relaxed), 0);
        drop(held);
        let t = std::time::Instant::now();
        while job.ran.load(Ordering::Relaxed) != 0b11 {
            assert!(t.elapsed().as_secs() < 20, "the job never finished");
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
    }
}
