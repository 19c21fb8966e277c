//! `tdroute-router plot KIND`: the pictures of docs/RESULTS.md, each as `OUT.png` and `OUT.svg`,
//! drawn from files other commands wrote. One library file per kind under [`crate::plot`].

use std::path::PathBuf;

use clap::{Args, Subcommand};
use plotters::style::RGBColor;
use tdroute_common::pair_csv;

use super::bounds;
use super::source::SourceArgs;
use super::{EXIT_BAD_INPUT, EXIT_OK};
use crate::plot::lambda_grid::LambdaGrid;
use crate::plot::latency::Latency;
use crate::plot::network_map::{MapRoute, NetworkMap};
use crate::plot::savings::Savings;
use crate::plot::{render, Figure};

/// Arguments of `tdroute-router plot` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The kind of picture.
    #[command(subcommand)]
    pub kind: PlotKind,
    /// Output prefix: writes PREFIX.png and PREFIX.svg.
    #[arg(long, value_name = "PREFIX", global = true)]
    pub out: Option<PathBuf>,
    /// Title of the picture.
    #[arg(long, global = true)]
    pub title: Option<String>,
}

/// The kinds of picture, one file each under [`crate::plot`].
#[derive(Debug, Subcommand)]
pub enum PlotKind {
    /// Heat map of a summary metric over alpha x beta (Figure 15 counterpart).
    LambdaGrid {
        /// Summary CSV of `eval --summary-csv` with `--tag alpha=.. --tag beta=..` rows.
        #[arg(long, value_name = "FILE")]
        summary: PathBuf,
        /// Column to show.
        #[arg(long, default_value = "lambda_fifo")]
        metric: String,
    },
    /// Histogram of the per-pair savings over the static route.
    Savings {
        /// Per-pair CSV of `eval --csv`.
        #[arg(long, value_name = "FILE")]
        pairs_csv: PathBuf,
        /// Histogram bins.
        #[arg(long, default_value_t = 40, value_parser = bounds::bins)]
        bins: usize,
    },
    /// Map coloured by predicted delay over free flow, with the routes of one pair.
    Map {
        /// The network and snapshot to draw.
        #[command(flatten)]
        source: SourceArgs,
        /// Per-pair CSV of `eval --csv` on the same network and snapshot.
        #[arg(long, value_name = "FILE")]
        pairs_csv: Option<PathBuf>,
        /// Row (`pair` column) to draw; default: the pair with the largest fifo saving.
        #[arg(long, value_parser = bounds::index)]
        pair: Option<usize>,
        /// Slot whose delays colour the map; default: the slot at the middle of the fifo trip
        /// (or slot 0 without a pair).
        #[arg(long, value_parser = bounds::index)]
        slot: Option<usize>,
    },
    /// Query latency (p50) against network size, from a summary CSV.
    Latency {
        /// Summary CSV of `eval --summary-csv` with a `nodes` column (one row per network).
        #[arg(long, value_name = "FILE")]
        summary: PathBuf,
    },
}

/// Runs `plot`: prints the files written; exit 0, or 2 with `error: ...` for bad input.
pub fn run(args: &PlotArgs) -> i32 {
    match execute(args) {
        Ok(paths) => {
            let mut out = std::io::stdout().lock();
            for p in paths {
                let _ = std::io::Write::write_fmt(&mut out, format_args!("{}\n", p.display()));
            }
            EXIT_OK
        }
        Err(msg) => {
            eprintln!("error: {msg}");
            EXIT_BAD_INPUT
        }
    }
}

fn draw(fig: &impl Figure, args: &PlotArgs) -> Result<Vec<PathBuf>, String> {
    let out = args.out.as_ref().ok_or("--out PREFIX is required")?;
    Ok(render(fig, out)?.to_vec())
}

fn execute(args: &PlotArgs) -> Result<Vec<PathBuf>, String> {
    let title = |default: &str| args.title.clone().unwrap_or_else(|| default.to_string());
    match &args.kind {
        PlotKind::LambdaGrid { summary, metric } => {
            let t = title(&format!("{metric} over the alpha/beta grid"));
            draw(&LambdaGrid::from_summary(summary, metric, &t)?, args)
        }
        PlotKind::Savings { pairs_csv, bins } => {
            let records = pair_csv::read(pairs_csv).map_err(|e| e.to_string())?;
            if records.is_empty() {
                return Err(format!("{}: no pairs", pairs_csv.display()));
            }
            let t = title("saving per pair over conventional Dijkstra");
            draw(&Savings::from_records(&records, &t, *bins), args)
        }
        PlotKind::Latency { summary } => {
            let t = title("query latency against network size");
            draw(&Latency::from_summary(summary, &t)?, args)
        }
        PlotKind::Map {
            source,
            pairs_csv,
            pair,
            slot,
        } => {
            let (net, snap) = source.load()?;
            let view = snap.view().view();
            let mut routes = Vec::new();
            let mut chosen_slot = slot.unwrap_or(0);
            let mut caption = format!("{}: delay factor", net.name());
            if let Some(path) = pairs_csv {
                let records = pair_csv::read(path).map_err(|e| e.to_string())?;
                let r = match pair {
                    Some(k) => records
                        .iter()
                        .find(|r| r.pair == *k)
                        .ok_or_else(|| format!("{}: no pair {k}", path.display()))?,
                    None => records
                        .iter()
                        .max_by(|a, b| a.fifo_saving().total_cmp(&b.fifo_saving()))
                        .ok_or_else(|| format!("{}: no pairs", path.display()))?,
                };
                let n_arcs = net.n_arcs() as u32;
                if r.static_arcs
                    .iter()
                    .chain(&r.fifo_arcs)
                    .chain(&r.paper_arcs)
                    .any(|&a| a >= n_arcs)
                {
                    return Err(format!(
                        "{}: pair {} names arcs beyond the network's {n_arcs}: another network?",
                        path.display(),
                        r.pair
                    ));
                }
                if slot.is_none() {
                    chosen_slot = view.slot_of(r.depart + r.fifo / 2.0);
                }
                caption = format!(
                    "{}: pair {} -> {}, static {:.0} s vs dynamic {:.0} s",
                    net.name(),
                    r.from,
                    r.to,
                    r.static_realized,
                    r.fifo
                );
                routes.push(MapRoute {
                    label: format!("static (Dijkstra at departure), {:.1} s", r.static_realized),
                    arcs: r.static_arcs.clone(),
                    colour: RGBColor(220, 30, 30),
                });
                if r.paper_arcs != r.fifo_arcs {
                    routes.push(MapRoute {
                        label: format!("paper (Algorithm 1), {:.1} s", r.paper_fifo),
                        arcs: r.paper_arcs.clone(),
                        colour: RGBColor(240, 140, 0),
                    });
                }
                routes.push(MapRoute {
                    label: format!("dynamic (exact fifo), {:.1} s", r.fifo),
                    arcs: r.fifo_arcs.clone(),
                    colour: RGBColor(30, 110, 240),
                });
            }
            if chosen_slot >= view.n_slots() {
                return Err(format!(
                    "--slot {chosen_slot}: the snapshot has {} slots",
                    view.n_slots()
                ));
            }
            let t = title(&format!("{caption}, slot {chosen_slot}"));
            draw(&NetworkMap::new(&net, &view, chosen_slot, routes, &t), args)
        }
    }
}
