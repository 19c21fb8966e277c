//! The Rust client's round trips, for comparison with the C API's (`examples/c/tdroute_bench.c`):
//! N asks of one pair against a running router, timed around each call, one JSON line out.
//! `launch_scripts/capi_bench.sh` runs both on the same router.
//!
//! `cargo run --release -p tdroute-capi --example rust_roundtrip -- PREFIX NETWORK FROM TO N`

use std::time::Instant;

use tdroute_client::{Query, RouterClient};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parsed = (|| {
        let [prefix, network, from, to, n] = args.as_slice() else {
            return None;
        };
        let n: usize = n.parse().ok().filter(|n| (1..=10_000_000).contains(n))?;
        Some((
            prefix.clone(),
            network.clone(),
            from.parse().ok()?,
            to.parse().ok()?,
            n,
        ))
    })();
    let Some((prefix, network, from, to, n)) = parsed else {
        eprintln!("usage: rust_roundtrip PREFIX NETWORK FROM TO N (N in 1..=10000000)");
        std::process::exit(2);
    };
    tdroute_common::ipc::set_log_level_warn();
    let mut c = RouterClient::connect(&prefix, &network).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1)
    });
    let q = Query::new(from, to);
    let mut us = Vec::with_capacity(n);
    for i in 0..n + 100 {
        let t = Instant::now();
        let a = c.ask(&q);
        let dt = t.elapsed().as_secs_f64() * 1e6;
        match a {
            Ok(a) if a.response.status == 0 => {}
            other => {
                eprintln!("error: ask: {other:?}");
                std::process::exit(1)
            }
        }
        if i >= 100 {
            us.push(dt);
        }
    }
    let mean = us.iter().sum::<f64>() / n as f64;
    us.sort_by(f64::total_cmp);
    println!(
        "{{\"client\":\"rust\",\"n\":{n},\"p50_us\":{:.2},\"p99_us\":{:.2},\"mean_us\":{mean:.2}}}",
        us[n / 2],
        us[(n - 1) * 99 / 100]
    );
}
