//! Load client: sends `--requests` route requests (up to `--window` in flight), checks every
//! answer belongs to its request and comes exactly once, and prints one JSON summary line.
#![forbid(unsafe_code)]
use std::collections::VecDeque;
use std::time::Duration;

use clap::Parser;
use tdroute_client::{Query, RouterClient};
use tdroute_common::ipc::set_log_level_warn;
use tdroute_common::wire::response::status;
use tdroute_common::{CategoryTable, NetworkSpec};

#[derive(Parser)]
struct Args {
    #[arg(long)]
    network: NetworkSpec,
    #[arg(long)]
    prefix: String,
    #[arg(long, default_value_t = 10_000)]
    requests: u64,
    #[arg(long, default_value_t = 8)]
    window: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn main() {
    let a = Args::parse();
    set_log_level_warn();
    let n = a
        .network
        .load(&CategoryTable::default())
        .expect("network")
        .n_nodes() as u64;
    let mut c = RouterClient::connect(&a.prefix, &a.network.name()).expect("connect");
    c.set_timeout(Duration::from_secs(10));
    let mut seen = vec![false; a.requests as usize + 1];
    let (mut answered, mut lost, mut dup, mut wrong, mut not_ok) = (0u64, 0u64, 0u64, 0u64, 0u64);
    let mut rtt = Vec::with_capacity(a.requests as usize);
    let mut inflight = VecDeque::new();
    let mut sent = 0u64;
    let mut x = a.seed.wrapping_mul(0x9E3779B97F4A7C15) | 1;
    let mut rnd = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    while answered + lost < a.requests {
        while sent < a.requests && inflight.len() < a.window {
            let q = Query::new((rnd() % n) as u32, (rnd() % n) as u32);
            let id = c.next_request_id();
            inflight.push_back((id, c.send(&q).expect("send")));
            sent += 1;
        }
        let (id, p) = inflight.pop_front().expect("in flight");
        match c.wait(&p) {
            Ok(ans) => {
                let r = &ans.response;
                if r.request_id != id || r.client_id != c.client_id() {
                    wrong += 1;
                } else if std::mem::replace(&mut seen[id as usize], true) {
                    dup += 1;
                }
                if r.status != status::OK {
                    not_ok += 1;
                }
                answered += 1;
                rtt.push(ans.round_trip_ns);
                // A second answer to the same request would be buffered by now or soon.
                if p.try_receive().ok().flatten().is_some() {
                    dup += 1;
                }
            }
            Err(_) => lost += 1,
        }
    }
    rtt.sort_unstable();
    let q = |f: f64| {
        rtt.get(((rtt.len() as f64 * f) as usize).min(rtt.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0) as f64
            / 1e3
    };
    println!(
        "{}",
        serde_json::json!({"client_id": c.client_id(), "answered": answered, "lost": lost, "duplicates": dup,
            "wrong_id": wrong, "not_ok": not_ok, "p50_us": q(0.5), "p99_us": q(0.99), "max_us": q(1.0)})
    );
}
