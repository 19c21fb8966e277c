//! The route service end to end with real processes: load, replanning, unreachable targets,
//! the CLI's exit codes, and no shared memory left behind.

use std::time::Duration;

use tdroute_client::{Query, RouterClient};
use tdroute_common::wire::response::status;
use tdroute_tests::{
    ask_args, assert_no_services_left, bin, code, eventually, prefix, run, stderr, stdout, Proc,
    Scratch,
};

fn client(prefix: &str, name: &str) -> RouterClient {
    tdroute_common::ipc::set_log_level_warn();
    let mut c = RouterClient::connect(prefix, name).unwrap();
    c.set_timeout(Duration::from_secs(2));
    c
}

fn wait_snapshot(c: &mut RouterClient) {
    eventually(Duration::from_secs(10), || {
        c.status().ok().filter(|s| s.has_snapshot == 1)
    })
    .expect("router has a snapshot");
}

#[test]
fn load_four_clients_ten_thousand_requests_each() {
    let p = prefix("load");
    let net = "builtin:city";
    let _pb = Proc::start(
        "td-test-publisher",
        &["--network", net, "--prefix", &p, "--period-ms", "200"],
    );
    let _r = Proc::start(
        "td-router",
        &["run", "--network", net, "--prefix", &p, "--period", "0.2"],
    );
    let mut c = client(&p, "city");
    wait_snapshot(&mut c);
    let before = c.status().unwrap().requests_answered;
    let mut clients: Vec<Proc> = (0..4)
        .map(|i| {
            Proc::start(
                "td-load-client",
                &[
                    "--network",
                    net,
                    "--prefix",
                    &p,
                    "--requests",
                    "10000",
                    "--seed",
                    &(i + 1).to_string(),
                ],
            )
        })
        .collect();
    let mut ids = std::collections::HashSet::new();
    for lc in &mut clients {
        let out = lc
            .lines()
            .recv_timeout(Duration::from_secs(300))
            .expect("load client summary");
        assert!(lc.child.wait().unwrap().success());
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        println!("load client: {v}");
        assert_eq!(v["answered"], 10_000, "{v}");
        assert_eq!(v["lost"], 0, "{v}");
        assert_eq!(v["duplicates"], 0, "{v}");
        assert_eq!(v["wrong_id"], 0, "{v}");
        assert_eq!(v["not_ok"], 0, "city is strongly connected: {v}");
        assert!(
            ids.insert(v["client_id"].as_u64().unwrap()),
            "client ids are distinct"
        );
    }
    let s = c.status().unwrap();
    assert_eq!(
        s.requests_answered - before,
        40_000,
        "the router answered each request once"
    );
    let l = &s.latency[tdroute_common::wire::status::stage::REQUEST_SERVICE];
    println!(
        "router request service: p50 {:.1} us, p99 {:.1} us, max {:.1} us over {} requests",
        l.p50_ns as f64 / 1e3,
        l.p99_ns as f64 / 1e3,
        l.max_ns as f64 / 1e3,
        l.count
    );
}

