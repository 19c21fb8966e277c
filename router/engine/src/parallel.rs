//! Where a preparation's parallel parts run: the caller's own workers ([`Parallel`]), or the
//! calling thread ([`Serial`]). The engine starts no threads of its own (a real-time service
//! owns its threads and their priorities), so a caller that wants the per-snapshot work spread
//! passes its pool in.

use std::sync::Mutex;

/// Most workers a preparation spreads over (more are left idle). The per-worker pieces of one
/// run are a fixed-capacity list of this many (`parts`), so preparing a snapshot allocates no
/// list of them.
pub const MAX_WORKERS: usize = 16;

/// Where a preparation runs its parallel parts: a pool's workers, or the caller ([`Serial`]).
///
/// The engine's per-snapshot preparation has two big parts (the scan of the payload and the
/// past-the-horizon landmarks' Dijkstra runs, docs/ROUTING.md); each is split into
/// `workers()` pieces that `run` executes.
pub trait Parallel: Sync {
    /// How many workers [`Self::run`] runs the job on (at least 1 is assumed).
    fn workers(&self) -> usize;
    /// Runs `job(w)` for every `w` in `0..self.workers()` and returns when all are done.
    fn run(&self, job: &(dyn Fn(usize) + Sync));
}

/// Everything on the calling thread: for a caller with no pool (the CLI, tests, a library
/// user on one thread).
pub struct Serial;

impl Parallel for Serial {
    fn workers(&self) -> usize {
        1
    }
    fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        job(0)
    }
}

/// The first `N` pieces of `it`, one per worker or task, each behind its own lock so the
/// workers of [`Parallel::run`] can take theirs: worker `w` takes piece `w` (absent if `it` had
/// fewer). A fixed-capacity list: no allocation per snapshot.
pub(crate) fn parts<const N: usize, I: Iterator>(it: I) -> heapless::Vec<Mutex<I::Item>, N> {
    // `take(N)`: collecting more than `N` would panic.
    it.take(N).map(Mutex::new).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_keeps_the_first_n_pieces_in_order() {
        let p = parts::<3, _>(10..20);
        let got: Vec<i32> = p.iter().map(|m| *m.lock().unwrap()).collect();
        assert_eq!(got, [10, 11, 12]);
        assert_eq!(parts::<3, _>(0..2).len(), 2, "fewer pieces than workers");
    }
}
