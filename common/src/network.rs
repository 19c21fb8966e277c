//! The road network in CSR form.
//!
//! Nodes are `0..n`. Arcs are directed and sorted by tail: the out-arcs of `u` are the arc ids
//! `first_out[u]..first_out[u + 1]` with heads `head[arc]`. The CSR index is the arc id everywhere,
//! the snapshot payload included. An undirected input edge becomes two arcs (the paper's forward and
//! backward traffic) that are each other's [`RoadNetwork::twin`].

use std::ops::Range;

use crate::category::CategoryTable;

/// A node id, `0..n_nodes`: the index into every per-node array.
pub type NodeId = u32;
/// An arc id, `0..n_arcs`: the CSR index, the same in the network, the snapshot payload and
/// every route.
pub type ArcId = u32;

/// Marks "no such arc" in [`RoadNetwork::twin`].
pub const NO_ARC: ArcId = ArcId::MAX;

/// What the node coordinates mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoordSystem {
    /// `x` = longitude, `y` = latitude, in degrees.
    LonLat,
    /// Planar coordinates; one unit is `metres_per_unit` metres.
    Planar {
        /// Metres per coordinate unit.
        metres_per_unit: f64,
    },
}

/// A node position in the network's [`CoordSystem`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coord {
    /// Longitude (degrees) or planar x.
    pub x: f64,
    /// Latitude (degrees) or planar y.
    pub y: f64,
}

/// Mean Earth radius (m) used for great-circle lengths.
pub const EARTH_RADIUS_M: f64 = 6_371_008.8;

/// Great-circle distance in metres between two lon/lat points (haversine).
pub fn haversine_m(a: Coord, b: Coord) -> f64 {
    let (lat1, lat2) = (a.y.to_radians(), b.y.to_radians());
    let dlat = lat2 - lat1;
    let dlon = (b.x - a.x).to_radians();
    let h = (dlat / 2.0).sin().powi(2) + lat1.cos() * lat2.cos() * (dlon / 2.0).sin().powi(2);
    2.0 * EARTH_RADIUS_M * h.sqrt().min(1.0).asin()
}

impl CoordSystem {
    /// Distance in metres between two points of this system.
    pub fn distance_m(&self, a: Coord, b: Coord) -> f64 {
        match *self {
            CoordSystem::LonLat => haversine_m(a, b),
            CoordSystem::Planar { metres_per_unit } => {
                ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt() * metres_per_unit
            }
        }
    }
}

/// A directed road network. Immutable once built; see [`NetworkBuilder`].
#[derive(Debug, Clone)]
pub struct RoadNetwork {
    name: String,
    first_out: Vec<u32>,
    head: Vec<NodeId>,
    tail: Vec<NodeId>,
    twin: Vec<ArcId>,
    length_m: Vec<f32>,
    category: Vec<u8>,
    coords: Vec<Coord>,
    coord_system: CoordSystem,
    open: Vec<bool>,
    degree: Vec<u32>,
    categories: CategoryTable,
    fingerprint: u64,
    osm: OsmIds,
}

/// The OpenStreetMap node id of every node and the index back, for networks imported from
/// OSM (empty otherwise). Kept beside the CSR arrays, outside the fingerprint: the ids name
/// nodes for people and other tools, they do not change routes.
#[derive(Debug, Clone, Default)]
struct OsmIds {
    /// By node id.
    ids: Vec<i64>,
    /// (OSM id, node id), sorted by OSM id.
    index: Vec<(i64, NodeId)>,
}

