//! The measurement's own client load: keeps `track` routes active (so every snapshot is
//! replanned for them), asks paced random fifo routes, and time-stamps every stage of every
//! answer and replan update in HDR histograms.
//!
//! Stages of an ask, all CLOCK_MONOTONIC: `client_send_ns` (set by the client library right
//! before the send) -> `router_received_ns` -> `router_answered_ns` (both in the response) ->
//! received here (`client_send_ns + round_trip_ns`, the client library's own reading).
//! Tracked asks are not recorded in the latency histograms (they come in a burst at start, not
//! paced); they are counted.

use std::time::{Duration, Instant};

use hdrhistogram::Histogram;
use tdroute_common::clock::elapsed_ns;
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::RouterStatus;

use tdroute_client::{ClientError, Query, RouterClient, Update};

/// Largest latency recorded (longer ones saturate): one minute.
const MAX_NS: u64 = 60_000_000_000;

fn hist() -> Histogram<u64> {
    Histogram::new_with_bounds(1, MAX_NS, 3).expect("valid histogram bounds")
}

/// What the load does.
#[derive(Debug, Clone, Copy)]
pub struct LoadConfig {
    /// How long the load runs.
    pub duration: Duration,
    /// Paced asks per second.
    pub rate_hz: f64,
    /// Routes kept active (re-tracked when one finishes).
    pub track: usize,
    /// Nodes of the network (random endpoints are drawn below it).
    pub n_nodes: u32,
    /// Seed of the random endpoints.
    pub seed: u64,
    /// How often the router's status is sampled (active routes over time).
    pub status_every: Duration,
}

/// Client-side histograms (ns), one per stage.
pub struct ClientHists {
    /// `client_send_ns` -> router received.
    pub request_transport: Histogram<u64>,
    /// Router received -> router answered (from the response's stamps).
    pub request_service: Histogram<u64>,
    /// The route computation alone (`compute_ns` in the response).
    pub compute: Histogram<u64>,
    /// Router answered -> answer received here.
    pub answer_transport: Histogram<u64>,
    /// Request sent -> answer received here.
    pub round_trip: Histogram<u64>,
    /// Replan update published by the router -> received here.
    pub update_delivery: Histogram<u64>,
}

impl ClientHists {
    fn new() -> Self {
        ClientHists {
            request_transport: hist(),
            request_service: hist(),
            compute: hist(),
            answer_transport: hist(),
            round_trip: hist(),
            update_delivery: hist(),
        }
    }
}

/// What happened during the load.
pub struct LoadOutcome {
    /// Latency histograms of every client-side stage.
    pub hists: ClientHists,
    /// Paced asks sent and answered.
    pub asked: u64,
    /// Of those, answered `ok`.
    pub answered_ok: u64,
    /// Answers with another status, by status code (index = code, last = unknown codes).
    pub answered_other: [u64; 9],
    /// Asks that got no answer within the client timeout.
    pub timeouts: u64,
    /// Track requests accepted (at start and to replace finished routes).
    pub tracked: u64,
    /// Track requests refused (status != ok).
    pub track_refused: u64,
    /// Of those, refused by the router's admission control (status `capacity`: one more
    /// route would not fit the replanning deadline; or `capacity_full`: no slot left). After one, the client tracks no more
    /// until a status sample shows room (`route_capacity` above the active routes).
    pub track_refused_capacity: u64,
    /// Replan updates received for the tracked routes.
    pub updates: u64,
    /// Tracked routes that finished (their last update arrived).
    pub finished: u64,
    /// Active routes reported by the router's status during the load (min, max, last).
    pub active_min: u32,
    /// See `active_min`.
    pub active_max: u32,
    /// Status samples taken.
    pub status_samples: u64,
    /// The run ended early on SIGINT/SIGTERM.
    pub interrupted: bool,
    /// Wall time the paced phase ran.
    pub elapsed: Duration,
    /// When the active set was first full and the paced phase began (CLOCK_MONOTONIC ns, the
    /// clock of the router's stamps).
    pub steady_from_ns: u64,
    /// When the paced phase ended (same clock).
    pub steady_until_ns: u64,
}

/// Deterministic endpoints (xorshift64).
struct Endpoints {
    x: u64,
    n: u32,
}

impl Endpoints {
    fn next(&mut self) -> Query {
        let mut r = || {
            self.x ^= self.x << 13;
            self.x ^= self.x >> 7;
            self.x ^= self.x << 17;
            (self.x % self.n as u64) as u32
        };
        let (from, to) = (r(), r());
        Query::new(from, to)
    }
}

/// Whether SIGINT/SIGTERM arrived (iceoryx2 records them).
fn stop_requested(client: &RouterClient) -> bool {
    client.node().wait(Duration::ZERO).is_err()
}

fn on_update(u: &Update, out: &mut LoadOutcome, active: &mut usize) {
    out.updates += 1;
    out.hists
        .update_delivery
        .saturating_record(elapsed_ns(u.update.published_ns, u.received_ns).max(1));
    if u.update.flags & flags::FINISHED != 0 {
        out.finished += 1;
        *active = active.saturating_sub(1);
    }
}

