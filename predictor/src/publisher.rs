//! The live loop of `tdroute-predictor run` (docs/CLI.md, docs/ARCHITECTURE.md): advance the simulation paced
//! against the wall clock, and every publish period roll the horizon out **straight into a
//! loaned shared-memory sample**, seal it, send it and notify.
//!
//! Why it is shaped like this:
//! - The rollout writes into the iceoryx2 loan (`SnapshotLoan::parts`), never into a buffer of
//!   its own: a 40 MB snapshot is written once, where the routers read it.
//! - `producer_timestamp_ns` is taken after the checksum is computed and right before the send
//!   (`SnapshotLoan::seal`), so "producer timestamp -> router received" is the transport's time,
//!   not the rollout's.
//! - Pacing is by deadline: publish `k` is due at `start + k * period`. A cycle that overruns
//!   its period moves the next deadline to "now" (the next snapshot goes out at once, missed
//!   ones are not made up for), so a slow rollout publishes as fast as it can without piling up.
//! - An optional *router window* (`Pacing::router_window`) keeps the predictor idle for a set
//!   time after each publish, whatever the deadline says: time partitioning, as an ECU schedule
//!   gives a deadline task its slot. A rollout that overruns its period would otherwise start
//!   the next one at once and take a core from the routers' replanning pass on the snapshot
//!   just sent (on a 2-core machine, one of its two workers' cores).
//! - The wait between publishes is a WaitSet over the publisher's `snapshot-event` listener:
//!   it wakes for a late subscriber (which then gets the latest snapshot at once through
//!   `handle_events` -> `update_connections`) and for SIGINT/SIGTERM, and otherwise sleeps.
//!
//! Allocation: after the first publish, a cycle allocates only what iceoryx2 0.10 allocates per
//! loan (one small `Arc`, see `tdroute_common::ipc`), provided the vehicle population stays
//! within the capacity reserved at start ([`LivePublisher::new`]); a population beyond it grows
//! the vehicle arrays (amortised doubling, a handful of times in a run). Logging formats
//! straight into the writer; the histograms have a fixed range. `tests/publish_alloc.rs`
//! counts it.

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use hdrhistogram::Histogram;
use tdroute_common::clock::{elapsed_ns, now_ns};
use tdroute_common::ipc::{IpcError, SnapshotPublisher, Waiter, Wake};
use tdroute_common::SnapshotHeader;

use crate::{Predictor, Simulation};

/// The live loop asks its stop conditions (signal, duration, catch-up budget) every this many
/// simulation steps while catching up.
pub const STEPS_PER_CHECK: u64 = 64;

/// How the per-publish log line is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogFormat {
    /// One human-readable line per publish.
    Text,
    /// One JSON object per line.
    Json,
    /// Nothing per publish (the summary is still available).
    Off,
}

/// Pacing of [`LivePublisher::run`].
#[derive(Debug, Clone, Copy)]
pub struct Pacing {
    /// Simulated seconds per wall-clock second.
    pub speed_factor: f64,
    /// Wall time between publishes.
    pub publish_period: Duration,
    /// Stop after this much wall time (`None`: until SIGINT/SIGTERM), counted from `start`.
    pub duration: Option<Duration>,
    /// When `duration` starts counting (`None`: when [`LivePublisher::run`] starts). The CLI
    /// sets the process start, so the warm-up counts too.
    pub start: Option<Instant>,
    /// A cycle steps the live simulation by at most this many periods' worth of simulated
    /// time, and for at most one period of wall time; if the machine cannot keep up, the
    /// simulation lags the wall clock (reported as `lag`) instead of never publishing.
    pub max_catch_up_periods: u32,
    /// After each publish the predictor does nothing for at least this long (no live steps, no
    /// rollout), leaving the cores to the subscribers' work on the new snapshot. Zero: the next
    /// cycle starts at its deadline, at once when overrunning.
    pub router_window: Duration,
}

impl Pacing {
    /// Pacing at `speed_factor` with a publish every `publish_period`, until stopped, catching up
    /// at most 4 periods per cycle, no router window.
    pub fn new(speed_factor: f64, publish_period: Duration) -> Self {
        Pacing {
            speed_factor,
            publish_period,
            duration: None,
            start: None,
            max_catch_up_periods: 4,
            router_window: Duration::ZERO,
        }
    }
}

