//! Helpers shared by the predictor's integration tests.
#![allow(dead_code)]

use std::sync::Arc;

use tdroute_common::ipc::{create_node, set_log_level_warn, IpcNode, ServiceNames};
use tdroute_common::{data, CategoryTable, NetworkSpec, RoadNetwork};
use tdroute_predictor::{InflowConfig, ModelConfig};

pub fn builtin(name: &str) -> Arc<RoadNetwork> {
    Arc::new(
        NetworkSpec::Builtin(name.into())
            .load(&CategoryTable::default())
            .unwrap(),
    )
}

/// The `cal` network, or `None` (with a SKIP line) when the data folder is absent.
pub fn cal() -> Option<Arc<RoadNetwork>> {
    let prefix = data::require("tpq-road-networks/cal", ".cnode")?;
    Some(Arc::new(
        NetworkSpec::Sstd(prefix)
            .load(&CategoryTable::default())
            .expect("cal loads"),
    ))
}

/// The default config without external traffic.
pub fn no_inflow() -> ModelConfig {
    ModelConfig {
        inflow: InflowConfig {
            initial_mean: 0.0,
            sigma: 0.0,
            ..InflowConfig::default()
        },
        ..ModelConfig::default()
    }
}

/// For an in-process publishing test named `tag`: the built-in network `name`, an iceoryx2 node
/// and the service names under a prefix of this process and `tag` (tests run side by side).
pub fn ipc_fixture(name: &str, tag: &str) -> (Arc<RoadNetwork>, IpcNode, ServiceNames) {
    set_log_level_warn();
    let pid = std::process::id();
    let names = ServiceNames::new(&format!("tdptest/{pid}/{tag}"), name).unwrap();
    let node = create_node(&format!("tdptest-{tag}-{pid}")).unwrap();
    (builtin(name), node, names)
}
