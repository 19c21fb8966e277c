//! `tdroute-router eval`: the paper's lambda experiment (static vs paper vs fifo routing over
//! many pairs on one prediction). Library side: [`crate::compare`].

use std::io::Write;
use std::path::{Path, PathBuf};

use super::endpoints::{parse_lat_lon, Endpoint};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use tdroute_common::output::{check_target, write_all};
use tdroute_common::pair_csv::{self, PairRecord};
use tdroute_common::{NodeId, RoadNetwork};

use super::bounds;
use super::source::SourceArgs;
use super::{EXIT_BAD_INPUT, EXIT_OK, EXIT_UNREACHABLE};
use crate::compare::summary::Summary;
use crate::compare::{self, EvalError, EvalOptions};
use tdroute_engine::{PreparedSnapshot, RoutingNetwork, Searcher};

/// `--pair FROM:TO`: two node ids, each as `--from` takes it.
fn parse_pair(s: &str) -> Result<(NodeId, NodeId), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| "expected FROM:TO".to_string())?;
    let id = |x: &str| bounds::node(x).map_err(|e| format!("'{x}': {e}"));
    Ok((id(a)?, id(b)?))
}

fn parse_tag(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}': expected KEY=VALUE"))?;
    let ok = |x: &str| !x.is_empty() && !x.contains(',') && !x.contains('\n');
    if !ok(k) || !ok(v) {
        return Err(format!(
            "'{s}': key and value must be non-empty, without commas"
        ));
    }
    Ok((k.to_string(), v.to_string()))
}

/// Arguments of `tdroute-router eval` (docs/CLI.md).
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("from_end").args(["from_osm", "from_coord"])))]
#[command(group(clap::ArgGroup::new("to_end").args(["to_osm", "to_coord"])))]
pub struct EvalArgs {
    /// The network and snapshot to compare on.
    #[command(flatten)]
    pub source: SourceArgs,
    /// Number of random reachable source/destination pairs, at most 1000000.
    #[arg(long, default_value_t = 1000, value_parser = bounds::pairs)]
    pub pairs: usize,
    /// Seed of the pair draw (same seed, same pairs).
    #[arg(long, default_value_t = 1, value_parser = bounds::seed)]
    pub seed: u64,
    /// Departure time (s, simulation clock). Default: the snapshot's t0. At most 1e9 s before
    /// or after t0, as for `route`.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true,
          value_parser = bounds::depart)]
    pub depart: Option<f64>,
    /// A fixed pair FROM:TO instead of random ones (repeatable).
    #[arg(long = "pair", value_name = "FROM:TO", value_parser = parse_pair)]
    pub fixed: Vec<(NodeId, NodeId)>,
    /// One more fixed pair from this OpenStreetMap node id (osm: networks; with --to-osm or
    /// --to-coord).
    #[arg(
        long,
        value_name = "ID",
        allow_negative_numbers = true,
        conflicts_with = "from_coord",
        requires = "to_end"
    )]
    pub from_osm: Option<i64>,
    /// Its target as an OpenStreetMap node id.
    #[arg(
        long,
        value_name = "ID",
        allow_negative_numbers = true,
        conflicts_with = "to_coord",
        requires = "from_end"
    )]
    pub to_osm: Option<i64>,
    /// One more fixed pair from the node nearest to LAT,LON (degrees, at most 5 km away).
    #[arg(long, value_name = "LAT,LON", value_parser = parse_lat_lon, allow_hyphen_values = true, requires = "to_end")]
    pub from_coord: Option<(f64, f64)>,
    /// Its target as the node nearest to LAT,LON.
    #[arg(long, value_name = "LAT,LON", value_parser = parse_lat_lon, allow_hyphen_values = true, requires = "from_end")]
    pub to_coord: Option<(f64, f64)>,
    /// Print the summary as one JSON object (with the per-pair records when there are <= 20).
    #[arg(long)]
    pub json: bool,
    /// Write the per-pair CSV (see tdroute_common::pair_csv) to FILE.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Append one summary row to FILE (header written when the file is new; repeatable).
    #[arg(long, value_name = "FILE")]
    pub summary_csv: Vec<PathBuf>,
    /// KEY=VALUE columns put in front of the summary row (repeatable), e.g. alpha=0.3.
    #[arg(long = "tag", value_name = "KEY=VALUE", value_parser = parse_tag)]
    pub tags: Vec<(String, String)>,
    /// Hide the progress bar (it is drawn on stderr only when stderr is a terminal).
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the subcommand; returns the exit code.
pub fn run(args: &EvalArgs) -> i32 {
    match execute(args) {
        Ok(()) => EXIT_OK,
        Err((code, msg)) => {
            eprintln!("error: {msg}");
            code
        }
    }
}

