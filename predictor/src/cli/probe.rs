//! `tdroute-predictor probe`: drive the routes `tdroute-router eval` chose through independent
//! runs of the traffic model that start from the state the prediction started from
//! (see [`crate::probe`] for the probe model). Give the same `--network`, `--config`,
//! `--vehicles`, `--slots`, `--slot-seconds`, `--warmup` and `--seed` as the `predict` run that
//! made the snapshot; `--snapshot` checks that they really re-create it.

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use serde_json::json;
use tdroute_common::bounded::{check_count, parse_count};
use tdroute_common::pair_csv;
use tdroute_common::snapshot::Expected;
use tdroute_common::Snapshot;

use super::sim_args::SimArgs;
use super::{progress_bar, CliError};
use crate::probe::{
    check_prediction, drive_all, realize, run_stream_seed, start_state, summarize, Estimate,
};
use crate::Predictor;

/// Arguments of `tdroute-predictor probe` (docs/CLI.md).
#[derive(Args, Debug)]
pub struct ProbeArgs {
    /// The settings of the `predict` run that made the snapshot.
    #[command(flatten)]
    pub sim: SimArgs,
    /// Per-pair CSV of `tdroute-router eval` on that snapshot.
    #[arg(long, value_name = "FILE")]
    pub pairs_csv: PathBuf,
    /// Use only the first M pairs of the CSV.
    #[arg(long, value_name = "M", value_parser = max_pairs)]
    pub max_pairs: Option<usize>,
    /// Number of independent runs, 2 to 10000.
    #[arg(long, default_value_t = 20, value_parser = runs)]
    pub runs: usize,
    /// Seed of the runs' random streams (independent of the prediction's).
    #[arg(long, default_value_t = 1, value_parser = super::sim_args::seed)]
    pub probe_seed: u64,
    /// The snapshot `eval` used: checked to be re-created exactly from these settings.
    #[arg(long, value_name = "FILE")]
    pub snapshot: Option<PathBuf>,
    /// Write one row per run to FILE.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Most `--runs`: each is a whole rollout of the horizon, so more is a typo that would run for
/// days (and a larger count would not fit the per-run table in memory).
pub const MAX_RUNS: usize = 10_000;

/// `--runs`: `2..=`[`MAX_RUNS`].
fn runs(text: &str) -> Result<usize, String> {
    parse_count(text, 2..=MAX_RUNS, "a number of runs")
}

/// `--max-pairs`: `1..=usize::MAX` (a CSV holds fewer; the count only truncates).
fn max_pairs(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=usize::MAX, "a number of pairs")
}

