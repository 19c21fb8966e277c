//! Per-network routing data, built once and shared by every snapshot and thread.

use std::sync::Arc;

use tdroute_common::RoadNetwork;

use crate::cch::Cch;
use crate::chains::{Chains, NONE};
use crate::core_graph::CoreGraph;
use crate::hierarchy::Hierarchy;
use crate::landmarks::{Landmarks, ReverseGraph, DEFAULT_LANDMARKS};
use crate::order_cache::{self, CacheDir, OrderCacheUse};

/// Where the per-arc lower bound for TD-A* comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LowerBoundSource {
    /// Free-flow time (length / free-flow speed), landmarks built once here. Used when the
    /// network has geometry: predicted times are never below free flow, and a snapshot that
    /// goes below is handled by scaling (see [`crate::PreparedSnapshot`]).
    FreeFlow,
    /// The network has no geometry (e.g. loaded from a profile CSV: every node at one point), so
    /// free-flow times mean nothing; each snapshot builds landmarks on its own per-arc minimum
    /// over slots. Only sensible for small networks, which is what profile networks are.
    PerSnapshot,
}

/// A road network plus the data every query on it can reuse.
#[derive(Debug)]
pub struct RoutingNetwork {
    net: Arc<RoadNetwork>,
    pub(crate) rev: ReverseGraph,
    pub(crate) source: LowerBoundSource,
    /// Per-arc lower bound the landmarks were built on (free-flow), empty for `PerSnapshot`.
    pub(crate) lower: Vec<f64>,
    pub(crate) landmarks: Option<Landmarks>,
    /// Each node's **row** in every per-node search table (the search's labels, both landmark
    /// sets): core nodes (`chains.rs`) first, in id order (with a CCH: in its nested-dissection
    /// order, so a rank is a row), then the interior ones. A search
    /// relaxes chains as shortcuts and so labels almost only core nodes; packed at the front,
    /// their labels and landmark rows lie together (about 0.4 MB on cal) instead of spread
    /// over the whole tables.
    pub(crate) row: Arc<[u32]>,
    /// The node of each row (inverse of `row`).
    pub(crate) node_at: Vec<u32>,
    /// Per row: the node has at most two distinct neighbours, so on a chain (or a dead end) a
    /// label-setting search passes through it without the heap (see `search.rs`).
    pub(crate) pass_through: Vec<bool>,
    /// Each row's out-arcs with what the search needs of them in one record, in row order:
    /// `hops[hop_first[r]..hop_first[r + 1]]`.
    pub(crate) hop_first: Vec<u32>,
    pub(crate) hops: Vec<Hop>,
    /// For each arc into a pass-through node: where a route can go next (`cont_first[arc]..
    /// cont_first[arc + 1]` into `cont`): the node's out-arcs minus the U-turn and self loops.
    /// Walking a chain then reads one small record per step instead of the CSR and flags.
    pub(crate) cont_first: Vec<u32>,
    pub(crate) cont: Vec<Continuation>,
    /// The runs of interior nodes as shortcuts (see `chains.rs`).
    pub(crate) chains: Chains,
    /// The core graph each snapshot's past-the-horizon landmarks are built on (`core_graph.rs`,
    /// `horizon.rs`);
    /// without landmarks for [`LowerBoundSource::PerSnapshot`].
    pub(crate) core: CoreGraph,
    /// The core graph's contraction hierarchy under free-flow times, for the search's exact
    /// free-flow potential (`hierarchy.rs`); its node `r` is the core node of row `r`. Built
    /// with the free-flow landmarks (none for [`LowerBoundSource::PerSnapshot`]), for small
    /// cores only (`hierarchy::MAX_NODES`), and only without a CCH
    /// ([`CorePotential::Landmarks`]).
    pub(crate) hierarchy: Option<Hierarchy>,
    /// The core graph's customizable contraction hierarchy (`cch.rs`), on every network with
    /// free-flow lower bounds unless [`CorePotential::Landmarks`]: each snapshot customizes it
    /// on its per-arc minima and last-slot values, and the search's potential is then the
    /// exact distance under those (`cch_potential.rs`). Its node `r` is the core node of row
    /// `r`, and so is its rank `r` (the rows are in its order), which is how the search asks
    /// it; its input edges are [`CoreGraph::edges`] in order.
    pub(crate) cch: Option<Cch>,
}

