//! Counters and per-stage HDR latency histograms, all allocated at start.

use hdrhistogram::Histogram;
use tdroute_common::realtime_profile::Counters;
use tdroute_common::snapshot::Reason;
use tdroute_common::wire::status::stage;
use tdroute_common::wire::status_rt::rt_flags;
use tdroute_common::wire::{LatencySummary, RealtimeStatus, RouterStatus, N_REASONS};

/// Largest latency a histogram records (longer ones saturate to it): one hour.
const MAX_NS: u64 = 3_600_000_000_000;

/// What the router counts; copied into [`RouterStatus`] on request.
pub struct Stats {
    hist: Vec<Histogram<u64>>,
    /// Snapshots that passed validation (a withdrawn one moves to `rejected`).
    pub accepted: u64,
    /// Snapshots withdrawn after use began: a block check failed (also in `rejected`).
    pub withdrawn: u64,
    /// Snapshots refused, per [`Reason`] (its number is the index).
    pub rejected: [u64; N_REASONS],
    /// Route requests answered (any status).
    pub requests_answered: u64,
    /// Route requests answered with a status other than OK.
    pub requests_failed: u64,
    /// Replan updates sent.
    pub updates_published: u64,
    /// Replan updates that could not be sent (no free sample, port error).
    pub publish_failures: u64,
    /// Passes whose last update came later than the deadline after the snapshot arrived (and
    /// superseded snapshots).
    pub deadline_misses: u64,
    /// Valid snapshots dropped, before their replanning pass started, for a newer one (also
    /// counted in `deadline_misses`; see `core.rs`). Logged, not in the wire status.
    pub superseded: u64,
    /// Times the snapshot in use turned stale.
    pub stale_events: u64,
    /// Tracked routes cancelled by their owner.
    pub routes_cancelled: u64,
    /// Tracked routes dropped because their client disconnected.
    pub routes_expired: u64,
    /// Tracked routes that finished (arrived) or could no longer be computed.
    pub routes_finished: u64,
    /// The real-time profile as applied at start (flags and threads; the steady-state and
    /// admission fields are filled on request). Set by `tdroute-router run`.
    pub realtime: RealtimeStatus,
    /// Tracked-route requests refused with status `capacity`.
    pub capacity_refusals: u64,
    /// Passes cut at the deadline.
    pub late_passes: u64,
    /// Routes late passes did not reach (carried to the next pass).
    pub routes_carried: u64,
    /// When the steady state began and the counters then.
    steady: Option<(u64, Counters)>,
}

impl Default for Stats {
    fn default() -> Self {
        Self::new()
    }
}

impl Stats {
    /// All zero, the histograms allocated (once: recording never allocates).
    pub fn new() -> Self {
        Stats {
            // 3 significant digits, 1 ns .. 1 h: fixed size, recording never allocates.
            hist: (0..stage::COUNT)
                .map(|_| Histogram::new_with_bounds(1, MAX_NS, 3).expect("valid bounds"))
                .collect(),
            accepted: 0,
            withdrawn: 0,
            rejected: [0; N_REASONS],
            requests_answered: 0,
            requests_failed: 0,
            updates_published: 0,
            publish_failures: 0,
            deadline_misses: 0,
            superseded: 0,
            stale_events: 0,
            routes_cancelled: 0,
            routes_expired: 0,
            routes_finished: 0,
            realtime: RealtimeStatus::default(),
            capacity_refusals: 0,
            late_passes: 0,
            routes_carried: 0,
            steady: None,
        }
    }

    /// Marks the start of the steady state at `now_ns` (once; later calls do nothing): page
    /// faults and allocations in the status count from here. The core calls it when its first
    /// replanning pass ends, so start-up, the first snapshot's mapping and preparation are not
    /// counted.
    pub fn mark_steady(&mut self, now_ns: u64) {
        if self.steady.is_some() {
            return;
        }
        if self.realtime.flags & rt_flags::LOCKED != 0 {
            // Read before the baseline: reading /proc allocates.
            self.realtime.locked_bytes = tdroute_common::realtime::locked_bytes();
        }
        self.steady = Some((now_ns.max(1), Counters::now()));
    }

    /// When the steady state began (CLOCK_MONOTONIC ns), if it has.
    pub fn steady_since_ns(&self) -> Option<u64> {
        self.steady.map(|(t, _)| t)
    }

    /// Records `ns` for stage `s` (index of [`stage`]).
    pub fn record(&mut self, s: usize, ns: u64) {
        self.hist[s].saturating_record(ns.max(1));
    }

    /// Counts a refused snapshot.
    pub fn reject(&mut self, reason: Reason) {
        self.rejected[reason as usize] += 1;
    }

