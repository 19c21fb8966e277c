//! `tdroute-router` under another name, built by `cargo test` for the process tests.
#![forbid(unsafe_code)]

/// As in `tdroute-router`: `status` reports the steady state's heap allocations.
#[global_allocator]
static GLOBAL: tdroute_common::alloc_count::CountingAllocator =
    tdroute_common::alloc_count::CountingAllocator;
fn main() {
    std::process::exit(tdroute_router::cli::main());
}