impl RoadNetwork {
    /// Short name used in service names and reports (e.g. `cal`, `builtin-city`).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of nodes.
    pub fn n_nodes(&self) -> usize {
        self.coords.len()
    }
    /// Number of arcs (directed; a two-way road is two).
    pub fn n_arcs(&self) -> usize {
        self.head.len()
    }
    /// Arc ids leaving `u`.
    #[inline]
    pub fn out_arcs(&self, u: NodeId) -> Range<usize> {
        self.first_out[u as usize] as usize..self.first_out[u as usize + 1] as usize
    }
    /// Node at the end of `arc`.
    #[inline]
    pub fn head(&self, arc: usize) -> NodeId {
        self.head[arc]
    }
    /// Node at the start of `arc`.
    #[inline]
    pub fn tail(&self, arc: usize) -> NodeId {
        self.tail[arc]
    }
    /// The arc driven the other way along the same road, or [`NO_ARC`].
    #[inline]
    pub fn twin(&self, arc: usize) -> ArcId {
        self.twin[arc]
    }
    /// Length of `arc` (m).
    #[inline]
    pub fn length_m(&self, arc: usize) -> f32 {
        self.length_m[arc]
    }
    /// Road category of `arc` (an index into [`Self::categories`]).
    #[inline]
    pub fn category_of(&self, arc: usize) -> u8 {
        self.category[arc]
    }
    /// The road categories the network was loaded with (speeds, lanes).
    pub fn categories(&self) -> &CategoryTable {
        &self.categories
    }
    /// Travel time (s) on an empty road: length / free-flow speed.
    #[inline]
    pub fn free_flow_time_s(&self, arc: usize) -> f32 {
        self.length_m[arc] / self.categories.get(self.category[arc]).free_flow_mps
    }
    /// Position of node `u` in [`Self::coord_system`].
    pub fn coord(&self, u: NodeId) -> Coord {
        self.coords[u as usize]
    }
    /// What the coordinates mean (lon/lat or planar).
    pub fn coord_system(&self) -> CoordSystem {
        self.coord_system
    }
    /// Whether external traffic may enter and leave at `u`.
    pub fn is_open(&self, u: NodeId) -> bool {
        self.open[u as usize]
    }
    /// The CSR offsets (`n_nodes + 1` of them): the out-arcs of `u` are
    /// `first_out[u]..first_out[u + 1]`.
    pub fn first_out(&self) -> &[u32] {
        &self.first_out
    }
    /// The head of every arc, by arc id.
    pub fn heads(&self) -> &[NodeId] {
        &self.head
    }
    /// The tail of every arc, by arc id (sorted: arcs are numbered by tail).
    pub fn tails(&self) -> &[NodeId] {
        &self.tail
    }
    /// The length of every arc (m), by arc id.
    pub fn lengths_m(&self) -> &[f32] {
        &self.length_m
    }
    /// Replaces the open flags (e.g. from a config); `open.len()` must be `n_nodes()`.
    pub fn set_open(&mut self, open: Vec<bool>) {
        assert_eq!(open.len(), self.n_nodes(), "one open flag per node");
        self.open = open;
    }
    /// Number of distinct neighbours of `u`, over in- and out-arcs.
    pub fn undirected_degree(&self, u: NodeId) -> usize {
        self.degree[u as usize] as usize
    }

    /// The OpenStreetMap id of node `u`, for a network imported from OSM (`None` otherwise, or
    /// for a node id outside the network).
    pub fn osm_id(&self, u: NodeId) -> Option<i64> {
        self.osm.ids.get(u as usize).copied()
    }

    /// Whether the nodes carry OpenStreetMap ids ([`Self::osm_id`]).
    pub fn has_osm_ids(&self) -> bool {
        !self.osm.ids.is_empty()
    }

    /// The node whose OpenStreetMap id is `id`, if the network has it (an OSM node off the car
    /// network, or outside its largest strongly connected component, is not in it).
    pub fn node_of_osm_id(&self, id: i64) -> Option<NodeId> {
        let i = self.osm.index.binary_search_by_key(&id, |e| e.0).ok()?;
        Some(self.osm.index[i].1)
    }