/// Which exact potential the core graph gets (docs/ROUTING.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CorePotential {
    /// The CCH on every network with free-flow lower bounds (geometry and positive free-flow
    /// times), whatever its size: what [`RoutingNetwork::new`] builds. It is the fastest
    /// potential measured at every size from cal (21k nodes: fewer pops, a third of the
    /// per-snapshot preparation) to Maine (195k), docs/BENCHMARKS.md.
    #[default]
    Auto,
    /// The CCH: today the same as [`CorePotential::Auto`], kept so that a test or bench that
    /// needs the CCH says so.
    Cch,
    /// No CCH: the hierarchy for small cores, the landmarks alone above (what the engine did
    /// before the CCH; the routing bench's same-run baseline).
    Landmarks,
}

/// One way on from a pass-through node.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Continuation {
    pub arc: u32,
    /// The row of the arc's head.
    pub head: u32,
    /// Whether `head` is pass-through as well.
    pub pass: bool,
}

/// One out-arc of a row, as the search relaxes it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Hop {
    pub arc: u32,
    /// The row of the arc's head.
    pub head: u32,
    /// The chain this arc starts, or `chains::NONE`.
    pub chain: u32,
    /// The row of that chain's end (`head` without a chain).
    pub end: u32,
}

impl RoutingNetwork {
    /// Everything a query on `net` reuses (chains, rows, landmarks, the core graph and its
    /// hierarchy: about 80 ms on cal), with the lower-bound source chosen from the network
    /// (free flow if it has geometry and positive free-flow times, else per snapshot).
    pub fn new(net: Arc<RoadNetwork>) -> Self {
        let source = Self::new_source(&net);
        Self::with_source(net, source)
    }

    /// Like [`RoutingNetwork::new`] with the lower-bound source forced (tests, benches).
    pub fn with_source(net: Arc<RoadNetwork>, source: LowerBoundSource) -> Self {
        Self::with_options(net, source, CorePotential::Auto, &CacheDir::Off).0
    }

    /// Like [`RoutingNetwork::new`] with the exact potential chosen (see [`CorePotential`]).
    pub fn with_potential(net: Arc<RoadNetwork>, potential: CorePotential) -> Self {
        let source = Self::new_source(&net);
        Self::with_options(net, source, potential, &CacheDir::Off).0
    }

    /// Like [`RoutingNetwork::with_potential`], with a large core's nested-dissection order
    /// taken from the cache in `dir` if it holds a valid one for this core, else computed
    /// and written there (`order_cache.rs`); says how the cache was used. What a router
    /// does at start: the order is most of the per-network time on a large network.
    pub fn with_order_cache(
        net: Arc<RoadNetwork>,
        potential: CorePotential,
        dir: &CacheDir,
    ) -> (Self, OrderCacheUse) {
        let source = Self::new_source(&net);
        Self::with_options(net, source, potential, dir)
    }

    fn new_source(net: &RoadNetwork) -> LowerBoundSource {
        let n = net.n_nodes();
        let has_geometry = n > 0 && (1..n as u32).any(|u| net.coord(u) != net.coord(0));
        let usable = (0..net.n_arcs()).all(|a| {
            let x = net.free_flow_time_s(a) as f64;
            x.is_finite() && x > 0.0
        });
        if has_geometry && usable {
            LowerBoundSource::FreeFlow
        } else {
            LowerBoundSource::PerSnapshot
        }
    }

