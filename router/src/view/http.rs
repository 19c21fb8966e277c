//! The HTTP side: a few worker threads take requests off a `tiny_http` server and answer them
//! from the shared state; route requests go through the IPC thread's bounded queue. Every bad
//! request (unknown path or node, wrong method, malformed or oversized body, bad query) gets a
//! 4xx with a JSON `{"error": ...}` and changes nothing (docs/VIEW.md, "Errors").

use std::io::Read;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use serde_json::{json, Value};
use tiny_http::{Header, Method, Request, Response, Server};

use super::pipeline::{Inbox, RouteAsk};
use super::state::{PageTiming, Shared, Unavailable};
use super::{page, push};

/// Largest request body accepted (bytes); a larger one is a 413 and is not read.
pub const MAX_BODY: usize = 16 * 1024;
/// Departures farther than this from 0 (s) are refused here (the router refuses more than
/// 1e9 s from its now; this only keeps nonsense off the queue).
const MAX_DEPART_S: f64 = 1e12;
/// How long a route request waits for the router through the queue.
const ROUTE_WAIT: Duration = Duration::from_secs(5);
/// HTTP worker threads.
pub const WORKERS: usize = 4;

/// Binds `addr` (port 0: any free port) and returns the server and the address it got.
pub fn bind(addr: SocketAddr) -> Result<(Arc<Server>, SocketAddr), String> {
    let server = Server::http(addr).map_err(|e| format!("cannot listen on {addr}: {e}"))?;
    let got = server
        .server_addr()
        .to_ip()
        .ok_or_else(|| format!("cannot listen on {addr}: not an IP address"))?;
    Ok((Arc::new(server), got))
}

/// Starts [`WORKERS`] threads answering requests until `shared` is stopped.
pub fn spawn_workers(
    server: Arc<Server>,
    shared: Arc<Shared>,
    inbox: Arc<Inbox>,
) -> Vec<std::thread::JoinHandle<()>> {
    (0..WORKERS)
        .filter_map(|i| {
            let (server, shared, inbox) = (server.clone(), shared.clone(), inbox.clone());
            std::thread::Builder::new()
                .name(format!("view-http-{i}"))
                .spawn(move || {
                    while !shared.stopped() {
                        match server.recv_timeout(Duration::from_millis(200)) {
                            Ok(Some(req)) => handle(req, &shared, &inbox),
                            Ok(None) => {}
                            Err(_) => std::thread::sleep(Duration::from_millis(50)),
                        }
                    }
                })
                .ok()
        })
        .collect()
}

fn header(name: &str, value: &str) -> Header {
    // Only called with fixed ASCII names and values below.
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("ASCII header")
}

fn send(req: Request, code: u16, content_type: &str, body: Vec<u8>) {
    let resp = Response::from_data(body)
        .with_status_code(code)
        .with_header(header("Content-Type", content_type))
        .with_header(header("Cache-Control", "no-store"))
        .with_header(header("X-Content-Type-Options", "nosniff"));
    let _ = req.respond(resp); // a browser that went away: nothing to do
}

fn send_json(req: Request, code: u16, v: &Value) {
    send(req, code, "application/json", v.to_string().into_bytes());
}

/// A JSON error answer `{"error": msg}`.
pub fn respond_error(req: Request, code: u16, msg: &str) {
    send_json(req, code, &json!({ "error": msg }));
}

/// The paths the server knows, and the method each takes.
const ROUTES: [(&str, Method); 10] = [
    ("/", Method::Get),
    ("/index.html", Method::Get),
    ("/view.js", Method::Get),
    ("/view.css", Method::Get),
    ("/api/geometry", Method::Get),
    ("/api/state", Method::Get),
    ("/api/events", Method::Get),
    ("/api/delays", Method::Get),
    ("/api/snapshot", Method::Get),
    ("/api/latency", Method::Get),
];
const POSTS: [&str; 2] = ["/api/route", "/api/shown"];

