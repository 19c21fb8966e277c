//! tdroute-router: time-dependent routing on predicted travel-time snapshots.
#![forbid(unsafe_code)]
fn main() {
    std::process::exit(tdroute_router::cli::main());
}
