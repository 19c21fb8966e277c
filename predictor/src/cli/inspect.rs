//! `tdroute-predictor inspect`: a snapshot's header and a summary of its travel times.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

use clap::Args;
use serde_json::json;
use tdroute_common::snapshot::Expected;
use tdroute_common::{NetworkSpec, Snapshot};

use super::{load_config, load_network_for, CliError};

/// Arguments of `tdroute-predictor inspect` (docs/CLI.md).
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// Snapshot file.
    pub file: PathBuf,
    /// Network the snapshot is for: checks the fingerprint and measures delay against free-flow
    /// times. Without it the baseline of each arc is its smallest value over the slots.
    #[arg(long)]
    pub network: Option<NetworkSpec>,
    /// Model config whose road categories (free-flow speeds) the network is loaded with; only
    /// meaningful with --network.
    #[arg(long, requires = "network")]
    pub config: Option<PathBuf>,
    /// Number of slowest arcs listed (any count: at most every arc is).
    #[arg(long, default_value_t = 10, value_parser = top)]
    pub top: usize,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `--top`: `0..=usize::MAX` (the list is cut, never sized, by it).
fn top(text: &str) -> Result<usize, String> {
    tdroute_common::bounded::parse_count(text, 0..=usize::MAX, "a number of arcs")
}

/// The baseline without `--network`: the snapshot carries no free-flow times, so the best it can
/// offer is each arc's own fastest slot (an arc congested in every slot shows no delay).
const BASELINE_MIN_OVER_SLOTS: &str =
    "per-arc minimum over the slots (no --network given; pass --network SPEC for free-flow times)";

/// One of the slowest arcs: the largest ratio of predicted to baseline time in any slot.
struct Slow {
    arc: usize,
    slot: usize,
    tt: f32,
    base: f32,
}

