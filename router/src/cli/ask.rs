//! `tdroute-router ask`: one route from a running router, optionally tracked.

use std::time::{Duration, Instant};

use clap::Args;
use serde_json::{json, Value};
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::{ReplanUpdate, RouteResponse};
use tdroute_common::{NetworkSpec, NodeId, RoadNetwork};

use super::bounds;
use super::endpoints::{add_geometry, parse_lat_lon, Endpoint};
use super::source::load_network;
use super::target::{exit_code, RouterTarget};
use super::{EXIT_BAD_INPUT, EXIT_NO_ROUTER, EXIT_OK, EXIT_ROUTER_ERROR, EXIT_UNREACHABLE};
use tdroute_client::{Query, RouterClient};
use tdroute_engine::Mode;

/// The arguments of `ask` (docs/CLI.md): the router, the query, and how to follow it.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("source_node").required(true).args(["from", "from_osm", "from_coord"])))]
#[command(group(clap::ArgGroup::new("target_node").required(true).args(["to", "to_osm", "to_coord"])))]
pub struct AskArgs {
    /// Which router (`--network`, `--prefix`, `--timeout-ms`).
    #[command(flatten)]
    pub router: RouterTarget,
    /// Origin node id.
    #[arg(long, value_name = "N", value_parser = bounds::node)]
    pub from: Option<NodeId>,
    /// Target node id.
    #[arg(long, value_name = "N", value_parser = bounds::node)]
    pub to: Option<NodeId>,
    /// Origin as an OpenStreetMap node id (needs --network osm:FILE, loaded here to look the
    /// id up).
    #[arg(
        long,
        value_name = "ID",
        allow_negative_numbers = true,
        requires = "network"
    )]
    pub from_osm: Option<i64>,
    /// Target as an OpenStreetMap node id (needs --network).
    #[arg(
        long,
        value_name = "ID",
        allow_negative_numbers = true,
        requires = "network"
    )]
    pub to_osm: Option<i64>,
    /// Origin as the node nearest to LAT,LON (degrees, at most 5 km away; needs --network).
    #[arg(long, value_name = "LAT,LON", value_parser = parse_lat_lon, allow_hyphen_values = true, requires = "network")]
    pub from_coord: Option<(f64, f64)>,
    /// Target as the node nearest to LAT,LON (needs --network).
    #[arg(long, value_name = "LAT,LON", value_parser = parse_lat_lon, allow_hyphen_values = true, requires = "network")]
    pub to_coord: Option<(f64, f64)>,
    /// The config the router was started with, if any (its `[osm]` rules decide which OSM
    /// nodes are in the network); used only to load --network here.
    #[arg(long, value_name = "FILE", requires = "network")]
    pub config: Option<std::path::PathBuf>,
    /// Departure (s, simulation clock). Default: now (the router's snapshot t0). At most 1e9 s
    /// before or after t0, as for `route`.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true,
          value_parser = bounds::depart)]
    pub depart: Option<f64>,
    /// Routing mode, as for `route`.
    #[arg(long, default_value_t = Mode::Fifo)]
    pub mode: Mode,
    /// Keep the route active and print its replan updates.
    #[arg(long)]
    pub track: bool,
    /// With --track: stop after N updates.
    #[arg(long, value_name = "N", requires = "track", value_parser = bounds::updates)]
    pub updates: Option<u64>,
    /// With --track: stop after this many seconds (default: until the route finishes or
    /// SIGINT/SIGTERM).
    #[arg(long = "for", value_name = "SECONDS", requires = "track",
          allow_negative_numbers = true, value_parser = bounds::for_s)]
    pub for_s: Option<f64>,
    /// Print JSON lines instead of text.
    #[arg(long)]
    pub json: bool,
    /// Client id to send (default: one derived from the process id and the clock); another
    /// process can cancel a tracked route with the same id (`tdroute-router cancel`).
    #[arg(long, value_name = "ID", value_parser = bounds::id)]
    pub client_id: Option<u64>,
}

