//! `ask`, `status` and `cancel` without `--network`: with one router running under the prefix
//! they use it; with several they exit 2 naming them; with none (or only a killed one) they
//! exit 3 saying so, within the timeout (docs/CLI.md, "Finding the router").

use std::process::Output;
use std::time::{Duration, Instant};

use serde_json::Value;
use tdroute_tests::{bin, code, eventually, prefix, run, stderr, stdout, Proc};

/// `td-router ARGS --prefix P --timeout-ms MS`: one of the client commands, without --network.
fn cli(p: &str, timeout_ms: u64, args: &[&str]) -> Output {
    let ms = timeout_ms.to_string();
    let mut all = args.to_vec();
    all.extend_from_slice(&["--prefix", p, "--timeout-ms", &ms]);
    run(bin("td-router"), &all)
}

fn router(p: &str, spec: &str) -> Proc {
    Proc::start("td-router", &["run", "--network", spec, "--prefix", p])
}

/// Waits until the router of `network` answers `status --network`.
fn wait_up(p: &str, network: &str) {
    eventually(Duration::from_secs(20), || {
        let o = run(
            bin("td-router"),
            &[
                "status",
                "--network",
                network,
                "--prefix",
                p,
                "--timeout-ms",
                "500",
            ],
        );
        (code(&o) == 0).then_some(())
    })
    .unwrap_or_else(|| panic!("router of {network} under {p} answers"));
}

const ASK: [&str; 5] = ["ask", "--from", "0", "--to", "50"];
const CANCEL: [&str; 5] = ["cancel", "--route", "1", "--client-id", "7"];

#[test]
fn one_router_is_found_without_network() {
    let p = prefix("discover-one");
    let _pb = Proc::start(
        "td-test-publisher",
        &[
            "--network",
            "builtin:city",
            "--prefix",
            &p,
            "--period-ms",
            "200",
        ],
    );
    let _r = router(&p, "builtin:city");
    wait_up(&p, "builtin:city");
    // status: the router's own JSON.
    let o = cli(&p, 2000, &["status", "--json"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let s: Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    assert!(s["requests_answered"].is_u64(), "{s}");
    // ask: a route, once the router has a snapshot.
    let answer = eventually(Duration::from_secs(20), || {
        let mut args = ASK.to_vec();
        args.push("--json");
        let o = cli(&p, 2000, &args);
        (code(&o) == 0).then(|| serde_json::from_str::<Value>(stdout(&o).trim()).unwrap())
    })
    .expect("ask without --network gets a route");
    assert_eq!(answer["status"], "ok", "{answer}");
    assert_eq!(answer["from"], 0);
    assert_eq!(answer["to"], 50);
    // cancel: the router itself answers (no such route: exit 4), so it was reached.
    let o = cli(&p, 2000, &CANCEL);
    assert_eq!(code(&o), 4, "{}", stderr(&o));
    assert!(stderr(&o).contains("not_found"), "{}", stderr(&o));
}

#[test]
fn two_routers_need_network_and_a_killed_one_does_not_count() {
    let p = prefix("discover-two");
    let _small = router(&p, "builtin:small");
    let mut city = router(&p, "builtin:city");
    wait_up(&p, "builtin:small");
    wait_up(&p, "builtin:city");
    for args in [&ASK[..], &["status"], &CANCEL[..]] {
        let o = cli(&p, 2000, args);
        let e = stderr(&o);
        assert_eq!(code(&o), 2, "{args:?}: {e}");
        assert!(
            e.contains("2 routers run under prefix")
                && e.contains("city, small")
                && e.contains("--network"),
            "{args:?}: {e}"
        );
        assert!(stdout(&o).is_empty(), "{args:?}");
    }
    // --network still chooses.
    let o = run(
        bin("td-router"),
        &[
            "status",
            "--network",
            "builtin:small",
            "--prefix",
            &p,
            "--json",
        ],
    );
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // A router killed with SIGKILL leaves its services behind; they must not count.
    city.kill9();
    let o = cli(&p, 2000, &["status", "--json"]);
    assert_eq!(
        code(&o),
        0,
        "the small router alone is found: {}",
        stderr(&o)
    );
    let o = cli(&p, 2000, &CANCEL);
    assert_eq!(code(&o), 4, "{}", stderr(&o));
}

#[test]
fn no_router_exits_3_within_the_timeout() {
    let p = prefix("discover-none");
    for args in [&ASK[..], &["status"], &CANCEL[..]] {
        let t = Instant::now();
        let o = cli(&p, 400, args);
        let took = t.elapsed();
        let e = stderr(&o);
        assert_eq!(code(&o), 3, "{args:?}: {e}");
        assert!(
            e.contains(&format!("no router running under prefix {p}")),
            "{args:?}: {e}"
        );
        // It keeps looking for the whole timeout (a router may be starting), then stops.
        assert!(took >= Duration::from_millis(400), "{args:?}: {took:?}");
        assert!(took < Duration::from_secs(10), "{args:?}: {took:?}");
        assert!(stdout(&o).is_empty(), "{args:?}");
    }
}

#[test]
fn only_a_killed_router_is_no_router() {
    let p = prefix("discover-killed");
    let mut r = router(&p, "builtin:small");
    wait_up(&p, "builtin:small");
    // A client keeps the router's services open after it dies: services alone are no router.
    tdroute_common::ipc::set_log_level_warn();
    let holder = tdroute_client::RouterClient::connect(&p, "small").unwrap();
    r.kill9();
    let o = cli(&p, 300, &["status"]);
    assert_eq!(code(&o), 3, "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no router running under prefix"),
        "{}",
        stderr(&o)
    );
    // Looking cleaned up after the dead router; once the client goes too, nothing is left.
    drop(holder);
    tdroute_tests::assert_no_services_left(&p, "small");
}

#[test]
fn a_bad_prefix_is_bad_input() {
    let o = cli("a//b", 300, &["status"]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains("prefix"), "{}", stderr(&o));
}
