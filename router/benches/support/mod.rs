//! What the router benches share: which network to run on and size knobs from the environment.

use tdroute_common::{data, NetworkSpec};

/// `$TDROUTE_BENCH_NETWORK` if set, else the paper's `cal` from the data folder; `None` (after a
/// `SKIP` line from [`data::require`]) when cal is not there.
pub fn bench_network() -> Option<NetworkSpec> {
    match std::env::var("TDROUTE_BENCH_NETWORK") {
        Ok(s) => Some(
            s.parse()
                .unwrap_or_else(|e| panic!("TDROUTE_BENCH_NETWORK: {e}")),
        ),
        Err(_) => data::require("tpq-road-networks/cal", ".cnode").map(NetworkSpec::Sstd),
    }
}

/// A count from the environment variable `name`, or `default`.
pub fn env_count(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}