    /// The node nearest to `(lon, lat)` (degrees) by great-circle distance, and that distance
    /// (m): ties go to the lower node id. `None` for an empty network or one without lon/lat
    /// coordinates ([`CoordSystem::LonLat`]). A linear scan: meant for resolving a command's
    /// `--from-coord`, not for a hot loop.
    pub fn nearest_node(&self, lon: f64, lat: f64) -> Option<(NodeId, f64)> {
        if self.coord_system != CoordSystem::LonLat {
            return None;
        }
        let p = Coord { x: lon, y: lat };
        let mut best: Option<(NodeId, f64)> = None;
        for (u, &c) in self.coords.iter().enumerate() {
            let d = haversine_m(p, c);
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((u as NodeId, d));
            }
        }
        best
    }

    /// 64-bit identity of the network: FNV-1a over n, the CSR arrays and the arc lengths.
    /// A snapshot carries it; a router refuses snapshots made for another network.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    fn compute_fingerprint(&self) -> u64 {
        let mut h = Fnv1a::new();
        h.write_u64(self.n_nodes() as u64);
        h.write_u64(self.n_arcs() as u64);
        for &x in &self.first_out {
            h.write_u32(x);
        }
        for &x in &self.head {
            h.write_u32(x);
        }
        for &x in &self.length_m {
            h.write_u32(x.to_bits());
        }
        h.finish()
    }
}

