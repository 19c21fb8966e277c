//! Loaders on the real files in ../shared/data (counts and ranges from its README).

use tdroute_common::data::require;
use tdroute_common::load::{dimacs, sstd};
use tdroute_common::network::NO_ARC;
use tdroute_common::{CategoryTable, CoordSystem, NetworkSpec, RoadNetwork};

fn check_lengths(net: &RoadNetwork) {
    for a in 0..net.n_arcs() {
        let l = net.length_m(a);
        assert!(l.is_finite() && l > 0.0, "arc {a} length {l}");
        assert!(l >= tdroute_common::load::MIN_LENGTH_M);
    }
}

fn check_ranges(net: &RoadNetwork, x: (f64, f64), y: (f64, f64)) {
    for u in 0..net.n_nodes() as u32 {
        let c = net.coord(u);
        assert!(
            c.x >= x.0 && c.x <= x.1 && c.y >= y.0 && c.y <= y.1,
            "node {u}: {c:?}"
        );
    }
}

/// Every arc of an undirected input has a twin going the other way with the same length.
fn check_twins(net: &RoadNetwork) {
    for a in 0..net.n_arcs() {
        let t = net.twin(a);
        assert_ne!(t, NO_ARC, "arc {a} has no twin");
        let t = t as usize;
        assert_eq!((net.tail(t), net.head(t)), (net.head(a), net.tail(a)));
        assert_eq!(net.length_m(t), net.length_m(a));
    }
}

#[test]
fn cal_counts_ranges_and_great_circle_lengths() {
    let Some(prefix) = require("tpq-road-networks/cal", ".cnode") else {
        return;
    };
    let net: RoadNetwork = format!("sstd:{}", prefix.display())
        .parse::<NetworkSpec>()
        .unwrap()
        .load(&CategoryTable::default())
        .unwrap();
    assert_eq!(net.name(), "cal");
    assert_eq!(net.n_nodes(), 21_048);
    assert_eq!(net.n_arcs(), 2 * 21_693);
    assert_eq!(net.coord_system(), CoordSystem::LonLat);
    check_lengths(&net);
    check_twins(&net);
    check_ranges(&net, (-124.39, -114.29), (32.54, 42.02));
    // Differential: great-circle length vs the file's degree distance x 111 km. Longitude degrees
    // shrink by cos(lat) (0.74..0.84 here), so the ratio lies in a loose [0.7, 1.05] band, and
    // its median well inside.
    let text = std::fs::read_to_string(prefix.with_file_name("cal.cedge")).unwrap();
    let mut ratios = Vec::new();
    for line in text.lines() {
        let f: Vec<&str> = line.split(' ').collect();
        let (u, v, d): (u32, u32, f64) = (
            f[1].parse().unwrap(),
            f[2].parse().unwrap(),
            f[3].parse().unwrap(),
        );
        if d < 0.003 {
            continue; // 6 printed decimals: too coarse for a ratio
        }
        let a = net.out_arcs(u).find(|&a| net.head(a) == v).unwrap();
        let r = net.length_m(a) as f64 / (d * 111_195.0);
        assert!((0.7..=1.05).contains(&r), "{line}: ratio {r}");
        ratios.push(r);
    }
    ratios.sort_by(f64::total_cmp);
    let med = ratios[ratios.len() / 2];
    assert!((0.8..=1.0).contains(&med), "median ratio {med}");
}