#[test]
fn a_tracked_route_gets_an_update_when_a_new_snapshot_changes_its_arrival() {
    let p = prefix("replan");
    let net = "builtin:city";
    // Departure far in the future: the vehicle stays at its origin, every snapshot replans it
    // from there; the test publisher changes every arc's times with each sequence.
    let mut pb = Proc::start(
        "td-test-publisher",
        &["--network", net, "--prefix", &p, "--period-ms", "300"],
    );
    let mut r = Proc::start(
        "td-router",
        &["run", "--network", net, "--prefix", &p, "--period", "0.3"],
    );
    let mut c = client(&p, "city");
    wait_snapshot(&mut c);
    let mut q = Query::new(0, 288);
    q.depart = Some(1e6);
    let a = c.track(&q).unwrap();
    assert_eq!(a.response.status, status::OK);
    assert_eq!(c.status().unwrap().active_routes, 1);
    let u = c
        .next_update(Duration::from_secs(5))
        .unwrap()
        .expect("an update within 5 s");
    let u = u.update;
    assert_eq!(u.route_id, a.response.request_id);
    assert_eq!(u.client_id, c.client_id());
    assert!(u.snapshot_sequence > a.response.snapshot_sequence);
    assert_eq!(u.old_arrival_s, a.response.arrival_s);
    assert_ne!(u.new_arrival_s, u.old_arrival_s);
    assert_eq!(u.path.as_slice().first(), Some(&0));
    assert_eq!(u.path.as_slice().last(), Some(&288));
    // The CLI shows the same: one JSON line for the answer and one per update.
    let out = run(
        bin("td-router"),
        &ask_args(
            &p,
            net,
            "5",
            "200",
            &["--track", "--updates", "2", "--json"],
        ),
    );
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let lines: Vec<serde_json::Value> = stdout(&out)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    for k in [
        "mode",
        "from",
        "to",
        "depart",
        "arrival",
        "travel_time",
        "path",
        "status",
        "stale",
        "snapshot_sequence",
        "compute_us",
        "round_trip_us",
    ] {
        assert!(lines[0].get(k).is_some(), "answer lacks {k}: {}", lines[0]);
    }
    assert_eq!(lines[1]["update"], lines[0]["route_id"]);
    drop(c);
    pb.terminate(Duration::from_secs(5));
    assert_eq!(
        r.terminate(Duration::from_secs(5)),
        Some(0),
        "router stops cleanly on SIGTERM"
    );
    assert_no_services_left(&p, "city");
}

/// A 4-node DIMACS network where node 4 has no way out and node 1 no way in.
fn one_way_network(dir: &Scratch) -> String {
    dir.file("oneway.gr", "p sp 4 3\na 1 2 100\na 2 3 100\na 3 4 100\n");
    format!("dimacs:{}", dir.path("oneway").display())
}

#[test]
fn unreachable_and_unknown_targets_get_statuses_and_exit_codes() {
    let p = prefix("unreach");
    let dir = Scratch::new("oneway");
    let net = one_way_network(&dir);
    let _pb = Proc::start(
        "td-test-publisher",
        &["--network", &net, "--prefix", &p, "--period-ms", "200"],
    );
    let mut r = Proc::start("td-router", &["run", "--network", &net, "--prefix", &p]);
    let mut c = client(&p, "oneway");
    wait_snapshot(&mut c);
    assert_eq!(
        c.ask(&Query::new(0, 3)).unwrap().response.status,
        status::OK
    );
    assert_eq!(
        c.ask(&Query::new(3, 0)).unwrap().response.status,
        status::UNREACHABLE
    );
    assert_eq!(
        c.ask(&Query::new(0, 4)).unwrap().response.status,
        status::UNKNOWN_NODE
    );
    // Departures: within 1e9 s of the snapshot's start answered, farther ones bad requests
    // (docs/ROUTING.md, "Departure range"). The publisher's start only grows, so `t0 + 1e9`
    // stays inside and `t0 - 1e9 - 1` outside whichever snapshot the router has by then.
    let t0 = c.ask(&Query::new(0, 3)).unwrap().response.departure_s;
    let at = |depart: f64| Query {
        depart: Some(depart),
        ..Query::new(0, 3)
    };
    let limit = tdroute_engine::MAX_DEPARTURE_OFFSET_S;
    assert_eq!(c.ask(&at(t0 + limit)).unwrap().response.status, status::OK);
    for bad in [t0 - limit - 1.0, 1e16, 1e300, -1e300] {
        let r = c.ask(&at(bad)).unwrap().response;
        assert_eq!(r.status, status::BAD_REQUEST, "{bad}");
    }
    let ask = |from: &str, to: &str, prefix: &str| {
        code(&run(
            bin("td-router"),
            &ask_args(prefix, &net, from, to, &["--timeout-ms", "300"]),
        ))
    };
    assert_eq!(ask("0", "3", &p), 0);
    assert_eq!(ask("3", "0", &p), 1);
    assert_eq!(ask("0", "9", &p), 2);
    assert_eq!(
        ask("0", "3", "tdtest/nobody/here"),
        3,
        "no router answering"
    );
    assert!(r.alive(), "router survived every bad request");
}
