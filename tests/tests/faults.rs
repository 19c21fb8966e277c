//! Faults with real processes (docs/ARCHITECTURE.md, "Invariants"): kill -9 of either side, bad snapshots, a second
//! publisher, bad requests. Each test uses its own service prefix and kills what it started.

use std::time::Duration;

use tdroute_client::{Query, RouterClient};
use tdroute_common::snapshot::Reason;
use tdroute_common::wire::response::{flags, status};
use tdroute_tests::{eventually, prefix, Proc};

const NET: &str = "builtin:small";
const NAME: &str = "small";

fn router(prefix: &str, period: &str) -> Proc {
    Proc::start(
        "td-router",
        &[
            "run",
            "--network",
            NET,
            "--prefix",
            prefix,
            "--period",
            period,
            "--stale-after",
            "3",
        ],
    )
}

fn publisher(prefix: &str, extra: &[&str]) -> Proc {
    let mut args = vec!["--network", NET, "--prefix", prefix];
    args.extend_from_slice(extra);
    Proc::start("td-test-publisher", &args)
}

fn client(prefix: &str) -> RouterClient {
    tdroute_common::ipc::set_log_level_warn();
    let mut c = RouterClient::connect(prefix, NAME).unwrap();
    c.set_timeout(Duration::from_secs(2));
    c
}

/// Waits until the router reports a snapshot with `pred(sequence, stale)`.
fn wait_status(
    c: &mut RouterClient,
    what: &str,
    pred: impl Fn(u64, bool) -> bool,
) -> tdroute_common::wire::RouterStatus {
    eventually(Duration::from_secs(10), || {
        c.status()
            .ok()
            .filter(|s| s.has_snapshot == 1 && pred(s.snapshot_sequence, s.stale == 1))
    })
    .unwrap_or_else(|| {
        panic!(
            "router never reported {what}: last {:?}",
            c.status().ok().map(|s| (s.snapshot_sequence, s.stale))
        )
    })
}

fn predictor(prefix: &str, period: &str) -> Proc {
    Proc::start(
        "td-predictor",
        &[
            "run",
            "--network",
            NET,
            "--prefix",
            prefix,
            "--publish-period",
            period,
            "--vehicles",
            "200",
            "--quiet",
        ],
    )
}

#[test]
fn predictor_killed_router_goes_stale_then_takes_the_new_predictor() {
    let p = prefix("kill-pred");
    let mut pred = predictor(&p, "0.1");
    let mut r = router(&p, "0.1");
    let mut c = client(&p);
    wait_status(&mut c, "a fresh snapshot", |seq, stale| seq >= 3 && !stale);
    pred.kill9();
    // Keeps answering from the last snapshot; after 3 x 100 ms it says stale.
    let s = wait_status(&mut c, "stale", |_, stale| stale);
    let (last, accepted) = (s.snapshot_sequence, s.snapshots_accepted);
    let a = c.ask(&Query::new(0, 24)).unwrap();
    assert_eq!(a.response.status, status::OK, "still answers");
    assert_ne!(a.response.flags & flags::STALE, 0, "answer marked stale");
    assert_eq!(a.response.snapshot_sequence, last);
    // A new predictor, no cleanup by hand: the router takes its snapshots.
    let _pred2 = predictor(&p, "0.1");
    let s = eventually(Duration::from_secs(20), || {
        c.status()
            .ok()
            .filter(|s| s.stale == 0 && s.snapshots_accepted >= accepted + 2)
    })
    .expect("router takes the new predictor's snapshots");
    assert_eq!(s.rejected(Reason::Network), 0);
    let a = c.ask(&Query::new(0, 24)).unwrap();
    assert_eq!(a.response.flags & flags::STALE, 0);
    assert!(r.alive());
}