    fn with_options(
        net: Arc<RoadNetwork>,
        source: LowerBoundSource,
        potential: CorePotential,
        cache: &CacheDir,
    ) -> (Self, OrderCacheUse) {
        let rev = ReverseGraph::of(&net);
        let chains = Chains::build(&net, &rev);
        let mut node_at: Vec<u32> = (0..net.n_nodes() as u32)
            .filter(|&v| !chains.interior[v as usize])
            .collect();
        let n_core = node_at.len();
        let small = n_core <= crate::hierarchy::MAX_NODES;
        let use_cch = source == LowerBoundSource::FreeFlow
            && match potential {
                CorePotential::Auto | CorePotential::Cch => true,
                CorePotential::Landmarks => false,
            };
        let mut cache_use = OrderCacheUse::NotNeeded;
        if use_cch {
            // The core's rows in nested-dissection order: the CCH's ranks are then its rows,
            // and nodes of one cell of the dissection (near each other in the plane) get
            // nearby rows, so a search's labels and the CCH's memo lie together.
            let order;
            (order, cache_use) = core_order(&net, &chains, &node_at, cache);
            node_at = order.iter().map(|&i| node_at[i as usize]).collect();
        }
        node_at.extend((0..net.n_nodes() as u32).filter(|&v| chains.interior[v as usize]));
        let mut row = vec![0u32; net.n_nodes()];
        for (r, &v) in node_at.iter().enumerate() {
            row[v as usize] = r as u32;
        }
        let row: Arc<[u32]> = row.into();
        let (lower, landmarks) = match source {
            LowerBoundSource::FreeFlow => {
                let lower: Vec<f64> = (0..net.n_arcs())
                    .map(|a| net.free_flow_time_s(a) as f64)
                    .collect();
                let lm = Landmarks::build(&net, &rev, &lower, DEFAULT_LANDMARKS, row.clone());
                (lower, Some(lm))
            }
            LowerBoundSource::PerSnapshot => (Vec::new(), None),
        };
        let pass_through: Vec<bool> = node_at
            .iter()
            .map(|&u| net.undirected_degree(u) <= 2)
            .collect();
        let mut hop_first = Vec::with_capacity(net.n_nodes() + 1);
        let mut hops = Vec::with_capacity(net.n_arcs());
        for &u in &node_at {
            hop_first.push(hops.len() as u32);
            for a in net.out_arcs(u) {
                let head = row[net.head(a) as usize];
                let chain = chains.start_of[a];
                let end = if chain == NONE {
                    head
                } else {
                    row[chains.end[chain as usize] as usize]
                };
                hops.push(Hop {
                    arc: a as u32,
                    head,
                    chain,
                    end,
                });
            }
        }
        hop_first.push(hops.len() as u32);
        let mut cont_first = Vec::with_capacity(net.n_arcs() + 1);
        let mut cont = Vec::new();
        for a in 0..net.n_arcs() {
            cont_first.push(cont.len() as u32);
            let (from, x) = (net.tail(a), net.head(a));
            if pass_through[row[x as usize] as usize] {
                for b in net.out_arcs(x) {
                    let h = net.head(b);
                    if h != from && h != x {
                        let head = row[h as usize];
                        cont.push(Continuation {
                            arc: b as u32,
                            head,
                            pass: pass_through[head as usize],
                        });
                    }
                }
            }
        }
        cont_first.push(cont.len() as u32);
        let core = landmarks.as_ref().map_or_else(CoreGraph::default, |lm| {
            CoreGraph::build(&net, &chains, lm, &node_at[..n_core])
        });
        let cch = use_cch.then(|| {
            // The rows are already in the order (above).
            let edges: Vec<(u32, u32)> = core.edges().map(|(u, v, _)| (u, v)).collect();
            let identity: Vec<u32> = (0..n_core as u32).collect();
            let cch = Cch::with_order(&identity, &edges);
            // The search asks the potential by row: a rank must be its row.
            debug_assert!(cch.rank.iter().enumerate().all(|(r, &k)| k as usize == r));
            cch
        });
        let hierarchy = (landmarks.is_some() && small && !use_cch).then(|| {
            let len = |src: u32| match src as usize {
                a if a < net.n_arcs() => lower[a],
                a => chains
                    .arcs_of((a - net.n_arcs()) as u32)
                    .iter()
                    .map(|&b| lower[b as usize])
                    .sum(),
            };
            Hierarchy::build(
                core.n_core(),
                core.edges().map(|(u, v, src)| (u, v, len(src))),
            )
        });
        let rn = RoutingNetwork {
            chains,
            core,
            net,
            rev,
            row,
            node_at,
            pass_through,
            hop_first,
            hops,
            cont_first,
            cont,
            source,
            lower,
            landmarks,
            hierarchy,
            cch,
        };
        (rn, cache_use)
    }

