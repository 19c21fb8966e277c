//! Helpers shared by the predictor's integration tests.
#![allow(dead_code)]

use std::sync::Arc;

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