/// JSON of an answer; the first seven fields are those of `route --json`.
pub fn answer_json(r: &RouteResponse, mode: Mode, from: NodeId, to: NodeId, rtt_ns: u64) -> Value {
    let ok = r.status == status::OK || r.status == status::PATH_TOO_LONG;
    let mut v = json!({
        "mode": mode.name(),
        "from": from,
        "to": to,
        "depart": r.departure_s,
        "status": status::name(r.status),
        "stale": r.flags & flags::STALE != 0,
        "snapshot_sequence": r.snapshot_sequence,
        "compute_us": r.compute_ns as f64 / 1e3,
        "round_trip_us": rtt_ns as f64 / 1e3,
    });
    if ok {
        v["arrival"] = json!(r.arrival_s);
        v["travel_time"] = json!(r.arrival_s - r.departure_s);
        v["path"] = json!(r.path.as_slice());
        if mode == Mode::Static {
            v["planned_travel_time"] = json!(r.travel_time_s);
        }
        if r.path.is_truncated() {
            v["path_total_len"] = json!(r.path.total_len);
        }
    }
    if r.flags & flags::TRACKED != 0 {
        v["route_id"] = json!(r.request_id);
        v["client_id"] = json!(r.client_id);
    }
    v
}

/// JSON of a replan update.
pub fn update_json(u: &ReplanUpdate, received_ns: u64) -> Value {
    json!({
        "update": u.route_id,
        "snapshot_sequence": u.snapshot_sequence,
        "status": status::name(u.status),
        "old_arrival": u.old_arrival_s,
        "arrival": u.new_arrival_s,
        "path_changed": u.flags & flags::PATH_CHANGED != 0,
        "finished": u.flags & flags::FINISHED != 0,
        "stale": u.flags & flags::STALE != 0,
        "path": u.path.as_slice(),
        "latency_us": received_ns.saturating_sub(u.snapshot_received_ns) as f64 / 1e3,
    })
}

fn print_answer(
    a: &RouteResponse,
    args: &AskArgs,
    (from, to): (NodeId, NodeId),
    net: Option<&RoadNetwork>,
    rtt: u64,
) {
    if args.json {
        let mut v = answer_json(a, args.mode, from, to, rtt);
        if let Some(net) = net {
            add_geometry(&mut v, net, from, to, a.path.as_slice());
        }
        say!("{v}");
        return;
    }
    let stale = if a.flags & flags::STALE != 0 {
        " (stale snapshot)"
    } else {
        ""
    };
    if a.status == status::OK || a.status == status::PATH_TOO_LONG {
        say!(
            "{} route {} -> {}: depart {:.3} s, arrive {:.3} s, travel time {:.3} s, {} nodes; snapshot {}{}; compute {:.1} us, round trip {:.1} us",
            args.mode, from, to, a.departure_s, a.arrival_s, a.arrival_s - a.departure_s,
            a.path.total_len, a.snapshot_sequence, stale, a.compute_ns as f64 / 1e3, rtt as f64 / 1e3
        );
        let p: Vec<String> = a.path.as_slice().iter().map(|u| u.to_string()).collect();
        say!("path: {}", p.join(" "));
    }
    if a.flags & flags::TRACKED != 0 {
        say!(
            "tracked: route {} of client {} (stop with `tdroute-router cancel --route {} --client-id {}`)",
            a.request_id, a.client_id, a.request_id, a.client_id
        );
    }
}

fn print_update(u: &ReplanUpdate, received_ns: u64, json: bool) {
    if json {
        say!("{}", update_json(u, received_ns));
        return;
    }
    let what = if u.flags & flags::FINISHED != 0 {
        "finished".to_string()
    } else if u.flags & flags::PATH_CHANGED != 0 {
        "new path".to_string()
    } else {
        "same path, new arrival".to_string()
    };
    say!(
        "update route {} (snapshot {}): {what}; arrival {:.3} s -> {:.3} s ({:+.3} s); {} nodes from {}",
        u.route_id,
        u.snapshot_sequence,
        u.old_arrival_s,
        u.new_arrival_s,
        u.new_arrival_s - u.old_arrival_s,
        u.path.total_len,
        u.path.as_slice().first().map_or("-".into(), |n| n.to_string()),
    );
}

