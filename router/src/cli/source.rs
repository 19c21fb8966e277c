//! The "what to route on" arguments shared by `eval` and `plot map`: a profile CSV, or a network
//! spec plus a snapshot file, loaded and validated with one error message for exit code 2.

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use tdroute_common::snapshot::{Expected, Validated};
use tdroute_common::{CategoryTable, NetworkSpec, RoadNetwork, Snapshot};

/// Where an offline command gets its network and snapshot: a profile CSV that holds both, or a
/// network spec with a snapshot file; `load` validates the snapshot once.
#[derive(Debug, Clone, Args)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["profile", "network"])))]
pub struct SourceArgs {
    /// Profile CSV (`from,to,time,travel_time`): network and snapshot in one file.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["network", "snapshot"])]
    pub profile: Option<PathBuf>,
    /// Network: builtin, builtin:NAME, sstd:PREFIX, dimacs:PREFIX or osm:FILE.osm.pbf (needs
    /// --snapshot).
    #[arg(long, value_name = "SPEC", requires = "snapshot")]
    pub network: Option<NetworkSpec>,
    /// Snapshot file for --network.
    #[arg(long, value_name = "FILE", requires = "network")]
    pub snapshot: Option<PathBuf>,
    /// Config file whose road tables (`[classify]`, `[[category]]`) give the network's
    /// categories, e.g. the predictor's config (docs/CONFIG.md); other tables are ignored here.
    #[arg(long, value_name = "FILE", requires = "network")]
    pub config: Option<PathBuf>,
}

/// The road categories of `--config FILE`, or the defaults.
pub fn categories(config: Option<&std::path::Path>) -> Result<CategoryTable, String> {
    match config {
        Some(p) => CategoryTable::from_config_file(p).map_err(|e| e.to_string()),
        None => Ok(CategoryTable::default()),
    }
}

/// The network `spec` with the road categories of `--config FILE` (or the defaults). A config
/// that does not suit the network (too few categories for a built-in one) is the config's
/// error and names its file.
pub fn load_network(
    spec: &NetworkSpec,
    config: Option<&std::path::Path>,
) -> Result<RoadNetwork, String> {
    let cats = categories(config)?;
    spec.check_categories(&cats).map_err(|m| match config {
        Some(p) => format!("{}: {m}", p.display()),
        None => m,
    })?;
    spec.load(&cats).map_err(|e| e.to_string())
}

impl SourceArgs {
    /// Loads the network and the snapshot and validates them together, once: the result carries
    /// the proof, so the commands prepare it with `PreparedSnapshot::from_valid` without a second
    /// checksum pass over the payload.
    pub fn load(&self) -> Result<(Arc<RoadNetwork>, Validated<Snapshot>), String> {
        let (net, snap, what) = if let Some(path) = &self.profile {
            let (net, snap) =
                tdroute_common::load::profile::load(path).map_err(|e| e.to_string())?;
            (net, snap, path.clone())
        } else {
            let spec = self.network.as_ref().ok_or("give --profile or --network")?;
            let net = load_network(spec, self.config.as_deref())?;
            let path = self.snapshot.clone().ok_or("--network needs --snapshot")?;
            let snap =
                Snapshot::read_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            (net, snap, path)
        };
        let snap = Validated::new(snap, &Expected::of(&net))
            .map_err(|e| format!("{}: invalid snapshot: {e}", what.display()))?;
        Ok((Arc::new(net), snap))
    }
}
