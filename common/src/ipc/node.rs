//! Node creation with an explicit default config and dead-node cleanup.
#![warn(missing_docs)]

use iceoryx2::prelude::*;

use super::IpcError;

/// The iceoryx2 node type every wrapper uses (inter-process, single-threaded ports).
pub type IpcNode = Node<ipc::Service>;

/// Creates a node named `name` with `Config::default()` (so iceoryx2 does not look for a
/// config file and warn that it found none). Creation also removes the resources of dead
/// nodes (iceoryx2's `cleanup_dead_nodes_on_creation`), so a process restarted after a
/// `kill -9` needs no manual cleanup.
///
/// Signals: iceoryx2's default `HandleTerminationRequests` is kept, so SIGINT/SIGTERM make
/// WaitSet waits return instead of killing the process, and the caller can shut down cleanly.
pub fn create_node(name: &str) -> Result<IpcNode, IpcError> {
    let node_name =
        NodeName::new(name).map_err(|e| IpcError::Node(format!("name {name:?}: {e:?}")))?;
    NodeBuilder::new()
        .name(&node_name)
        .config(&Config::default())
        .create::<ipc::Service>()
        .map_err(|e| IpcError::Node(format!("{e:?}")))
}

/// Removes what dead processes left behind (ports, data segments); returns how many dead nodes
/// were cleaned up. Cheap enough to call when a peer looks gone (e.g. on a stale snapshot).
pub fn cleanup_dead_nodes(node: &IpcNode) -> u64 {
    node.try_cleanup_dead_nodes().cleanups
}

/// Quiets iceoryx2's own logging below warnings (its default prints info lines), and makes
/// what it still logs one short line per message, a burst folded into one line per second
/// (`log.rs`).
pub fn set_log_level_warn() {
    super::log::install();
    set_log_level(LogLevel::Warn);
}

/// Which of the services of `names` exist right now (in any messaging pattern). Empty once
/// every process using them has stopped and dead nodes were cleaned up: demos and tests use it
/// to prove they left nothing behind in shared memory.
pub fn existing_services(names: &super::ServiceNames) -> Result<Vec<String>, IpcError> {
    let config = Config::default();
    let mut found = Vec::new();
    for name in names.all() {
        let sn = super::names::service_name(&name)?;
        for pattern in [
            MessagingPattern::PublishSubscribe,
            MessagingPattern::Event,
            MessagingPattern::RequestResponse,
        ] {
            let exists = <ipc::Service as Service>::does_exist(&sn, &config, pattern)
                .map_err(|e| IpcError::service(&name, e))?;
            if exists {
                found.push(name.clone());
                break;
            }
        }
    }
    Ok(found)
}
