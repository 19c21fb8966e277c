//! `tdroute-router` under another name, built by `cargo test` for the process tests.
#![forbid(unsafe_code)]
fn main() {
    std::process::exit(tdroute_router::cli::main());
}
