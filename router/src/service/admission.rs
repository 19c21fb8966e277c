//! Admission control: the replanning deadline as a contract (docs/CLI.md, "Admission
//! control"). The router predicts how long a pass over `n` tracked routes takes,
//!
//! ```text
//! predicted(n) = fixed + n * per_route
//! ```
//!
//! and refuses to track one more route (status `capacity`) when `predicted(tracked + 1)`
//! exceeds the deadline. `fixed` is the part of a pass that does not grow with the routes
//! (snapshot received -> the first worker began: validation, preparation and waking the
//! threads; and the last worker's end -> the last update published: waking the event loop),
//! the **largest of the last [`WINDOW`] passes** that replanned a route. `per_route` is the
//! workers' wall time, from the first one's start to the last one's end, per route replanned,
//! over the same passes: the larger of their total time over their total
//! routes and the largest single ratio among passes of at least [`MIN_ROUTES`] routes. A
//! conservative estimate that follows the load within a few snapshots and never rests on one
//! lucky pass; and one stall of a few milliseconds in a pass of three routes (the VM's, or a
//! preemption) does not make every route look that expensive, as the largest single ratio
//! would (it cut the built-in demo's capacity to four routes). While the window holds fewer
//! than [`MIN_ROUTES`] routes in all, `per_route` is at least the tracking estimate below: a
//! few replans of routes near their targets say little about what a new route costs.
//!
//! Before any pass has replanned a route, `per_route` is estimated from the searches that
//! tracked the routes (their mean, divided by the worker threads): a replan starts from the old
//! plan and is bounded by its replayed arrival, so it costs about what the full search did or
//! less (the mean, not the largest: one slow search on a loaded machine would otherwise hold
//! the capacity near zero until the first pass). With nothing measured at all, routes are
//! admitted up to the slots.
//!
//! Pure arithmetic, no clock: the core feeds it the times it measured.

use tdroute_common::wire::status_rt::capacity_basis;

/// Passes the estimate looks back on.
pub const WINDOW: usize = 4;

/// Routes a pass needs for its own time per route to count alone (a stall spread over this
/// many routes is a small error per route).
pub const MIN_ROUTES: u64 = 64;

/// One pass as the estimate sees it.
#[derive(Debug, Clone, Copy, Default)]
struct Pass {
    fixed_ns: u64,
    routes_ns: u64,
    routes: u64,
}

/// The estimate and its inputs.
#[derive(Debug, Clone, Default)]
pub struct Admission {
    /// The last passes that replanned a route; ring buffer.
    passes: [Pass; WINDOW],
    n_passes: usize,
    /// Sum (ns) and count of the tracking searches so far: the estimate before any pass.
    tracking_sum_ns: u64,
    tracking_n: u64,
}

impl Admission {
    /// Records a pass: `fixed_ns` the part that does not grow with the routes (see the module
    /// doc), `routes_ns` the workers' wall time, `routes` replanned.
    /// A pass that replanned nothing says nothing about the cost per route.
    pub fn observe_pass(&mut self, fixed_ns: u64, routes_ns: u64, routes: usize) {
        if routes == 0 {
            return;
        }
        self.passes[self.n_passes % WINDOW] = Pass {
            fixed_ns,
            routes_ns,
            routes: routes as u64,
        };
        self.n_passes += 1;
    }

    /// Records the search that tracked a route (ns).
    pub fn observe_tracking(&mut self, compute_ns: u64) {
        self.tracking_sum_ns = self.tracking_sum_ns.saturating_add(compute_ns.max(1));
        self.tracking_n += 1;
    }

    /// Where the estimate comes from (one of [`capacity_basis`]).
    pub fn basis(&self) -> u32 {
        if self.n_passes > 0 {
            capacity_basis::PASSES
        } else if self.tracking_n > 0 {
            capacity_basis::TRACKING
        } else {
            capacity_basis::NONE
        }
    }