/// What one publish did, with its stage times (ns, CLOCK_MONOTONIC differences).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Cycle {
    /// Sequence number the snapshot carries (1 for the first publish).
    pub sequence: u64,
    /// Simulation time of slot 0 (s).
    pub t0_s: f64,
    /// Vehicles in the live state at publish time.
    pub vehicles: usize,
    /// Subscribers the sample was delivered to.
    pub receivers: usize,
    /// Live simulation steps taken before this publish, and their time.
    pub steps: u64,
    /// Time of those live steps (ns).
    pub advance_ns: u64,
    /// Loan + rollout written into the loan.
    pub rollout_ns: u64,
    /// Checksum of the payload.
    pub seal_ns: u64,
    /// `producer_timestamp_ns` -> sent and notified.
    pub send_ns: u64,
    /// The snapshot header's `producer_timestamp_ns`, stamped right before the send.
    pub producer_timestamp_ns: u64,
    /// Simulated seconds the live state is behind the wall-clock target (0 when keeping up).
    pub lag_s: f64,
    /// The cycle took longer than the publish period.
    pub overrun: bool,
}

impl Cycle {
    /// Loan -> notified: how long a publish took end to end (without the live steps).
    pub fn publish_ns(&self) -> u64 {
        self.rollout_ns + self.seal_ns + self.send_ns
    }
}

/// HDR histograms of the stage times (ns), 1 ns .. 1 h at 3 significant digits (fixed size:
/// recording never allocates).
pub struct StageTimings {
    /// Live simulation steps before each publish.
    pub advance: Histogram<u64>,
    /// Loan plus the rollout written into it.
    pub rollout: Histogram<u64>,
    /// Checksum of the payload.
    pub seal: Histogram<u64>,
    /// `producer_timestamp_ns` -> sent and notified.
    pub send: Histogram<u64>,
    /// Loan -> notified, the whole publish.
    pub publish: Histogram<u64>,
}

const HIST_MAX_NS: u64 = 3_600_000_000_000;

fn histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, HIST_MAX_NS, 3).expect("static histogram bounds are valid")
}

impl Default for StageTimings {
    fn default() -> Self {
        StageTimings {
            advance: histogram(),
            rollout: histogram(),
            seal: histogram(),
            send: histogram(),
            publish: histogram(),
        }
    }
}

impl StageTimings {
    fn record(&mut self, c: &Cycle) {
        self.advance.saturating_record(c.advance_ns.max(1));
        self.rollout.saturating_record(c.rollout_ns.max(1));
        self.seal.saturating_record(c.seal_ns.max(1));
        self.send.saturating_record(c.send_ns.max(1));
        self.publish.saturating_record(c.publish_ns().max(1));
    }

    /// `(name, histogram)` of every stage, in pipeline order.
    pub fn stages(&self) -> [(&'static str, &Histogram<u64>); 5] {
        [
            ("advance", &self.advance),
            ("rollout", &self.rollout),
            ("seal", &self.seal),
            ("send", &self.send),
            ("publish", &self.publish),
        ]
    }

    /// Writes one line per stage: count, p50, p99, max in ms (text) or one JSON object.
    pub fn write_summary(&self, w: &mut dyn Write, format: LogFormat) -> std::io::Result<()> {
        let ms = |ns: u64| ns as f64 / 1e6;
        match format {
            LogFormat::Json => {
                write!(w, "{{\"event\":\"summary\"")?;
                for (name, h) in self.stages() {
                    write!(
                        w,
                        ",\"{name}\":{{\"count\":{},\"p50_ns\":{},\"p99_ns\":{},\"max_ns\":{}}}",
                        h.len(),
                        h.value_at_quantile(0.5),
                        h.value_at_quantile(0.99),
                        h.max()
                    )?;
                }
                writeln!(w, "}}")
            }
            _ => {
                writeln!(
                    w,
                    "stage timings (ms)      count        p50        p99        max"
                )?;
                for (name, h) in self.stages() {
                    writeln!(
                        w,
                        "  {name:<20} {:>7} {:>10.3} {:>10.3} {:>10.3}",
                        h.len(),
                        ms(h.value_at_quantile(0.5)),
                        ms(h.value_at_quantile(0.99)),
                        ms(h.max())
                    )?;
                }
                Ok(())
            }
        }
    }
}

/// Why [`LivePublisher::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// SIGINT or SIGTERM.
    Signal,
    /// `Pacing::duration` passed.
    Duration,
}