/// FNV-1a, 64 bit: tiny, dependency-free and stable across platforms and releases.
struct Fnv1a(u64);
impl Fnv1a {
    fn new() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn write_u32(&mut self, x: u32) {
        self.write(&x.to_le_bytes());
    }
    fn write_u64(&mut self, x: u64) {
        self.write(&x.to_le_bytes());
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

/// Distinct neighbours per node, counting arcs in both directions.
fn undirected_degrees(n: usize, tail: &[NodeId], head: &[NodeId]) -> Vec<u32> {
    let mut pairs: Vec<(NodeId, NodeId)> = Vec::with_capacity(2 * tail.len());
    for (&u, &v) in tail.iter().zip(head) {
        if u != v {
            pairs.push((u, v));
            pairs.push((v, u));
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    let mut degree = vec![0u32; n];
    for (u, _) in pairs {
        degree[u as usize] += 1;
    }
    degree
}

/// One arc as given to the builder.
#[derive(Debug, Clone, Copy)]
struct RawArc {
    tail: NodeId,
    head: NodeId,
    length_m: f32,
    category: u8,
    /// Index of the input arc it was created together with (the other direction), if any.
    partner: u32,
}

/// Collects nodes and edges in input order and builds the CSR network.
///
/// Arc ids are assigned by a stable sort on the tail, so the same input always gives the same
/// ids and the same fingerprint.
#[derive(Debug, Clone)]
pub struct NetworkBuilder {
    name: String,
    coords: Vec<Coord>,
    arcs: Vec<RawArc>,
    osm_ids: Vec<i64>,
}

impl NetworkBuilder {
    /// An empty network named `name`; add nodes, then arcs and edges.
    pub fn new(name: impl Into<String>) -> Self {
        NetworkBuilder {
            name: name.into(),
            coords: Vec::new(),
            arcs: Vec::new(),
            osm_ids: Vec::new(),
        }
    }

    /// The OpenStreetMap id of every node, in node order (an OSM import sets them; see
    /// [`RoadNetwork::osm_id`]). [`Self::build`] ignores a list whose length is not the node
    /// count.
    pub fn set_osm_ids(&mut self, ids: Vec<i64>) {
        self.osm_ids = ids;
    }

    /// A network named `name` with `n` nodes at the origin (coordinates set later with
    /// [`Self::set_coord`], e.g. by a loader that reads them from another file).
    pub fn with_nodes(name: impl Into<String>, n: usize) -> Self {
        let mut b = Self::new(name);
        b.coords = vec![Coord { x: 0.0, y: 0.0 }; n];
        b
    }

    /// Adds a node at `(x, y)`; returns its id (nodes are numbered in the order added).
    pub fn add_node(&mut self, x: f64, y: f64) -> NodeId {
        self.coords.push(Coord { x, y });
        (self.coords.len() - 1) as NodeId
    }

    /// Moves node `u` to `(x, y)`.
    pub fn set_coord(&mut self, u: NodeId, x: f64, y: f64) {
        self.coords[u as usize] = Coord { x, y };
    }

    /// Nodes added so far.
    pub fn n_nodes(&self) -> usize {
        self.coords.len()
    }

    /// A one-way arc `tail -> head`.
    pub fn add_arc(&mut self, tail: NodeId, head: NodeId, length_m: f32, category: u8) {
        self.arcs.push(RawArc {
            tail,
            head,
            length_m,
            category,
            partner: u32::MAX,
        });
    }

    /// A two-way road: arcs `u -> v` and `v -> u`, each the other's twin.
    pub fn add_edge(&mut self, u: NodeId, v: NodeId, length_m: f32, category: u8) {
        let i = self.arcs.len() as u32;
        self.arcs.push(RawArc {
            tail: u,
            head: v,
            length_m,
            category,
            partner: i + 1,
        });
        self.arcs.push(RawArc {
            tail: v,
            head: u,
            length_m,
            category,
            partner: i,
        });
    }

    /// Builds the CSR network. Open nodes default to the boundary: nodes with one neighbour.
    ///
    /// Panics if an arc names a node that was not added or a category the table lacks: loaders
    /// check their input before they call this.
    pub fn build(self, coord_system: CoordSystem, categories: CategoryTable) -> RoadNetwork {
        let n = self.coords.len();
        let m = self.arcs.len();
        assert!(m < NO_ARC as usize, "too many arcs");
        // Counting sort by tail, stable in input order.
        let mut first_out = vec![0u32; n + 1];
        for a in &self.arcs {
            assert!(
                (a.tail as usize) < n && (a.head as usize) < n,
                "arc names an unknown node"
            );
            assert!(
                (a.category as usize) < categories.categories.len(),
                "unknown category"
            );
            first_out[a.tail as usize + 1] += 1;
        }
        for u in 0..n {
            first_out[u + 1] += first_out[u];
        }
        let mut next = first_out.clone();
        let mut new_id = vec![0u32; m];
        for (i, a) in self.arcs.iter().enumerate() {
            new_id[i] = next[a.tail as usize];
            next[a.tail as usize] += 1;
        }
        let mut head = vec![0; m];
        let mut tail = vec![0; m];
        let mut length_m = vec![0.0; m];
        let mut category = vec![0; m];
        let mut twin = vec![NO_ARC; m];
        for (i, a) in self.arcs.iter().enumerate() {
            let id = new_id[i] as usize;
            head[id] = a.head;
            tail[id] = a.tail;
            length_m[id] = a.length_m;
            category[id] = a.category;
            if a.partner != u32::MAX {
                twin[id] = new_id[a.partner as usize];
            }
        }
        // One-way input arcs: pair with any reverse arc that has no twin yet.
        for a in 0..m {
            if twin[a] != NO_ARC {
                continue;
            }
            let (u, v) = (tail[a], head[a]);
            let range = first_out[v as usize] as usize..first_out[v as usize + 1] as usize;
            if let Some(b) = range
                .into_iter()
                .find(|&b| head[b] == u && twin[b] == NO_ARC && b != a)
            {
                twin[a] = b as ArcId;
                twin[b] = a as ArcId;
            }
        }
        let degree = undirected_degrees(n, &tail, &head);
        let mut net = RoadNetwork {
            name: self.name,
            first_out,
            head,
            tail,
            twin,
            length_m,
            category,
            coords: self.coords,
            coord_system,
            open: Vec::new(),
            degree,
            categories,
            fingerprint: 0,
            osm: OsmIds::default(),
        };
        if self.osm_ids.len() == n {
            let mut index: Vec<(i64, NodeId)> = self
                .osm_ids
                .iter()
                .enumerate()
                .map(|(u, &id)| (id, u as NodeId))
                .collect();
            index.sort_unstable();
            net.osm = OsmIds {
                ids: self.osm_ids,
                index,
            };
        }
        net.open = (0..n as NodeId)
            .map(|u| net.undirected_degree(u) == 1)
            .collect();
        net.fingerprint = net.compute_fingerprint();
        net
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> RoadNetwork {
        let mut b = NetworkBuilder::new("t");
        for i in 0..4 {
            b.add_node(i as f64, 0.0);
        }
        b.add_edge(0, 1, 100.0, 0);
        b.add_edge(1, 2, 200.0, 1);
        b.add_arc(2, 0, 300.0, 2);
        b.add_edge(2, 3, 50.0, 2);
        b.build(
            CoordSystem::Planar {
                metres_per_unit: 1.0,
            },
            CategoryTable::default(),
        )
    }

    #[test]
    fn csr_is_sorted_by_tail_and_twins_pair_up() {
        let g = triangle();
        assert_eq!(g.n_nodes(), 4);
        assert_eq!(g.n_arcs(), 7);
        for u in 0..4 {
            for a in g.out_arcs(u) {
                assert_eq!(g.tail(a), u);
                let t = g.twin(a);
                if t != NO_ARC {
                    assert_eq!(g.twin(t as usize) as usize, a);
                    assert_eq!(g.head(t as usize), u);
                    assert_eq!(g.tail(t as usize), g.head(a));
                }
            }
        }
        // 2 -> 0 is one-way: no twin.
        let a20 = g.out_arcs(2).find(|&a| g.head(a) == 0).unwrap();
        assert_eq!(g.twin(a20), NO_ARC);
    }

    #[test]
    fn boundary_nodes_are_open() {
        let g = triangle();
        assert!(g.is_open(3));
        assert!(!g.is_open(0) && !g.is_open(1) && !g.is_open(2));
        assert_eq!(g.undirected_degree(0), 2);
        assert_eq!(g.undirected_degree(2), 3);
    }

    #[test]
    fn fingerprint_sees_lengths_and_topology() {
        let a = triangle();
        let mut b = NetworkBuilder::new("t");
        for i in 0..4 {
            b.add_node(i as f64, 0.0);
        }
        b.add_edge(0, 1, 100.0, 0);
        b.add_edge(1, 2, 200.5, 1);
        b.add_arc(2, 0, 300.0, 2);
        b.add_edge(2, 3, 50.0, 2);
        let b = b.build(
            CoordSystem::Planar {
                metres_per_unit: 1.0,
            },
            CategoryTable::default(),
        );
        assert_ne!(a.fingerprint(), b.fingerprint());
        assert_eq!(a.fingerprint(), triangle().fingerprint());
    }

    /// docs/WIRE.md ("Network fingerprint") spells out the hashed bytes for programs in other
    /// languages: this recomputes it from that description alone.
    #[test]
    fn fingerprint_is_fnv1a_of_the_documented_bytes() {
        let g = triangle();
        let mut bytes = Vec::new();
        bytes.extend_from_slice(&(g.n_nodes() as u64).to_le_bytes());
        bytes.extend_from_slice(&(g.n_arcs() as u64).to_le_bytes());
        for &x in g.first_out() {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
        for &x in g.heads() {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
        for &x in g.lengths_m() {
            bytes.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        assert_eq!(bytes.len(), 16 + 4 * (g.n_nodes() + 1) + 8 * g.n_arcs());
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        assert_eq!(g.fingerprint(), h);
    }

    #[test]
    fn haversine_one_degree_of_latitude() {
        let d = haversine_m(Coord { x: 0.0, y: 0.0 }, Coord { x: 0.0, y: 1.0 });
        assert!((d - 111_195.0).abs() < 10.0, "{d}");
    }
}
