//! From the ways of a PBF file to the car network: every node of a car way becomes a network
//! node (degree-2 nodes too: the router contracts chains), every pair of consecutive way nodes
//! an edge with its haversine length, the free-flow speeds become categories, and only the
//! largest strongly connected component is kept.
//!
//! The result is a [`Graph`], the builder's input, which the cache stores as it is; the
//! network is always made from a `Graph` by [`assemble`], so a network from the cache is the
//! same, arc for arc, as one from the file.

use std::collections::{BTreeMap, HashMap};

use super::raw::RawOsm;
use super::rules::{Direction, OsmRules};
use super::BuildCounts;
use crate::category::{Category, CategoryTable, JAM_KMH_MIN};
use crate::load::checked_length;
use crate::network::{haversine_m, Coord, CoordSystem, NetworkBuilder, RoadNetwork};

/// "No arc this way" in [`Edge::forward`] / [`Edge::backward`].
pub const NO_CATEGORY: u8 = u8::MAX;

/// The most categories a network may have (category ids are `u8`, [`NO_CATEGORY`] reserved).
pub const MAX_CATEGORIES: usize = 255;

/// One stretch of road between two consecutive way nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Edge {
    /// First node (network id).
    pub u: u32,
    /// Second node.
    pub v: u32,
    /// Haversine length (m), clamped to the loaders' minimum.
    pub length_m: f32,
    /// Category of the arc `u -> v`, or [`NO_CATEGORY`] if a car may not drive that way.
    pub forward: u8,
    /// Category of the arc `v -> u`, or [`NO_CATEGORY`].
    pub backward: u8,
}

/// The imported network before the CSR build: what the cache holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Graph {
    /// Network name (the file name without `.osm.pbf`).
    pub name: String,
    /// OSM node id of every network node.
    pub osm_ids: Vec<i64>,
    /// (longitude, latitude) of every node, degrees.
    pub coords: Vec<(f64, f64)>,
    /// The edges, in way order.
    pub edges: Vec<Edge>,
    /// The config's categories followed by the ones the speeds needed.
    pub categories: CategoryTable,
}

/// The network of `g`: nodes in order, a two-way edge of one category as twin arcs
/// ([`NetworkBuilder::add_edge`]), anything else as single arcs.
pub fn assemble(g: &Graph) -> RoadNetwork {
    let mut b = NetworkBuilder::new(g.name.clone());
    for &(lon, lat) in &g.coords {
        b.add_node(lon, lat);
    }
    for e in &g.edges {
        if e.forward != NO_CATEGORY && e.forward == e.backward {
            b.add_edge(e.u, e.v, e.length_m, e.forward);
        } else {
            if e.forward != NO_CATEGORY {
                b.add_arc(e.u, e.v, e.length_m, e.forward);
            }
            if e.backward != NO_CATEGORY {
                b.add_arc(e.v, e.u, e.length_m, e.backward);
            }
        }
    }
    b.set_osm_ids(g.osm_ids.clone());
    b.build(CoordSystem::LonLat, g.categories.clone())
}

/// An edge before its categories are known: (base category, km/h) per direction.
struct Pending {
    u: u32,
    v: u32,
    length_m: f32,
    forward: Option<(u8, u32)>,
    backward: Option<(u8, u32)>,
}

