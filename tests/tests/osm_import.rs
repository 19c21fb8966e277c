//! The OpenStreetMap import on the three extracts of the shared data (`osm/`, README there):
//! the counts the README took independently (pyosmium), and the invariants of the network the
//! import builds (one strongly connected component, haversine lengths, OSM ids both ways,
//! nearest node, one-way roads).

use std::collections::BTreeSet;
use std::path::PathBuf;

use tdroute_common::load::osm::{load_with, CacheDir, OsmReport};
use tdroute_common::network::{haversine_m, NO_ARC};
use tdroute_common::{data, CategoryTable, RoadNetwork};

/// (file, car-routable ways, distinct nodes on them, ways with `maxspeed`), from the README of
/// the data folder.
const EXTRACTS: &[(&str, usize, usize, usize)] = &[
    ("andorra-latest.osm.pbf", 2_556, 26_860, 643),
    ("monaco-latest.osm.pbf", 869, 5_276, 235),
    ("helsinki.osm.pbf", 1_002, 2_332, 793),
];

fn extract(file: &str) -> Option<PathBuf> {
    data::require(&format!("osm/{file}"), "")
}

fn import(path: &std::path::Path) -> (RoadNetwork, OsmReport) {
    load_with(path, &CategoryTable::default(), &CacheDir::Off).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn counts_match_the_readme() {
    for &(file, ways, nodes, maxspeed) in EXTRACTS {
        let Some(path) = extract(file) else { continue };
        let (net, r) = import(&path);
        assert_eq!(r.read.road_ways, ways, "{file}: road ways ({r})");
        assert_eq!(r.read.road_way_nodes, nodes, "{file}: nodes on them ({r})");
        assert_eq!(
            r.read.road_ways_with_maxspeed, maxspeed,
            "{file}: with maxspeed"
        );
        assert_eq!(net.n_nodes(), r.build.nodes, "{file}");
        assert_eq!(net.n_arcs(), r.build.arcs, "{file}");
        // The kept component is most of the car network, and never more than the road nodes.
        assert!(r.build.nodes_before <= nodes, "{file}: {r}");
        assert!(
            net.n_nodes() * 10 >= r.build.nodes_before * 7,
            "{file}: {r}"
        );
        assert_eq!(
            net.name(),
            file.trim_end_matches(".osm.pbf").trim_end_matches(".pbf")
        );
    }
}

/// Forward and backward reachability from node 0 by plain search.
fn reaches_all(net: &RoadNetwork, forward: bool) -> bool {
    let n = net.n_nodes();
    let mut into: Vec<Vec<u32>> = vec![Vec::new(); n];
    for a in 0..net.n_arcs() {
        let (u, v) = (net.tail(a), net.head(a));
        if forward {
            into[u as usize].push(v);
        } else {
            into[v as usize].push(u);
        }
    }
    let mut seen = vec![false; n];
    let mut todo = vec![0u32];
    seen[0] = true;
    while let Some(u) = todo.pop() {
        for &v in &into[u as usize] {
            if !seen[v as usize] {
                seen[v as usize] = true;
                todo.push(v);
            }
        }
    }
    seen.iter().all(|&s| s)
}

#[test]
fn the_network_is_one_strongly_connected_component_with_haversine_lengths() {
    for &(file, ..) in EXTRACTS {
        let Some(path) = extract(file) else { continue };
        let (net, _) = import(&path);
        assert!(
            reaches_all(&net, true) && reaches_all(&net, false),
            "{file}"
        );
        for a in 0..net.n_arcs() {
            let d = haversine_m(net.coord(net.tail(a)), net.coord(net.head(a)));
            let len = f64::from(net.length_m(a));
            assert!(
                (len - d.max(0.1)).abs() <= 1e-3 * d.max(1.0),
                "{file}: arc {a}: length {len} m, haversine {d} m"
            );
            assert_ne!(net.tail(a), net.head(a), "{file}: self loop");
        }
    }
}

#[test]
fn osm_ids_map_both_ways_and_coordinates_find_their_node() {
    for &(file, ..) in EXTRACTS {
        let Some(path) = extract(file) else { continue };
        let (net, _) = import(&path);
        assert!(net.has_osm_ids());
        let mut ids = BTreeSet::new();
        for u in 0..net.n_nodes() as u32 {
            let id = net.osm_id(u).unwrap();
            assert!(ids.insert(id), "{file}: OSM id {id} twice");
            assert_eq!(net.node_of_osm_id(id), Some(u), "{file}");
            let c = net.coord(u);
            assert!((-90.0..=90.0).contains(&c.y) && (-180.0..=180.0).contains(&c.x));
        }
        assert_eq!(net.node_of_osm_id(-1), None);
        assert_eq!(net.osm_id(net.n_nodes() as u32), None);
        for u in (0..net.n_nodes() as u32).step_by(97) {
            let c = net.coord(u);
            let (v, d) = net.nearest_node(c.x, c.y).unwrap();
            assert_eq!(d, 0.0, "{file}: node {u}");
            assert_eq!(net.coord(v), c, "{file}: node {u} -> {v}");
        }
        // A point between two nodes snaps to one of them, at most half their distance away.
        let a = (0..net.n_arcs()).find(|&a| net.length_m(a) > 20.0).unwrap();
        let (p, q) = (net.coord(net.tail(a)), net.coord(net.head(a)));
        let (v, d) = net
            .nearest_node((p.x + q.x) / 2.0, (p.y + q.y) / 2.0)
            .unwrap();
        assert!(d <= haversine_m(p, q) / 2.0 + 0.5, "{file}: {d}");
        let _ = v;
    }
}

#[test]
fn one_way_roads_have_one_arc_and_two_way_roads_two() {
    let Some(path) = extract("monaco-latest.osm.pbf") else {
        return;
    };
    let (net, r) = import(&path);
    assert!(r.read.oneway_ways > 0, "{r}");
    let single = (0..net.n_arcs()).filter(|&a| net.twin(a) == NO_ARC).count();
    let paired = net.n_arcs() - single;
    // Monaco's centre is full of one-way streets, and most streets are still two-way.
    assert!(single > 100, "{single} one-way arcs");
    assert!(paired > single, "{paired} paired, {single} single");
}

#[test]
fn speeds_come_from_maxspeed_and_the_class_defaults() {
    let Some(path) = extract("helsinki.osm.pbf") else {
        return;
    };
    let (net, r) = import(&path);
    let cats = net.categories();
    // The config's three categories first, then the speeds the extract needs.
    assert_eq!(
        &cats.categories[..3],
        &CategoryTable::default().categories[..]
    );
    assert_eq!(cats.categories.len(), 3 + r.build.derived_categories);
    assert!(r.build.derived_categories > 0, "{r}");
    let kmh: BTreeSet<u32> = (0..net.n_arcs())
        .map(|a| (cats.get(net.category_of(a)).free_flow_mps * 3.6).round() as u32)
        .collect();
    // Central Helsinki posts 20, 30 and 40 km/h (793 of its 1,002 road ways carry maxspeed).
    for v in [20, 30, 40] {
        assert!(kmh.contains(&v), "{kmh:?}");
    }
    for c in &cats.categories[3..] {
        let base = cats
            .categories
            .iter()
            .find(|b| c.name.starts_with(&format!("{}@", b.name)))
            .unwrap_or_else(|| panic!("{} names no base category", c.name));
        assert_eq!((c.lanes, c.lane_width_m), (base.lanes, base.lane_width_m));
        assert!(c.jam_mps <= c.free_flow_mps && c.jam_mps > 0.0);
    }
}