    /// `(fixed_ns, per_route_ns)` for a pool of `threads` workers; `None` with nothing measured.
    pub fn estimate(&self, threads: usize) -> Option<(u64, u64)> {
        let k = self.n_passes.min(WINDOW);
        if k > 0 {
            let recent = &self.passes[..k];
            let fixed = recent.iter().map(|p| p.fixed_ns).max().unwrap_or(0);
            let (ns, routes) = recent.iter().fold((0u128, 0u128), |(t, n), p| {
                (t + u128::from(p.routes_ns), n + u128::from(p.routes))
            });
            let overall = ns.div_ceil(routes.max(1)).min(u128::from(u64::MAX)) as u64;
            let largest = recent
                .iter()
                .filter(|p| p.routes >= MIN_ROUTES)
                .map(|p| p.routes_ns.div_ceil(p.routes))
                .max()
                .unwrap_or(0);
            // Fewer routes than that in the whole window say little about a new route (the
            // few replanned may be nearly at their targets): the tracking searches bound it.
            let few = if routes < u128::from(MIN_ROUTES) {
                self.tracking_estimate(threads).unwrap_or(0)
            } else {
                0
            };
            return Some((fixed, overall.max(largest).max(few).max(1)));
        }
        self.tracking_estimate(threads)
            .map(|per_route| (0, per_route))
    }

    /// The mean tracking search divided by the workers; `None` before the first.
    fn tracking_estimate(&self, threads: usize) -> Option<u64> {
        (self.tracking_n > 0).then(|| {
            let mean = self.tracking_sum_ns / self.tracking_n;
            mean.div_ceil(threads.max(1) as u64).max(1)
        })
    }

    /// Tracked routes a pass is predicted to replan within `deadline_ns`; `None` with nothing
    /// measured.
    pub fn capacity(&self, deadline_ns: u64, threads: usize) -> Option<u64> {
        let (fixed, per_route) = self.estimate(threads)?;
        Some(deadline_ns.saturating_sub(fixed) / per_route)
    }

    /// One more tracked route (`tracked` now) keeps the predicted pass within `deadline_ns`.
    pub fn admits(&self, tracked: usize, deadline_ns: u64, threads: usize) -> bool {
        self.capacity(deadline_ns, threads)
            .is_none_or(|cap| (tracked as u64) < cap)
    }