/// Builds the graph of `raw`'s car ways under `rules`, with `base` (the config's categories)
/// extended by the speeds; `name` names the network. The error says what was wrong (the caller
/// adds the file).
pub fn build(
    raw: &RawOsm,
    rules: &OsmRules,
    base: &CategoryTable,
    name: &str,
) -> Result<(Graph, BuildCounts), String> {
    let mut counts = BuildCounts::default();
    let mut nodes = raw.nodes.clone();
    if !nodes.windows(2).all(|w| w[0].0 < w[1].0) {
        nodes.sort_by_key(|n| n.0);
        let before = nodes.len();
        nodes.dedup_by_key(|n| n.0);
        counts.duplicate_nodes = before - nodes.len();
    }
    let position = |id: i64| -> Option<(f64, f64)> {
        let i = nodes.binary_search_by_key(&id, |n| n.0).ok()?;
        let (_, lat, lon) = nodes[i];
        Some((f64::from(lon) / 1e7, f64::from(lat) / 1e7))
    };
    let mut local: HashMap<i64, u32> = HashMap::new();
    let mut osm_ids: Vec<i64> = Vec::new();
    let mut coords: Vec<(f64, f64)> = Vec::new();
    let mut pending: Vec<Pending> = Vec::new();
    for w in &raw.ways {
        let refs = &raw.refs[w.start..w.end];
        let base_cat = OsmRules::category_index(&rules.classes[&raw.classes[w.class]], base);
        let fwd = (w.direction != Direction::Backward).then(|| (base_cat, kmh_key(w.forward_kmh)));
        let bwd = (w.direction != Direction::Forward).then(|| (base_cat, kmh_key(w.backward_kmh)));
        for pair in refs.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if a == b {
                continue;
            }
            let (Some(pa), Some(pb)) = (position(a), position(b)) else {
                counts.segments_missing_nodes += 1;
                continue;
            };
            let mut id = |osm: i64, p: (f64, f64)| -> u32 {
                *local.entry(osm).or_insert_with(|| {
                    osm_ids.push(osm);
                    coords.push(p);
                    (osm_ids.len() - 1) as u32
                })
            };
            let (u, v) = (id(a, pa), id(b, pb));
            let len = haversine_m(Coord { x: pa.0, y: pa.1 }, Coord { x: pb.0, y: pb.1 });
            let length_m = checked_length(len)
                .map_err(|m| format!("the road from OSM node {a} to node {b}: {m}"))?;
            pending.push(Pending {
                u,
                v,
                length_m,
                forward: fwd,
                backward: bwd,
            });
        }
    }
    if pending.is_empty() {
        return Err(format!(
            "no car roads: expected ways with a routable highway class ({}) a car may drive \
             ({} ways read, {} of them roads, {} closed to cars)",
            raw.classes.join(", "),
            raw.counts.ways,
            raw.counts.road_ways,
            raw.counts.excluded_access + raw.counts.excluded_reversible + raw.counts.excluded_area
        ));
    }
    counts.nodes_before = osm_ids.len();
    counts.arcs_before = pending
        .iter()
        .map(|p| p.forward.is_some() as usize + p.backward.is_some() as usize)
        .sum();
    let keep = largest_component(osm_ids.len(), &pending);
    // Renumber the kept nodes in their order of first use.
    let mut new_id = vec![u32::MAX; osm_ids.len()];
    let mut g = Graph {
        name: name.to_string(),
        osm_ids: Vec::new(),
        coords: Vec::new(),
        edges: Vec::new(),
        categories: base.clone(),
    };
    for (old, &k) in keep.iter().enumerate() {
        if k {
            new_id[old] = g.osm_ids.len() as u32;
            g.osm_ids.push(osm_ids[old]);
            g.coords.push(coords[old]);
        }
    }
    let (table, index) = derived_categories(base, &pending, &keep);
    g.categories = table;
    for p in &pending {
        if !(keep[p.u as usize] && keep[p.v as usize]) {
            continue;
        }
        let cat = |d: Option<(u8, u32)>| d.map_or(NO_CATEGORY, |k| index[&k]);
        g.edges.push(Edge {
            u: new_id[p.u as usize],
            v: new_id[p.v as usize],
            length_m: p.length_m,
            forward: cat(p.forward),
            backward: cat(p.backward),
        });
    }
    counts.nodes = g.osm_ids.len();
    counts.arcs = g
        .edges
        .iter()
        .map(|e| (e.forward != NO_CATEGORY) as usize + (e.backward != NO_CATEGORY) as usize)
        .sum();
    counts.derived_categories = g.categories.categories.len() - base.categories.len();
    Ok((g, counts))
}

