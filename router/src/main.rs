//! tdroute-router: time-dependent routing on predicted travel-time snapshots.
fn main() {
    std::process::exit(tdroute_router::cli::main());
}
