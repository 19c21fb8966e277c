//! What the view tests share: a live predictor + router + view on `builtin` under a prefix of
//! their own, a raw HTTP/1.1 client (so a test can send exactly the bytes it means, bad ones
//! included), and the offline router's answer on a snapshot the view served.
#![allow(dead_code)] // each test file uses its part

pub mod webdriver;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::time::Duration;

use serde_json::Value;
use tdroute_tests::{assert_no_services_left, eventually, prefix, start_builtin_pipeline, Proc};

/// A predictor, a router and a view on `builtin` (network name `city`).
pub struct Pipeline {
    pub prefix: String,
    pub predictor: Proc,
    pub router: Proc,
    pub view: Proc,
    /// `127.0.0.1:PORT` of the view.
    pub addr: String,
}

impl Pipeline {
    /// Starts the three and waits until the view has a snapshot.
    pub fn start(tag: &str, publish_period_s: &str) -> Pipeline {
        let p = prefix(tag);
        let (predictor, router) = start_builtin_pipeline(&p, publish_period_s);
        let mut view = Proc::start(
            "td-router",
            &[
                "view",
                "--network",
                "builtin",
                "--prefix",
                &p,
                "--listen",
                "127.0.0.1:0",
                "--status-period-ms",
                "200",
            ],
        );
        let first = view
            .lines()
            .recv_timeout(Duration::from_secs(60))
            .expect("the view prints its URL");
        let addr = first
            .strip_prefix("view: http://")
            .and_then(|r| r.split('/').next())
            .unwrap_or_else(|| panic!("unexpected first line: {first}"))
            .to_string();
        let pipe = Pipeline {
            prefix: p,
            predictor,
            router,
            view,
            addr,
        };
        eventually(Duration::from_secs(90), || {
            let (c, v) = pipe.get_json("/api/state");
            (c == 200 && v["snapshot"].is_object() && v["router"]["has_snapshot"] == true)
                .then_some(())
        })
        .expect("the view has a snapshot and the router's status");
        pipe
    }

    /// Sends `raw` (a whole request) and returns the status code and body.
    pub fn raw(&self, raw: &[u8]) -> (u16, Vec<u8>) {
        http(&self.addr, raw)
    }

    pub fn get(&self, path: &str) -> (u16, Vec<u8>) {
        self.raw(format!("GET {path} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n").as_bytes())
    }

    pub fn get_json(&self, path: &str) -> (u16, Value) {
        let (c, b) = self.get(path);
        (c, serde_json::from_slice(&b).unwrap_or(Value::Null))
    }

    pub fn post_json(&self, path: &str, body: &str) -> (u16, Value) {
        let (c, b) = self.raw(
            format!(
                "POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n\
                 Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
                body.len()
            )
            .as_bytes(),
        );
        (c, serde_json::from_slice(&b).unwrap_or(Value::Null))
    }

    /// SIGTERM to all three: each exits 0 and nothing is left in shared memory.
    pub fn stop(mut self) {
        assert_eq!(
            self.view.terminate(Duration::from_secs(10)),
            Some(0),
            "view exit"
        );
        assert_eq!(
            self.router.terminate(Duration::from_secs(10)),
            Some(0),
            "router exit"
        );
        assert_eq!(
            self.predictor.terminate(Duration::from_secs(10)),
            Some(0),
            "predictor exit"
        );
        assert_no_services_left(&self.prefix, "city");
    }
}

/// One request on a fresh connection; reads the answer to the end (the server closes).
pub fn http(addr: &str, raw: &[u8]) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(addr).unwrap_or_else(|e| panic!("connect {addr}: {e}"));
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    // A server may answer (413) and close before the whole body is written: not an error.
    let _ = s.write_all(raw);
    // Read until the server closes or the announced body is complete (a server may keep the
    // connection open despite `Connection: close`).
    let mut out = Vec::new();
    let mut buf = [0u8; 64 * 1024];
    loop {
        match s.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(k) => out.extend_from_slice(&buf[..k]),
        }
        if complete(&out) {
            break;
        }
    }
    parse_response(&out)
        .unwrap_or_else(|| panic!("no HTTP answer: {:?}", String::from_utf8_lossy(&out)))
}

/// Whether `out` holds a whole answer with a Content-Length.
fn complete(out: &[u8]) -> bool {
    let Some(end) = out.windows(4).position(|w| w == b"\r\n\r\n") else {
        return false;
    };
    let head = String::from_utf8_lossy(&out[..end]).to_ascii_lowercase();
    head.lines()
        .find_map(|l| l.strip_prefix("content-length:"))
        .and_then(|l| l.trim().parse::<usize>().ok())
        .is_some_and(|n| out.len() >= end + 4 + n)
}

/// Status code and body of a whole HTTP/1.1 answer (Content-Length or chunked).
pub fn parse_response(out: &[u8]) -> Option<(u16, Vec<u8>)> {
    let end = out.windows(4).position(|w| w == b"\r\n\r\n")?;
    let head = String::from_utf8_lossy(&out[..end]).to_string();
    let code: u16 = head.split_whitespace().nth(1)?.parse().ok()?;
    let mut body = out[end + 4..].to_vec();
    let lower = head.to_ascii_lowercase();
    if lower.contains("transfer-encoding: chunked") {
        let mut plain = Vec::new();
        let mut rest = &body[..];
        loop {
            let nl = rest.windows(2).position(|w| w == b"\r\n")?;
            let n = usize::from_str_radix(String::from_utf8_lossy(&rest[..nl]).trim(), 16).ok()?;
            if n == 0 {
                break;
            }
            plain.extend_from_slice(rest.get(nl + 2..nl + 2 + n)?);
            rest = rest.get(nl + 4 + n..)?;
        }
        body = plain;
    } else if let Some(l) = lower
        .lines()
        .find_map(|l| l.strip_prefix("content-length:"))
    {
        body.truncate(l.trim().parse().ok()?);
    }
    Some((code, body))
}

/// Saves the view's copy of snapshot `seq` to `path` (`GET /api/snapshot?seq=`).
pub fn save_snapshot(pipe: &Pipeline, seq: u64, path: &Path) {
    let (code, bytes) = pipe.get(&format!("/api/snapshot?seq={seq}"));
    assert_eq!(
        code,
        200,
        "snapshot {seq}: {}",
        String::from_utf8_lossy(&bytes)
    );
    std::fs::write(path, bytes).unwrap();
}

/// Relative difference within `1e-9`.
pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(1.0)
}