/// Runs `inspect`: prints a snapshot file's header and where it predicts the most delay, so a
/// snapshot can be checked without a router.
pub fn run(a: &InspectArgs) -> Result<(), CliError> {
    let snap =
        Snapshot::read_file(&a.file).map_err(|e| CliError(format!("{}: {e}", a.file.display())))?;
    let view = snap.view();
    let h = snap.header;
    let k_n = h.n_slots as usize;
    let n_arcs = h.n_arcs as usize;
    // `baseline_kind` is printed and put into the JSON: a reader must know whether "delay" means
    // over free flow (docs/CLI.md's definition) or only over the snapshot's own minimum.
    let (base, baseline_kind): (Vec<f32>, &str) = match &a.network {
        Some(spec) => {
            let cfg = load_config(a.config.as_deref())?;
            let net = load_network_for(spec, &cfg, a.config.as_deref())?;
            view.validate(&Expected::of(&net))
                .map_err(|e| CliError(format!("{}: {e}", a.file.display())))?;
            (
                (0..n_arcs).map(|arc| net.free_flow_time_s(arc)).collect(),
                "free-flow time",
            )
        }
        None => {
            view.validate_self()
                .map_err(|e| CliError(format!("{}: {e}", a.file.display())))?;
            (
                (0..n_arcs)
                    .map(|arc| {
                        view.profile(arc)
                            .iter()
                            .copied()
                            .fold(f32::INFINITY, f32::min)
                    })
                    .collect(),
                BASELINE_MIN_OVER_SLOTS,
            )
        }
    };
    let mut slow: Vec<Slow> = (0..n_arcs)
        .map(|arc| {
            let p = view.profile(arc);
            let (slot, &tt) = p
                .iter()
                .enumerate()
                .max_by(|x, y| x.1.total_cmp(y.1))
                .unwrap_or((0, &0.0));
            Slow {
                arc,
                slot,
                tt,
                base: base[arc],
            }
        })
        .collect();
    slow.sort_by(|x, y| {
        (y.tt / y.base)
            .total_cmp(&(x.tt / x.base))
            .then(x.arc.cmp(&y.arc))
    });
    slow.truncate(a.top);
    let delay: Vec<f64> = (0..k_n)
        .map(|k| {
            let s: f64 = (0..n_arcs)
                .map(|arc| (snap.tt[arc * k_n + k] - base[arc]) as f64)
                .sum();
            s / n_arcs.max(1) as f64
        })
        .collect();
    let p = h.params;
    let law = match p.speed_law {
        0 => "continuous".to_string(),
        1 => "paper".to_string(),
        u32::MAX => "not from the model".to_string(),
        x => format!("unknown ({x})"),
    };
    let transform = match p.turn_transform {
        0 => "greenshields".to_string(),
        1 => "uniform".to_string(),
        x => format!("unknown ({x})"),
    };
    if a.json {
        let out = json!({
            "file": a.file.display().to_string(),
            "fingerprint": format!("{:#018x}", h.fingerprint),
            "sequence": h.sequence,
            "producer_timestamp_ns": h.producer_timestamp_ns,
            "t0_s": h.t0_s, "slot_s": h.slot_s, "n_slots": h.n_slots, "n_arcs": h.n_arcs,
            "checksum": format!("{:#010x}", h.checksum),
            "params": {
                "seed": p.seed, "alpha": p.alpha, "beta": p.beta, "sim_dt_s": p.sim_dt_s,
                "n_vehicles": p.n_vehicles, "speed_law": law, "turn_transform": transform,
            },
            "baseline": baseline_kind,
            "slowest_arcs": slow.iter().map(|s| json!({
                "arc": s.arc, "slot": s.slot, "tt_s": s.tt, "baseline_s": s.base,
                "ratio": s.tt / s.base,
            })).collect::<Vec<_>>(),
            "mean_delay_s_per_slot": delay,
        });
        print_out(&format!("{}\n", serde_json::to_string_pretty(&out)?));
        return Ok(());
    }
    let mut o = String::new();
    writeln!(o, "snapshot {}", a.file.display())?;
    writeln!(o, "  fingerprint   {:#018x}", h.fingerprint)?;
    writeln!(o, "  sequence      {}", h.sequence)?;
    writeln!(o, "  t0            {} s", h.t0_s)?;
    writeln!(o, "  slots         {} x {} s", h.n_slots, h.slot_s)?;
    writeln!(o, "  arcs          {}", h.n_arcs)?;
    writeln!(o, "  checksum      {:#010x}", h.checksum)?;
    writeln!(
        o,
        "  model         seed {} alpha {} beta {} dt {} s, {} vehicles, speed law {}, transform {}",
        p.seed, p.alpha, p.beta, p.sim_dt_s, p.n_vehicles, law, transform
    )?;
    writeln!(o, "slowest arcs (baseline: {baseline_kind})")?;
    writeln!(
        o,
        "  {:>8} {:>5} {:>12} {:>12} {:>8}",
        "arc", "slot", "tt (s)", "base (s)", "ratio"
    )?;
    for s in &slow {
        writeln!(
            o,
            "  {:>8} {:>5} {:>12.2} {:>12.2} {:>8.3}",
            s.arc,
            s.slot,
            s.tt,
            s.base,
            s.tt / s.base
        )?;
    }
    if a.network.is_some() {
        writeln!(o, "mean delay over free flow per slot (s)")?;
    } else {
        writeln!(
            o,
            "mean delay over the baseline per slot (s; baseline: {baseline_kind})"
        )?;
    }
    for (k, d) in delay.iter().enumerate() {
        writeln!(o, "  slot {k:>4}: {d:.4}")?;
    }
    print_out(&o);
    Ok(())
}

/// Writes `text` to stdout; a reader that has gone (`inspect FILE | head`) ends the output
/// quietly instead of the panic `println!` gives on a closed pipe.
fn print_out(text: &str) {
    let mut out = std::io::stdout().lock();
    let _ = out.write_all(text.as_bytes()).and_then(|()| out.flush());
}