#[test]
fn ol_and_tg_are_planar_with_their_default_scales() {
    for (stem, nodes, edges, scale, ymax) in [
        ("OL", 6_105, 7_035, 2.5, 10_000.0),
        ("TG", 18_263, 23_874, 9.0, 9_965.2),
    ] {
        let Some(prefix) = require(&format!("tpq-road-networks/{stem}"), ".cnode") else {
            return;
        };
        let net = sstd::load(&prefix, &CategoryTable::default()).unwrap();
        assert_eq!(net.name(), stem);
        assert_eq!(net.n_nodes(), nodes);
        assert_eq!(net.n_arcs(), 2 * edges, "{stem}: parallel edges are kept");
        assert_eq!(
            net.coord_system(),
            CoordSystem::Planar {
                metres_per_unit: scale
            }
        );
        check_lengths(&net);
        check_twins(&net);
        check_ranges(&net, (0.0, 10_000.0), (0.0, ymax));
        // Length = L2Distance x scale, and L2Distance matches the coordinates (README).
        for a in 0..net.n_arcs() {
            let g = net
                .coord_system()
                .distance_m(net.coord(net.tail(a)), net.coord(net.head(a)));
            let l = net.length_m(a) as f64;
            assert!(
                (l - g).abs() <= 1e-3 * g.max(1.0),
                "{stem} arc {a}: {l} vs {g}"
            );
        }
        // Explicit scale override.
        let half =
            sstd::load_with_scale(&prefix, &CategoryTable::default(), Some(scale / 2.0)).unwrap();
        for a in (0..net.n_arcs()).step_by(97) {
            let (l, h) = (net.length_m(a), half.length_m(a));
            assert!((h - l / 2.0).abs() <= 1e-4 * l || h == tdroute_common::load::MIN_LENGTH_M);
        }
    }
}

#[test]
fn dimacs_de_distance_graph() {
    let Some(prefix) = require("dimacs9-tiger-states/USA-road-d.DE", ".gr.gz") else {
        return;
    };
    let net = dimacs::load(&prefix, &CategoryTable::default()).unwrap();
    assert_eq!(net.name(), "USA-road-d.DE");
    assert_eq!(net.n_nodes(), 49_109);
    assert_eq!(net.n_arcs(), 121_024 - 448, "self loops dropped");
    assert_eq!(net.coord_system(), CoordSystem::LonLat);
    check_lengths(&net);
    // Delaware: roughly lon -75.8..-75.0, lat 38.4..39.9.
    check_ranges(&net, (-76.0, -74.9), (38.3, 40.0));
    // Every arc has its reverse (README), so every arc gets a twin of the same length.
    check_twins(&net);
    // Decimetres: length vs great circle between the endpoints, median ~1.0 for arcs over 50 m.
    let mut r: Vec<f64> = (0..net.n_arcs())
        .filter(|&a| net.length_m(a) > 50.0)
        .map(|a| {
            let g = net
                .coord_system()
                .distance_m(net.coord(net.tail(a)), net.coord(net.head(a)));
            net.length_m(a) as f64 / g
        })
        .collect();
    r.sort_by(f64::total_cmp);
    let med = r[r.len() / 2];
    assert!(
        (0.99..1.01).contains(&med),
        "median length / great circle {med}"
    );
}

#[test]
fn dimacs_de_travel_time_graph_shares_topology_and_coordinates() {
    let (Some(d), Some(t)) = (
        require("dimacs9-tiger-states/USA-road-d.DE", ".gr.gz"),
        require("dimacs9-tiger-states/USA-road-t.DE", ".gr.gz"),
    ) else {
        return;
    };
    let cats = CategoryTable::default();
    let (d, t) = (
        dimacs::load(&d, &cats).unwrap(),
        dimacs::load(&t, &cats).unwrap(),
    );
    assert_eq!(t.n_arcs(), d.n_arcs());
    assert_eq!(t.first_out(), d.first_out());
    assert_eq!(t.heads(), d.heads());
    assert_eq!(
        t.coord_system(),
        CoordSystem::LonLat,
        "the -d sibling's .co is used"
    );
    assert_eq!(t.coord(0), d.coord(0));
    check_lengths(&t);
}

#[test]
fn dimacs_vt_counts() {
    let Some(prefix) = require("dimacs9-tiger-states/USA-road-d.VT", ".gr.gz") else {
        return;
    };
    let net = dimacs::load(&prefix, &CategoryTable::default()).unwrap();
    assert_eq!(net.n_nodes(), 97_975);
    assert_eq!(net.n_arcs(), 215_116 - 990);
}
