//! Settings of a running router, fixed at start.

use std::time::Duration;

/// What `tdroute-router run` was started with (docs/CLI.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServiceConfig {
    /// Routes that may be kept active at once; every slot is allocated at start.
    pub capacity: usize,
    /// Expected wall-clock time between two snapshots.
    pub period: Duration,
    /// The snapshot in use is stale once no new one was accepted for `stale_after * period`.
    pub stale_after: f64,
    /// Replanning deadline: snapshot received -> last replan update published.
    pub deadline: Duration,
    /// Replanning worker threads, spawned once at start. The event-loop thread is not one of
    /// them: it answers requests while they replan.
    pub threads: usize,
    /// Clients connected at once, each allowed to track routes: sizes the route, status and
    /// replan services and their events (docs/WIRE.md, QoS).
    pub max_clients: usize,
    /// Admission control (docs/CLI.md): a tracked route is refused (status `capacity`) when
    /// the predicted pass would exceed `deadline`. Off in [`Default`] (library users, tests and
    /// benches track what they ask for); `tdroute-router run` turns it on unless
    /// `--no-admission`.
    pub admission: bool,
    /// A pass that runs late stops taking routes at the deadline (less a margin) and carries
    /// the rest to the next pass, counted; routes are taken most urgent first either way. Off
    /// in [`Default`] (every pass replans every route); on in `tdroute-router run` unless
    /// `--no-admission`.
    pub cut_late_passes: bool,
}

impl Default for ServiceConfig {
    fn default() -> Self {
        ServiceConfig {
            capacity: 2048,
            period: Duration::from_secs(1),
            stale_after: 3.0,
            deadline: Duration::from_millis(50),
            threads: 2,
            max_clients: tdroute_common::ipc::DEFAULT_MAX_CLIENTS,
            admission: false,
            cut_late_passes: false,
        }
    }
}

impl ServiceConfig {
    /// `stale_after * period` in ns.
    pub fn stale_ns(&self) -> u64 {
        (self.period.as_secs_f64() * self.stale_after * 1e9) as u64
    }

    /// Checks the numbers a user typed; the message names the option.
    pub fn check(&self) -> Result<(), String> {
        if self.capacity == 0 || self.capacity > u32::MAX as usize {
            return Err(format!(
                "--capacity {}: expected 1..=4294967295",
                self.capacity
            ));
        }
        if self.period.is_zero() {
            return Err("--period: expected a positive number of seconds".into());
        }
        if !(self.stale_after.is_finite() && self.stale_after > 0.0) {
            return Err(format!(
                "--stale-after {}: expected a positive number",
                self.stale_after
            ));
        }
        let max = tdroute_common::ipc::MAX_CLIENTS_LIMIT;
        if self.max_clients == 0 || self.max_clients > max {
            return Err(format!(
                "--max-clients {}: expected 1..={max}",
                self.max_clients
            ));
        }
        if self.threads == 0 || self.threads > 64 {
            return Err(format!("--threads {}: expected 1..=64", self.threads));
        }
        Ok(())
    }
}
