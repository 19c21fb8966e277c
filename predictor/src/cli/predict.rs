//! `tdroute-predictor predict`: one snapshot file from a fresh simulation.

use std::path::PathBuf;

use clap::Args;
use tdroute_common::snapshot::Expected;
use tdroute_common::NetworkSpec;

use super::{load_config, load_network, progress_bar, CliError};
use crate::{Predictor, Simulation};

#[derive(Args, Debug)]
pub struct PredictArgs {
    /// Road network: builtin[:NAME], sstd:PREFIX or dimacs:PREFIX.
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
    /// Length of one slot (s).
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
    pub slot_seconds: f64,
    /// Seconds simulated before the prediction starts (t0 = warm-up).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub warmup: f64,
    /// Seed of every random draw; same seed, same snapshot bytes.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Snapshot file to write (atomically).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: &PredictArgs) -> Result<(), CliError> {
    if a.slots == 0 {
        return Err(CliError("--slots must be at least 1".into()));
    }
    if !(a.slot_seconds.is_finite() && a.slot_seconds > 0.0) {
        return Err(CliError(format!(
            "--slot-seconds {}: expected a positive number of seconds",
            a.slot_seconds
        )));
    }
    if !(a.warmup.is_finite() && a.warmup >= 0.0) {
        return Err(CliError(format!(
            "--warmup {}: expected a number of seconds >= 0",
            a.warmup
        )));
    }
    if a.vehicles > u32::MAX as usize / 2 {
        return Err(CliError(format!("--vehicles {}: too many", a.vehicles)));
    }
    let cfg = load_config(a.config.as_deref())?;
    if a.slot_seconds < cfg.dt_s {
        return Err(CliError(format!(
            "--slot-seconds {} is shorter than the simulation step dt_s = {}",
            a.slot_seconds, cfg.dt_s
        )));
    }
    let net = load_network(&a.network, &cfg)?;
    let mut sim = Simulation::new(net.clone(), &cfg, a.vehicles, a.seed);
    let warm_steps = (a.warmup / cfg.dt_s).round() as u64;
    if warm_steps > 0 {
        let pb = progress_bar(warm_steps, "warm-up");
        for i in 0..warm_steps {
            sim.step();
            if i % 64 == 0 {
                pb.set_position(i);
            }
        }
        pb.finish_and_clear();
    }
    let pb = progress_bar(a.slots as u64, "predict");
    let mut predictor = Predictor::new(a.slots, a.slot_seconds);
    let snap = predictor.predict_with(&sim, &mut |done, _| pb.set_position(done as u64));
    pb.finish_and_clear();
    snap.view().validate(&Expected::of(&net)).map_err(|e| {
        CliError(format!(
            "internal error: the snapshot fails validation: {e}"
        ))
    })?;
    snap.write_file(&a.out)
        .map_err(|e| CliError(format!("cannot write {}: {e}", a.out.display())))?;
    let c = sim.counters();
    eprintln!(
        "wrote {}: {} arcs x {} slots of {} s, t0 = {} s, {} vehicles (entered {}, exited {} during warm-up)",
        a.out.display(),
        net.n_arcs(),
        a.slots,
        a.slot_seconds,
        sim.time_s(),
        sim.n_vehicles(),
        c.entered,
        c.exited
    );
    Ok(())
}