/// Runs the load; `on_status` sees every status sample.
pub fn run(
    client: &mut RouterClient,
    cfg: &LoadConfig,
    mut on_status: impl FnMut(&RouterStatus),
) -> Result<LoadOutcome, ClientError> {
    let mut out = LoadOutcome {
        hists: ClientHists::new(),
        asked: 0,
        answered_ok: 0,
        answered_other: [0; 9],
        timeouts: 0,
        tracked: 0,
        track_refused: 0,
        track_refused_capacity: 0,
        updates: 0,
        finished: 0,
        active_min: u32::MAX,
        active_max: 0,
        status_samples: 0,
        interrupted: false,
        elapsed: Duration::ZERO,
        steady_from_ns: 0,
        steady_until_ns: 0,
    };
    let mut ends = Endpoints {
        x: cfg.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
        n: cfg.n_nodes.max(1),
    };
    let mut active = 0usize;
    client.subscribe()?;
    // Fill the active set first (refusals, e.g. unreachable pairs, are retried with new pairs;
    // give up after as many refusals as wanted routes, or at the router's first capacity
    // refusal: it is full, and asking again at once would only be refused again).
    let mut full = false;
    while !full && active < cfg.track && (out.track_refused as usize) <= cfg.track {
        match track_one(client, &mut ends, &mut out)? {
            Tracking::Tracked => active += 1,
            Tracking::Full => full = true,
            Tracking::Refused => {}
        }
    }
    let start = Instant::now();
    out.steady_from_ns = tdroute_common::clock::now_ns();
    let period = Duration::from_secs_f64(1.0 / cfg.rate_hz);
    let mut next_ask = start;
    let mut next_status = start;
    let mut step =
        |client: &mut RouterClient, out: &mut LoadOutcome| -> Result<bool, ClientError> {
            // Replan updates already here: delivery time, and replace finished routes.
            while let Some(u) = client.next_update(Duration::ZERO)? {
                on_update(&u, out, &mut active);
            }
            while !full && active < cfg.track && out.track_refused as usize <= 2 * cfg.track {
                match track_one(client, &mut ends, out)? {
                    Tracking::Tracked => active += 1,
                    Tracking::Full => full = true,
                    Tracking::Refused => {}
                }
            }
            let now = Instant::now();
            if now >= next_status {
                let s = client.status()?;
                out.status_samples += 1;
                out.active_min = out.active_min.min(s.active_routes);
                out.active_max = out.active_max.max(s.active_routes);
                // Room again (the estimate follows the passes): try one more.
                full &= s.realtime.route_capacity <= s.active_routes;
                on_status(&s);
                next_status = now + cfg.status_every;
            }
            if now >= next_ask {
                ask_one(client, &mut ends, out)?;
                // Late by more than a period: do not make up for missed asks.
                next_ask = (next_ask + period).max(now);
            }
            let wait = next_ask
                .min(next_status)
                .saturating_duration_since(Instant::now())
                .min(Duration::from_millis(5));
            // Sleep on the replan listener, so an update is timed when it arrives, not at the next
            // tick; then check for SIGINT/SIGTERM (iceoryx2 owns the signal handlers).
            if let Some(u) = client.next_update(wait)? {
                on_update(&u, out, &mut active);
            }
            Ok(!stop_requested(client))
        };
    while start.elapsed() < cfg.duration {
        match step(client, &mut out) {
            Ok(true) => {}
            Ok(false) => {
                out.interrupted = true;
                break;
            }
            // A signal during a wait surfaces as that wait's error: stop, keep what we have.
            Err(ClientError::Ipc(e)) if e.is_interrupt() => {
                out.interrupted = true;
                break;
            }
            Err(e) => return Err(e),
        }
    }
    out.elapsed = start.elapsed();
    out.steady_until_ns = tdroute_common::clock::now_ns();
    if out.active_min == u32::MAX {
        out.active_min = 0;
    }
    Ok(out)
}

/// What the router did with a track request.
enum Tracking {
    Tracked,
    /// Refused for the router's capacity (status `capacity` or `capacity_full`).
    Full,
    /// Refused for this pair (e.g. unreachable): another pair may be taken.
    Refused,
}

/// Asks a route to be kept active.
fn track_one(
    client: &mut RouterClient,
    ends: &mut Endpoints,
    out: &mut LoadOutcome,
) -> Result<Tracking, ClientError> {
    let a = client.track(&ends.next())?;
    if a.response.status == status::OK && a.response.flags & flags::TRACKED != 0 {
        out.tracked += 1;
        return Ok(Tracking::Tracked);
    }
    out.track_refused += 1;
    if matches!(a.response.status, status::CAPACITY | status::CAPACITY_FULL) {
        out.track_refused_capacity += 1;
        return Ok(Tracking::Full);
    }
    Ok(Tracking::Refused)
}

fn ask_one(
    client: &mut RouterClient,
    ends: &mut Endpoints,
    out: &mut LoadOutcome,
) -> Result<(), ClientError> {
    let pending = client.send(&ends.next())?;
    let sent = pending.request().client_send_ns;
    out.asked += 1;
    let a = match client.wait(&pending) {
        Ok(a) => a,
        Err(ClientError::NoRouter { .. }) => {
            out.timeouts += 1;
            return Ok(());
        }
        Err(e) => return Err(e),
    };
    let r = &a.response;
    let received = sent + a.round_trip_ns;
    let h = &mut out.hists;
    let rec = |h: &mut Histogram<u64>, ns: u64| h.saturating_record(ns.max(1));
    rec(
        &mut h.request_transport,
        elapsed_ns(sent, r.router_received_ns),
    );
    rec(
        &mut h.request_service,
        elapsed_ns(r.router_received_ns, r.router_answered_ns),
    );
    rec(&mut h.compute, r.compute_ns);
    rec(
        &mut h.answer_transport,
        elapsed_ns(r.router_answered_ns, received),
    );
    rec(&mut h.round_trip, a.round_trip_ns);
    if r.status == status::OK {
        out.answered_ok += 1;
    } else {
        out.answered_other[(r.status as usize).min(8)] += 1;
    }
    Ok(())
}
