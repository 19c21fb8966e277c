//! `ask` with OpenStreetMap ends against a live router on an `osm:` network: the test
//! publisher serves one snapshot of Monaco, the router answers, and `ask --from-osm/--to-osm`
//! and `ask --from-coord/--to-coord` must give the route that `route --snapshot` finds offline
//! on the same snapshot (rebuilt here from the publisher's recipe), with the OSM ids and
//! coordinates of its path.

use std::time::Duration;

use serde_json::Value;
use tdroute_common::load::osm::{load_with, CacheDir};
use tdroute_common::{data, CategoryTable, Snapshot};
use tdroute_tests::{code, eventually, fill_varying, run, stderr, stdout, Proc, Scratch};

/// What the test publisher's snapshot `seq` holds (td-test-publisher: 12 slots of 300 s,
/// t0 = 60 s per sequence number, values from `fill_varying`).
fn published(net: &tdroute_common::RoadNetwork, seq: u64) -> Snapshot {
    let n_slots = 12;
    let mut s = Snapshot::free_flow(net, n_slots, 300.0);
    s.header.t0_s = seq as f64 * 60.0;
    s.header.sequence = seq;
    fill_varying(net, n_slots, seq, &mut s.tt);
    s.seal();
    s
}

fn json(o: &std::process::Output) -> Value {
    assert_eq!(code(o), 0, "{}", stderr(o));
    serde_json::from_str(stdout(o).trim()).expect("one JSON object")
}

#[test]
fn ask_by_osm_id_and_position_equals_the_offline_route() {
    let Some(pbf) = data::require("osm/monaco-latest.osm.pbf", "") else {
        return;
    };
    let scratch = Scratch::new("osm-ask");
    // Every process reads the import cache of this test's own folder (the first one writes it).
    std::env::set_var("TDROUTE_CACHE_DIR", scratch.dir());
    let spec = format!("osm:{}", pbf.display());
    let (net, _) = load_with(&pbf, &CategoryTable::default(), &CacheDir::Off).unwrap();
    let prefix = tdroute_tests::prefix("osm-ask");
    let mut publisher = Proc::start(
        "td-test-publisher",
        &[
            "--network",
            &spec,
            "--prefix",
            &prefix,
            "--count",
            "1",
            "--period-ms",
            "100",
        ],
    );
    let mut router = Proc::start(
        "td-router",
        &["run", "--network", &spec, "--prefix", &prefix],
    );

    let snap_file = scratch.path("one.snap");
    published(&net, 1).write_file(&snap_file).unwrap();
    let snap = snap_file.display().to_string();
    // Pairs spread over the map; departures inside the snapshot (t0 = 60 s).
    let n = net.n_nodes() as u64;
    for i in 0..4u64 {
        let (a, b) = ((i * 7919 + 13) % n, (i * 104_729 + n / 2) % n);
        let (oa, ob) = (net.osm_id(a as u32).unwrap(), net.osm_id(b as u32).unwrap());
        let (pa, pb) = (net.coord(a as u32), net.coord(b as u32));
        let depart = (100 + 300 * i).to_string();
        let (oa, ob) = (oa.to_string(), ob.to_string());
        let (ca, cb) = (format!("{},{}", pa.y, pa.x), format!("{},{}", pb.y, pb.x));
        let by_osm = ["--from-osm", &oa, "--to-osm", &ob];
        let by_pos = ["--from-coord", &ca, "--to-coord", &cb];
        let offline = json(&run(
            tdroute_tests::bin("td-router"),
            &[
                &["route", "--network", &spec, "--snapshot", &snap][..],
                &by_osm,
                &["--depart", &depart, "--json"],
            ]
            .concat(),
        ));
        for ends in [by_osm, by_pos] {
            let args = [
                &["ask", "--network", &spec, "--prefix", &prefix][..],
                &ends,
                &["--depart", &depart, "--json", "--timeout-ms", "2000"],
            ]
            .concat();
            // The router may still be starting or waiting for its first snapshot.
            let live = eventually(Duration::from_secs(60), || {
                let o = run(tdroute_tests::bin("td-router"), &args);
                (code(&o) == 0).then(|| json(&o))
            })
            .unwrap_or_else(|| {
                let o = run(tdroute_tests::bin("td-router"), &args);
                panic!("ask {ends:?} never answered: {}", stderr(&o))
            });
            assert_eq!(live["snapshot_sequence"], 1, "{live}");
            assert_eq!(live["path"], offline["path"], "{ends:?}");
            let (got, want) = (
                live["arrival"].as_f64().unwrap(),
                offline["arrival"].as_f64().unwrap(),
            );
            // The router answers in f64 as the offline search does; the same search, the same
            // number (up to the last bits of the wire's f64 round trip).
            assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} vs {want}");
            assert_eq!(live["path_osm_ids"], offline["path_osm_ids"], "{ends:?}");
            assert_eq!(
                live["path_osm_ids"][0].as_i64(),
                Some(net.osm_id(a as u32).unwrap())
            );
            assert_eq!(live["path_lat_lon"], offline["path_lat_lon"], "{ends:?}");
        }
    }
    assert!(router.alive() && publisher.alive());
    assert_eq!(router.terminate(Duration::from_secs(5)), Some(0));
    publisher.terminate(Duration::from_secs(5));
    let name = spec.parse::<tdroute_common::NetworkSpec>().unwrap().name();
    tdroute_tests::assert_no_services_left(&prefix, &name);
}