fn handle(mut req: Request, shared: &Arc<Shared>, inbox: &Inbox) {
    let url = req.url().to_string();
    let (path, query) = url.split_once('?').unwrap_or((&url, ""));
    let method = req.method().clone();
    let known_get = ROUTES.iter().any(|(p, _)| *p == path);
    let known_post = POSTS.contains(&path);
    match method {
        Method::Get if known_get => {}
        Method::Post if known_post => {
            let body = match read_body(&mut req) {
                Ok(b) => b,
                Err((code, msg)) => return respond_error(req, code, &msg),
            };
            let (code, v) = post(path, &body, shared, inbox);
            return send_json(req, code, &v);
        }
        _ if known_get || known_post => {
            return respond_error(
                req,
                405,
                &format!("{path} takes {}", if known_get { "GET" } else { "POST" }),
            )
        }
        _ => return respond_error(req, 404, &format!("no such path: {path}")),
    }
    let params = match Params::parse(query) {
        Ok(p) => p,
        Err(msg) => return respond_error(req, 400, &msg),
    };
    let allowed: &[&str] = match path {
        "/api/delays" => &["slot", "seq"],
        "/api/snapshot" => &["seq"],
        // The page's own options (read by its script: docs/VIEW.md, "The page").
        "/" | "/index.html" => &["fade"],
        _ => &[],
    };
    if let Some(k) = params.unknown(allowed) {
        return respond_error(
            req,
            400,
            &format!("{path}: unknown parameter '{k}' (known: {allowed:?})"),
        );
    }
    match path {
        "/" | "/index.html" => send(
            req,
            200,
            "text/html; charset=utf-8",
            page::INDEX_HTML.into(),
        ),
        "/view.js" => send(
            req,
            200,
            "text/javascript; charset=utf-8",
            page::VIEW_JS.into(),
        ),
        "/view.css" => send(req, 200, "text/css; charset=utf-8", page::VIEW_CSS.into()),
        "/api/geometry" => send(
            req,
            200,
            "application/octet-stream",
            shared.geometry.clone(),
        ),
        "/api/state" => send_json(req, 200, &shared.state_json()),
        "/api/events" => {
            if let Some(req) = push::open(req, shared.clone()) {
                let msg = format!("{} event streams are open already", push::MAX_STREAMS);
                respond_error(req, 503, &msg);
            }
        }
        "/api/latency" => {
            let rows: Vec<Value> = shared
                .timing()
                .iter()
                .map(|t| {
                    json!({"sequence": t.sequence, "produced_ns": t.produced_ns,
                           "router_received_ns": t.router_received_ns,
                           "view_received_ns": t.view_received_ns, "shown_ns": t.shown_ns,
                           "draw_ms": t.page.map(|p| p.draw_ms),
                           "page_ms": t.page.and_then(|p| p.page_ms)})
                })
                .collect();
            send_json(req, 200, &Value::Array(rows))
        }
        "/api/delays" => {
            let slot = match params.number("slot") {
                Ok(Some(s)) => s,
                Ok(None) => return respond_error(req, 400, "/api/delays needs ?slot=K"),
                Err(m) => return respond_error(req, 400, &m),
            };
            let seq = match params.number("seq") {
                Ok(s) => s,
                Err(m) => return respond_error(req, 400, &m),
            };
            let slot = usize::try_from(slot).unwrap_or(usize::MAX);
            match shared.delays(seq, slot) {
                Ok(b) => send(req, 200, "application/octet-stream", b.to_vec()),
                Err(e) => unavailable(req, &e),
            }
        }
        "/api/snapshot" => {
            let seq = match params.number("seq") {
                Ok(s) => s,
                Err(m) => return respond_error(req, 400, &m),
            };
            match shared.snapshot(seq) {
                Ok(h) => send(req, 200, "application/octet-stream", h.snap.to_bytes()),
                Err(e) => unavailable(req, &e),
            }
        }
        _ => respond_error(req, 404, &format!("no such path: {path}")),
    }
}

fn unavailable(req: Request, e: &Unavailable) {
    let code = match e {
        Unavailable::NoSnapshot => 503,
        Unavailable::NotHeld(..) => 404,
        Unavailable::BadSlot(..) => 400,
    };
    respond_error(req, code, &e.to_string())
}

