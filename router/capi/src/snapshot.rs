//! The zero-copy snapshot view and the road -> arc map, in safe Rust.

use std::path::Path;
use std::time::Duration;

use tdroute_common::ipc::{
    create_node, IpcNode, ServiceNames, SnapshotQos, SnapshotSample, SnapshotSubscriber,
};
use tdroute_common::snapshot::Snapshot;
use tdroute_common::{CategoryTable, NetworkSpec, RoadNetwork};

use crate::error::Failure;
use crate::types::tdr_error::*;
use crate::types::{tdr_network_info, tdr_snapshot_view};

/// A subscriber of one network's snapshots and the sample it holds for C.
pub struct Reader {
    // Drop order: the held sample before the subscriber before the node.
    held: Option<SnapshotSample>,
    sub: SnapshotSubscriber,
    _node: IpcNode,
}

impl Reader {
    /// Opens the snapshot service of `network` under `prefix` (created if no predictor runs yet).
    pub fn open(prefix: &str, network: &str) -> Result<Self, Failure> {
        tdroute_common::ipc::set_log_level_warn();
        let ipc = |e: tdroute_common::ipc::IpcError| Failure::new(TDR_ERR_IPC, e.to_string());
        let names = ServiceNames::new(prefix, network)
            .map_err(|e| Failure::new(TDR_ERR_INVALID_ARGUMENT, e.to_string()))?;
        let node =
            create_node(&format!("tdroute-capi-reader-{}", std::process::id())).map_err(ipc)?;
        let sub = SnapshotSubscriber::open(&node, &names, &SnapshotQos::default()).map_err(ipc)?;
        Ok(Reader {
            held: None,
            sub,
            _node: node,
        })
    }

    /// Takes the newest snapshot (waiting up to `timeout` if none is new) and describes it.
    /// The previous one is released first, so at most one sample is held. With nothing new
    /// within `timeout`, the one held stays and is described again; `TIMEOUT` if none is held.
    pub fn acquire(&mut self, timeout: Duration) -> Result<tdr_snapshot_view, Failure> {
        let ipc = |e: tdroute_common::ipc::IpcError| Failure::new(TDR_ERR_IPC, e.to_string());
        if self.sub.has_new().map_err(ipc)? || self.held.is_none() {
            self.held = None;
            self.held = self.sub.wait_latest(timeout).map_err(ipc)?;
        }
        let s = self
            .held
            .as_ref()
            .ok_or_else(|| Failure::from(TDR_ERR_TIMEOUT))?;
        let h = s.header();
        // The values section only (the summaries follow it in the sample: docs/WIRE.md).
        let values = s.view().tt;
        Ok(tdr_snapshot_view {
            sequence: h.sequence,
            fingerprint: h.fingerprint,
            t0_s: h.t0_s,
            slot_s: h.slot_s,
            n_slots: h.n_slots,
            n_arcs: h.n_arcs,
            version: h.version,
            reserved: 0,
            values: values.as_ptr(),
            n_values: values.len(),
            received_ns: s.received_ns(),
        })
    }

    /// Releases the held sample (its view's pointers are then invalid).
    pub fn release(&mut self) {
        self.held = None;
    }

    /// Writes the held snapshot to `path` in the snapshot file format (docs/WIRE.md), which
    /// `tdroute-router route --snapshot` reads: a copy, for logs and offline checks.
    pub fn save(&self, path: &Path) -> Result<(), Failure> {
        let s = self.held.as_ref().ok_or_else(|| {
            Failure::new(TDR_ERR_INVALID_ARGUMENT, "no snapshot acquired to save")
        })?;
        // The sample's payload is the values then the summaries (layout version 2).
        let v = s.view();
        let snap = Snapshot {
            header: *v.header,
            tt: v.tt.to_vec(),
            summary: v.summary.to_vec(),
        };
        snap.write_file(path)
            .map_err(|e| Failure::new(TDR_ERR_INVALID_ARGUMENT, format!("{}: {e}", path.display())))
    }
}

/// Loads a network spec as every command takes it (`builtin`, `sstd:PREFIX`, `dimacs:PREFIX`, ...).
pub fn load_network(spec: &str) -> Result<RoadNetwork, Failure> {
    let spec: NetworkSpec = spec.parse().map_err(|e| {
        Failure::new(
            TDR_ERR_INVALID_ARGUMENT,
            format!("network spec {spec:?}: {e}"),
        )
    })?;
    spec.load(&CategoryTable::default())
        .map_err(|e| Failure::new(TDR_ERR_NETWORK, e.to_string()))
}

/// The counts C needs to size its buffers and check a snapshot against the network.
pub fn info(net: &RoadNetwork) -> tdr_network_info {
    tdr_network_info {
        n_nodes: net.n_nodes() as u32,
        n_arcs: net.n_arcs() as u32,
        fingerprint: net.fingerprint(),
    }
}

/// The arc index (the snapshot's column) of the road `u -> v`: the lowest such arc id when
/// there are parallel roads (arc order: docs/CLI.md, `tdroute-router arcs`).
pub fn arc(net: &RoadNetwork, u: u32, v: u32) -> Result<u32, Failure> {
    let n = net.n_nodes();
    for x in [u, v] {
        if x as usize >= n {
            return Err(Failure::new(
                TDR_ERR_INVALID_ARGUMENT,
                format!(
                    "node {x}: the network has nodes 0..={}",
                    n.saturating_sub(1)
                ),
            ));
        }
    }
    net.out_arcs(u)
        .find(|&a| net.head(a) == v)
        .map(|a| a as u32)
        .ok_or_else(|| Failure::new(TDR_ERR_NO_ARC, format!("no road {u} -> {v}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roads_map_to_their_arcs_and_strangers_are_refused() {
        let net = load_network("builtin:small").unwrap();
        let mut checked = 0;
        for u in 0..net.n_nodes() as u32 {
            for a in net.out_arcs(u) {
                let v = net.head(a);
                let got = arc(&net, u, v).unwrap();
                assert_eq!(net.head(got as usize), v);
                assert!(got as usize <= a, "the lowest parallel arc");
                checked += 1;
            }
        }
        assert_eq!(checked, net.n_arcs());
        let n = net.n_nodes() as u32;
        assert_eq!(arc(&net, n, 0).unwrap_err().code, TDR_ERR_INVALID_ARGUMENT);
        assert_eq!(
            arc(&net, 0, u32::MAX).unwrap_err().code,
            TDR_ERR_INVALID_ARGUMENT
        );
        assert_eq!(arc(&net, 0, 0).unwrap_err().code, TDR_ERR_NO_ARC);
        assert_eq!(
            load_network("nonsense:x").unwrap_err().code,
            TDR_ERR_INVALID_ARGUMENT
        );
        assert_eq!(
            load_network("sstd:/nonexistent/x").unwrap_err().code,
            TDR_ERR_NETWORK
        );
    }
}