/// The live simulation, its predictor and the publish counters.
pub struct LivePublisher {
    sim: Simulation,
    predictor: Predictor,
    sequence: u64,
    overruns: u64,
    pending_steps: u64,
    pending_advance_ns: u64,
    timings: StageTimings,
}

impl LivePublisher {
    /// `vehicle_headroom`: vehicles beyond the current population that the live state and the
    /// rollout copy can hold without reallocating (inflow grows the population).
    pub fn new(mut sim: Simulation, mut predictor: Predictor, vehicle_headroom: usize) -> Self {
        sim.reserve_vehicles(vehicle_headroom);
        predictor.reserve_vehicles(vehicle_headroom);
        LivePublisher {
            sim,
            predictor,
            sequence: 0,
            overruns: 0,
            pending_steps: 0,
            pending_advance_ns: 0,
            timings: StageTimings::default(),
        }
    }

    /// The live simulation.
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }
    /// The predictor that rolls it out.
    pub fn predictor(&self) -> &Predictor {
        &self.predictor
    }
    /// Sequence of the last snapshot published (0: none yet).
    pub fn sequence(&self) -> u64 {
        self.sequence
    }
    /// Cycles that took longer than the publish period.
    pub fn overruns(&self) -> u64 {
        self.overruns
    }
    /// Stage-time histograms of every publish so far (the summary at exit).
    pub fn timings(&self) -> &StageTimings {
        &self.timings
    }
    /// Payload length of every snapshot in words: `n_arcs * n_slots` values and the summaries
    /// after them (`SnapshotHeader::payload_len`).
    pub fn payload_len(&self) -> usize {
        tdroute_common::snapshot::PayloadLayout::new(
            self.sim.net().n_arcs(),
            self.predictor.n_slots(),
        )
        .words()
    }

    /// Steps the live simulation until its clock reaches `target_s` (to the nearest step), at
    /// most `max_steps` steps. Returns the steps taken.
    pub fn advance_to(&mut self, target_s: f64, max_steps: u64) -> u64 {
        self.advance_until(target_s, max_steps, None, &mut || false)
    }

    /// [`Self::advance_to`] bounded in wall time too: it also returns once `deadline` has
    /// passed or `stop()` says so (both asked every [`STEPS_PER_CHECK`] steps). The catch-up of
    /// one wake-up then never takes longer than the caller allows, whatever the speed factor.
    pub fn advance_until(
        &mut self,
        target_s: f64,
        max_steps: u64,
        deadline: Option<Instant>,
        stop: &mut dyn FnMut() -> bool,
    ) -> u64 {
        let start = now_ns();
        let dt = self.sim.dt_s();
        let mut n = 0;
        while n < max_steps && self.sim.time_s() + 0.5 * dt <= target_s {
            self.sim.step();
            n += 1;
            if n.is_multiple_of(STEPS_PER_CHECK)
                && (deadline.is_some_and(|d| Instant::now() >= d) || stop())
            {
                break;
            }
        }
        self.pending_steps += n;
        self.pending_advance_ns += elapsed_ns(start, now_ns());
        n
    }

    /// One publish: loan a sample, roll the horizon out into it, seal, send, notify. The
    /// sequence goes up by one per publish, starting at 1.
    pub fn publish(&mut self, publisher: &SnapshotPublisher) -> Result<Cycle, IpcError> {
        let cycle = self.publish_until(publisher, &mut || false)?;
        Ok(cycle.expect("a publish that is never stopped completes"))
    }

    /// [`Self::publish`] that gives up when `stop()` says so during the rollout (asked every
    /// few steps, see [`crate::predictor::STEPS_PER_STOP_CHECK`]): `Ok(None)`, nothing sent,
    /// the loan returned unsent, the sequence unchanged.
    pub fn publish_until(
        &mut self,
        publisher: &SnapshotPublisher,
        stop: &mut dyn FnMut() -> bool,
    ) -> Result<Option<Cycle>, IpcError> {
        let t_start = now_ns();
        let net = self.sim.net();
        let mut header = SnapshotHeader::new(
            net.fingerprint(),
            net.n_arcs() as u32,
            self.predictor.n_slots() as u32,
            self.sim.time_s(),
            self.predictor.slot_s(),
        );
        header.sequence = self.sequence + 1;
        let mut loan = publisher.loan(header)?;
        let done = {
            let (h, tt) = loan.parts();
            self.predictor.rollout_into_until(&self.sim, h, tt, stop)
        };
        if !done {
            return Ok(None);
        }
        let t_rolled = now_ns();
        loan.seal();
        let stamp = loan.header().producer_timestamp_ns;
        let published = publisher.publish(loan)?;
        let t_sent = now_ns();
        self.sequence += 1;
        debug_assert_eq!(published.sequence, self.sequence);
        let cycle = Cycle {
            sequence: self.sequence,
            t0_s: header.t0_s,
            vehicles: self.sim.n_vehicles(),
            receivers: published.receivers,
            steps: std::mem::take(&mut self.pending_steps),
            advance_ns: std::mem::take(&mut self.pending_advance_ns),
            rollout_ns: elapsed_ns(t_start, t_rolled),
            seal_ns: elapsed_ns(t_rolled, stamp),
            send_ns: elapsed_ns(stamp, t_sent),
            producer_timestamp_ns: stamp,
            lag_s: 0.0,
            overrun: false,
        };
        self.timings.record(&cycle);
        Ok(Some(cycle))
    }

    /// The paced loop: publish at once, then every `pacing.publish_period`, advancing the live
    /// simulation to `speed_factor` x the wall time elapsed before each publish. Waits on the
    /// publisher's listener between publishes (late subscribers are connected at once) and
    /// returns on SIGINT/SIGTERM or when `pacing.duration` has passed. One log line per publish
    /// goes to `log` in `format`.
    pub fn run(
        &mut self,
        publisher: &SnapshotPublisher,
        pacing: &Pacing,
        log: &mut dyn Write,
        format: LogFormat,
    ) -> Result<Stop, IpcError> {
        let waiter = Waiter::new(&[publisher.listener()])?;
        let period = pacing.publish_period;
        let period_sim_s = pacing.speed_factor * period.as_secs_f64();
        let max_steps = ((period_sim_s * f64::from(pacing.max_catch_up_periods.max(1)))
            / self.sim.dt_s())
        .ceil()
        .max(1.0) as u64;
        let wall0 = Instant::now();
        let sim0 = self.sim.time_s();
        let stop_at = pacing
            .duration
            .and_then(|d| pacing.start.unwrap_or(wall0).checked_add(d));
        let duration_over = || stop_at.is_some_and(|s| Instant::now() >= s);
        // Asked inside the long parts of a cycle (catch-up steps, the rollout).
        let mut stop = || termination_requested() || duration_over();
        let why = || {
            if termination_requested() {
                Stop::Signal
            } else {
                Stop::Duration
            }
        };
        let mut next = wall0;
        loop {
            if termination_requested() {
                return Ok(Stop::Signal);
            }
            if duration_over() {
                return Ok(Stop::Duration);
            }
            let now = Instant::now();
            let target = sim0 + pacing.speed_factor * (now - wall0).as_secs_f64();
            // One wake-up catches up for at most one period of wall time, so a speed factor the
            // machine cannot follow makes the simulation lag instead of never publishing.
            self.advance_until(target, max_steps, Some(now + period), &mut stop);
            if stop() {
                return Ok(why());
            }
            let Some(mut cycle) = self.publish_until(publisher, &mut stop)? else {
                return Ok(why());
            };
            // Drains our own SAMPLE notification and connects subscribers that appeared during
            // the rollout (they get this snapshot from the history at once).
            publisher.handle_events()?;
            // Within a step of the target counts as keeping up (steps are whole).
            let lag = target - self.sim.time_s();
            cycle.lag_s = if lag > self.sim.dt_s() { lag } else { 0.0 };
            next += period;
            let after = Instant::now();
            if after > next {
                cycle.overrun = true;
                self.overruns += 1;
                next = after;
            }
            // A router window that reaches past the next deadline delays the next cycle to
            // its end; the deadlines after it count from there (as after an overrun).
            next = next.max(after + pacing.router_window);
            // A log write that fails (stderr closed) must not stop the publisher.
            let _ = write_cycle(log, format, &cycle, period);
            // At least one wait per cycle, so termination is noticed even when overrunning.
            loop {
                let now = Instant::now();
                if stop_at.is_some_and(|s| now >= s) {
                    return Ok(Stop::Duration);
                }
                let until = stop_at.map_or(next, |s| s.min(next));
                match waiter.wait(Some(until.saturating_duration_since(now)))? {
                    Wake::Shutdown => return Ok(Stop::Signal),
                    Wake::Events { .. } => {
                        publisher.handle_events()?;
                    }
                    Wake::Timeout => {}
                }
                if Instant::now() >= next {
                    break;
                }
            }
        }
    }
}