    /// Count and quantiles of stage `s`, as the status reports them.
    pub fn summary(&self, s: usize) -> LatencySummary {
        let h = &self.hist[s];
        if h.is_empty() {
            return LatencySummary::default();
        }
        LatencySummary {
            count: h.len(),
            p50_ns: h.value_at_quantile(0.5),
            p90_ns: h.value_at_quantile(0.9),
            p99_ns: h.value_at_quantile(0.99),
            p999_ns: h.value_at_quantile(0.999),
            max_ns: h.max(),
        }
    }

    /// Fills the counter and latency fields of `out` (the caller fills the snapshot fields).
    pub fn fill(&self, out: &mut RouterStatus) {
        out.snapshots_accepted = self.accepted;
        out.snapshots_rejected = self.rejected;
        out.requests_answered = self.requests_answered;
        out.requests_failed = self.requests_failed;
        out.updates_published = self.updates_published;
        out.deadline_misses = self.deadline_misses;
        out.stale_events = self.stale_events;
        out.publish_failures = self.publish_failures;
        out.routes_cancelled = self.routes_cancelled;
        out.routes_expired = self.routes_expired;
        out.routes_finished = self.routes_finished;
        out.snapshots_superseded = self.superseded;
        out.snapshots_withdrawn = self.withdrawn;
        self.fill_realtime(&mut out.realtime);
        for s in 0..stage::COUNT {
            out.latency[s] = self.summary(s);
        }
    }
}

impl Stats {
    /// The real-time block: the profile, the steady-state counters (a `getrusage` call, no
    /// allocation) and the admission counters; the core adds its capacity estimate.
    fn fill_realtime(&self, rt: &mut RealtimeStatus) {
        *rt = self.realtime;
        if let Some((since, base)) = &self.steady {
            let d = Counters::now().since(base);
            rt.steady_since_ns = *since;
            rt.steady_minor_faults = d.minor_faults;
            rt.steady_major_faults = d.major_faults;
            // Nothing counted at all: the counting allocator is not this binary's allocator.
            rt.steady_allocations = if tdroute_common::alloc_count::all_threads() == 0 {
                u64::MAX
            } else {
                d.allocations
            };
        }
        rt.capacity_refusals = self.capacity_refusals;
        rt.late_passes = self.late_passes;
        rt.routes_carried = self.routes_carried;
        rt.route_capacity = u32::MAX;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_follow_the_samples() {
        let mut st = Stats::new();
        assert_eq!(st.summary(stage::REPLAN).count, 0);
        for v in 1..=1000u64 {
            st.record(stage::REPLAN, v * 1000);
        }
        st.record(stage::REPLAN, u64::MAX); // saturates, no panic
        let s = st.summary(stage::REPLAN);
        assert_eq!(s.count, 1001);
        assert!((495_000..=505_000).contains(&s.p50_ns), "{s:?}");
        assert!((985_000..=995_000).contains(&s.p99_ns), "{s:?}");
        assert!(s.max_ns >= MAX_NS - MAX_NS / 500, "{s:?}");
        let mut out = RouterStatus::default();
        st.reject(Reason::Checksum);
        (st.stale_events, st.publish_failures, st.routes_cancelled) = (2, 3, 4);
        (st.routes_expired, st.routes_finished) = (5, 6);
        st.fill(&mut out);
        assert_eq!(out.rejected(Reason::Checksum), 1);
        assert_eq!(
            (out.stale_events, out.publish_failures, out.routes_cancelled),
            (2, 3, 4)
        );
        assert_eq!((out.routes_expired, out.routes_finished), (5, 6));
        assert_eq!(out.latency[stage::REPLAN], s);
    }

    #[test]
    fn the_steady_state_starts_once_and_counts_from_there() {
        let mut st = Stats::new();
        let mut out = RouterStatus::default();
        st.fill(&mut out);
        assert_eq!(
            out.realtime.steady_since_ns, 0,
            "not steady before the mark"
        );
        st.mark_steady(1234);
        st.mark_steady(9999); // the first mark stays
        assert_eq!(st.steady_since_ns(), Some(1234));
        // Fault fresh pages in after the mark: counted.
        let v = std::hint::black_box(vec![1u8; 4 << 20]);
        (st.capacity_refusals, st.late_passes, st.routes_carried) = (7, 8, 9);
        st.realtime.flags = rt_flags::REQUESTED;
        st.fill(&mut out);
        drop(v);
        let rt = &out.realtime;
        assert_eq!(rt.steady_since_ns, 1234);
        assert!(rt.steady_minor_faults > 0, "{rt:?}");
        // This test binary does not install the counting allocator.
        assert_eq!(rt.steady_allocations, u64::MAX);
        assert_eq!(
            (rt.capacity_refusals, rt.late_passes, rt.routes_carried),
            (7, 8, 9)
        );
        assert_eq!(rt.flags, rt_flags::REQUESTED);
        assert_eq!(rt.route_capacity, u32::MAX, "the core fills the estimate");
    }
}
