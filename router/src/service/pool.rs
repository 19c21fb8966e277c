//! A persistent pool of replanning workers: threads are spawned once at start, and each
//! snapshot's replanning is one `run` that borrows its job (no spawn, no allocation per run).

use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

type Job = dyn Fn(usize) + Sync;

#[derive(Clone, Copy)]
struct JobPtr(*const Job); // 'static only nominally: see `run`
                           // SAFETY: the pointee is `Sync`, and `run` keeps it alive until every worker is done with it.
unsafe impl Send for JobPtr {}

struct State {
    epoch: u64,
    job: Option<JobPtr>,
    busy: usize,
    shutdown: bool,
}

struct Shared {
    state: Mutex<State>,
    start: Condvar,
    done: Condvar,
}

/// `workers()` workers: the calling thread is worker 0, the others are threads of the pool.
pub struct WorkerPool {
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
}

impl WorkerPool {
    /// A pool of `workers` (>= 1) workers, spawning `workers - 1` threads.
    pub fn new(workers: usize) -> Self {
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                epoch: 0,
                job: None,
                busy: 0,
                shutdown: false,
            }),
            start: Condvar::new(),
            done: Condvar::new(),
        });
        let threads = (1..workers.max(1))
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
        self.threads.len() + 1
    }

    /// Runs `job(w)` once on every worker `w` in `0..workers()`, in parallel, and returns when
    /// all are done. The job typically pulls chunks of work off an atomic counter.
    pub fn run<'j>(&self, job: &'j (dyn Fn(usize) + Sync + 'j)) {
        if self.threads.is_empty() {
            job(0);
            return;
        }
        // SAFETY: only the lifetime is erased; we wait below until no worker uses it.
        let ptr: *const Job =
            unsafe { std::mem::transmute::<&'j (dyn Fn(usize) + Sync + 'j), &'static Job>(job) };
        {
            let mut st = self.shared.state.lock().unwrap_or_else(|e| e.into_inner());
            st.job = Some(JobPtr(ptr));
            st.epoch += 1;
            st.busy = self.threads.len();
            self.shared.start.notify_all();
        }
        // A panic here must still wait for the workers before unwinding frees the job.
        let mine = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| job(0)));
        let mut st = self.shared.state.lock().unwrap_or_else(|e| e.into_inner());
        while st.busy > 0 {
            st = self.shared.done.wait(st).unwrap_or_else(|e| e.into_inner());
        }
        st.job = None;
        drop(st);
        if let Err(p) = mine {
            std::panic::resume_unwind(p);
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
            if st.shutdown {
                return;
            }
            seen = st.epoch;
            st.job.expect("a job is set with each epoch")
        };
        // SAFETY: `run` keeps the job alive until `busy` reaches 0, which needs us below.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| unsafe { (*job.0)(w) }));
        if r.is_err() {
            eprintln!("error: replanning worker {w} panicked (its routes keep their old plan)");
        }
        let mut st = sh.state.lock().unwrap_or_else(|e| e.into_inner());
        st.busy -= 1;
        if st.busy == 0 {
            sh.done.notify_one();
        }
    }
}

impl Drop for WorkerPool {
    fn drop(&mut self) {
        {
            let mut st = self.shared.state.lock().unwrap_or_else(|e| e.into_inner());
            st.shutdown = true;
            self.shared.start.notify_all();
        }
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn the_pool_threads_take_part() {
        let pool = WorkerPool::new(2);
        let next = AtomicUsize::new(0);
        let by = [AtomicUsize::new(0), AtomicUsize::new(0)];
        pool.run(&|w| {
            if w == 0 {
                // Leave the work to the pool thread until it has done some (however loaded the
                // machine is), then join in.
                let until = std::time::Instant::now() + std::time::Duration::from_secs(20);
                while by[1].load(Ordering::Relaxed) == 0 && std::time::Instant::now() < until {
                    std::thread::sleep(std::time::Duration::from_millis(1));
                }
            }
            while next.fetch_add(1, Ordering::Relaxed) < 40 {
                by[w].fetch_add(1, Ordering::Relaxed);
            }
        });
        let (a, b) = (by[0].load(Ordering::Relaxed), by[1].load(Ordering::Relaxed));
        assert_eq!(a + b, 40);
        assert!(b > 0, "the pool thread ran items: {a} {b}");
    }

    #[test]
    fn every_item_is_done_exactly_once_per_run() {
        for workers in [1, 2, 4] {
            let pool = WorkerPool::new(workers);
            assert_eq!(pool.workers(), workers);
            for round in 0..50 {
                let hits: Vec<AtomicUsize> = (0..1000).map(|_| AtomicUsize::new(0)).collect();
                let next = AtomicUsize::new(0);
                let used = AtomicUsize::new(0);
                pool.run(&|w| {
                    used.fetch_or(1 << w, Ordering::Relaxed);
                    loop {
                        let i = next.fetch_add(7, Ordering::Relaxed);
                        if i >= hits.len() {
                            break;
                        }
                        for h in &hits[i..(i + 7).min(hits.len())] {
                            h.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                });
                assert!(
                    hits.iter().all(|h| h.load(Ordering::Relaxed) == 1),
                    "round {round}"
                );
                assert!(
                    used.load(Ordering::Relaxed) & 1 == 1,
                    "worker 0 is the caller"
                );
            }
        }
    }
}