    /// When a pass that started on a snapshot received at `received_ns` stops taking routes:
    /// the deadline minus a margin for publishing what is done, a tenth of the deadline or one
    /// chunk of `chunk` routes' predicted time if longer, at most half the deadline.
    pub fn cutoff_ns(
        &self,
        received_ns: u64,
        deadline_ns: u64,
        threads: usize,
        chunk: usize,
    ) -> u64 {
        let chunk_ns = self
            .estimate(threads)
            .map_or(0, |(_, per_route)| per_route.saturating_mul(chunk as u64));
        let margin = (deadline_ns / 10).max(chunk_ns).min(deadline_ns / 2);
        received_ns.saturating_add(deadline_ns - margin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    #[test]
    fn nothing_measured_admits_everything() {
        let a = Admission::default();
        assert_eq!(a.basis(), capacity_basis::NONE);
        assert_eq!(a.capacity(50 * MS, 2), None);
        assert!(a.admits(usize::MAX, 50 * MS, 2));
    }

    #[test]
    fn tracking_searches_estimate_per_worker() {
        let mut a = Admission::default();
        a.observe_tracking(140_000); // mean 100 us, 2 workers share the pass
        a.observe_tracking(60_000);
        assert_eq!(a.basis(), capacity_basis::TRACKING);
        assert_eq!(a.estimate(2), Some((0, 50_000)));
        assert_eq!(a.capacity(50 * MS, 2), Some(1000));
        assert!(a.admits(999, 50 * MS, 2));
        assert!(!a.admits(1000, 50 * MS, 2), "the 1001st would not fit");
        assert_eq!(a.estimate(0), Some((0, 100_000)), "0 threads counts as 1");
    }

    #[test]
    fn passes_replace_the_tracking_estimate_and_the_worst_recent_pass_counts() {
        let mut a = Admission::default();
        a.observe_tracking(10 * MS);
        a.observe_pass(MS, 9 * MS, 0); // replanned nothing: ignored
        assert_eq!(a.basis(), capacity_basis::TRACKING);
        a.observe_pass(2 * MS, 10 * MS, 100); // 100 us per route
        assert_eq!(a.basis(), capacity_basis::PASSES);
        assert_eq!(a.estimate(2), Some((2 * MS, 100_000)));
        // (50 - 2) ms / 100 us
        assert_eq!(a.capacity(50 * MS, 2), Some(480));
        a.observe_pass(MS, 10 * MS, 200); // cheaper: the worse one still counts
        assert_eq!(a.capacity(50 * MS, 2), Some(480));
        for _ in 0..WINDOW {
            a.observe_pass(MS, 10 * MS, 200);
        }
        // The expensive pass left the window.
        assert_eq!(a.capacity(50 * MS, 2), Some(980));
    }

    #[test]
    fn a_stall_in_a_small_pass_is_spread_over_the_window() {
        let mut a = Admission::default();
        // Three routes; one pass stalled 10 ms, three took 0.3 ms: 10.9 ms over 12 routes.
        a.observe_pass(MS, 10 * MS, 3);
        for _ in 0..3 {
            a.observe_pass(MS, 300_000, 3);
        }
        assert_eq!(a.estimate(2), Some((MS, 908_334)));
        assert_eq!(
            a.capacity(50 * MS, 2),
            Some(53),
            "not 4, as the stalled pass alone says"
        );
        // Cheap replans of a few routes are bounded below by the tracking searches (mean 80
        // us over 2 workers) while the window holds fewer than MIN_ROUTES routes.
        let mut c = Admission::default();
        c.observe_tracking(80_000);
        for _ in 0..WINDOW {
            c.observe_pass(MS, 15_000, 3);
        }
        assert_eq!(c.estimate(2), Some((MS, 40_000)), "not 5 us per route");
        // A large pass counts alone: its 100 us per route beats the window's mean.
        a.observe_pass(MS, 100 * MS, 1000);
        assert_eq!(a.estimate(2).unwrap().1, 100_000);
    }

    #[test]
    fn extremes_neither_overflow_nor_divide_by_zero() {
        let mut a = Admission::default();
        a.observe_pass(u64::MAX, u64::MAX, 1);
        assert_eq!(a.capacity(50 * MS, 2), Some(0));
        assert!(!a.admits(0, 50 * MS, 2));
        let mut b = Admission::default();
        b.observe_pass(0, 0, usize::MAX);
        assert_eq!(b.estimate(1), Some((0, 1)), "at least 1 ns per route");
        assert_eq!(b.capacity(u64::MAX, 1), Some(u64::MAX));
        assert!(a.cutoff_ns(u64::MAX, u64::MAX, 1, 8) == u64::MAX);
    }

    #[test]
    fn the_cutoff_leaves_a_margin_within_the_deadline() {
        let mut a = Admission::default();
        // Nothing measured: a tenth of the deadline.
        assert_eq!(a.cutoff_ns(1000, 50 * MS, 2, 8), 1000 + 45 * MS);
        // A chunk of 8 routes at 1 ms each is longer than a tenth: 8 ms.
        a.observe_pass(0, 100 * MS, 100);
        assert_eq!(a.cutoff_ns(1000, 50 * MS, 2, 8), 1000 + 42 * MS);
        // Never more than half the deadline.
        a.observe_pass(0, 10_000 * MS, 100);
        assert_eq!(a.cutoff_ns(0, 50 * MS, 2, 8), 25 * MS);
    }
}
