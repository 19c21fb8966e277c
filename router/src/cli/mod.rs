//! Command-line interface of `tdroute-router`: one file per subcommand, `main.rs` only calls
//! [`main`].
//!
//! Exit codes shared by every subcommand: 0 success, 1 the answer is "no route" (target
//! unreachable), 2 bad input (arguments, files, snapshot validation, unknown nodes).

pub mod route;

use clap::{Parser, Subcommand};

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: the target is unreachable.
pub const EXIT_UNREACHABLE: i32 = 1;
/// Exit code: bad input.
pub const EXIT_BAD_INPUT: i32 = 2;

#[derive(Debug, Parser)]
#[command(
    name = "tdroute-router",
    version,
    about = "Time-dependent routing on predicted travel-time snapshots"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Answer one query, or a batch from a CSV file, offline.
    Route(route::RouteArgs),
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
    }
}
