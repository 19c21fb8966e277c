//! Every loader error path on small hand-written files: the error names the file and the line and
//! says what was expected. Also the documented policies (self loops, zero lengths, gzip, units).

mod support;

use support::{assert_err, TempDir};
use tdroute_common::load::{dimacs, profile, sstd, MIN_LENGTH_M};
use tdroute_common::network::NO_ARC;
use tdroute_common::{CategoryTable, CoordSystem};

const NODES: &str = "0 0 0\n1 3 4\n2 6 8\n";
const EDGES: &str = "0 0 1 5\n1 1 2 5\n";

fn sstd_err(nodes: &str, edges: &str) -> (TempDir, String) {
    let d = TempDir::new("sstd");
    d.write("net.cnode", nodes);
    d.write("net.cedge", edges);
    let e = sstd::load(&d.path("net"), &CategoryTable::default())
        .unwrap_err()
        .to_string();
    (d, e)
}

#[test]
fn sstd_node_file_errors() {
    let cases: &[(&str, usize, &[&str])] = &[
        (
            "0 0 0\n1 3\n",
            2,
            &["expected 3 fields `NodeID X Y`", "found 2"],
        ),
        ("0 0 0\n1 3 4 5\n", 2, &["expected 3 fields"]),
        (
            "0 0 0\nx 3 4\n",
            2,
            &["field NodeID", "non-negative integer", "'x'"],
        ),
        (
            "0 0 0\n-1 3 4\n",
            2,
            &["field NodeID", "non-negative integer"],
        ),
        (
            "0 0 0\n2 3 4\n",
            2,
            &["field NodeID: expected 1", "0..n-1 in order", "found 2"],
        ),
        ("1 0 0\n", 1, &["expected 0"]),
        (
            "0 0 0\n1 abc 4\n",
            2,
            &["field X: expected a finite number", "'abc'"],
        ),
        (
            "0 0 0\n1 3 inf\n",
            2,
            &["field Y: expected a finite number"],
        ),
        (
            "0 0 0\n1 NaN 1\n",
            2,
            &["field X: expected a finite number"],
        ),
    ];
    for (nodes, line, needles) in cases {
        let (d, e) = sstd_err(nodes, EDGES);
        assert_err(&e, &d.path("net.cnode"), Some(*line), needles);
    }
    let (d, e) = sstd_err("\n\n", EDGES);
    assert_err(
        &e,
        &d.path("net.cnode"),
        None,
        &["empty file", "NodeID X Y"],
    );
    let d = TempDir::new("sstd-missing");
    let e = sstd::load(&d.path("net"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &d.path("net.cnode"), None, &["cannot read"]);
}

#[test]
fn sstd_edge_file_errors() {
    let cases: &[(&str, usize, &[&str])] = &[
        (
            "0 0 1 5\n1 1 2\n",
            2,
            &[
                "expected 4 fields `EdgeID StartNodeID EndNodeID L2Distance`",
                "found 3",
            ],
        ),
        ("e 0 1 5\n", 1, &["field EdgeID", "non-negative integer"]),
        ("0 0 3 5\n", 1, &["field EndNodeID", "below 3", "found 3"]),
        (
            "0 -1 2 5\n",
            1,
            &["field StartNodeID", "non-negative integer"],
        ),
        ("0 0 1 -5\n", 1, &["field L2Distance", ">= 0"]),
        (
            "0 0 1 five\n",
            1,
            &["field L2Distance: expected a finite number"],
        ),
        (
            "0 0 1 inf\n",
            1,
            &["field L2Distance: expected a finite number"],
        ),
    ];
    for (edges, line, needles) in cases {
        let (d, e) = sstd_err(NODES, edges);
        assert_err(&e, &d.path("net.cedge"), Some(*line), needles);
    }
    let (d, e) = sstd_err(NODES, "");
    assert_err(&e, &d.path("net.cedge"), None, &["empty file"]);
    let d = TempDir::new("sstd-noedges");
    d.write("net.cnode", NODES);
    let e = sstd::load(&d.path("net"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &d.path("net.cedge"), None, &["cannot read"]);
}

#[test]
fn sstd_policies_lonlat_planar_self_loops_zero_length_parallel() {
    let d = TempDir::new("sstd-ok");
    // Planar (x > 180): lengths = L2Distance x 1 m (unknown stem). Edge 2 is a self loop (dropped),
    // edge 3 has length 0 (clamped), edge 4 is parallel to edge 0 (kept).
    d.write("plan.cnode", "0 0 0\n1 300 400\n2 300 400\n");
    d.write("plan.cedge", "0 0 1 500\n1 1 2 0\n2 2 2 0\n3 0 1 500\n");
    let net = sstd::load(&d.path("plan"), &CategoryTable::default()).unwrap();
    assert_eq!(net.name(), "plan");
    assert_eq!(net.n_arcs(), 6);
    assert_eq!(
        net.coord_system(),
        CoordSystem::Planar {
            metres_per_unit: 1.0
        }
    );
    let lens: Vec<f32> = (0..6).map(|a| net.length_m(a)).collect();
    assert_eq!(lens.iter().filter(|&&l| l == 500.0).count(), 4);
    assert_eq!(lens.iter().filter(|&&l| l == MIN_LENGTH_M).count(), 2);
    // Category by length: 500 m is an arterial by default, the clamped arc local.
    let cats = CategoryTable::default();
    for a in 0..6 {
        assert_eq!(net.category_of(a), cats.classify(net.length_m(a)));
        assert_ne!(net.twin(a), NO_ARC);
    }
    // Lon/lat: one degree of latitude is ~111 km whatever the file's distance column says.
    d.write("ll.cnode", "0 10 0\n1 10 1\n");
    d.write("ll.cedge", "0 0 1 123\n");
    let net = sstd::load(&d.path("ll"), &cats).unwrap();
    assert_eq!(net.coord_system(), CoordSystem::LonLat);
    assert!(
        (net.length_m(0) - 111_195.0).abs() < 20.0,
        "{}",
        net.length_m(0)
    );
    // The override forces planar with the given scale.
    let net = sstd::load_with_scale(&d.path("ll"), &cats, Some(2.0)).unwrap();
    assert_eq!(net.length_m(0), 246.0);
    let e = sstd::load_with_scale(&d.path("ll"), &cats, Some(0.0)).unwrap_err();
    assert!(e.to_string().contains("positive finite"), "{e}");
}

fn dimacs_err(gr: &str, co: Option<&str>) -> (TempDir, String) {
    let d = TempDir::new("dimacs");
    d.write("g.gr", gr);
    if let Some(co) = co {
        d.write("g.co", co);
    }
    let e = dimacs::load(&d.path("g"), &CategoryTable::default())
        .unwrap_err()
        .to_string();
    (d, e)
}

const GR: &str = "c test\np sp 3 2\na 1 2 10\na 2 1 10\n";

#[test]
fn dimacs_graph_errors() {
    let cases: &[(&str, usize, &[&str])] = &[
        (
            "c x\na 1 2 3\n",
            2,
            &["arc line before the problem line", "p sp n m"],
        ),
        ("p sp 3\n", 1, &["expected a problem line `p sp n m`"]),
        ("p max 3 1\n", 1, &["expected a problem line `p sp n m`"]),
        ("p sp x 1\n", 1, &["field n", "non-negative integer"]),
        (
            "p sp 3 1\np sp 3 1\n",
            2,
            &["second problem line", "first at line 1"],
        ),
        ("p sp 3 1\na 1 2\n", 2, &["expected 4 fields `a u v w`"]),
        (
            "p sp 3 1\na 0 2 5\n",
            2,
            &["field u: expected a node id in 1..=3, found 0"],
        ),
        (
            "p sp 3 1\na 1 4 5\n",
            2,
            &["field v: expected a node id in 1..=3, found 4"],
        ),
        (
            "p sp 3 1\na 1 2 -5\n",
            2,
            &["field w", "non-negative integer weight"],
        ),
        (
            "p sp 3 1\na 1 2 2.5\n",
            2,
            &["field w", "non-negative integer weight"],
        ),
        (
            "p sp 3 1\nx 1 2 5\n",
            2,
            &["expected a `c`, `p` or `a` line"],
        ),
        (
            "c\np sp 3 2\na 1 2 5\n",
            2,
            &["announces 2 arcs", "1 `a` lines"],
        ),
        (
            "p sp 3 1\na 1 2 5\na 2 1 5\n",
            1,
            &["announces 1 arcs", "2 `a` lines"],
        ),
    ];
    for (gr, line, needles) in cases {
        let (d, e) = dimacs_err(gr, None);
        assert_err(&e, &d.path("g.gr"), Some(*line), needles);
    }
    let (d, e) = dimacs_err("c only comments\n", None);
    assert_err(&e, &d.path("g.gr"), None, &["no problem line"]);
    let d = TempDir::new("dimacs-missing");
    let e = dimacs::load(&d.path("g"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &d.path("g.gr"), None, &["not found", "g.gr.gz"]);
    // Corrupt gzip.
    d.write("h.gr.gz", "not gzip");
    let e = dimacs::load(&d.path("h"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &d.path("h.gr.gz"), None, &["gzip"]);
}

#[test]
fn dimacs_coordinate_errors() {
    let p = "p aux sp co 3\n";
    let all = "v 1 1000000 2000000\nv 2 1 1\nv 3 1 1\n";
    let cases: Vec<(String, usize, Vec<&str>)> = vec![
        (
            "v 1 1 1\n".into(),
            1,
            vec!["coordinate line before the problem line"],
        ),
        (
            "p aux sp co\n".into(),
            1,
            vec!["expected one problem line `p aux sp co n`"],
        ),
        (format!("{p}{p}"), 2, vec!["expected one problem line"]),
        (
            "p aux sp co 4\n".into(),
            1,
            vec!["field n: expected 3", "found 4"],
        ),
        (
            format!("{p}v 1 1\n"),
            2,
            vec!["expected 4 fields `v id x y`"],
        ),
        (
            format!("{p}v 4 1 1\n"),
            2,
            vec!["field id: expected a node id in 1..=3, found 4"],
        ),
        (
            format!("{p}v 1 1.5 1\n"),
            2,
            vec!["field x", "longitude x 1e6"],
        ),
        (
            format!("{p}v 1 1 y\n"),
            2,
            vec!["field y", "latitude x 1e6"],
        ),
        (
            format!("{p}v 1 1 1\nv 1 1 1\n"),
            3,
            vec!["node 1 already has coordinates (line 2)"],
        ),
        (
            format!("{p}w 1 1 1\n"),
            2,
            vec!["expected a `c`, `p` or `v` line"],
        ),
    ];
    for (co, line, needles) in &cases {
        let (d, e) = dimacs_err(GR, Some(co));
        assert_err(&e, &d.path("g.co"), Some(*line), needles);
    }
    let (d, e) = dimacs_err(GR, Some(&format!("{p}v 1 1 1\nv 3 1 1\n")));
    assert_err(
        &e,
        &d.path("g.co"),
        None,
        &["all 3 nodes, found 2", "node 2 has none"],
    );
    let (d, e) = dimacs_err(GR, Some("c nothing\n"));
    assert_err(&e, &d.path("g.co"), None, &["no problem line"]);
    // And the complete file loads.
    let d = TempDir::new("dimacs-co-ok");
    d.write("g.gr", GR);
    d.write("g.co", &format!("{p}{all}"));
    let net = dimacs::load(&d.path("g"), &CategoryTable::default()).unwrap();
    assert_eq!(net.coord_system(), CoordSystem::LonLat);
    assert_eq!((net.coord(0).x, net.coord(0).y), (1.0, 2.0));
}

#[test]
fn dimacs_policies_gzip_units_self_loops_zero_weights_twins() {
    let gr = "c x\np sp 3 5\na 1 2 15\na 2 1 15\na 2 2 7\na 2 3 0\na 3 2 25\n";
    let d = TempDir::new("dimacs-ok");
    d.write_gz("USA-road-d.X.gr.gz", gr);
    let net = dimacs::load(&d.path("USA-road-d.X"), &CategoryTable::default()).unwrap();
    assert_eq!(net.name(), "USA-road-d.X");
    assert_eq!(net.n_nodes(), 3);
    assert_eq!(net.n_arcs(), 4, "the self loop is dropped");
    assert_eq!(
        net.coord_system(),
        CoordSystem::Planar {
            metres_per_unit: 1.0
        }
    );
    assert_eq!(net.coord(2).x, 0.0);
    let len = |u: u32, v: u32| net.length_m(net.out_arcs(u).find(|&a| net.head(a) == v).unwrap());
    assert_eq!(len(0, 1), 1.5);
    assert_eq!(len(1, 2), MIN_LENGTH_M, "weight 0 is clamped");
    assert_eq!(len(2, 1), 2.5);
    for a in 0..4 {
        let t = net.twin(a) as usize;
        assert_eq!((net.tail(t), net.head(t)), (net.head(a), net.tail(a)));
    }
    // Plain beats gzip when both exist; -t means travel-time units.
    d.write("USA-road-t.X.gr", "p sp 2 1\na 1 2 100\n");
    d.write_gz("USA-road-t.X.gr.gz", gr);
    let t = dimacs::load(&d.path("USA-road-t.X"), &CategoryTable::default()).unwrap();
    assert_eq!(t.n_arcs(), 1);
    assert!((t.length_m(0) as f64 - 100.0 * dimacs::METRES_PER_TIME_UNIT).abs() < 1e-5);
    let t = dimacs::load_with_unit(
        &d.path("USA-road-t.X"),
        &CategoryTable::default(),
        dimacs::WeightUnit::Decimetres,
    )
    .unwrap();
    assert_eq!(t.length_m(0), 10.0);
}

fn profile_err(text: &str) -> (TempDir, String) {
    let d = TempDir::new("profile");
    let p = d.write("p.csv", text);
    let e = profile::load(&p).unwrap_err().to_string();
    (d, e)
}

#[test]
fn profile_errors() {
    let h = "from,to,time,travel_time\n";
    let cases: Vec<(String, usize, Vec<&str>)> = vec![
        (
            "from,to,time\n0,1,0,5\n".into(),
            1,
            vec!["expected the header `from,to,time,travel_time`"],
        ),
        ("0,1,0,5\n".into(), 1, vec!["expected the header"]),
        (
            format!("{h}0,1,0\n"),
            2,
            vec!["expected 4 fields", "found 3"],
        ),
        (
            format!("{h}0,1,0,5,6\n"),
            2,
            vec!["expected 4 fields", "found 5"],
        ),
        (
            format!("{h}0,x,0,5\n"),
            2,
            vec!["field to: expected a non-negative integer node id", "'x'"],
        ),
        (
            format!("{h}-1,1,0,5\n"),
            2,
            vec![
                "field from: expected a non-negative integer node id",
                "'-1'",
            ],
        ),
        (
            format!("{h}0,1,zero,5\n"),
            2,
            vec!["field time", "decimal seconds"],
        ),
        (
            format!("{h}0,1,0,5\n0,1,1.0005,5\n"),
            3,
            vec!["field time", "more than 3 decimals", "'1.0005'"],
        ),
        (
            format!("{h}0,1,0,fast\n"),
            2,
            vec!["field travel_time: expected a number"],
        ),
        (
            format!("{h}0,1,0,0\n"),
            2,
            vec!["field travel_time: expected a positive finite"],
        ),
        (format!("{h}0,1,0,-3\n"), 2, vec!["positive finite"]),
        (format!("{h}0,1,0,inf\n"), 2, vec!["positive finite"]),
        (format!("{h}0,1,0,NaN\n"), 2, vec!["positive finite"]),
        (
            format!("{h}0,1,0,5\n1,2,0,4\n0,1,0,6\n"),
            4,
            vec!["arc 0->1", "line 2", "one value per arc and time"],
        ),
        (
            format!("{h}0,1,0,5\n1,2,3,4\n1,2,6,4\n"),
            3,
            vec!["arc 1->2 has no breakpoint at the earliest time 0"],
        ),
    ];
    for (text, line, needles) in &cases {
        let (d, e) = profile_err(text);
        assert_err(&e, &d.path("p.csv"), Some(*line), needles);
    }
    let (d, e) = profile_err("");
    assert_err(
        &e,
        &d.path("p.csv"),
        None,
        &["empty file", "from,to,time,travel_time"],
    );
    let (d, e) = profile_err(h);
    assert_err(&e, &d.path("p.csv"), None, &["no data rows"]);
    let (d, e) = profile_err(&format!("{h}0,1,0,5\n0,1,1,5\n0,1,1000000.001,5\n"));
    assert_err(
        &e,
        &d.path("p.csv"),
        None,
        &["exceeds", "coarser common grid"],
    );
    let d = TempDir::new("profile-missing");
    let e = profile::load(&d.path("none.csv")).unwrap_err();
    assert_err(&e, &d.path("none.csv"), None, &["cannot read"]);
}

#[test]
fn profile_same_value_repeat_is_deduplicated_and_single_time_is_one_slot() {
    let d = TempDir::new("profile-ok");
    let p = d.write(
        "p.csv",
        "from,to,time,travel_time\r\n3,1,10,5\r\n3,1,10,5\r\n1,3,10.0,2.5\r\n",
    );
    let (net, snap) = profile::load(&p).unwrap();
    assert_eq!(net.n_nodes(), 4, "node ids 0..=max id");
    assert_eq!(net.n_arcs(), 2);
    assert_eq!(
        (snap.header.t0_s, snap.header.slot_s, snap.header.n_slots),
        (10.0, 1.0, 1)
    );
    let a31 = net.out_arcs(3).next().unwrap();
    assert_eq!(snap.view().profile(a31), &[5.0]);
    assert_eq!(net.twin(a31) as usize, net.out_arcs(1).next().unwrap());
    assert!(snap.view().validate_self().is_ok());
}

/// The shared text layer: bytes that are not UTF-8 (the line is named), a `.gz` that is not gzip,
/// and a profile time too large to convert to milliseconds.
#[test]
fn non_utf8_bad_gzip_and_huge_times_are_clear_errors() {
    let d = TempDir::new("text");
    let cnode = d.path("bin.cnode");
    std::fs::write(&cnode, b"0 0 0\n1 3 4\n2 \xff\xfe 8\n").unwrap();
    d.write("bin.cedge", EDGES);
    let e = sstd::load(&d.path("bin"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &cnode, Some(3), &["expected UTF-8 text"]);

    let p = d.path("bin.csv");
    std::fs::write(&p, b"from,to,time,travel_time\n0,1,0,\xc3\n").unwrap();
    let e = profile::load(&p).unwrap_err();
    assert_err(&e, &p, Some(2), &["expected UTF-8 text"]);

    let gz = d.write("g.gr.gz", "p sp 3 2\na 1 2 10\na 2 1 10\n");
    let e = dimacs::load(&d.path("g"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &gz, None, &["cannot decompress gzip data"]);

    let h = "from,to,time,travel_time\n";
    let (_d, e) = profile_err(&format!("{h}0,1,0,5\n0,1,20000000000000,5\n"));
    assert!(e.contains(":3: field time") && e.contains("1e12"), "{e}");
    let (_d, e) = profile_err(&format!("{h}0,1,0,5\n0,1,99999999999999999999,5\n"));
    assert!(e.contains(":3: field time") && e.contains("1e12"), "{e}");
}