/// km/h as the integer a category is keyed by (maxspeed values are whole numbers; mph
/// conversions round to the nearest km/h).
fn kmh_key(kmh: f64) -> u32 {
    kmh.round().clamp(1.0, 500.0) as u32
}

/// Which nodes lie in the largest strongly connected component (ties: the one found first).
fn largest_component(n: usize, edges: &[Pending]) -> Vec<bool> {
    let mut first_out = vec![0usize; n + 1];
    let arcs = || {
        edges.iter().flat_map(|p| {
            let f = p.forward.map(|_| (p.u, p.v));
            let b = p.backward.map(|_| (p.v, p.u));
            f.into_iter().chain(b)
        })
    };
    for (u, _) in arcs() {
        first_out[u as usize + 1] += 1;
    }
    for i in 0..n {
        first_out[i + 1] += first_out[i];
    }
    let mut next = first_out.clone();
    let mut head = vec![0u32; first_out[n]];
    for (u, v) in arcs() {
        head[next[u as usize]] = v;
        next[u as usize] += 1;
    }
    let (comp, count) = super::scc::components(&first_out, &head);
    let mut size = vec![0usize; count];
    for &c in &comp {
        size[c as usize] += 1;
    }
    // The largest; among equals the component of the lowest node id.
    let mut best = comp.first().copied().unwrap_or(0) as usize;
    for &c in &comp {
        if size[c as usize] > size[best] {
            best = c as usize;
        }
    }
    comp.iter().map(|&c| c as usize == best).collect()
}

/// The config's categories plus one per (category, speed) the kept arcs need where the speed
/// is not the category's own: `local@30` is `local` at 30 km/h, its jam speed scaled by the
/// same ratio, lanes and lane width unchanged. With more than [`MAX_CATEGORIES`] in all, the
/// speeds are rounded to 5, then 10, 20, ... km/h until they fit. Returns the table and the
/// index of every (category, km/h) key.
fn derived_categories(
    base: &CategoryTable,
    pending: &[Pending],
    keep: &[bool],
) -> (CategoryTable, BTreeMap<(u8, u32), u8>) {
    let mut keys: BTreeMap<(u8, u32), ()> = BTreeMap::new();
    for p in pending {
        if keep[p.u as usize] && keep[p.v as usize] {
            for k in [p.forward, p.backward].into_iter().flatten() {
                keys.insert(k, ());
            }
        }
    }
    let own = |c: u8| (base.get(c).free_flow_mps * 3.6).round() as u32;
    let mut step = 1u32;
    loop {
        let rounded = |kmh: u32| ((kmh + step / 2) / step * step).max(1);
        let mut distinct: BTreeMap<(u8, u32), ()> = BTreeMap::new();
        for &(c, kmh) in keys.keys() {
            let r = rounded(kmh);
            if r != own(c) {
                distinct.insert((c, r), ());
            }
        }
        if base.categories.len() + distinct.len() <= MAX_CATEGORIES || step >= 500 {
            let mut table = base.clone();
            let mut at: BTreeMap<(u8, u32), u8> = BTreeMap::new();
            for &(c, kmh) in distinct.keys() {
                if table.categories.len() >= MAX_CATEGORIES {
                    break;
                }
                let b = base.get(c);
                let ff = kmh as f32 / 3.6;
                let jam = (b.jam_mps * ff / b.free_flow_mps).clamp(JAM_KMH_MIN / 3.6, ff);
                at.insert((c, kmh), table.categories.len() as u8);
                table.categories.push(Category {
                    name: format!("{}@{kmh}", b.name),
                    free_flow_mps: ff,
                    jam_mps: jam,
                    lanes: b.lanes,
                    lane_width_m: b.lane_width_m,
                });
            }
            let index = keys
                .keys()
                .map(|&(c, kmh)| {
                    let r = rounded(kmh);
                    let i = if r == own(c) {
                        c
                    } else {
                        at.get(&(c, r)).copied().unwrap_or(c)
                    };
                    ((c, kmh), i)
                })
                .collect();
            return (table, index);
        }
        step = if step == 1 { 5 } else { step * 2 };
    }
}
