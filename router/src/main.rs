//! tdroute-router: time-dependent routing on predicted travel-time snapshots.
#![forbid(unsafe_code)]

/// Counts heap allocations, so that `status` can report those of the steady state (an atomic
/// add per allocation; docs/CLI.md, "Real-time profile").
#[global_allocator]
static GLOBAL: tdroute_common::alloc_count::CountingAllocator =
    tdroute_common::alloc_count::CountingAllocator;
fn main() {
    std::process::exit(tdroute_router::cli::main());
}
