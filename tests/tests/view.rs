//! `tdroute-router view` against a live predictor + router on `builtin`, over raw HTTP: bad
//! requests get 4xx and change nothing (the router sees no request, no route is tracked), a
//! route asked through the view equals the offline router's on the snapshot the view serves,
//! a tracked route shows up in the state with its replans, and the command's own bad input
//! exits 2. The page in a real browser: view_browser.rs.

mod view_support;

use std::time::Duration;

use serde_json::Value;
use tdroute_tests::offline_route;
use tdroute_tests::{bin, code, eventually, run, stderr, Scratch};
use view_support::{close, save_snapshot, Pipeline};

/// What a bad request could change: the router's request count, the tracked routes.
fn footprint(pipe: &Pipeline) -> (u64, usize) {
    // The router's count of route requests, read through the view's status poll after it has
    // settled (the poll runs every 200 ms).
    std::thread::sleep(Duration::from_millis(500));
    let (_, s) = pipe.get_json("/api/state");
    let answered = s["router"]["requests_answered"].as_u64().expect("status");
    let failed = s["router"]["requests_failed"].as_u64().expect("status");
    (
        answered + failed,
        s["routes"].as_array().map_or(0, Vec::len),
    )
}

fn post_raw(pipe: &Pipeline, ctype: Option<&str>, body: &[u8]) -> (u16, Value) {
    let mut raw = String::from("POST /api/route HTTP/1.1\r\nHost: x\r\nConnection: close\r\n");
    if let Some(c) = ctype {
        raw += &format!("Content-Type: {c}\r\n");
    }
    raw += &format!("Content-Length: {}\r\n\r\n", body.len());
    let mut bytes = raw.into_bytes();
    bytes.extend_from_slice(body);
    let (c, b) = pipe.raw(&bytes);
    (c, serde_json::from_slice(&b).unwrap_or(Value::Null))
}

