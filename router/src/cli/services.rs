//! `tdroute-router services`: which iceoryx2 services of a prefix and network exist right now.
//! Scripts use it to prove a run left nothing behind in shared memory.

use clap::Args;
use tdroute_common::ipc::{
    cleanup_dead_nodes, create_node, existing_services, resolve_prefix, set_log_level_warn,
    ServiceNames,
};
use tdroute_common::NetworkSpec;

use super::{EXIT_BAD_INPUT, EXIT_NO_ROUTER, EXIT_OK};

/// The arguments of `services` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct ServicesArgs {
    /// Network spec whose services to list (only its name is used).
    #[arg(long, value_name = "SPEC")]
    pub network: NetworkSpec,
    /// Service-name prefix (default $TDROUTE_PREFIX or `tdroute`).
    #[arg(long, value_name = "P")]
    pub prefix: Option<String>,
}

/// Prints one existing service name per line (after removing what dead processes left);
/// exit 0 when none exists, 1 when some do.
pub fn run(args: &ServicesArgs) -> i32 {
    set_log_level_warn();
    let names = match ServiceNames::for_spec(&resolve_prefix(args.prefix.as_deref()), &args.network)
    {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    // Creating a node cleans up dead nodes' resources; run it once more explicitly.
    match create_node(&format!("tdroute-services-{}", std::process::id())) {
        Ok(node) => {
            cleanup_dead_nodes(&node);
        }
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_NO_ROUTER;
        }
    }
    match existing_services(&names) {
        Ok(found) => {
            for f in &found {
                say!("{f}");
            }
            if found.is_empty() {
                EXIT_OK
            } else {
                1
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_NO_ROUTER
        }
    }
}
