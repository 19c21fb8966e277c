//! Tracked routes with real processes: cancel (library and CLI), routes of a killed client
//! expiring, and the router's client limit (`run --max-clients`) refusing clearly.

use std::time::Duration;

use tdroute_client::{CancelOutcome, ClientError, Query, RouterClient};
use tdroute_common::ipc::IpcError;
use tdroute_common::wire::response::status;
use tdroute_tests::{ask_args, assert_no_services_left, bin, eventually, prefix, Proc};

const NET: &str = "builtin:city";

fn client(prefix: &str) -> RouterClient {
    tdroute_common::ipc::set_log_level_warn();
    let mut c = RouterClient::connect(prefix, "city").unwrap();
    c.set_timeout(Duration::from_secs(2));
    c
}

fn pipeline(p: &str, extra: &[&str]) -> (Proc, Proc) {
    let pb = Proc::start(
        "td-test-publisher",
        &["--network", NET, "--prefix", p, "--period-ms", "200"],
    );
    let mut args = vec!["run", "--network", NET, "--prefix", p, "--period", "0.2"];
    args.extend_from_slice(extra);
    let r = Proc::start("td-router", &args);
    // The router sizes its services only if it creates them: a client connecting first would
    // create them with the default limits (docs/CLI.md). Wait for the router's last one.
    let names = tdroute_common::ipc::ServiceNames::new(p, "city").unwrap();
    eventually(Duration::from_secs(10), || {
        let found = tdroute_common::ipc::existing_services(&names).unwrap();
        found.contains(&names.replan()).then_some(())
    })
    .expect("the router created its services");
    (pb, r)
}

/// Stops what [`pipeline`] started: the router must exit 0 and leave no service behind.
fn stop(mut pb: Proc, mut r: Proc, p: &str) {
    pb.terminate(Duration::from_secs(5));
    assert_eq!(r.terminate(Duration::from_secs(5)), Some(0));
    assert_no_services_left(p, "city");
}

fn wait_snapshot(c: &mut RouterClient) {
    eventually(Duration::from_secs(10), || {
        c.status().ok().filter(|s| s.has_snapshot == 1)
    })
    .expect("router has a snapshot");
}

fn cli(args: &[&str]) -> std::process::Output {
    std::process::Command::new(bin("td-router"))
        .args(args)
        .output()
        .unwrap()
}

/// Departs far ahead: every snapshot replans it from the origin and changes its arrival.
fn far_query() -> Query {
    let mut q = Query::new(0, 288);
    q.depart = Some(1e6);
    q
}

#[test]
fn a_cancelled_route_gets_no_more_updates_and_only_its_owner_cancels() {
    let p = prefix("cancel");
    let (pb, r) = pipeline(&p, &[]);
    let mut a = client(&p);
    let mut b = client(&p);
    wait_snapshot(&mut a);
    let ans = a.track(&far_query()).unwrap();
    assert_eq!(ans.response.status, status::OK);
    let route = ans.response.request_id;
    let u = a.next_update(Duration::from_secs(5)).unwrap();
    assert_eq!(
        u.expect("updates flow before the cancel").update.route_id,
        route
    );

    assert_eq!(b.cancel(route).unwrap(), CancelOutcome::NotOwner);
    assert_eq!(a.status().unwrap().active_routes, 1, "still tracked");
    assert_eq!(a.cancel(route).unwrap(), CancelOutcome::Cancelled);
    let s = a.status().unwrap();
    assert_eq!((s.active_routes, s.routes_cancelled), (0, 1));
    let accepted = s.snapshots_accepted;
    assert!(
        a.next_update(Duration::from_millis(1500))
            .unwrap()
            .is_none(),
        "no update after the cancel"
    );
    let s = a.status().unwrap();
    assert!(
        s.snapshots_accepted >= accepted + 3,
        "snapshots kept coming meanwhile: {} -> {}",
        accepted,
        s.snapshots_accepted
    );
    assert_eq!(a.cancel(route).unwrap(), CancelOutcome::NotFound);

    // The CLI: a tracking `ask` under a chosen client id, cancelled from another process.
    let mut tracker = Proc::start(
        "td-router",
        &ask_args(
            &p,
            NET,
            "5",
            "200",
            &["--track", "--json", "--client-id", "4242"],
        ),
    );
    let lines = tracker.lines();
    let first: serde_json::Value =
        serde_json::from_str(&lines.recv_timeout(Duration::from_secs(5)).unwrap()).unwrap();
    assert_eq!(first["status"], "ok", "{first}");
    assert_eq!(first["client_id"], 4242, "{first}");
    let rid = first["route_id"].as_u64().expect("route_id").to_string();
    let base = ["cancel", "--network", NET, "--prefix", &p, "--route", &rid];
    let wrong = cli(&[&base[..], &["--client-id", "999"]].concat());
    assert_eq!(wrong.status.code(), Some(4), "{wrong:?}");
    assert!(
        String::from_utf8_lossy(&wrong.stderr).contains("not_owner"),
        "{wrong:?}"
    );
    let ok = cli(&[&base[..], &["--client-id", "4242", "--json"]].concat());
    assert_eq!(ok.status.code(), Some(0), "{ok:?}");
    let v: serde_json::Value = serde_json::from_slice(&ok.stdout).unwrap();
    assert_eq!(v["status"], "ok", "{v}");
    let again = cli(&[&base[..], &["--client-id", "4242"]].concat());
    assert_eq!(again.status.code(), Some(4), "{again:?}");
    assert!(String::from_utf8_lossy(&again.stderr).contains("not_found"));
    let st = cli(&["status", "--network", NET, "--prefix", &p, "--json"]);
    let st: serde_json::Value = serde_json::from_slice(&st.stdout).unwrap();
    assert_eq!(st["routes_cancelled"], 2, "{st}");
    assert_eq!(st["active_routes"], 0, "{st}");
    assert_eq!(tracker.terminate(Duration::from_secs(5)), Some(0));

    drop((a, b));
    stop(pb, r, &p);
}