#[test]
fn router_killed_predictor_goes_on_and_a_restarted_router_has_a_snapshot_at_once() {
    let p = prefix("kill-router");
    // One publish every 30 s: the restarted router's snapshot, long before the next publish,
    // can only come from the service's history.
    let mut pred = predictor(&p, "30");
    let mut r = router(&p, "30");
    let mut c = client(&p);
    let first = wait_status(&mut c, "a snapshot", |_, _| true);
    r.kill9();
    std::thread::sleep(Duration::from_millis(200));
    assert!(pred.alive(), "predictor survives the router's death");
    let started = std::time::Instant::now();
    let _r2 = router(&p, "30");
    let s = wait_status(&mut c, "the history snapshot", |_, _| true);
    let took = started.elapsed();
    assert!(s.snapshot_sequence >= first.snapshot_sequence);
    if took < Duration::from_secs(25) {
        assert_eq!(
            s.snapshots_accepted, 1,
            "restarted router got exactly the latest one"
        );
        assert_eq!(s.snapshot_sequence, first.snapshot_sequence);
    }
    println!(
        "restarted router had snapshot {} after {took:?}",
        s.snapshot_sequence
    );
    assert!(pred.alive());
}

#[test]
fn bad_snapshots_are_rejected_by_reason_and_the_good_one_stays() {
    let p = prefix("bad-snaps");
    let mut r = router(&p, "10");
    let mut c = client(&p);
    // The router must be subscribed before a short-lived publisher sends.
    eventually(Duration::from_secs(10), || c.status().ok()).expect("router up");
    let one = |kind: &str, seq: &str| {
        let mut pb = publisher(
            &p,
            &[
                "--kind",
                kind,
                "--count",
                "1",
                "--first-sequence",
                seq,
                "--exit",
            ],
        );
        let code = pb.child.wait().unwrap();
        assert!(code.success(), "publisher {kind}: {code:?}");
    };
    one("good", "1");
    wait_status(&mut c, "the good snapshot", |seq, _| seq == 1);
    let kinds = [
        ("checksum", Reason::Checksum),
        ("network", Reason::Network),
        ("size", Reason::Size),
        ("nan", Reason::Values),
        ("negative", Reason::Values),
    ];
    for (i, (kind, _)) in kinds.iter().enumerate() {
        one(kind, &(10 + i).to_string());
    }
    let s = eventually(Duration::from_secs(5), || {
        c.status()
            .ok()
            .filter(|s| s.snapshots_rejected.iter().sum::<u64>() == 5)
    })
    .unwrap_or_else(|| {
        panic!(
            "not all rejected: {:?}",
            c.status().ok().map(|s| s.snapshots_rejected)
        )
    });
    for reason in [Reason::Checksum, Reason::Network, Reason::Size] {
        assert_eq!(s.rejected(reason), 1, "{reason:?}");
    }
    assert_eq!(s.rejected(Reason::Values), 2);
    assert_eq!(s.snapshots_accepted, 1);
    assert_eq!(s.snapshot_sequence, 1, "the good snapshot stays in use");
    let a = c.ask(&Query::new(0, 24)).unwrap();
    assert_eq!(
        (a.response.status, a.response.snapshot_sequence),
        (status::OK, 1)
    );
    assert!(r.alive());
}

#[test]
fn a_second_publisher_is_refused() {
    let p = prefix("second-pub");
    let mut first = publisher(&p, &["--period-ms", "100"]);
    let l = first.lines();
    l.recv_timeout(Duration::from_secs(10))
        .expect("first publisher ready");
    let mut second = publisher(&p, &["--period-ms", "100"]);
    let code = second.child.wait().unwrap();
    assert_eq!(code.code(), Some(3), "second publisher must fail");
    assert!(first.alive());
}

#[test]
fn a_second_router_is_refused_and_bad_requests_get_statuses() {
    let p = prefix("bad-req");
    let _pb = publisher(&p, &["--period-ms", "200"]);
    let mut r = router(&p, "10");
    let mut c = client(&p);
    // Before a snapshot is in, or after: never a crash. Wait for one.
    wait_status(&mut c, "a snapshot", |_, _| true);
    let mut second = router(&p, "10");
    assert_eq!(second.child.wait().unwrap().code(), Some(3));
    let a = c.ask(&Query::new(0, 1_000_000)).unwrap();
    assert_eq!(a.response.status, status::UNKNOWN_NODE);
    let mut bad = Query::new(0, 3);
    bad.depart = Some(f64::INFINITY);
    assert_eq!(c.ask(&bad).unwrap().response.status, status::BAD_REQUEST);
    assert_eq!(
        c.ask(&Query::new(0, 24)).unwrap().response.status,
        status::OK
    );
    assert!(r.alive());
    let s = c.status().unwrap();
    assert_eq!(s.requests_failed, 2);
}
