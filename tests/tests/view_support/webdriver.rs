//! A tiny W3C WebDriver client over the raw HTTP client above: just the commands the browser
//! test needs (session, navigate, execute script, pointer actions, screenshot), against
//! Debian's `chromedriver` driving headless `chromium`. No WebDriver crate: it would bring an
//! async runtime into the test build for six JSON calls.

use std::net::TcpListener;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use serde_json::{json, Value};
use tdroute_tests::eventually;

/// The key W3C WebDriver uses for an element reference.
pub const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

/// `chromium` and `chromedriver` on PATH, or `None`.
pub fn find_browser() -> Option<(PathBuf, PathBuf)> {
    let which = |name: &str| -> Option<PathBuf> {
        std::env::var_os("PATH").and_then(|p| {
            std::env::split_paths(&p)
                .map(|d| d.join(name))
                .find(|f| f.is_file())
        })
    };
    Some((which("chromium")?, which("chromedriver")?))
}

/// A running chromedriver and one browser session; both end on drop.
pub struct Browser {
    driver: Child,
    addr: String,
    session: String,
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

impl Browser {
    /// Starts chromedriver on a free loopback port and a headless chromium session with a
    /// window of `w` x `h`.
    pub fn start(chromium: &PathBuf, chromedriver: &PathBuf, w: u32, h: u32) -> Browser {
        let port = free_port();
        let driver = Command::new(chromedriver)
            .arg(format!("--port={port}"))
            .arg("--allowed-ips=127.0.0.1")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromedriver");
        let addr = format!("127.0.0.1:{port}");
        let mut b = Browser {
            driver,
            addr,
            session: String::new(),
        };
        eventually(Duration::from_secs(30), || {
            std::net::TcpStream::connect(&b.addr).ok()?;
            let (_, v) = b.call("GET", "/status", None);
            (v["value"]["ready"] == true).then_some(())
        })
        .expect("chromedriver ready");
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {
                "binary": chromium,
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                         "--hide-scrollbars", format!("--window-size={w},{h}")]
            }
        }}});
        let (code, v) = b.call("POST", "/session", Some(&caps));
        assert_eq!(code, 200, "new session: {v}");
        b.session = v["value"]["sessionId"]
            .as_str()
            .expect("session id")
            .to_string();
        b
    }

    fn call(&self, method: &str, path: &str, body: Option<&Value>) -> (u16, Value) {
        let body = body.map(|b| b.to_string()).unwrap_or_default();
        let raw = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\n\
             Content-Length: {}\r\nConnection: close\r\n\r\n{body}",
            self.addr,
            body.len()
        );
        let (code, b) = super::http(&self.addr, raw.as_bytes());
        (code, serde_json::from_slice(&b).unwrap_or(Value::Null))
    }

    /// A session command; panics with the driver's answer unless it succeeds.
    pub fn cmd(&self, method: &str, path: &str, body: Value) -> Value {
        let p = format!("/session/{}{path}", self.session);
        let (code, v) = self.call(method, &p, (method == "POST").then_some(&body));
        assert_eq!(code, 200, "{method} {path}: {v}");
        v["value"].clone()
    }

    /// Opens `url`.
    pub fn goto(&self, url: &str) {
        self.cmd("POST", "/url", json!({ "url": url }));
    }

    /// Runs `script` (a function body; `arguments` are `args`) in the page; its return value.
    pub fn js(&self, script: &str, args: Value) -> Value {
        self.cmd(
            "POST",
            "/execute/sync",
            json!({ "script": script, "args": args }),
        )
    }

    /// Waits until `script` returns something other than null/false (then returns it).
    pub fn wait_js(&self, script: &str, limit: Duration) -> Option<Value> {
        eventually(limit, || {
            let v = self.js(script, json!([]));
            (!v.is_null() && v != false).then_some(v)
        })
    }

    /// The element of a CSS selector.
    pub fn element(&self, css: &str) -> Value {
        let v = self.cmd(
            "POST",
            "/element",
            json!({"using": "css selector", "value": css}),
        );
        v[ELEMENT].clone()
    }

    /// A real mouse click at (`x`, `y`) relative to the centre of element `el`.
    pub fn click_at(&self, el: &Value, x: i64, y: i64) {
        self.cmd(
            "POST",
            "/actions",
            json!({"actions": [{"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
                "actions": [
                    {"type": "pointerMove", "duration": 0, "origin": {ELEMENT: el}, "x": x, "y": y},
                    {"type": "pointerDown", "button": 0},
                    {"type": "pointerUp", "button": 0}
                ]}]}),
        );
        self.cmd("DELETE", "/actions", Value::Null);
    }

    /// The page as PNG bytes.
    pub fn screenshot(&self) -> Vec<u8> {
        let v = self.cmd("GET", "/screenshot", Value::Null);
        base64_decode(v.as_str().expect("base64 screenshot")).expect("valid base64")
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let p = format!("/session/{}", self.session);
            let _ = self.call("DELETE", &p, None);
        }
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

/// Standard base64 (with padding, whitespace ignored).
pub fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let val = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let clean: Vec<u8> = s.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let mut out = Vec::with_capacity(clean.len() / 4 * 3);
    for chunk in clean.chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let mut n = 0u32;
        for (i, &c) in chunk.iter().enumerate() {
            let v = if c == b'=' { 0 } else { val(c)? };
            n |= v << (18 - 6 * i);
        }
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(
            &bytes[..3usize
                .saturating_sub(pad)
                .min(chunk.len().saturating_sub(1))],
        );
    }
    Some(out)
}

#[test]
fn base64_decodes_the_standard_alphabet() {
    assert_eq!(base64_decode("aGVsbG8=").unwrap(), b"hello");
    assert_eq!(base64_decode("aGVsbG8h").unwrap(), b"hello!");
    assert_eq!(base64_decode("aGk=").unwrap(), b"hi");
    assert_eq!(base64_decode("aA==").unwrap(), b"h");
    assert!(base64_decode("a$==").is_none());
}