#[test]
fn routes_of_a_killed_client_expire() {
    let p = prefix("expire");
    let (pb, r) = pipeline(&p, &[]);
    let mut c = client(&p);
    wait_snapshot(&mut c);
    let mut tracker = Proc::start(
        "td-router",
        &ask_args(
            &p,
            NET,
            "0",
            "288",
            &["--depart", "1e6", "--track", "--json"],
        ),
    );
    let lines = tracker.lines();
    lines.recv_timeout(Duration::from_secs(5)).expect("answer");
    assert_eq!(c.status().unwrap().active_routes, 1);
    tracker.kill9();
    let s = eventually(Duration::from_secs(10), || {
        c.status().ok().filter(|s| s.routes_expired == 1)
    })
    .expect("the killed client's route expires within the sweep period");
    assert_eq!(s.active_routes, 0);
    assert_eq!(s.routes_cancelled, 0);
    drop(c);
    stop(pb, r, &p);
}

#[test]
fn a_client_beyond_max_clients_is_refused_with_a_clear_error() {
    let p = prefix("maxcl");
    let (pb, r) = pipeline(&p, &["--max-clients", "2"]);
    let mut a = client(&p);
    wait_snapshot(&mut a);
    let mut b = client(&p);
    // Both may track (one replan subscriber each).
    assert_eq!(a.track(&far_query()).unwrap().response.status, status::OK);
    assert_eq!(b.track(&far_query()).unwrap().response.status, status::OK);
    let s = a.status().unwrap();
    assert_eq!((s.max_clients, s.connected_clients), (2, 2));

    let t = std::time::Instant::now();
    match RouterClient::connect(&p, "city") {
        Err(ClientError::Ipc(e @ IpcError::Full { .. })) => {
            assert!(e.to_string().contains("--max-clients"), "{e}")
        }
        Err(e) => panic!("expected IpcError::Full, got {e}"),
        Ok(_) => panic!("a third client was accepted"),
    }
    assert!(t.elapsed() < Duration::from_secs(2), "refused at once");
    let out = cli(&ask_args(&p, NET, "0", "5", &[]));
    assert_eq!(out.status.code(), Some(3), "{out:?}");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--max-clients"),
        "{out:?}"
    );
    // A place frees up when a client disconnects (its route expires with it).
    drop(b);
    let mut c = client(&p);
    assert_eq!(
        c.ask(&Query::new(0, 5)).unwrap().response.status,
        status::OK
    );
    drop((a, c));
    stop(pb, r, &p);
}

/// Services a client created before the router keep the client's default size: a router that
/// needs more refuses to start with a clear message; one that needs less runs with that size.
#[test]
fn services_created_by_an_early_client_keep_their_size() {
    let p = prefix("early");
    let mut early = client(&p); // creates route, status and the events with the default limits
    let mut big = std::process::Command::new(bin("td-router"))
        .args([
            "run",
            "--network",
            NET,
            "--prefix",
            &p,
            "--max-clients",
            "32",
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let code = eventually(Duration::from_secs(20), || big.try_wait().unwrap());
    let Some(code) = code else {
        let _ = big.kill();
        let _ = big.wait();
        panic!("a router needing more than the existing services started");
    };
    let mut err = String::new();
    std::io::Read::read_to_string(&mut big.stderr.take().unwrap(), &mut err).unwrap();
    assert_eq!(code.code(), Some(3), "{err}");
    assert!(err.contains("smaller limits"), "{err}");

    let (pb, r) = pipeline(&p, &["--max-clients", "4"]);
    wait_snapshot(&mut early);
    let s = early.status().unwrap();
    assert_eq!(
        s.max_clients as usize,
        tdroute_common::ipc::DEFAULT_MAX_CLIENTS,
        "the limit in force is the existing services' one"
    );
    drop(early);
    stop(pb, r, &p);
}
