//! The arguments `predict` and `run` share (network, config, population, snapshot shape, seed)
//! and their checks, so both commands accept and refuse the same things with the same words.

use std::ops::Bound::{self, Excluded, Included};
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use tdroute_common::bounded::{
    check_count, check_in, compact, ensure_memory, parse_count, parse_id, parse_in,
};
use tdroute_common::{NetworkSpec, RoadNetwork};

use super::{load_config, load_network_for, CliError};
use crate::config::ModelConfig;

/// Most vehicles a run may start with. The structure-of-arrays state is 18 bytes per vehicle
/// before sort buffers and the room reserved for entering vehicles, so this is a few GB: a
/// larger number is most likely a typo, and an allocation failure would abort the process
/// instead of saying so. Inflow never grows the population beyond it either
/// ([`crate::simulation::MAX_POPULATION`]).
pub const MAX_VEHICLES: usize = crate::simulation::MAX_POPULATION;

/// Longest `--slot-seconds` (one day): a slot is a step of the travel-time profile, and the
/// rollout simulates every second of every slot.
pub const MAX_SLOT_SECONDS: f64 = 86_400.0;

/// Longest `--warmup` (seven days of simulated traffic, far more than any network needs to
/// fill up); the warm-up runs as fast as the machine goes, shows progress and stops on SIGTERM.
pub const MAX_WARMUP_SECONDS: f64 = 604_800.0;

const SLOT_RANGE: (Bound<f64>, Bound<f64>) = (Excluded(0.0), Included(MAX_SLOT_SECONDS));
const WARMUP_RANGE: std::ops::RangeInclusive<f64> = 0.0..=MAX_WARMUP_SECONDS;
const SECONDS: &str = "a number of seconds";

/// `--vehicles`: `0..=`[`MAX_VEHICLES`].
pub fn vehicles(text: &str) -> Result<usize, String> {
    parse_count(text, 0..=MAX_VEHICLES, "a number of vehicles")
}

/// Most `--slots`: the snapshot header's `n_slots` is a `u32` (and `predict` bounds the
/// payload, arcs x slots, by `predict::MAX_SNAPSHOT_VALUES`).
pub const MAX_SLOTS: usize = u32::MAX as usize;

/// `--slots`: `1..=`[`MAX_SLOTS`].
pub fn slots(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=MAX_SLOTS, "a number of slots")
}

/// `--seed` (and `probe --probe-seed`): any `u64`.
pub fn seed(text: &str) -> Result<u64, String> {
    parse_id(text, 0..=u64::MAX, "a seed")
}

/// Bytes of memory a run needs per vehicle, generously: the structure-of-arrays state (18
/// bytes), its sort and crossing scratch, the rollout's working copy of the state, and the
/// room reserved for entering vehicles (as many again), rounded up.
pub const BYTES_PER_VEHICLE: usize = 256;

/// Bytes of memory per travel time of the snapshot (arcs x slots), generously: the snapshot's
/// `f32` and, for `run`, its share of the shared-memory segment.
pub const BYTES_PER_VALUE: usize = 16;

/// What a run of `vehicles` on `n_arcs` x `slots` needs at most, saturating.
pub fn memory_needed(vehicles: usize, n_arcs: usize, slots: usize) -> usize {
    vehicles
        .saturating_mul(BYTES_PER_VEHICLE)
        .saturating_add(n_arcs.saturating_mul(slots).saturating_mul(BYTES_PER_VALUE))
}

/// `--slot-seconds`: seconds in (0, [`MAX_SLOT_SECONDS`]].
pub fn slot_seconds(text: &str) -> Result<f64, String> {
    parse_in(text, SLOT_RANGE, SECONDS)
}

/// `--warmup`: seconds in [0, [`MAX_WARMUP_SECONDS`]].
pub fn warmup_seconds(text: &str) -> Result<f64, String> {
    parse_in(text, WARMUP_RANGE, SECONDS)
}

/// The arguments every command that simulates shares (network, config, population, snapshot
/// shape, warm-up, seed), so `predict`, `run` and `probe` build the same model from the same flags.
#[derive(Args, Debug)]
pub struct SimArgs {
    /// Road network: builtin, builtin:NAME, sstd:PREFIX or dimacs:PREFIX.
    #[arg(long)]
    pub network: NetworkSpec,
    /// Model config (TOML); defaults as in docs/CONFIG.md.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Vehicles placed at t = 0, at most 100000000 (and what memory holds).
    #[arg(long, default_value_t = 10_000, value_parser = vehicles)]
    pub vehicles: usize,
    /// Time slots in the snapshot, at most 4294967295 (and what memory holds).
    #[arg(long, default_value_t = 60, value_parser = slots)]
    pub slots: usize,
    /// Length of one slot (s), at most 86400.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true, value_parser = slot_seconds)]
    pub slot_seconds: f64,
    /// Seconds simulated before the (first) prediction starts (t0 = warm-up), at most 604800.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = warmup_seconds)]
    pub warmup: f64,
    /// Seed of every random draw; same seed, same snapshot bytes.
    #[arg(long, default_value_t = 1, value_parser = seed)]
    pub seed: u64,
}

impl SimArgs {
    /// Checks the numbers, loads the config and the network, and checks them together.
    pub fn load(&self) -> Result<(ModelConfig, Arc<RoadNetwork>), CliError> {
        // A `SimArgs` built in code skips clap's parsers: check the same ranges again.
        check_count(self.slots, 1..=MAX_SLOTS, "a number of slots")
            .map_err(|e| CliError(format!("--slots {}: {e}", self.slots)))?;
        check_in(self.slot_seconds, SLOT_RANGE, SECONDS).map_err(|e| {
            CliError(format!(
                "--slot-seconds {}: {e}",
                compact(self.slot_seconds)
            ))
        })?;
        check_in(self.warmup, WARMUP_RANGE, SECONDS)
            .map_err(|e| CliError(format!("--warmup {}: {e}", compact(self.warmup))))?;
        check_count(self.vehicles, 0..=MAX_VEHICLES, "a number of vehicles")
            .map_err(|e| CliError(format!("--vehicles {}: {e}", self.vehicles)))?;
        let cfg = load_config(self.config.as_deref())?;
        if self.slot_seconds < cfg.dt_s {
            return Err(CliError(format!(
                "--slot-seconds {} is shorter than the simulation step dt_s = {}",
                compact(self.slot_seconds),
                compact(cfg.dt_s)
            )));
        }
        let net = load_network_for(&self.network, &cfg, self.config.as_deref())?;
        Ok((cfg, net))
    }

    /// Refuses, with the counts that ask for it, a run whose vehicles and snapshot (`n_arcs` x
    /// slots) need more memory than the process can have now: the allocations they size would
    /// abort the process if they failed. Call it after [`Self::load`] and any limit of the
    /// command's own, before building the simulation.
    pub fn ensure_memory(&self, n_arcs: usize) -> Result<(), CliError> {
        ensure_memory(
            memory_needed(self.vehicles, n_arcs, self.slots),
            &format!(
                "--vehicles {} on {n_arcs} arcs x --slots {}",
                self.vehicles, self.slots
            ),
        )
        .map_err(CliError)
    }

    /// Warm-up steps of the config's `dt_s`.
    pub fn warmup_steps(&self, cfg: &ModelConfig) -> u64 {
        (self.warmup / cfg.dt_s).round() as u64
    }
}