    /// Where a route to interior node `t` comes from: for each chain through it, the row of
    /// the chain's start and the free-flow time from there to `t` (the seeds of a hierarchy
    /// query to `t`).
    pub(crate) fn free_flow_entries(&self, t: u32) -> impl Iterator<Item = (u32, f64)> + '_ {
        let ch = &self.chains;
        ch.through(t).iter().filter_map(move |&c| {
            let (_, acc) = ch.reach(&self.net, c, t, |a| self.lower[a])?;
            Some((self.row[ch.start[c as usize] as usize], acc))
        })
    }

    /// The road network routed on.
    pub fn network(&self) -> &RoadNetwork {
        &self.net
    }
    /// The road network's shared handle, for a caller that keeps it beyond this value.
    pub fn network_arc(&self) -> &Arc<RoadNetwork> {
        &self.net
    }
    /// Where TD-A*'s lower bounds come from on this network (see [`LowerBoundSource`]).
    pub fn lower_bound_source(&self) -> LowerBoundSource {
        self.source
    }
    /// Row `r`'s out-arcs (see the field `hops`).
    #[inline]
    pub(crate) fn hops_of(&self, r: u32) -> &[Hop] {
        &self.hops[self.hop_first[r as usize] as usize..self.hop_first[r as usize + 1] as usize]
    }

    /// Whether the core graph has a contraction hierarchy (cores up to `hierarchy::MAX_NODES`
    /// nodes), so tracked routes get the exact free-flow potential.
    pub fn has_hierarchy(&self) -> bool {
        self.hierarchy.is_some()
    }

    /// Whether the core graph has a customizable contraction hierarchy (see [`CorePotential`]),
    /// so every search's potential is the exact distance under the snapshot's minima.
    pub fn has_cch(&self) -> bool {
        self.cch.is_some()
    }

    /// The CCH's size, if there is one: nodes (the core's), supergraph edges, and the depth
    /// of its elimination tree (what a potential query walks at most), for benches and logs.
    pub fn cch_size(&self) -> Option<(usize, usize, usize)> {
        self.cch
            .as_ref()
            .map(|c| (c.n_nodes(), c.n_edges(), c.depth()))
    }

    /// How many chains the search relaxes as one shortcut each (see `chains.rs`).
    pub fn chain_count(&self) -> usize {
        self.chains.len()
    }
}

/// The nested-dissection order of the core graph whose nodes are `core` (ids): indices into
/// `core`, contracted first to last. Its edges are the arcs between core nodes and the chains
/// (as in `CoreGraph::build`), its positions the nodes' coordinates on a plane.
fn core_order(
    net: &RoadNetwork,
    chains: &Chains,
    core: &[u32],
    cache: &CacheDir,
) -> (Vec<u32>, OrderCacheUse) {
    let mut index = vec![NONE; net.n_nodes()];
    for (i, &v) in core.iter().enumerate() {
        index[v as usize] = i as u32;
    }
    let mut edges = Vec::with_capacity(net.n_arcs());
    for a in 0..net.n_arcs() {
        let (u, v) = (index[net.tail(a) as usize], index[net.head(a) as usize]);
        if u != NONE && v != NONE {
            edges.push((u, v));
        }
    }
    for c in 0..chains.len() {
        let (u, v) = (chains.start[c], chains.end[c]);
        edges.push((index[u as usize], index[v as usize]));
    }
    let xy: Vec<(f64, f64)> = core.iter().map(|&v| plane(net, v)).collect();
    let compute = || Cch::order(core.len(), &xy, &edges);
    if core.len() <= order_cache::MIN_CORE {
        return (compute(), OrderCacheUse::NotNeeded);
    }
    order_cache::order_with(cache, &xy, &edges, compute)
}

/// Node `v`'s position on a plane, for the nested-dissection order: planar coordinates as they
/// are, longitude scaled by the cosine of the latitude.
fn plane(net: &RoadNetwork, v: u32) -> (f64, f64) {
    let c = net.coord(v);
    match net.coord_system() {
        tdroute_common::CoordSystem::LonLat => (c.x * c.y.to_radians().cos(), c.y),
        tdroute_common::CoordSystem::Planar { .. } => (c.x, c.y),
    }
}
