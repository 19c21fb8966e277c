//! `tdroute-router cancel`: stop tracking a route that a client asked to keep active.

use std::time::Duration;

use clap::Args;
use serde_json::json;
use tdroute_common::ipc::{resolve_prefix, set_log_level_warn};
use tdroute_common::wire::response::status;
use tdroute_common::NetworkSpec;

use super::{EXIT_BAD_INPUT, EXIT_NO_ROUTER, EXIT_OK, EXIT_ROUTER_ERROR};
use crate::client::{CancelOutcome, RouterClient};

#[derive(Debug, Args)]
pub struct CancelArgs {
    /// Network spec the router runs on (only its name is used).
    #[arg(long, value_name = "SPEC")]
    pub network: NetworkSpec,
    /// The route: `route_id` of the tracking answer (`ask --track --json`), i.e. its request id.
    #[arg(long, value_name = "ID")]
    pub route: u64,
    /// The client id the route was tracked under (`client_id` in `ask --track --json`); only
    /// that id may cancel it.
    #[arg(long, value_name = "ID")]
    pub client_id: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    #[arg(long, value_name = "P")]
    pub prefix: Option<String>,
    #[arg(long, value_name = "MS", default_value_t = 2000)]
    pub timeout_ms: u64,
}

/// The answer's status name and exit code.
fn outcome(o: CancelOutcome) -> (&'static str, i32) {
    match o {
        CancelOutcome::Cancelled => ("ok", EXIT_OK),
        CancelOutcome::NotFound => (status::name(status::NOT_FOUND), EXIT_ROUTER_ERROR),
        CancelOutcome::NotOwner => (status::name(status::NOT_OWNER), EXIT_ROUTER_ERROR),
        CancelOutcome::Other(s) if s == status::BAD_REQUEST => (status::name(s), EXIT_BAD_INPUT),
        CancelOutcome::Other(s) => (status::name(s), EXIT_ROUTER_ERROR),
    }
}

pub fn run(args: &CancelArgs) -> i32 {
    set_log_level_warn();
    let prefix = resolve_prefix(args.prefix.as_deref());
    let result = RouterClient::connect(&prefix, &args.network.name()).and_then(|mut c| {
        c.set_timeout(Duration::from_millis(args.timeout_ms));
        c.set_client_id(args.client_id);
        c.cancel(args.route)
    });
    let o = match result {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_NO_ROUTER;
        }
    };
    let (name, code) = outcome(o);
    if args.json {
        say!(
            "{}",
            json!({"route_id": args.route, "client_id": args.client_id, "status": name})
        );
    } else if code == EXIT_OK {
        say!(
            "cancelled route {} of client {}",
            args.route,
            args.client_id
        );
    }
    if code != EXIT_OK {
        let why = match o {
            CancelOutcome::NotFound => {
                "no such route is tracked (never tracked, finished, cancelled or expired)"
            }
            CancelOutcome::NotOwner => "the route is tracked for another client id",
            _ => "the router refused the request",
        };
        eprintln!(
            "error: router answered {name} for route {} of client {}: {why}",
            args.route, args.client_id
        );
    }
    code
}
