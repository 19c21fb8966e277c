//! Command-line interface of `tdroute-router`: one file per subcommand, `main.rs` only calls
//! [`main`].
//!
//! Exit codes shared by every subcommand: 0 success, 1 the answer is "no route" (target
//! unreachable), 2 bad input (arguments, files, snapshot validation, unknown nodes, several
//! routers and no `--network`); the commands that talk to a running router add 3 (no router
//! answering or, without `--network`, none running / transport failure) and 4 (the router
//! answered with another error: no snapshot yet, capacity full, ...).

/// `println!` that ignores a closed stdout (e.g. piped into `head`) instead of panicking.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

pub mod arcs;
pub mod ask;
pub mod bounds;
pub mod cancel;
pub mod endpoints;
#[cfg(feature = "tools")]
pub mod eval;
#[cfg(feature = "tools")]
pub mod measure;
#[cfg(feature = "tools")]
pub mod plot;
pub mod route;
pub mod run;
pub mod services;
pub mod source;
pub mod status;
pub mod subset;
pub mod target;
#[cfg(feature = "tools")]
pub mod view;

use clap::{Parser, Subcommand};

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: the target is unreachable.
pub const EXIT_UNREACHABLE: i32 = 1;
/// Exit code: bad input.
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code: no router answered within the timeout (or the transport failed).
pub const EXIT_NO_ROUTER: i32 = 3;
/// Exit code: the router answered with an error of its own (no snapshot, capacity full, ...).
pub const EXIT_ROUTER_ERROR: i32 = 4;

#[derive(Debug, Parser)]
#[command(
    name = "tdroute-router",
    version,
    about = "Time-dependent routing on predicted travel-time snapshots"
)]
/// The `tdroute-router` command line: one subcommand (docs/CLI.md).
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands; each one's `run` returns the process exit code (docs/CLI.md, "Exit codes").
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Answer one query, or a batch from a CSV file, offline.
    Route(route::RouteArgs),
    /// Serve routes over iceoryx2 from the predictor's live snapshots.
    Run(run::RunArgs),
    /// Ask a running router for a route (optionally tracked).
    Ask(ask::AskArgs),
    /// Stop tracking a route (one a client asked to keep active).
    Cancel(cancel::CancelArgs),
    /// Print a running router's status.
    Status(status::StatusArgs),
    #[cfg(feature = "tools")]
    /// Run predictor + router for a set time under load and report every stage's latency.
    Measure(measure::MeasureArgs),
    #[cfg(feature = "tools")]
    /// (internal) The publisher process of `measure --bench`'s snapshot hand-off.
    #[command(hide = true)]
    HandoffChild(measure::HandoffChildArgs),
    /// List the iceoryx2 services of a prefix and network that exist now (exit 1 if any).
    Services(services::ServicesArgs),
    #[cfg(feature = "tools")]
    /// Compare static, paper and fifo routing over many pairs (the paper's lambda).
    Eval(eval::EvalArgs),
    #[cfg(feature = "tools")]
    /// Draw a picture (PNG and SVG) from eval's CSV files, a network and a snapshot.
    Plot(plot::PlotArgs),
    /// Cut a connected subnetwork of N nodes and write it as sstd:OUT.
    Subset(subset::SubsetArgs),
    /// Print the network's arcs in CSR order (the snapshot's columns), for foreign readers.
    Arcs(arcs::ArcsArgs),
    #[cfg(feature = "tools")]
    /// Serve a web view of the running pipeline (map, congestion, routes, latency).
    View(view::ViewArgs),
}

/// Parses the arguments and runs the subcommand; returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                EXIT_BAD_INPUT
            } else {
                EXIT_OK
            };
        }
    };
    match cli.command {
        Command::Route(args) => route::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Ask(args) => ask::run(&args),
        Command::Cancel(args) => cancel::run(&args),
        Command::Status(args) => status::run(&args),
        Command::Services(args) => services::run(&args),
        #[cfg(feature = "tools")]
        Command::Eval(args) => eval::run(&args),
        #[cfg(feature = "tools")]
        Command::Plot(args) => plot::run(&args),
        Command::Subset(args) => subset::run(&args),
        Command::Arcs(args) => arcs::run(&args),
        #[cfg(feature = "tools")]
        Command::Measure(args) => measure::run(&args),
        #[cfg(feature = "tools")]
        Command::HandoffChild(args) => measure::handoff_child(&args),
        #[cfg(feature = "tools")]
        Command::View(args) => view::run(&args),
    }
}
