//! The snapshot preparer: one thread of the router that checks a received snapshot's
//! summaries and prepares it (`tdroute_engine::Prepared`), so that the event-loop thread never
//! does that bulk work and answers route requests on the snapshot in use meanwhile.
//!
//! The event loop hands over one snapshot at a time with the spare tables to build into
//! ([`Preparer::submit`]), goes on serving, and takes the result when the preparer wakes it
//! ([`Preparer::try_take`]). The preparation's parallel parts run on the replanning pool,
//! which is idle then: a snapshot is only submitted between passes and block checks, and none
//! starts before its result is taken (`core.rs`). Nothing here allocates once the thread runs:
//! the job and its result move through one slot allocated at start.
//!
//! Like the pool's workers, the thread owns (through `Arc`s) everything it reads, so dropping
//! the core while a preparation runs does not wait for it and cannot free memory under it:
//! the thread finishes, drops what it held and exits.

use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;

use tdroute_common::clock::now_ns;
use tdroute_common::snapshot::{Expected, SnapshotError, Validated};
use tdroute_engine::{Prepared, RoutingNetwork, SpareTables};

use super::holder::SnapshotHolder;
use super::pool::WorkerPool;

/// What the preparer produced from a submitted snapshot.
pub(crate) struct Ready<H: SnapshotHolder> {
    /// The prepared snapshot, or why it was refused (its summaries failed, or, `None`, the
    /// check or the preparation panicked: a bug, reported on stderr). A refused snapshot's tables come
    /// back in `spare`.
    pub(crate) result: Result<Prepared<H>, Option<SnapshotError>>,
    pub(crate) spare: Option<SpareTables>,
    /// CLOCK_MONOTONIC ns when the check began and when the summaries had been checked.
    pub(crate) started_ns: u64,
    pub(crate) checked_ns: u64,
}

struct Job<H: SnapshotHolder> {
    holder: H,
    spare: SpareTables,
}

/// What the thread is handed. Not boxed: it moves through the one slot without allocating.
#[allow(clippy::large_enum_variant)]
enum Work<H: SnapshotHolder> {
    Prepare(Job<H>),
    /// Run once on the thread (at set-up: the real-time profile binds and schedules it).
    Call(Box<dyn FnOnce() + Send>),
}

struct State<H: SnapshotHolder> {
    work: Option<Work<H>>,
    /// Calls run so far ([`Preparer::call`]).
    calls: u64,
    ready: Option<Ready<H>>,
    /// A job was submitted and its result not taken yet.
    busy: bool,
    shutdown: bool,
}

struct Shared<H: SnapshotHolder> {
    state: Mutex<State<H>>,
    /// Signals a new job (to the thread) and a result (to [`Preparer::wait`]).
    changed: Condvar,
    /// Held by the thread while it checks and prepares; a test holds it to slow a preparation
    /// down ([`Preparer::gate`]).
    gate: Arc<Mutex<()>>,
}

impl<H: SnapshotHolder> Shared<H> {
    fn lock(&self) -> MutexGuard<'_, State<H>> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The preparer thread and its hand-over slot.
pub(crate) struct Preparer<H: SnapshotHolder> {
    shared: Arc<Shared<H>>,
    thread: Option<JoinHandle<()>>,
}

impl<H: SnapshotHolder> Preparer<H> {
    /// Starts the thread. Snapshots are checked against `expected` and prepared for `rn`, the
    /// parallel parts on `pool`, whose waker (if any) is woken when a result is ready.
    ///
    /// # Panics
    /// If the operating system refuses to start a thread (at start-up only).
    pub(crate) fn new(rn: Arc<RoutingNetwork>, expected: Expected, pool: Arc<WorkerPool>) -> Self {
        let shared = Arc::new(Shared {
            state: Mutex::new(State {
                work: None,
                calls: 0,
                ready: None,
                busy: false,
                shutdown: false,
            }),
            changed: Condvar::new(),
            gate: Arc::new(Mutex::new(())),
        });
        let sh = shared.clone();
        let thread = std::thread::Builder::new()
            .name("prepare".into())
            .spawn(move || run(&sh, &rn, &expected, &pool))
            .expect("spawn the snapshot preparer");
        Preparer {
            shared,
            thread: Some(thread),
        }
    }

    /// Hands `holder` over to be checked and prepared into `spare`; returns at once. The
    /// caller submits one at a time and takes its result before the next (`core.rs`).
    pub(crate) fn submit(&self, holder: H, spare: SpareTables) {
        let mut st = self.shared.lock();
        debug_assert!(!st.busy && st.work.is_none(), "one snapshot at a time");
        st.work = Some(Work::Prepare(Job { holder, spare }));
        st.busy = true;
        self.shared.changed.notify_all();
    }