#[test]
fn bad_requests_get_4xx_and_change_nothing() {
    let pipe = Pipeline::start("view-bad", "0.5");
    let before = footprint(&pipe);
    let n = 301; // builtin city's nodes
    let bodies: Vec<(String, u16)> = vec![
        (format!(r#"{{"from": 0, "to": {n}}}"#), 400),
        (format!(r#"{{"from": {}, "to": 1}}"#, u32::MAX), 400),
        (r#"{"from": 4294967296, "to": 1}"#.into(), 400),
        (r#"{"from": -1, "to": 1}"#.into(), 400),
        (r#"{"from": 1.5, "to": 1}"#.into(), 400),
        (r#"{"from": "1", "to": 2}"#.into(), 400),
        (r#"{"from": 1}"#.into(), 400),
        (r#"{"from": 1, "to": 2, "evil": true}"#.into(), 400),
        (r#"{"from": 1, "to": 2, "depart": 1e300}"#.into(), 400),
        (r#"{"from": 1, "to": 2, "track": "yes"}"#.into(), 400),
        (r#"{"from": 1, "to": 2"#.into(), 400),
        ("[1, 2]".into(), 400),
        ("".into(), 400),
        ("null".into(), 400),
    ];
    for (body, want) in &bodies {
        let (c, v) = pipe.post_json("/api/route", body);
        assert_eq!(c, *want, "{body}: {v}");
        assert!(v["error"].is_string(), "{body}: an error message, got {v}");
    }
    let (c, v) = post_raw(&pipe, Some("application/json"), &[0xff, 0xfe, b'{']);
    assert_eq!(c, 400, "not UTF-8: {v}");
    let (c, v) = post_raw(&pipe, None, br#"{"from": 1, "to": 2}"#);
    assert_eq!(c, 415, "no Content-Type: {v}");
    let (c, v) = post_raw(&pipe, Some("text/plain"), br#"{"from": 1, "to": 2}"#);
    assert_eq!(c, 415, "a form's Content-Type: {v}");
    // A huge body: refused from its length, before it is read.
    let huge = vec![b' '; 4 << 20];
    let (c, v) = post_raw(&pipe, Some("application/json"), &huge);
    assert_eq!(c, 413, "{v}");
    // One just over the limit, announced without a length (chunked): refused when read.
    let mut chunked = b"POST /api/route HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
                        Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
        .to_vec();
    let part = vec![b' '; 20_000];
    chunked.extend_from_slice(format!("{:x}\r\n", part.len()).as_bytes());
    chunked.extend_from_slice(&part);
    chunked.extend_from_slice(b"\r\n0\r\n\r\n");
    assert_eq!(pipe.raw(&chunked).0, 413);
    for (path, want) in [
        ("/nope", 404),
        ("/api", 404),
        ("/api/route", 405),
        ("/api/delays", 400),
        ("/api/delays?slot=", 400),
        ("/api/delays?slot=-1", 400),
        ("/api/delays?slot=60", 400),
        ("/api/delays?slot=18446744073709551615", 400),
        ("/api/delays?slot=99999999999999999999", 400),
        ("/api/delays?slot=1&slot=2", 400),
        ("/api/delays?slot=1&x=2", 400),
        ("/api/delays?slot=0&seq=0", 404),
        ("/api/snapshot?seq=18446744073709551615", 404),
        ("/api/state?x=1", 400),
        ("/?x=1", 400),
        ("/?fade=30&fade=40", 400),
        ("/../../etc/passwd", 404),
    ] {
        let (c, b) = pipe.get(path);
        assert_eq!(c, want, "GET {path}: {}", String::from_utf8_lossy(&b));
    }
    for (method, path) in [
        ("POST", "/api/state"),
        ("DELETE", "/api/route"),
        ("PUT", "/"),
    ] {
        let raw = format!(
            "{method} {path} HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
        );
        assert_eq!(pipe.raw(raw.as_bytes()).0, 405, "{method} {path}");
    }
    assert_eq!(
        pipe.post_json("/api/shown", r#"{"seq": 18446744073709551615}"#)
            .0,
        404
    );
    assert_eq!(pipe.post_json("/api/shown", r#"{"sequence": 1}"#).0, 400);
    assert_eq!(footprint(&pipe), before, "bad requests changed something");
    // The same measure sees a good request (so the check above could fail).
    let (c, v) = pipe.post_json("/api/route", r#"{"from": 3, "to": 296, "track": true}"#);
    assert_eq!(c, 200, "{v}");
    let after = footprint(&pipe);
    assert!(
        after.0 > before.0 && after.1 == before.1 + 1,
        "{before:?} -> {after:?}"
    );
    // The view still serves after all that.
    assert_eq!(pipe.get("/api/geometry").0, 200);
    assert_eq!(pipe.get("/?fade=30").0, 200, "the page's own option");
    pipe.stop();
}

#[test]
fn a_route_through_the_view_equals_the_offline_router_on_its_snapshot() {
    let pipe = Pipeline::start("view-eq", "0.5");
    let scratch = Scratch::new("view-eq");
    for (from, to) in [(3u64, 296u64), (0, 150), (280, 5)] {
        let (c, a) = pipe.post_json("/api/route", &format!(r#"{{"from": {from}, "to": {to}}}"#));
        assert_eq!(c, 200, "{a}");
        assert_eq!(a["status"], "ok", "{a}");
        let seq = a["snapshot_sequence"].as_u64().unwrap();
        let file = scratch.path(&format!("s{seq}.tdsnap"));
        save_snapshot(&pipe, seq, &file);
        let off = offline_route(&file, from, to, a["departure_s"].as_f64().unwrap());
        assert_eq!(off["path"], a["path"], "{from} -> {to}: {off} vs {a}");
        let (x, y) = (
            off["arrival"].as_f64().unwrap(),
            a["arrival_s"].as_f64().unwrap(),
        );
        assert!(
            close(x, y),
            "{from} -> {to}: arrival {x} offline vs {y} through the view"
        );
    }
    pipe.stop();
}

#[test]
fn a_tracked_route_is_replanned_in_the_state_and_delays_follow_the_snapshot() {
    let pipe = Pipeline::start("view-track", "0.5");
    let (c, a) = pipe.post_json("/api/route", r#"{"from": 0, "to": 300, "track": true}"#);
    assert_eq!(c, 200, "{a}");
    assert_eq!(a["tracked"], true);
    let first = a["snapshot_sequence"].as_u64().unwrap();
    let id = a["route_id"].as_u64().unwrap();
    let later = eventually(Duration::from_secs(30), || {
        let (_, s) = pipe.get_json("/api/state");
        let r = s["routes"]
            .as_array()?
            .iter()
            .find(|r| r["route_id"] == id && r["own"] == true)?
            .clone();
        (r["snapshot_sequence"].as_u64()? > first).then_some(r)
    })
    .expect("a replan of the tracked route in the state");
    assert!(later["arrival_s"].as_f64().unwrap() > 0.0, "{later}");
    // Delay bytes: one per arc, of the snapshot named, with the header the docs give.
    let (_, s) = pipe.get_json("/api/state");
    let seq = s["snapshot"]["sequence"].as_u64().unwrap();
    let n_arcs = s["n_arcs"].as_u64().unwrap() as usize;
    let (c, b) = pipe.get(&format!("/api/delays?seq={seq}&slot=59"));
    if c == 200 {
        assert_eq!(b.len(), 16 + n_arcs);
        assert_eq!(u64::from_le_bytes(b[..8].try_into().unwrap()), seq);
        assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()), 59);
        assert!(
            b[16..].iter().any(|&c| c > 0),
            "some congestion predicted somewhere"
        );
    } else {
        assert_eq!(
            c,
            404,
            "only a snapshot passed on meanwhile: {}",
            String::from_utf8_lossy(&b)
        );
    }
    let (c, g) = pipe.get("/api/geometry");
    assert_eq!(c, 200);
    assert_eq!(&g[..8], b"TDVGEO01");
    assert_eq!(g.len(), 56 + 8 * 301 + 8 * n_arcs);
    pipe.stop();
}

#[test]
fn bad_command_lines_exit_2() {
    let r = bin("td-router");
    for args in [
        &["view", "--network", "builtin", "--listen", "0.0.0.0:0"][..],
        &["view", "--network", "builtin", "--listen", "localhost"],
        &["view", "--network", "nope:x"],
        &["view", "--network", "builtin", "--status-period-ms", "0"],
        &["view", "--network", "builtin", "--status-period-ms", "1e9"],
        &["view", "--network", "builtin", "--timeout-ms", "-5"],
        &["view"],
    ] {
        let o = run(&r, args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("error"), "{args:?}: {}", stderr(&o));
    }
    // A port in use is bad input too, named in the message.
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let o = run(&r, &["view", "--network", "builtin", "--listen", &addr]);
    assert_eq!(code(&o), 2, "{}", stderr(&o));
    assert!(stderr(&o).contains(&addr), "{}", stderr(&o));
}