/// The body, at most [`MAX_BODY`] bytes, of a JSON request (its Content-Type must say so:
/// a page of another site cannot send that without the browser asking first, which this
/// server never allows).
fn read_body(req: &mut Request) -> Result<Vec<u8>, (u16, String)> {
    let json = req.headers().iter().any(|h| {
        h.field.equiv("Content-Type")
            && h.value.as_str().split(';').next().map(str::trim) == Some("application/json")
    });
    if !json {
        return Err((
            415,
            "the body must be JSON (Content-Type: application/json)".into(),
        ));
    }
    if req.body_length().is_some_and(|n| n > MAX_BODY) {
        return Err((
            413,
            format!(
                "body of {} bytes; at most {MAX_BODY}",
                req.body_length().unwrap_or(0)
            ),
        ));
    }
    let mut body = Vec::new();
    req.as_reader()
        .take(MAX_BODY as u64 + 1)
        .read_to_end(&mut body)
        .map_err(|e| (400, format!("reading the body: {e}")))?;
    if body.len() > MAX_BODY {
        return Err((413, format!("body over {MAX_BODY} bytes")));
    }
    Ok(body)
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RouteBody {
    from: u32,
    to: u32,
    #[serde(default)]
    track: bool,
    #[serde(default)]
    depart: Option<f64>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ShownBody {
    seq: u64,
    #[serde(default)]
    draw_ms: Option<f64>,
    #[serde(default)]
    page_ms: Option<f64>,
}

/// Page timings (ms) above this are refused: an hour is already no figure of a page drawing.
const MAX_PAGE_MS: f64 = 3.6e6;

impl ShownBody {
    /// The page's own timing, each figure checked to be milliseconds in `0..=MAX_PAGE_MS`.
    fn page(&self) -> Result<Option<PageTiming>, String> {
        for (what, v) in [("draw_ms", self.draw_ms), ("page_ms", self.page_ms)] {
            if let Some(v) = v {
                if !(0.0..=MAX_PAGE_MS).contains(&v) {
                    return Err(format!(
                        "{what} = {v}: expected milliseconds in [0, {MAX_PAGE_MS:e}]"
                    ));
                }
            }
        }
        Ok(self.draw_ms.map(|draw_ms| PageTiming {
            draw_ms,
            page_ms: self.page_ms,
        }))
    }
}

/// A JSON object of type `T` (serde would also take an array of the fields in order: refused,
/// so a body means one thing only).
fn object<T: serde::de::DeserializeOwned>(body: &[u8]) -> Result<T, String> {
    let v: Value = serde_json::from_slice(body).map_err(|e| e.to_string())?;
    if !v.is_object() {
        return Err(format!("expected a JSON object, got {v}"));
    }
    serde_json::from_value(v).map_err(|e| e.to_string())
}

fn post(path: &str, body: &[u8], shared: &Shared, inbox: &Inbox) -> (u16, Value) {
    let bad = |m: String| (400, json!({ "error": m }));
    match path {
        "/api/route" => {
            let b: RouteBody = match object(body) {
                Ok(b) => b,
                Err(e) => return bad(format!("/api/route: {e} (expected {{\"from\": N, \"to\": N, \"track\": bool, \"depart\": seconds}})")),
            };
            let n = shared.net.n_nodes();
            for (what, u) in [("from", b.from), ("to", b.to)] {
                if u as usize >= n {
                    return bad(format!(
                        "unknown node {what} = {u}: the network has nodes 0..{n}"
                    ));
                }
            }
            if let Some(d) = b.depart {
                if d.is_nan() || d.abs() > MAX_DEPART_S {
                    return bad(format!(
                        "depart = {d}: expected seconds within ±{MAX_DEPART_S:e}"
                    ));
                }
            }
            inbox.ask(
                RouteAsk {
                    from: b.from,
                    to: b.to,
                    depart: b.depart,
                    track: b.track,
                },
                ROUTE_WAIT,
            )
        }
        "/api/shown" => {
            let b = match object::<ShownBody>(body) {
                Ok(b) => b,
                Err(e) => {
                    return bad(format!(
                    "/api/shown: {e} (expected {{\"seq\": N, \"draw_ms\": ms, \"page_ms\": ms}})"
                ))
                }
            };
            match b.page() {
                Err(e) => bad(format!("/api/shown: {e}")),
                Ok(page) if shared.shown(b.seq, page) => (200, json!({ "seq": b.seq })),
                Ok(_) => (
                    404,
                    json!({ "error": format!("snapshot {} was not seen", b.seq) }),
                ),
            }
        }
        _ => (404, json!({ "error": format!("no such path: {path}") })),
    }
}

/// A query string's `key=value` pairs (no percent-decoding: every value is a number).
struct Params(Vec<(String, String)>);

impl Params {
    fn parse(q: &str) -> Result<Params, String> {
        let mut v = Vec::new();
        for part in q.split('&').filter(|p| !p.is_empty()) {
            let (k, val) = part.split_once('=').ok_or_else(|| {
                format!("query parameter '{part}' has no value (expected KEY=VALUE)")
            })?;
            if v.iter().any(|(kk, _)| kk == k) {
                return Err(format!("query parameter '{k}' given twice"));
            }
            v.push((k.to_string(), val.to_string()));
        }
        Ok(Params(v))
    }

    fn unknown(&self, allowed: &[&str]) -> Option<&str> {
        self.0
            .iter()
            .map(|(k, _)| k.as_str())
            .find(|k| !allowed.contains(k))
    }

    fn number(&self, key: &str) -> Result<Option<u64>, String> {
        match self.0.iter().find(|(k, _)| k == key) {
            None => Ok(None),
            Some((_, v)) => v
                .parse::<u64>()
                .map(Some)
                .map_err(|_| format!("{key} = '{v}': expected a whole number 0..={}", u64::MAX)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn query_parameters_are_checked() {
        let p = Params::parse("slot=3&seq=18446744073709551615").unwrap();
        assert_eq!(p.number("slot"), Ok(Some(3)));
        assert_eq!(p.number("seq"), Ok(Some(u64::MAX)));
        assert_eq!(p.number("nope"), Ok(None));
        assert_eq!(p.unknown(&["slot", "seq"]), None);
        assert_eq!(p.unknown(&["slot"]), Some("seq"));
        assert!(Params::parse("slot=1&slot=2").is_err());
        assert!(Params::parse("slot").is_err());
        for bad in [
            "slot=-1",
            "slot=1e3",
            "slot=",
            "slot=18446744073709551616",
            "slot=NaN",
        ] {
            assert!(Params::parse(bad).unwrap().number("slot").is_err(), "{bad}");
        }
        assert_eq!(Params::parse("").unwrap().0.len(), 0);
    }

    #[test]
    fn a_page_timing_is_milliseconds_within_an_hour() {
        let page = |s: &str| object::<ShownBody>(s.as_bytes()).and_then(|b| b.page());
        assert_eq!(page(r#"{"seq": 1}"#), Ok(None));
        assert_eq!(
            page(r#"{"seq": 1, "draw_ms": 12.5, "page_ms": null}"#),
            Ok(Some(PageTiming {
                draw_ms: 12.5,
                page_ms: None
            }))
        );
        assert_eq!(
            page(r#"{"seq": 1, "draw_ms": 0, "page_ms": 3600000}"#),
            Ok(Some(PageTiming {
                draw_ms: 0.0,
                page_ms: Some(3.6e6)
            }))
        );
        for bad in [
            r#"{"seq": 1, "draw_ms": -1}"#,
            r#"{"seq": 1, "draw_ms": 1e300}"#,
            r#"{"seq": 1, "draw_ms": 3600000.5}"#,
            r#"{"seq": 1, "draw_ms": 1, "page_ms": -0.001}"#,
        ] {
            let e = page(bad).unwrap_err();
            assert!(
                e.contains("_ms = ") && e.contains("expected milliseconds"),
                "{bad}: {e}"
            );
        }
        assert!(page(r#"{"seq": 1, "draw_ms": "fast"}"#).is_err());
        assert!(
            page(r#"{"seq": 1, "drawn_ms": 1}"#).is_err(),
            "unknown field"
        );
    }
}
