//! Read-only tables the step function gathers from, built once per (network, config).
//!
//! The paper's Edge class (Table 2) splits into these per-arc constants (one 16-byte
//! [`ArcConst`] per arc, so one gather fetches everything the hot loop needs) and the mutable
//! per-arc counters kept by [`crate::Simulation`]. Its Node class maps onto the network's CSR
//! (connections), the open flags here, and the inflow state in the simulation.
//!
//! ## Occupancy, per speed law
//! Both laws compute an arc's occupancy as `load[arc] * occ_factor[arc]`, where `load` is the
//! sum over the vehicles on the arc of a per-vehicle-category weight:
//!
//! - **paper** (Algorithm 2 as written, density = vehicle count): `occ = sum(thickness_v) /
//!   length * edge_thickness`, i.e. weight = vehicle thickness, factor = edge thickness / length.
//!   Its unit is metres (not dimensionless), kept for reproduction.
//! - **continuous** (default): the fraction of the road surface covered by vehicles,
//!   `occ = sum(thickness_v * length_v) / (length * edge_thickness)`, dimensionless, 1 meaning
//!   bumper to bumper over every lane. Weight = thickness x length, factor = 1/(length x width).

use tdroute_common::RoadNetwork;

use crate::config::ModelConfig;
use crate::speed_law::SpeedLaw;

/// Lengths below this (m) count as this in occupancy factors, so zero-length arcs stay finite.
pub const MIN_LENGTH_M: f32 = 0.1;

/// Per-arc constants of the model, computed once per network so the step reads one small
/// record per arc.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C)]
pub struct ArcConst {
    /// Arc length (m), at least [`MIN_LENGTH_M`].
    pub length_m: f32,
    /// occupancy = load * occ_factor.
    pub occ_factor: f32,
    /// Free-flow speed of the arc's road category (m/s).
    pub free_flow_mps: f32,
    /// Jam speed of the arc's road category (m/s).
    pub jam_mps: f32,
}

/// Everything the step needs that does not change while it runs, precomputed from the network
/// and the config.
#[derive(Debug, Clone)]
pub struct ModelTables {
    /// Per arc, by arc id.
    pub arcs: Vec<ArcConst>,
    /// Per vehicle category: contribution to `load`.
    pub cat_load: Vec<f32>,
    /// Per vehicle category: maximum speed (m/s).
    pub cat_vmax: Vec<f32>,
    /// Cumulative normalised category shares, for drawing a category.
    pub cat_cdf: Vec<f32>,
    /// Cumulative arc lengths (m, f64), for placing vehicles uniformly along the road length.
    pub length_cdf: Vec<f64>,
    /// Whether each node is open to external traffic.
    pub open: Vec<bool>,
    /// The open nodes, ascending.
    pub open_nodes: Vec<u32>,
    /// The speed law of the config.
    pub law: SpeedLaw,
}

impl ModelTables {
    /// The tables of `net` under `cfg`.
    pub fn new(net: &RoadNetwork, cfg: &ModelConfig) -> Self {
        let cats = net.categories();
        let arcs = (0..net.n_arcs())
            .map(|a| {
                let c = cats.get(net.category_of(a));
                let len = net.length_m(a);
                let l = len.max(MIN_LENGTH_M);
                let w = c.thickness_m();
                ArcConst {
                    length_m: len,
                    occ_factor: match cfg.speed_law {
                        SpeedLaw::Paper => w / l,
                        SpeedLaw::Continuous => 1.0 / (l * w),
                    },
                    free_flow_mps: c.free_flow_mps,
                    jam_mps: c.jam_mps,
                }
            })
            .collect();
        let cat_load = cfg
            .vehicles
            .iter()
            .map(|v| match cfg.speed_law {
                SpeedLaw::Paper => v.thickness_m,
                SpeedLaw::Continuous => v.thickness_m * v.length_m,
            })
            .collect();
        let cat_vmax = cfg.vehicles.iter().map(|v| v.max_speed_kmh / 3.6).collect();
        let total: f32 = cfg.vehicles.iter().map(|v| v.share).sum();
        let mut acc = 0.0;
        let mut cat_cdf: Vec<f32> = cfg
            .vehicles
            .iter()
            .map(|v| {
                acc += v.share / total;
                acc
            })
            .collect();
        if let Some(last) = cat_cdf.last_mut() {
            *last = 1.0;
        }
        let mut sum = 0.0f64;
        let length_cdf = (0..net.n_arcs())
            .map(|a| {
                sum += net.length_m(a) as f64;
                sum
            })
            .collect();
        let open: Vec<bool> = match &cfg.open_nodes {
            None => (0..net.n_nodes() as u32).map(|u| net.is_open(u)).collect(),
            Some(list) => {
                let mut o = vec![false; net.n_nodes()];
                for &u in list {
                    assert!(
                        (u as usize) < net.n_nodes(),
                        "open node {u} out of range: call ModelConfig::check_network first"
                    );
                    o[u as usize] = true;
                }
                o
            }
        };
        let open_nodes = (0..net.n_nodes() as u32)
            .filter(|&u| open[u as usize])
            .collect();
        ModelTables {
            arcs,
            cat_load,
            cat_vmax,
            cat_cdf,
            length_cdf,
            open,
            open_nodes,
            law: cfg.speed_law,
        }
    }
}
