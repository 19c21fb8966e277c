//! `tdroute-predictor` under another name, built by `cargo test` for the process tests.
#![forbid(unsafe_code)]
use clap::Parser;

fn main() {
    let cli = tdroute_predictor::cli::Cli::parse();
    if let Err(e) = tdroute_predictor::cli::run(cli) {
        eprintln!("error: {}", e.message);
        std::process::exit(e.code);
    }
}