fn bad(msg: impl std::fmt::Display) -> (i32, String) {
    (EXIT_BAD_INPUT, msg.to_string())
}

fn execute(args: &EvalArgs) -> Result<(), (i32, String)> {
    // Every output is checked before the run (a long one) and written only after it, all at
    // once: a bad --summary-csv never leaves a --csv behind.
    let outputs = Outputs::check(args).map_err(bad)?;
    let (net, snap) = args.source.load().map_err(bad)?;
    let mut fixed = args.fixed.clone();
    let ends = (
        Endpoint::of(None, args.from_osm, args.from_coord),
        Endpoint::of(None, args.to_osm, args.to_coord),
    );
    if let (Some(from), Some(to)) = ends {
        fixed.push((
            from.resolve(&net, "--from").map_err(bad)?,
            to.resolve(&net, "--to").map_err(bad)?,
        ));
    }
    let rn = RoutingNetwork::new(net.clone());
    let prepared = PreparedSnapshot::from_valid(&rn, snap.view())
        .map_err(|e| bad(format!("invalid snapshot: {e}")))?;
    let mut searcher = Searcher::new(&rn);
    let opts = EvalOptions {
        pairs: args.pairs,
        seed: args.seed,
        depart: args.depart,
        fixed,
    };
    let total = if opts.fixed.is_empty() {
        opts.pairs
    } else {
        opts.fixed.len()
    };
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template("eval {bar:40} {pos}/{len} pairs {elapsed_precise} eta {eta}")
            .expect("static template"),
    );
    let records = compare::run(&mut searcher, &prepared, &opts, || bar.inc(1));
    bar.finish_and_clear();
    let records = records.map_err(|e| match e {
        EvalError::Route {
            err: tdroute_engine::RouteError::Unreachable,
            ..
        } => (EXIT_UNREACHABLE, e.to_string()),
        e => bad(e),
    })?;
    let summary = Summary::of(&records);
    let row = SummaryRow {
        args,
        net: &net,
        slots: snap.source().header.n_slots,
        summary: &summary,
    };
    outputs.write(&records, &row).map_err(bad)?;
    let depart = args.depart.unwrap_or(snap.source().header.t0_s);
    let mut out = std::io::stdout().lock();
    let printed = if args.json {
        let mut v = json!({
            "network": net.name(),
            "nodes": net.n_nodes(),
            "arcs": net.n_arcs(),
            "slots": snap.source().header.n_slots,
            "slot_s": snap.source().header.slot_s,
            "seed": args.seed,
            "depart": depart,
            "summary": summary,
        });
        if records.len() <= 20 {
            v["pairs"] = records
                .iter()
                .map(|r| {
                    let mut j = record_json(r);
                    if net.has_osm_ids() {
                        j["from_osm"] = json!(net.osm_id(r.from));
                        j["to_osm"] = json!(net.osm_id(r.to));
                    }
                    j
                })
                .collect();
        }
        writeln!(out, "{v}")
    } else {
        let mut text = format!(
            "network {} ({} nodes, {} arcs), snapshot {} slots of {} s, depart {depart} s, seed {}\n",
            net.name(),
            net.n_nodes(),
            net.n_arcs(),
            snap.source().header.n_slots,
            snap.source().header.slot_s,
            args.seed
        );
        if records.len() <= 20 {
            for r in &records {
                text.push_str(&record_human(r));
            }
        }
        text.push_str(&summary.human());
        writeln!(out, "{text}")
    };
    printed.map_err(|e| bad(format!("stdout: {e}")))?;
    Ok(())
}

fn joined(xs: &[u32]) -> String {
    xs.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join("-")
}

