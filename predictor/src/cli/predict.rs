//! `tdroute-predictor predict`: one snapshot file from a fresh simulation.

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

use clap::Args;
use tdroute_common::bounded::compact;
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

/// What `--out` may name: a new path or a regular file (replaced atomically). A symlink to a
/// regular file is followed, so the link stays and its target is replaced. Anything else (a
/// FIFO, a device such as `/dev/null`, a socket, a directory) is refused: renaming over it
/// would replace a special file with a regular one. Returns the path to write.
pub fn out_target(out: &Path) -> Result<PathBuf, CliError> {
    let refuse = |what: &str| {
        CliError(format!(
            "--out {}: is {what}: expected a regular file or a new path (the snapshot is \
             written to a temporary file and renamed over it)",
            out.display()
        ))
    };
    let meta = match std::fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out.to_path_buf()),
        Err(e) => return Err(CliError(format!("--out {}: {e}", out.display()))),
    };
    let (meta, target) = if meta.file_type().is_symlink() {
        let target =
            std::fs::canonicalize(out).map_err(|_| refuse("a symbolic link to nothing"))?;
        let meta = std::fs::metadata(&target)
            .map_err(|e| CliError(format!("--out {}: {e}", out.display())))?;
        (meta, target)
    } else {
        (meta, out.to_path_buf())
    };
    let t = meta.file_type();
    if t.is_file() {
        return Ok(target);
    }
    Err(refuse(if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }))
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
    // Checked again: the path may have changed during a long run.
    let target = out_target(&args.out)?;
    snap.write_file(&target)
        .map_err(|e| CliError(format!("cannot write {}: {e}", args.out.display())))?;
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
