//! Prediction (docs/MODEL.md, "Prediction"): roll a copy of the live state forward over the horizon and turn
//! each arc's mean vehicle speed per slot into a travel time.

use tdroute_common::snapshot::{seal_payload, ModelParams, PayloadLayout, SnapshotHeader};
use tdroute_common::Snapshot;

use crate::simulation::Simulation;

/// The smallest travel time written (s), so a zero-length arc still gets a positive value.
pub const MIN_TRAVEL_TIME_S: f32 = 1e-3;

/// A cancellable rollout asks its stop callback after this many simulation steps (and after
/// every slot), so a long horizon stops within a few milliseconds of a request.
pub const STEPS_PER_STOP_CHECK: u32 = 64;

/// A stop callback that never stops.
fn never() -> bool {
    false
}

/// Owns the rollout copy and the per-arc accumulators; after the first prediction for a network
/// it allocates nothing (buffers are reused).
#[derive(Debug)]
pub struct Predictor {
    n_slots: usize,
    slot_s: f64,
    work: Option<Simulation>,
    /// Vehicle slots kept free in the rollout copy beyond the live population
    /// ([`Self::reserve_vehicles`]).
    headroom: usize,
    speed_sum: Vec<f32>,
    count: Vec<u32>,
}

/// A 64-bit mix (SplitMix64 finaliser) to derive the rollout's stream from seed and step count.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Predictor {
    /// A predictor for `n_slots` slots of `slot_s` seconds. Panics on 0 slots or a slot length
    /// that is not a positive finite number (the CLI checks user input first).
    pub fn new(n_slots: usize, slot_s: f64) -> Self {
        assert!(n_slots > 0, "a prediction needs at least one slot");
        assert!(
            slot_s.is_finite() && slot_s > 0.0,
            "slot length must be positive"
        );
        Predictor {
            n_slots,
            slot_s,
            work: None,
            headroom: 0,
            speed_sum: Vec::new(),
            count: Vec::new(),
        }
    }

    /// Slots per snapshot.
    pub fn n_slots(&self) -> usize {
        self.n_slots
    }
    /// Slot length (s).
    pub fn slot_s(&self) -> f64 {
        self.slot_s
    }

    /// Keeps room for `additional` vehicles beyond the live population in the rollout copy, so
    /// that inflow during the horizon does not grow its vehicle arrays (a live loop that must
    /// not allocate per publish sets this once; `Vec::reserve` is a no-op while it fits).
    pub fn reserve_vehicles(&mut self, additional: usize) {
        self.headroom = additional;
    }

    /// The rollout copy as the last prediction left it (the state at the horizon's end).
    pub fn rollout_state(&self) -> Option<&Simulation> {
        self.work.as_ref()
    }

    /// Rolls a copy of `live` forward over the horizon and writes header and payload.
    ///
    /// `tt[arc * n_slots + k]` = length / (mean speed of the vehicle-steps driven on `arc` during
    /// slot k), or the free-flow time where no vehicle drove; never below the free-flow time, and
    /// always finite and positive. The header gets fingerprint, t0 = live time, slot, n_slots,
    /// n_arcs, the model parameters and the checksum; its `sequence` and
    /// `producer_timestamp_ns` are left as the caller set them (the publisher owns those).
    /// The rollout draws from its own random stream (derived from the seed and the live step
    /// count), so the same live state always gives the same snapshot.
    pub fn predict_into(&mut self, live: &Simulation, header: &mut SnapshotHeader, tt: &mut [f32]) {
        self.predict_into_with(live, header, tt, &mut |_, _| {});
    }

    /// [`Self::predict_into`], calling `progress(slots_done, n_slots)` after each slot.
    pub fn predict_into_with(
        &mut self,
        live: &Simulation,
        header: &mut SnapshotHeader,
        tt: &mut [f32],
        progress: &mut dyn FnMut(usize, usize),
    ) {
        self.rollout_into_with(live, header, tt, progress);
        seal_payload(header, tt);
    }

    /// [`Self::predict_into`] without the checksum: header and payload are written, `checksum`
    /// is left stale. For a publisher that seals separately (and times the seal as its own
    /// stage), e.g. `SnapshotLoan::seal`.
    pub fn rollout_into(&mut self, live: &Simulation, header: &mut SnapshotHeader, tt: &mut [f32]) {
        self.rollout_into_with(live, header, tt, &mut |_, _| {});
    }

    fn rollout_into_with(
        &mut self,
        live: &Simulation,
        header: &mut SnapshotHeader,
        tt: &mut [f32],
        progress: &mut dyn FnMut(usize, usize),
    ) {
        let stream = Self::prediction_stream_seed(live);
        let values = self.values_of(live, tt);
        self.rollout_seeded(live, stream, header, values, progress, &mut never);
    }

    /// The values section of a whole payload `tt` for `live`'s network.
    ///
    /// # Panics
    /// If `tt` is not `n_arcs * n_slots` values plus room for the summaries (a caller's bug:
    /// the publisher loans exactly `SnapshotHeader::payload_len` words).
    fn values_of<'t>(&self, live: &Simulation, tt: &'t mut [f32]) -> &'t mut [f32] {
        let layout = PayloadLayout::new(live.net().n_arcs(), self.n_slots);
        assert_eq!(
            tt.len(),
            layout.words(),
            "tt must be a whole payload: n_arcs * n_slots values, then room for the summaries"
        );
        &mut tt[..layout.n_values()]
    }

    /// [`Self::rollout_into`] that gives up as soon as `stop()` says so (it is asked every
    /// [`STEPS_PER_STOP_CHECK`] steps): returns false then, with `header` and `tt` partly
    /// written, to be thrown away. For a live publisher that must honour SIGTERM and its
    /// duration even in the middle of a long horizon.
    pub fn rollout_into_until(
        &mut self,
        live: &Simulation,
        header: &mut SnapshotHeader,
        tt: &mut [f32],
        stop: &mut dyn FnMut() -> bool,
    ) -> bool {
        let stream = Self::prediction_stream_seed(live);
        let values = self.values_of(live, tt);
        self.rollout_seeded(live, stream, header, values, &mut |_, _| {}, stop)
    }

    /// The random stream a prediction from `live` rolls forward with (derived from the run's
    /// seed and the live step count).
    pub fn prediction_stream_seed(live: &Simulation) -> u64 {
        mix(live.seed() ^ mix(live.counters().steps.wrapping_add(1)))
    }

    /// Like [`Self::predict`], but the rollout draws from the stream `stream_seed`: another
    /// possible future from the same live state (the probe runs of `tdroute-predictor probe`).
    /// With [`Self::prediction_stream_seed`] it is the prediction itself.
    pub fn rollout(&mut self, live: &Simulation, stream_seed: u64) -> Snapshot {
        self.rollout_with(live, stream_seed, &mut |_, _| {})
    }

    /// The rollout behind every prediction, with an explicit random stream; leaves the checksum
    /// stale (see [`Self::rollout_into`]). Returns false if `stop` ended it early.
    fn rollout_seeded(
        &mut self,
        live: &Simulation,
        stream_seed: u64,
        header: &mut SnapshotHeader,
        tt: &mut [f32],
        progress: &mut dyn FnMut(usize, usize),
        stop: &mut dyn FnMut() -> bool,
    ) -> bool {
        let net = live.net().clone();
        let n_arcs = net.n_arcs();
        let k_n = self.n_slots;
        assert_eq!(
            tt.len(),
            n_arcs * k_n,
            "tt must hold n_arcs * n_slots values"
        );
        let work = match &mut self.work {
            Some(w) => {
                w.copy_from(live);
                w
            }
            None => self.work.insert(live.clone()),
        };
        work.reserve_vehicles(self.headroom);
        work.reseed(stream_seed);
        self.speed_sum.resize(n_arcs, 0.0);
        self.count.resize(n_arcs, 0);
        let t0 = live.time_s();
        let half_dt = 0.5 * live.dt_s();
        for k in 0..k_n {
            let end = t0 + (k + 1) as f64 * self.slot_s;
            self.speed_sum.fill(0.0);
            self.count.fill(0);
            let mut steps = 0u32;
            while work.time_s() + half_dt <= end {
                work.step_recording(&mut self.speed_sum, &mut self.count);
                steps += 1;
                if steps.is_multiple_of(STEPS_PER_STOP_CHECK) && stop() {
                    return false;
                }
            }
            if stop() {
                return false;
            }
            for arc in 0..n_arcs {
                let ff = net.free_flow_time_s(arc);
                let c = self.count[arc];
                let t = if c == 0 {
                    ff
                } else {
                    let mean = self.speed_sum[arc] / c as f32;
                    (net.length_m(arc) / mean).max(ff)
                };
                let t = t.max(MIN_TRAVEL_TIME_S);
                debug_assert!(t.is_finite() && t > 0.0);
                tt[arc * k_n + k] = t;
            }
            progress(k + 1, k_n);
        }
        let (sequence, stamp) = (header.sequence, header.producer_timestamp_ns);
        *header = SnapshotHeader::new(
            net.fingerprint(),
            n_arcs as u32,
            k_n as u32,
            t0,
            self.slot_s,
        );
        header.sequence = sequence;
        header.producer_timestamp_ns = stamp;
        header.params = ModelParams {
            seed: live.seed(),
            alpha: live.alpha(),
            beta: live.beta(),
            sim_dt_s: live.dt_s() as f32,
            n_vehicles: live.n_vehicles().min(u32::MAX as usize) as u32,
            speed_law: live.speed_law().code(),
            turn_transform: live.turn_transform().code(),
            reserved: [0; 6],
        };
        true
    }

    /// Convenience: a new owned snapshot (sequence 0, timestamp 0).
    pub fn predict(&mut self, live: &Simulation) -> Snapshot {
        self.predict_with(live, &mut |_, _| {})
    }

    /// [`Self::predict`] with a progress callback.
    pub fn predict_with(
        &mut self,
        live: &Simulation,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Snapshot {
        self.rollout_with(live, Self::prediction_stream_seed(live), progress)
    }

    /// [`Self::predict_with`] that gives up as soon as `stop()` says so (asked every
    /// [`STEPS_PER_STOP_CHECK`] steps): `None` then. For a long batch prediction that must stop
    /// on SIGTERM.
    pub fn predict_until(
        &mut self,
        live: &Simulation,
        progress: &mut dyn FnMut(usize, usize),
        stop: &mut dyn FnMut() -> bool,
    ) -> Option<Snapshot> {
        self.rollout_until(live, Self::prediction_stream_seed(live), progress, stop)
    }

    /// [`Self::rollout`] with a progress callback: a new owned snapshot.
    fn rollout_with(
        &mut self,
        live: &Simulation,
        stream_seed: u64,
        progress: &mut dyn FnMut(usize, usize),
    ) -> Snapshot {
        self.rollout_until(live, stream_seed, progress, &mut never)
            .expect("a rollout that is never stopped completes")
    }

    /// [`Self::rollout_with`], `None` if `stop` ended it early.
    fn rollout_until(
        &mut self,
        live: &Simulation,
        stream_seed: u64,
        progress: &mut dyn FnMut(usize, usize),
        stop: &mut dyn FnMut() -> bool,
    ) -> Option<Snapshot> {
        let n_arcs = live.net().n_arcs();
        let mut snap = Snapshot::filled(
            live.net().fingerprint(),
            n_arcs,
            self.n_slots,
            live.time_s(),
            self.slot_s,
            0.0,
        );
        if !self.rollout_seeded(
            live,
            stream_seed,
            &mut snap.header,
            &mut snap.tt,
            progress,
            stop,
        ) {
            return None;
        }
        snap.seal();
        Some(snap)
    }
}
