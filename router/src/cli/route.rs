//! `tdroute-router route`: offline queries on a profile CSV or a network plus snapshot file.

mod answer;
mod batch;

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use tdroute_common::NodeId;

use super::bounds;
use super::endpoints::{add_geometry, parse_lat_lon, Endpoint};
use super::source::SourceArgs;
use super::{EXIT_BAD_INPUT, EXIT_OK};
use answer::{describe, error_json, exit_code, human, route_json};
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};

/// Arguments of `tdroute-router route`: what to route on and one query or a batch file.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("query").required(true).args(["from", "from_osm", "from_coord", "queries"])))]
#[command(group(clap::ArgGroup::new("source_node").args(["from", "from_osm", "from_coord"])))]
#[command(group(clap::ArgGroup::new("target_node").args(["to", "to_osm", "to_coord"])))]
pub struct RouteArgs {
    /// What to route on: a profile CSV, or a network and a snapshot file.
    #[command(flatten)]
    pub source: SourceArgs,
    /// Source node.
    #[arg(long, value_name = "N", requires = "target_node", conflicts_with = "queries",
          value_parser = bounds::node)]
    pub from: Option<NodeId>,
    /// Target node.
    #[arg(long, value_name = "N", requires = "source_node", value_parser = bounds::node)]
    pub to: Option<NodeId>,
    /// Source as an OpenStreetMap node id (networks imported with osm:FILE).
    #[arg(
        long,
        value_name = "ID",
        allow_negative_numbers = true,
        requires = "target_node",
        conflicts_with = "queries"
    )]
    pub from_osm: Option<i64>,
    /// Target as an OpenStreetMap node id.
    #[arg(
        long,
        value_name = "ID",
        allow_negative_numbers = true,
        requires = "source_node"
    )]
    pub to_osm: Option<i64>,
    /// Source as the node nearest to LAT,LON (degrees; at most 5 km away).
    #[arg(long, value_name = "LAT,LON", value_parser = parse_lat_lon, allow_hyphen_values = true, requires = "target_node", conflicts_with = "queries")]
    pub from_coord: Option<(f64, f64)>,
    /// Target as the node nearest to LAT,LON.
    #[arg(long, value_name = "LAT,LON", value_parser = parse_lat_lon, allow_hyphen_values = true, requires = "source_node")]
    pub to_coord: Option<(f64, f64)>,
    /// Departure time (s, simulation clock). Default: the snapshot's t0. At most 1e9 s before
    /// or after t0 (docs/ROUTING.md, "Departure range"); outside that it exits 2.
    #[arg(
        long,
        value_name = "SECONDS",
        allow_negative_numbers = true,
        conflicts_with = "queries",
        value_parser = bounds::depart
    )]
    pub depart: Option<f64>,
    /// fifo (exact earliest arrival), paper (Algorithm 1 as written) or static.
    #[arg(long, default_value_t = Mode::Fifo)]
    pub mode: Mode,
    /// Print the route as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Batch: CSV of `from,to,depart` lines, or of the columns a header line names (each end
    /// `from` / `from_osm` / `from_lat,from_lon`, the same for `to`, and `depart`); prints one
    /// JSON object per line.
    #[arg(long, value_name = "FILE")]
    pub queries: Option<PathBuf>,
}

/// Answers the query or the batch offline and returns the exit code (0, 1 unreachable, 2 bad input).
pub fn run(args: &RouteArgs) -> i32 {
    let (net, snap) = match args.source.load() {
        Ok(x) => x,
        Err(msg) => {
            eprintln!("error: {msg}");
            return EXIT_BAD_INPUT;
        }
    };
    let rn = RoutingNetwork::new(net);
    let prep = match PreparedSnapshot::from_valid(&rn, snap.view()) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: invalid snapshot: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let mut searcher = Searcher::new(&rn);
    let n_nodes = rn.network().n_nodes();
    if let Some(path) = &args.queries {
        return batch::batch(path, args.mode, &rn, &prep, &mut searcher);
    }
    let ends = (
        Endpoint::of(args.from, args.from_osm, args.from_coord),
        Endpoint::of(args.to, args.to_osm, args.to_coord),
    );
    let (Some(from), Some(to)) = ends else {
        // clap requires both (the `query` group and `requires`); say so rather than panic.
        eprintln!("error: --from and --to are both required without --queries");
        return EXIT_BAD_INPUT;
    };
    let (from, to) = match (
        from.resolve(rn.network(), "--from"),
        to.resolve(rn.network(), "--to"),
    ) {
        (Ok(f), Ok(t)) => (f, t),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let depart = args.depart.unwrap_or(snap.source().header.t0_s);
    let mut route = Route::default();
    let started = Instant::now();
    let query = TdQuery::new(from, to, depart, args.mode);
    let result = searcher.route(&prep, &query, &mut route);
    let us = started.elapsed().as_secs_f64() * 1e6;
    match result {
        Ok(()) => {
            if args.json {
                let mut v = route_json(&route, us);
                add_geometry(&mut v, rn.network(), from, to, &route.path);
                say!("{v}");
            } else {
                say!("{}", human(&route));
                if rn.network().has_osm_ids() {
                    let ids: Vec<String> = route
                        .path
                        .iter()
                        .filter_map(|&u| rn.network().osm_id(u).map(|i| i.to_string()))
                        .collect();
                    say!("osm ids: {}", ids.join(" "));
                }
            }
            EXIT_OK
        }
        Err(e) => {
            let msg = describe(e, from, to, "--depart", n_nodes);
            if args.json {
                let v = error_json(args.mode, Some((from, to, depart)), &msg);
                say!("{v}");
            }
            eprintln!("error: {msg}");
            exit_code(e)
        }
    }
}
