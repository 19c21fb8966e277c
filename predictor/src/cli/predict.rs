//! `tdroute-predictor predict`: one snapshot file from a fresh simulation.

use std::path::{Path, PathBuf};

use clap::Args;
use tdroute_common::bounded::compact;
use tdroute_common::output::check_target;
use tdroute_common::snapshot::Expected;

use super::sim_args::SimArgs;
use super::{progress_bar, CliError, Failure, EXIT_RUNTIME};
use crate::publisher::termination_requested;
use crate::{Predictor, Simulation};

/// Most travel times (`n_arcs * slots`) one snapshot file may hold: 4 GiB of payload. The
/// rollout needs a few times that in memory; beyond it the allocation would abort the process
/// instead of saying what is wrong. (`run` is bounded by its /dev/shm check instead.)
pub const MAX_SNAPSHOT_VALUES: usize = 1 << 30;

/// Arguments of `tdroute-predictor predict` (docs/CLI.md).
#[derive(Args, Debug)]
pub struct PredictArgs {
    /// Network, model, population and snapshot shape, shared with `run` and `probe`.
    #[command(flatten)]
    pub sim: SimArgs,
    /// Snapshot file to write (atomically): a new path or a regular file.
    #[arg(long)]
    pub out: PathBuf,
}

/// What `--out` may name: a new path or a regular file (replaced atomically), a symlink to a
/// regular file followed; a FIFO, a device, a socket or a directory is refused before any work
/// (`tdroute_common::output::check_target`).
fn out_target(out: &Path) -> Result<(), CliError> {
    check_target(out).map_err(|e| CliError(format!("--out {e}")))?;
    Ok(())
}

/// Why a prediction stopped before its snapshot was complete.
fn interrupted(stage: &str) -> Failure {
    Failure {
        code: EXIT_RUNTIME,
        message: format!("stopped by SIGINT/SIGTERM during the {stage}: no snapshot written"),
    }
}

/// Runs `predict`: warms the model up, rolls it over the horizon once and writes the snapshot
/// file, the offline form of what `run` publishes.
pub fn run(args: &PredictArgs) -> Result<(), Failure> {
    // Installs the SIGINT/SIGTERM handler: a signal is noticed between steps and ends the
    // command cleanly (nothing written) instead of killing it mid-write.
    termination_requested();
    let a = &args.sim;
    out_target(&args.out)?;
    let (cfg, net) = a.load()?;
    let values = net.n_arcs().saturating_mul(a.slots);
    if values > MAX_SNAPSHOT_VALUES {
        return Err(CliError(format!(
            "--slots {}: {} arcs x {} slots = {values} travel times, expected at most \
             {MAX_SNAPSHOT_VALUES} ({} GiB) in one snapshot file",
            a.slots,
            net.n_arcs(),
            a.slots,
            (MAX_SNAPSHOT_VALUES * 4) >> 30
        ))
        .into());
    }
    a.ensure_memory(net.n_arcs())?;
    let mut sim = Simulation::new(net.clone(), &cfg, a.vehicles, a.seed);
    let warm_steps = a.warmup_steps(&cfg);
    if warm_steps > 0 {
        let pb = progress_bar(warm_steps, "warm-up");
        for i in 0..warm_steps {
            sim.step();
            if i % 64 == 0 {
                pb.set_position(i);
                if termination_requested() {
                    pb.abandon();
                    return Err(interrupted("warm-up"));
                }
            }
        }
        pb.finish_and_clear();
    }
    let pb = progress_bar(a.slots as u64, "predict");
    let mut predictor = Predictor::new(a.slots, a.slot_seconds);
    let snap = predictor.predict_until(
        &sim,
        &mut |done, _| pb.set_position(done as u64),
        &mut termination_requested,
    );
    let Some(snap) = snap else {
        pb.abandon();
        return Err(interrupted("rollout"));
    };
    pb.finish_and_clear();
    snap.view().validate(&Expected::of(&net)).map_err(|e| {
        CliError(format!(
            "internal error: the snapshot fails validation: {e}"
        ))
    })?;
    // The writer checks the target again: the path may have changed during a long run.
    snap.write_file(&args.out)
        .map_err(|e| CliError(format!("--out {e}")))?;
    let c = sim.counters();
    eprintln!(
        "wrote {}: {} arcs x {} slots of {} s, t0 = {} s, {} vehicles (entered {}, exited {} during warm-up)",
        args.out.display(),
        net.n_arcs(),
        a.slots,
        compact(a.slot_seconds),
        compact(sim.time_s()),
        sim.n_vehicles(),
        c.entered,
        c.exited
    );
    Ok(())
}
