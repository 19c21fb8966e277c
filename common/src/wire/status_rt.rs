//! The real-time and admission part of the router status ([`super::RouterStatus::realtime`]):
//! what of the real-time profile is in force, the faults and allocations of the steady state,
//! and the replanning capacity the router admits tracked routes against (docs/WIRE.md,
//! "Router status"; docs/CLI.md, "Real-time profile" and "Admission").

use iceoryx2::prelude::ZeroCopySend;

/// Threads [`RealtimeStatus::threads`] lists: the event loop and the first 15 workers.
pub const MAX_STATUS_THREADS: usize = 16;

/// Bits of [`RealtimeStatus::flags`].
pub mod rt_flags {
    /// Some part of the real-time profile was asked for.
    pub const REQUESTED: u32 = 1 << 0;
    /// Some part was refused and the router runs without it (`--rt-best-effort`).
    pub const DEGRADED: u32 = 1 << 1;
    /// Locking memory was asked for.
    pub const LOCK_ASKED: u32 = 1 << 2;
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` is in force.
    pub const LOCKED: u32 = 1 << 3;
    /// Locking memory was refused.
    pub const MEMORY_REFUSED: u32 = 1 << 4;
    /// A thread's `SCHED_FIFO` priority was refused.
    pub const PRIORITY_REFUSED: u32 = 1 << 5;
    /// A thread's CPU list was refused.
    pub const AFFINITY_REFUSED: u32 = 1 << 6;
}

/// Values of [`ThreadSched::role`].
pub mod thread_role {
    /// The event loop (ports, requests, publishing).
    pub const EVENT_LOOP: u32 = 0;
    /// A replanning worker (`replan-N`, N = [`super::ThreadSched::index`]).
    pub const WORKER: u32 = 1;
    /// The snapshot preparer (`prepare`: checks and prepares snapshots off the event loop).
    pub const PREPARE: u32 = 2;

    /// Stable short name of a role.
    pub fn name(role: u32) -> &'static str {
        match role {
            EVENT_LOOP => "event_loop",
            WORKER => "worker",
            PREPARE => "prepare",
            _ => "unknown",
        }
    }
}

/// Values of [`RealtimeStatus::capacity_basis`].
pub mod capacity_basis {
    /// Nothing measured yet: tracked routes are admitted up to the slots.
    pub const NONE: u32 = 0;
    /// Estimated from the searches that tracked the routes (a full search costs at least a
    /// replan that starts from the old plan).
    pub const TRACKING: u32 = 1;
    /// Measured on the replanning passes so far.
    pub const PASSES: u32 = 2;
}

/// One thread's scheduling as the kernel reported it after the profile was applied. 24 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("tdroute::ThreadSched")]
pub struct ThreadSched {
    /// One of [`thread_role`].
    pub role: u32,
    /// Worker number (0 for the event loop).
    pub index: u32,
    /// Linux scheduling policy number: 0 `SCHED_OTHER`, 1 `SCHED_FIFO`, 2 `SCHED_RR`, ...
    pub policy: u32,
    /// Real-time priority (0 in the normal classes).
    pub priority: u32,
    /// CPUs the thread may run on: bit `i` is CPU `i` (CPUs from 64 on are not shown).
    pub cpu_mask: u64,
}

/// The real-time profile in force, the steady state's faults and allocations, and admission
/// control. 472 bytes, no implicit padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("tdroute::RealtimeStatus")]
pub struct RealtimeStatus {
    /// Bits of [`rt_flags`].
    pub flags: u32,
    /// Entries of `threads` in use (event loop first, then the workers in order).
    pub n_threads: u32,
    /// Per thread, as the kernel reported it after the profile was applied.
    pub threads: [ThreadSched; MAX_STATUS_THREADS],
    /// Bytes locked in memory (`VmLck`) when this status was filled.
    pub locked_bytes: u64,
    /// CLOCK_MONOTONIC (ns) when the steady state began (the end of the first replanning
    /// pass); 0: not yet. The three counters below count from then.
    pub steady_since_ns: u64,
    /// Minor page faults of the router process in the steady state.
    pub steady_minor_faults: u64,
    /// Major page faults of the router process in the steady state.
    pub steady_major_faults: u64,
    /// Heap allocations of the router process in the steady state; `u64::MAX`: not counted
    /// (a binary without the counting allocator).
    pub steady_allocations: u64,
    /// Predicted wall time (ns) one more tracked route adds to a replanning pass; 0: unknown.
    pub replan_ns_per_route: u64,
    /// Tracked routes a pass is predicted to replan within the deadline (`u32::MAX`: not yet
    /// known, admitted up to the slots).
    pub route_capacity: u32,
    /// Where `replan_ns_per_route` comes from: one of [`capacity_basis`].
    pub capacity_basis: u32,
    /// Tracked-route requests refused with status `capacity` (the pass would miss the deadline).
    pub capacity_refusals: u64,
    /// Passes cut at the deadline: the routes not reached were carried to the next pass.
    pub late_passes: u64,
    /// Routes carried to the next pass by late passes (each counted once per pass).
    pub routes_carried: u64,
}

const _: () = assert!(std::mem::size_of::<ThreadSched>() == 24);
const _: () = assert!(std::mem::size_of::<RealtimeStatus>() == 472);

impl ThreadSched {
    /// `role` thread number `index` in `state` (CPUs from 64 on are left out of the mask).
    pub fn of(role: u32, index: u32, state: &crate::realtime::ThreadState) -> Self {
        ThreadSched {
            role,
            index,
            policy: state.policy,
            priority: state.priority,
            cpu_mask: state
                .cpus
                .iter()
                .filter(|&&c| c < 64)
                .fold(0u64, |m, &c| m | (1u64 << c)),
        }
    }

    /// The CPUs of `cpu_mask`, ascending.
    pub fn cpus(&self) -> Vec<usize> {
        (0..64)
            .filter(|c| self.cpu_mask & (1u64 << c) != 0)
            .collect()
    }
}

impl RealtimeStatus {
    /// The listed threads.
    pub fn threads(&self) -> &[ThreadSched] {
        &self.threads[..(self.n_threads as usize).min(MAX_STATUS_THREADS)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::realtime::ThreadState;

    #[test]
    fn a_thread_state_becomes_a_mask_and_back() {
        let st = ThreadState {
            policy: crate::realtime::POLICY_FIFO,
            priority: 80,
            cpus: vec![0, 2, 63, 64, 1000],
        };
        let t = ThreadSched::of(thread_role::WORKER, 3, &st);
        assert_eq!(t.cpu_mask, 1 | 4 | (1 << 63));
        assert_eq!(t.cpus(), vec![0, 2, 63]);
        assert_eq!((t.policy, t.priority, t.index), (1, 80, 3));
        assert_eq!(thread_role::name(t.role), "worker");
        let mut s = RealtimeStatus {
            n_threads: 99,
            ..Default::default()
        };
        assert_eq!(s.threads().len(), MAX_STATUS_THREADS);
        s.n_threads = 1;
        assert_eq!(s.threads().len(), 1);
    }
}
