//! The arguments `predict` and `run` share (network, config, population, snapshot shape, seed)
//! and their checks, so both commands accept and refuse the same things with the same words.

use std::ops::Bound::{self, Excluded, Included};
use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use tdroute_common::bounded::{check_in, compact, parse_in};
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
    /// Vehicles placed at t = 0.
    #[arg(long, default_value_t = 10_000)]
    pub vehicles: usize,
    /// Time slots in the snapshot.
    #[arg(long, default_value_t = 60)]
    pub slots: usize,
    /// Length of one slot (s), at most 86400.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true, value_parser = slot_seconds)]
    pub slot_seconds: f64,
    /// Seconds simulated before the (first) prediction starts (t0 = warm-up), at most 604800.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = warmup_seconds)]
    pub warmup: f64,
    /// Seed of every random draw; same seed, same snapshot bytes.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl SimArgs {
    /// Checks the numbers, loads the config and the network, and checks them together.
    pub fn load(&self) -> Result<(ModelConfig, Arc<RoadNetwork>), CliError> {
        if self.slots == 0 {
            return Err(CliError("--slots must be at least 1".into()));
        }
        if self.slots > u32::MAX as usize {
            return Err(CliError(format!(
                "--slots {}: at most {} (the header's n_slots is a u32)",
                self.slots,
                u32::MAX
            )));
        }
        // A `SimArgs` built in code skips clap's parsers: check the same ranges again.
        check_in(self.slot_seconds, SLOT_RANGE, SECONDS).map_err(|e| {
            CliError(format!(
                "--slot-seconds {}: {e}",
                compact(self.slot_seconds)
            ))
        })?;
        check_in(self.warmup, WARMUP_RANGE, SECONDS)
            .map_err(|e| CliError(format!("--warmup {}: {e}", compact(self.warmup))))?;
        if self.vehicles > MAX_VEHICLES {
            return Err(CliError(format!(
                "--vehicles {}: expected at most {MAX_VEHICLES}",
                self.vehicles
            )));
        }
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

    /// Warm-up steps of the config's `dt_s`.
    pub fn warmup_steps(&self, cfg: &ModelConfig) -> u64 {
        (self.warmup / cfg.dt_s).round() as u64
    }
}