/// Runs `probe`: drives the routes of an `eval` per-pair CSV through independent runs of the
/// model, to judge prediction when the future is not known exactly (docs/RESULTS.md).
pub fn run(a: &ProbeArgs) -> Result<(), CliError> {
    // A `ProbeArgs` built in code skips the parser (two runs: a confidence interval needs two).
    check_count(a.runs, 2..=MAX_RUNS, "a number of runs")
        .map_err(|e| CliError(format!("--runs {}: {e}", a.runs)))?;
    // The one output is checked before the runs (they take long) and written after them.
    if let Some(path) = &a.csv {
        tdroute_common::output::check_target(path).map_err(|e| CliError(format!("--csv {e}")))?;
    }
    let (cfg, net) = a.sim.load()?;
    a.sim.ensure_memory(net.n_arcs())?;
    let mut records = pair_csv::read(&a.pairs_csv).map_err(|e| CliError(e.to_string()))?;
    if let Some(m) = a.max_pairs {
        records.truncate(m);
    }
    if records.is_empty() {
        return Err(CliError(format!("{}: no pairs", a.pairs_csv.display())));
    }
    let n_arcs = net.n_arcs() as u32;
    for r in &records {
        if r.static_arcs
            .iter()
            .chain(&r.paper_arcs)
            .chain(&r.fifo_arcs)
            .any(|&x| x >= n_arcs)
        {
            return Err(CliError(format!(
                "{}: pair {} names an arc id beyond the network's {n_arcs} arcs: \
                 was it evaluated on another network?",
                a.pairs_csv.display(),
                r.pair
            )));
        }
    }
    let live = start_state(net.clone(), &cfg, a.sim.vehicles, a.sim.seed, a.sim.warmup);
    let mut predictor = Predictor::new(a.sim.slots, a.sim.slot_seconds);
    let mut checked = None;
    if let Some(path) = &a.snapshot {
        let snap =
            Snapshot::read_file(path).map_err(|e| CliError(format!("{}: {e}", path.display())))?;
        snap.view()
            .validate(&Expected::of(&net))
            .map_err(|e| CliError(format!("{}: {e}", path.display())))?;
        if !check_prediction(&mut predictor, &live, &snap) {
            return Err(CliError(format!(
                "{}: these settings do not re-create this snapshot (give the --network, \
                 --config, --vehicles, --slots, --slot-seconds, --warmup and --seed of its \
                 predict run)",
                path.display()
            )));
        }
        checked = Some(path.display().to_string());
    }
    let t0 = live.time_s();
    if let Some(r) = records.iter().find(|r| r.depart < t0 - 1e-9) {
        return Err(CliError(format!(
            "pair {} departs at {} s, before the runs start at t0 = {t0} s",
            r.pair, r.depart
        )));
    }
    // The prediction itself, as the router saw it: the reference line of the report.
    let predicted = predictor.predict(&live);
    let on_prediction = summarize(usize::MAX, 0, &drive_all(&predicted, &records));
    let pb = progress_bar(a.runs as u64, "probe");
    let mut runs = Vec::with_capacity(a.runs);
    for k in 0..a.runs {
        let seed = run_stream_seed(a.probe_seed, k);
        let snap = realize(&mut predictor, &live, seed);
        runs.push(summarize(k, seed, &drive_all(&snap, &records)));
        pb.inc(1);
    }
    pb.finish_and_clear();
    let col = |f: fn(&crate::probe::RunSummary) -> f64| runs.iter().map(f).collect::<Vec<_>>();
    let lf = Estimate::of(&col(|r| r.lambda_fifo));
    let lp = Estimate::of(&col(|r| r.lambda_paper));
    let faster = Estimate::of(&col(|r| r.share_fifo_faster));
    let slower = Estimate::of(&col(|r| r.share_fifo_slower));
    if let Some(path) = &a.csv {
        let mut text = String::from(
            "run,stream_seed,lambda_fifo,lambda_paper,share_fifo_faster,share_fifo_slower,mean_static_s\n",
        );
        for r in &runs {
            let _ = writeln!(
                text,
                "{},{},{},{},{},{},{}",
                r.run,
                r.stream_seed,
                r.lambda_fifo,
                r.lambda_paper,
                r.share_fifo_faster,
                r.share_fifo_slower,
                r.mean_static_s
            );
        }
        tdroute_common::output::write_atomic(path, text.as_bytes())
            .map_err(|e| CliError(format!("--csv {e}")))?;
    }
    if a.json {
        println!(
            "{}",
            json!({
                "network": net.name(),
                "pairs": records.len(),
                "runs": a.runs,
                "probe_seed": a.probe_seed,
                "snapshot_checked": checked,
                "on_prediction": {"lambda_fifo": on_prediction.lambda_fifo,
                                  "lambda_paper": on_prediction.lambda_paper,
                                  "share_fifo_faster": on_prediction.share_fifo_faster},
                "realized": {"lambda_fifo": lf, "lambda_paper": lp,
                             "share_fifo_faster": faster, "share_fifo_slower": slower},
                "per_run": runs,
            })
        );
    } else {
        println!(
            "{} pairs of {} driven through {} independent runs (probe seed {}){}\n\
             on the prediction itself: lambda fifo {:.2} s, paper {:.2} s, fifo faster in {:.1} %\n\
             realized, mean over runs +- 95 % CI:\n\
             \x20 lambda fifo  {:.2} +- {:.2} s\n\
             \x20 lambda paper {:.2} +- {:.2} s\n\
             \x20 fifo route faster than static in {:.1} +- {:.1} % of pairs, slower in {:.1} +- {:.1} %",
            records.len(),
            net.name(),
            a.runs,
            a.probe_seed,
            if checked.is_some() { " (snapshot re-created exactly)" } else { "" },
            on_prediction.lambda_fifo,
            on_prediction.lambda_paper,
            100.0 * on_prediction.share_fifo_faster,
            lf.mean,
            lf.ci95,
            lp.mean,
            lp.ci95,
            100.0 * faster.mean,
            100.0 * faster.ci95,
            100.0 * slower.mean,
            100.0 * slower.ci95,
        );
    }
    Ok(())
}