/// One log line for `c` (nothing for [`LogFormat::Off`]).
pub fn write_cycle(
    w: &mut dyn Write,
    format: LogFormat,
    c: &Cycle,
    period: Duration,
) -> std::io::Result<()> {
    let ms = |ns: u64| ns as f64 / 1e6;
    match format {
        LogFormat::Off => Ok(()),
        LogFormat::Json => writeln!(
            w,
            "{{\"event\":\"publish\",\"sequence\":{},\"t0_s\":{},\"vehicles\":{},\"receivers\":{},\
             \"steps\":{},\"advance_ns\":{},\"rollout_ns\":{},\"seal_ns\":{},\"send_ns\":{},\
             \"publish_ns\":{},\"producer_timestamp_ns\":{},\"lag_s\":{},\"overrun\":{}}}",
            c.sequence,
            c.t0_s,
            c.vehicles,
            c.receivers,
            c.steps,
            c.advance_ns,
            c.rollout_ns,
            c.seal_ns,
            c.send_ns,
            c.publish_ns(),
            c.producer_timestamp_ns,
            c.lag_s,
            c.overrun
        ),
        LogFormat::Text => {
            write!(
                w,
                "seq {} t0 {:.0} s vehicles {} subscribers {} | steps {} {:.1} ms | rollout {:.1} ms \
                 seal {:.2} ms send {:.3} ms publish {:.1} ms",
                c.sequence,
                c.t0_s,
                c.vehicles,
                c.receivers,
                c.steps,
                ms(c.advance_ns),
                ms(c.rollout_ns),
                ms(c.seal_ns),
                ms(c.send_ns),
                ms(c.publish_ns())
            )?;
            if c.lag_s > 0.0 {
                write!(
                    w,
                    " | lag {:.0} s (simulation slower than the speed factor)",
                    c.lag_s
                )?;
            }
            if c.overrun {
                write!(
                    w,
                    " | OVERRUN: cycle longer than the {:.3} s period, publishing back to back",
                    period.as_secs_f64()
                )?;
            }
            writeln!(w)
        }
    }
}

/// Set once a termination request was seen: iceoryx2's handler forgets a signal once asked.
static TERMINATION: AtomicBool = AtomicBool::new(false);

/// Whether SIGINT or SIGTERM has arrived. iceoryx2's signal handler (the one its WaitSet
/// consults) records them; the first call installs it, so call this once at start-up, before
/// any long work, or the default action of SIGTERM would kill the process. Sticky: once true,
/// every later call is true too (the handler itself forgets a signal once asked, and a WaitSet
/// that consumed one reports it as `Wake::Shutdown`).
pub fn termination_requested() -> bool {
    if TERMINATION.load(Ordering::Relaxed) {
        return true;
    }
    let now = iceoryx2_bb_posix::signal::SignalHandler::termination_requested();
    if now {
        TERMINATION.store(true, Ordering::Relaxed);
    }
    now
}