/// Exit code of an answer status.
fn code_of(s: u32) -> i32 {
    match s {
        status::OK => EXIT_OK,
        status::UNREACHABLE => EXIT_UNREACHABLE,
        status::UNKNOWN_NODE | status::BAD_REQUEST => EXIT_BAD_INPUT,
        _ => EXIT_ROUTER_ERROR,
    }
}

/// Runs `ask`; returns the exit code (module `cli`'s table, docs/CLI.md).
pub fn run(args: &AskArgs) -> i32 {
    let (Some(from), Some(to)) = (
        Endpoint::of(args.from, args.from_osm, args.from_coord),
        Endpoint::of(args.to, args.to_osm, args.to_coord),
    ) else {
        // clap requires one of each group; say so rather than panic.
        eprintln!("error: give --from (or --from-osm, --from-coord) and --to");
        return EXIT_BAD_INPUT;
    };
    // The network is loaded here only to resolve OSM ids and positions, and to add the path's
    // OSM ids and coordinates to --json answers of an osm: network.
    let wants_net = from.needs_network()
        || to.needs_network()
        || (args.json && matches!(args.router.network, Some(NetworkSpec::Osm(_))));
    let net = match (&args.router.network, wants_net) {
        (Some(spec), true) => match load_network(spec, args.config.as_deref()) {
            Ok(n) => Some(n),
            Err(e) => {
                eprintln!("error: {e}");
                return EXIT_BAD_INPUT;
            }
        },
        _ => None,
    };
    let resolve = |e: Endpoint, flag: &str| match &net {
        Some(n) => e.resolve(n, flag),
        None => match e {
            Endpoint::Node(u) => Ok(u),
            _ => Err(format!("{flag}-osm and {flag}-coord need --network SPEC")),
        },
    };
    let (from, to) = match (resolve(from, "--from"), resolve(to, "--to")) {
        (Ok(f), Ok(t)) => (f, t),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    let mut c = match args.router.connect() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return exit_code(&e);
        }
    };
    // iceoryx2 installs its SIGINT/SIGTERM handler on the first signal check, not when the node
    // is created: check once now, so a signal that arrives before the first update is caught
    // (exit 0, shared memory removed) instead of killing the process with its ports in place.
    if c.node().wait(Duration::ZERO).is_err() {
        return EXIT_OK;
    }
    if let Some(id) = args.client_id {
        c.set_client_id(id);
    }
    let q = Query {
        from,
        to,
        depart: args.depart,
        mode: args.mode,
    };
    let answer = if args.track { c.track(&q) } else { c.ask(&q) };
    let a = match answer {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            return exit_code(&e);
        }
    };
    let r = &a.response;
    print_answer(r, args, (from, to), net.as_ref(), a.round_trip_ns);
    if r.status != status::OK {
        eprintln!(
            "error: router answered {} for {} -> {}",
            status::name(r.status),
            from,
            to
        );
        return code_of(r.status);
    }
    if !args.track {
        return EXIT_OK;
    }
    track(&mut c, args)
}

/// Prints updates until the limit, the route's end, or a termination signal.
fn track(c: &mut RouterClient, args: &AskArgs) -> i32 {
    let until = args
        .for_s
        .map(|s| Instant::now() + Duration::from_secs_f64(s));
    let mut seen = 0u64;
    loop {
        if args.updates.is_some_and(|n| seen >= n) {
            return EXIT_OK;
        }
        let slice = Duration::from_millis(200);
        let wait = match until {
            Some(t) => {
                let left = t.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    return EXIT_OK;
                }
                left.min(slice)
            }
            None => slice,
        };
        match c.next_update(wait) {
            Ok(Some(u)) => {
                seen += 1;
                print_update(&u.update, u.received_ns, args.json);
                if u.update.flags & flags::FINISHED != 0 {
                    return EXIT_OK;
                }
            }
            Ok(None) => {}
            // A signal interrupts the wait: that is the normal way to stop tracking.
            Err(_) if c.node().wait(Duration::ZERO).is_err() => return EXIT_OK,
            Err(e) => {
                eprintln!("error: {e}");
                return EXIT_NO_ROUTER;
            }
        }
        // iceoryx2 turns SIGINT/SIGTERM into a flag the node reports.
        if c.node().wait(Duration::ZERO).is_err() {
            return EXIT_OK;
        }
    }
}