    /// The result, if the preparation has ended (never blocks).
    pub(crate) fn try_take(&self) -> Option<Ready<H>> {
        let mut st = self.shared.lock();
        let r = st.ready.take();
        if r.is_some() {
            st.busy = false;
        }
        r
    }

    /// Blocks until the submitted snapshot's result is ready and returns it (`None`: nothing
    /// was submitted).
    pub(crate) fn wait(&self) -> Option<Ready<H>> {
        let mut st = self.shared.lock();
        loop {
            if let Some(r) = st.ready.take() {
                st.busy = false;
                return Some(r);
            }
            if !st.busy {
                return None;
            }
            st = self
                .shared
                .changed
                .wait(st)
                .unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Runs `f` on the preparer's thread and returns when it has run (set-up only: not while a
    /// snapshot is being prepared).
    pub(crate) fn call(&self, f: Box<dyn FnOnce() + Send>) {
        let mut st = self.shared.lock();
        debug_assert!(!st.busy && st.work.is_none(), "between preparations only");
        let target = st.calls + 1;
        st.work = Some(Work::Call(f));
        self.shared.changed.notify_all();
        while st.calls < target {
            st = self
                .shared
                .changed
                .wait(st)
                .unwrap_or_else(|e| e.into_inner());
        }
    }

    /// The lock the thread holds while it works: holding it stalls the next preparation at its
    /// start (tests show with it that requests never wait for a preparation).
    pub(crate) fn gate(&self) -> Arc<Mutex<()>> {
        self.shared.gate.clone()
    }
}

impl<H: SnapshotHolder> Drop for Preparer<H> {
    /// Tells the thread to exit: joined if idle; if it is preparing, it finishes on what it
    /// owns and exits on its own, so a drop never waits for a preparation.
    fn drop(&mut self) {
        let busy = {
            let mut st = self.shared.lock();
            st.shutdown = true;
            self.shared.changed.notify_all();
            st.work.is_some() || (st.busy && st.ready.is_none())
        };
        if let Some(t) = self.thread.take().filter(|_| !busy) {
            let _ = t.join();
        }
    }
}

fn run<H: SnapshotHolder>(
    sh: &Shared<H>,
    rn: &Arc<RoutingNetwork>,
    expected: &Expected,
    pool: &WorkerPool,
) {
    loop {
        let work = {
            let mut st = sh.lock();
            loop {
                if let Some(w) = st.work.take() {
                    break w;
                }
                if st.shutdown {
                    return;
                }
                st = sh.changed.wait(st).unwrap_or_else(|e| e.into_inner());
            }
        };
        let job = match work {
            Work::Prepare(job) => job,
            Work::Call(f) => {
                if std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).is_err() {
                    eprintln!("error: a set-up call on the snapshot preparer panicked");
                }
                let mut st = sh.lock();
                st.calls += 1;
                sh.changed.notify_all();
                continue;
            }
        };
        let ready = {
            let _gate = sh.gate.lock().unwrap_or_else(|e| e.into_inner());
            // A panic anywhere in the check or the preparation (a bug) still produces a result,
            // so whoever waits for it never hangs; the snapshot is dropped.
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                prepare(job, rn, expected, pool)
            }))
            .unwrap_or_else(|_| {
                eprintln!("error: a snapshot check or preparation panicked (the one in use stays)");
                let now = now_ns();
                Ready {
                    result: Err(None),
                    spare: None,
                    started_ns: now,
                    checked_ns: now,
                }
            })
        };
        let mut st = sh.lock();
        st.ready = Some(ready);
        sh.changed.notify_all();
        drop(st);
        pool.wake();
    }
}

/// Checks the summaries (`O(arcs)`; the blocks are the workers' after use) and prepares.
fn prepare<H: SnapshotHolder>(
    job: Job<H>,
    rn: &Arc<RoutingNetwork>,
    expected: &Expected,
    pool: &WorkerPool,
) -> Ready<H> {
    let Job { holder, spare } = job;
    let started_ns = now_ns();
    let valid = match Validated::usable(holder, expected) {
        Ok(v) => v,
        Err(e) => {
            let now = now_ns();
            return Ready {
                result: Err(Some(e)),
                spare: Some(spare),
                started_ns,
                checked_ns: now,
            };
        }
    };
    let checked_ns = now_ns();
    // Validated against this network's `expected`: cannot be refused as another network's.
    let result = Prepared::from_parts(rn.clone(), spare, valid, pool).map_err(Some);
    Ready {
        result,
        spare: None,
        started_ns,
        checked_ns,
    }
}
