//! `tdroute-router route`: offline queries on a profile CSV or a network plus snapshot file.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use serde_json::{json, Value};
use tdroute_common::NodeId;

use super::bounds;
use super::endpoints::{add_geometry, parse_lat_lon, Endpoint};
use super::source::SourceArgs;
use super::{EXIT_BAD_INPUT, EXIT_OK, EXIT_UNREACHABLE};
use tdroute_engine::{
    Mode, PreparedSnapshot, Route, RouteError, RoutingNetwork, Searcher, TdQuery,
};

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
    /// Batch: CSV of `from,to,depart` lines (header line `from,to,depart` optional); prints one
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
        return batch(path, args.mode, &prep, &mut searcher, n_nodes);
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

/// The exit code of a query that found no route: 1 unreachable, 2 a bad query.
fn exit_code(e: RouteError) -> i32 {
    match e {
        RouteError::Unreachable => EXIT_UNREACHABLE,
        RouteError::UnknownNode(_) | RouteError::DepartureOutOfRange { .. } => EXIT_BAD_INPUT,
    }
}

/// What went wrong, for a person; `depart_name` is how the departure was given (the flag, or
/// the batch field); `n_nodes` is the network's node count, for the range of ids.
fn describe(e: RouteError, from: NodeId, to: NodeId, depart_name: &str, n_nodes: usize) -> String {
    match e {
        RouteError::Unreachable => format!("no route: node {to} is unreachable from node {from}"),
        RouteError::UnknownNode(u) => format!(
            "unknown node {u}: the network has nodes 0..={}",
            n_nodes.saturating_sub(1)
        ),
        RouteError::DepartureOutOfRange { .. } => format!("{depart_name}: {e}"),
    }
}

/// The JSON object of a found route. Field names are part of the CLI contract (docs/CLI.md).
pub fn route_json(r: &Route, query_us: f64) -> Value {
    let mut v = json!({
        "mode": r.mode.name(),
        "from": r.from,
        "to": r.to,
        "depart": r.depart,
        "arrival": r.arrival,
        "travel_time": r.travel_time,
        "path": r.path,
        "arcs": r.arcs,
        "entry_times": r.entry_times,
        "query_us": (query_us * 10.0).round() / 10.0,
    });
    if let Some(p) = r.planned_travel_time {
        v["planned_travel_time"] = json!(p);
    }
    v
}

fn error_json(mode: Mode, query: Option<(NodeId, NodeId, f64)>, error: &str) -> Value {
    let mut v = json!({ "mode": mode.name(), "error": error });
    if let Some((from, to, depart)) = query {
        v["from"] = json!(from);
        v["to"] = json!(to);
        v["depart"] = json!(depart);
    }
    v
}

/// The short human-readable summary of a route (lines without the final newline). Printed with
/// `say!`: a closed stdout (`... | head`) ends the output quietly instead of panicking.
fn human(r: &Route) -> String {
    let mut s = format!(
        "{} route {} -> {}: depart {:.3} s, arrive {:.3} s, travel time {:.3} s, {} arcs\n",
        r.mode,
        r.from,
        r.to,
        r.depart,
        r.arrival,
        r.travel_time,
        r.arcs.len()
    );
    if let Some(p) = r.planned_travel_time {
        s += &format!("planned (departure-slot weights): {p:.3} s\n");
    }
    let path: Vec<String> = r.path.iter().map(|u| u.to_string()).collect();
    s += &format!("path: {}", path.join(" "));
    s
}

/// Parses one batch line `from,to,depart`.
fn parse_query(line: &str) -> Result<(NodeId, NodeId, f64), String> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != 3 {
        return Err(format!(
            "expected 3 fields from,to,depart, found {}",
            fields.len()
        ));
    }
    // The flags' parsers, so a field is refused exactly as the flag would be.
    let field = |name: &str, s: &str, e: String| format!("field {name}: {e}, found '{s}'");
    let node = |name: &str, s: &str| bounds::node(s).map_err(|e| field(name, s, e));
    let depart = bounds::depart(fields[2]).map_err(|e| field("depart", fields[2], e))?;
    Ok((node("from", fields[0])?, node("to", fields[1])?, depart))
}

/// Batch mode: one JSON object per non-empty line, in order. Exit code: 0 when every line got a
/// route, else 1 when the worst was an unreachable target, 2 when any line was malformed or
/// named an unknown node. The run always goes on to the end of the file.
fn batch(
    path: &Path,
    mode: Mode,
    prep: &PreparedSnapshot,
    searcher: &mut Searcher,
    n_nodes: usize,
) -> i32 {
    let text = match tdroute_common::load::read_text(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut route = Route::default();
    let mut code = EXIT_OK;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || (i == 0 && line.replace(' ', "") == "from,to,depart") {
            continue;
        }
        let obj = match parse_query(line) {
            Err(msg) => {
                let msg = format!("{}:{}: {msg}", path.display(), i + 1);
                eprintln!("error: {msg}");
                code = code.max(EXIT_BAD_INPUT);
                error_json(mode, None, &msg)
            }
            Ok((from, to, depart)) => {
                let started = Instant::now();
                let query = TdQuery::new(from, to, depart, mode);
                let result = searcher.route(prep, &query, &mut route);
                let us = started.elapsed().as_secs_f64() * 1e6;
                match result {
                    Ok(()) => route_json(&route, us),
                    Err(e) => {
                        code = code.max(exit_code(e));
                        let msg = describe(e, from, to, "field depart", n_nodes);
                        if let RouteError::DepartureOutOfRange { .. } = e {
                            eprintln!("error: {}:{}: {msg}", path.display(), i + 1);
                        }
                        let mut v = error_json(mode, Some((from, to, depart)), &msg);
                        v["line"] = json!(i + 1);
                        v
                    }
                }
            }
        };
        if writeln!(out, "{obj}").is_err() {
            return EXIT_BAD_INPUT; // stdout closed
        }
    }
    let _ = out.flush();
    code
}