fn record_human(r: &PairRecord) -> String {
    format!(
        "pair {} -> {}:\n  static  planned {:.3}  realized {:.3}  path {}\n  paper   own {:.3}  \
         driven under fifo {:.3}  path {}\n  fifo    {:.3}  path {}\n",
        r.from,
        r.to,
        r.static_planned,
        r.static_realized,
        joined(&r.static_path),
        r.paper_own,
        r.paper_fifo,
        joined(&r.paper_path),
        r.fifo,
        joined(&r.fifo_path),
    )
}

fn record_json(r: &PairRecord) -> serde_json::Value {
    json!({
        "from": r.from, "to": r.to, "depart": r.depart,
        "static": {"planned_travel_time": r.static_planned, "travel_time": r.static_realized,
                   "path": r.static_path},
        "paper": {"own_travel_time": r.paper_own, "travel_time": r.paper_fifo,
                  "path": r.paper_path},
        "fifo": {"travel_time": r.fifo, "path": r.fifo_path},
    })
}

/// The files `eval` writes (`--csv`, every `--summary-csv`), checked before the run: each
/// target a new path or a regular file, each existing summary with this run's header.
struct Outputs<'a> {
    csv: Option<&'a Path>,
    summaries: Vec<&'a Path>,
    header: String,
}

/// What one summary row says: the run's tags and shape, and its summary.
struct SummaryRow<'a> {
    args: &'a EvalArgs,
    net: &'a RoadNetwork,
    slots: u32,
    summary: &'a Summary,
}

/// The summary CSV's header for `tags`: the tag keys, the run's shape, the summary columns.
fn summary_header(tags: &[(String, String)]) -> String {
    let mut header: Vec<String> = tags.iter().map(|t| t.0.clone()).collect();
    header.extend(["network", "nodes", "arcs", "slots", "seed"].map(String::from));
    header.extend(Summary::csv_column_names().iter().map(|c| c.to_string()));
    header.join(",")
}

impl<'a> Outputs<'a> {
    fn check(args: &'a EvalArgs) -> Result<Self, String> {
        let o = Outputs {
            csv: args.csv.as_deref(),
            summaries: args.summary_csv.iter().map(PathBuf::as_path).collect(),
            header: summary_header(&args.tags),
        };
        for p in o.csv.iter().chain(&o.summaries) {
            check_target(p).map_err(|e| e.to_string())?;
        }
        for p in &o.summaries {
            o.existing(p)?;
        }
        Ok(o)
    }

    /// The summary file's text so far: empty for a new file, its content when its header is
    /// this run's, else the error naming both headers.
    fn existing(&self, path: &Path) -> Result<String, String> {
        // `check_target` let only a new path or a regular file through.
        let text = if path.exists() {
            tdroute_common::load::read_text(path).map_err(|e| e.to_string())?
        } else {
            String::new()
        };
        match text.lines().next() {
            None => Ok(String::new()),
            Some(h) if h == self.header => Ok(text),
            Some(h) => Err(format!(
                "{}:1: its header `{h}` differs from this run's `{}` (other --tag keys?)",
                path.display(),
                self.header
            )),
        }
    }

    /// Writes every output at once ([`tdroute_common::output::write_all`]).
    fn write(&self, records: &[PairRecord], row: &SummaryRow) -> Result<(), String> {
        let mut files: Vec<(&Path, String)> = Vec::new();
        if let Some(p) = self.csv {
            files.push((p, pair_csv::to_csv(records)));
        }
        let line = row.line();
        for p in &self.summaries {
            let mut text = self.existing(p)?;
            if text.is_empty() {
                text = format!("{}\n", self.header);
            } else if !text.ends_with('\n') {
                text.push('\n');
            }
            text.push_str(&line);
            text.push('\n');
            files.push((p, text));
        }
        let files: Vec<(&Path, &[u8])> = files.iter().map(|(p, t)| (*p, t.as_bytes())).collect();
        write_all(&files).map_err(|e| e.to_string())
    }
}

impl SummaryRow<'_> {
    /// The row's cells, in the order of [`summary_header`].
    fn line(&self) -> String {
        let mut row: Vec<String> = self.args.tags.iter().map(|t| t.1.clone()).collect();
        row.extend([
            self.net.name().to_string(),
            self.net.n_nodes().to_string(),
            self.net.n_arcs().to_string(),
            self.slots.to_string(),
            self.args.seed.to_string(),
        ]);
        row.extend(self.summary.csv_columns().iter().map(|c| c.1.to_string()));
        row.join(",")
    }
}
