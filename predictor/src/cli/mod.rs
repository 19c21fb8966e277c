//! The `tdroute-predictor` command line: one file per subcommand, `main.rs` only dispatches.

use std::fmt;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Arc;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use tdroute_common::{NetworkSpec, RoadNetwork};

use crate::config::ModelConfig;

pub mod inspect;
pub mod predict;
pub mod probe;
pub mod run;
pub mod sim_args;

/// The `tdroute-predictor` command line (`main.rs` parses it and calls [`Command`]'s handler).
#[derive(Parser, Debug)]
#[command(
    name = "tdroute-predictor",
    version,
    about = "Traffic model and travel-time prediction"
)]
pub struct Cli {
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands, one file each in this module.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate traffic, roll it over the horizon and write one snapshot file.
    Predict(predict::PredictArgs),
    /// Print a snapshot file's header and a summary.
    Inspect(inspect::InspectArgs),
    /// Publish live snapshots over iceoryx2 shared memory until SIGINT/SIGTERM.
    Run(run::RunArgs),
    /// Drive the routes of `tdroute-router eval` through independent runs of the traffic model.
    Probe(probe::ProbeArgs),
}

/// A failure the user can fix: printed as `error: ...`, exit status 2 ([`EXIT_USAGE`]).
#[derive(Debug)]
pub struct CliError(pub String);

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
// Not `std::error::Error`: that would clash with the blanket `From` below.

impl<E: std::error::Error> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError(e.to_string())
    }
}

/// Exit status of a runtime failure (transport error while running).
pub const EXIT_RUNTIME: i32 = 1;
/// Exit status of bad input: arguments, files, a /dev/shm too small for the service.
pub const EXIT_USAGE: i32 = 2;
/// Exit status when another predictor already publishes on the service.
pub const EXIT_BUSY: i32 = 3;

/// A failed command: the message printed as `error: ...` and the exit status.
#[derive(Debug)]
pub struct Failure {
    /// Process exit status ([`EXIT_RUNTIME`], [`EXIT_USAGE`] or [`EXIT_BUSY`]).
    pub code: i32,
    /// What went wrong and what was expected, printed after `error: `.
    pub message: String,
}

impl From<CliError> for Failure {
    fn from(e: CliError) -> Self {
        Failure {
            code: EXIT_USAGE,
            message: e.0,
        }
    }
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Predict(a) => predict::run(&a),
        Command::Inspect(a) => Ok(inspect::run(&a)?),
        Command::Run(a) => run::run(&a),
        Command::Probe(a) => Ok(probe::run(&a)?),
    }
}

/// The config from `--config FILE`, or the defaults.
pub fn load_config(path: Option<&Path>) -> Result<ModelConfig, CliError> {
    match path {
        Some(p) => Ok(ModelConfig::from_toml_file(p)?),
        None => Ok(ModelConfig::default()),
    }
}

/// Loads the network with the config's road categories and checks the config against it.
pub fn load_network(spec: &NetworkSpec, cfg: &ModelConfig) -> Result<Arc<RoadNetwork>, CliError> {
    load_network_for(spec, cfg, None)
}

/// [`load_network`] for a config read from `config_file`: a config error that only shows against
/// the network (an `open_nodes` id beyond it) then names that file like every other config error.
pub fn load_network_for(
    spec: &NetworkSpec,
    cfg: &ModelConfig,
    config_file: Option<&Path>,
) -> Result<Arc<RoadNetwork>, CliError> {
    // A config that does not suit the network is the config's error: it names the file.
    spec.check_categories(cfg.categories()).map_err(|m| {
        CliError(match config_file {
            Some(p) => format!("{}: {m}", p.display()),
            None => format!("config: {m}"),
        })
    })?;
    let net = spec
        .load(cfg.categories())
        .map_err(|e| CliError(format!("network {spec}: {e}")))?;
    cfg.check_network(&net).map_err(|mut e| {
        if let Some(p) = config_file {
            e.path = p.to_path_buf();
        }
        CliError(e.to_string())
    })?;
    Ok(Arc::new(net))
}

/// A progress bar on stderr, hidden when stderr is not a terminal.
pub fn progress_bar(len: u64, what: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(len);
    if let Ok(style) = ProgressStyle::with_template("{msg:>10} [{bar:40}] {pos}/{len} {elapsed}") {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}
