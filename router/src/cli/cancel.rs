//! `tdroute-router cancel`: stop tracking a route that a client asked to keep active.

use clap::Args;
use serde_json::json;
use tdroute_common::wire::response::status;

use super::target::{exit_code, RouterTarget};
use super::{EXIT_BAD_INPUT, EXIT_OK, EXIT_ROUTER_ERROR};
use tdroute_client::CancelOutcome;

/// The arguments of `cancel` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct CancelArgs {
    /// Which router (`--network`, `--prefix`, `--timeout-ms`).
    #[command(flatten)]
    pub router: RouterTarget,
    /// The route: `route_id` of the tracking answer (`ask --track --json`), i.e. its request id.
    #[arg(long, value_name = "ID", value_parser = super::bounds::id)]
    pub route: u64,
    /// The client id the route was tracked under (`client_id` in `ask --track --json`); only
    /// that id may cancel it.
    #[arg(long, value_name = "ID", value_parser = super::bounds::id)]
    pub client_id: u64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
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

/// Runs `cancel`; returns the exit code (0 cancelled, 2 bad input, 3 no router, 4 refused).
pub fn run(args: &CancelArgs) -> i32 {
    let result = args.router.connect().and_then(|mut c| {
        c.set_client_id(args.client_id);
        c.cancel(args.route)
    });
    let o = match result {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return exit_code(&e);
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
