//! Snapshot hand-off across processes: `cargo bench -p tdroute-common --bench ipc_handoff`.
//!
//! The bench re-runs itself as the publisher child (`ipc::handoff`, shared with
//! `tdroute-router measure --bench`). For a 4 KB and a 40 MB payload it measures the transport
//! part (producer timestamp taken right before `publish` -> subscriber holds the sample, woken
//! through the WaitSet), the time to write the payload into a loaned sample, the first write
//! after `SnapshotPublisher::create`, and validation; plus two control cases that show where a
//! big snapshot's transport time goes (4 KB after streaming 40 MB through the publisher's
//! caches; 4 KB after a 15 ms idle wait; 40 MB without rewriting the payload). Baseline in the same run: the same bytes
//! through a Unix domain socket. Prints p50/p99 and the ratios.

use std::process::Command;

use tdroute_common::ipc::handoff::{self, quantile, Case};
use tdroute_common::ipc::set_log_level_warn;

const ROUNDS: usize = 200;
const BIG: usize = 10_000_000;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    set_log_level_warn();
    if args.get(1).map(String::as_str) == Some("child") {
        let (prefix, case) = Case::from_args(&args[2..]).unwrap();
        handoff::publisher_child(&prefix, &case).unwrap();
        return;
    }
    println!("snapshot hand-off, {ROUNDS} rounds per case (p50 / p99, microseconds)");
    let cases = [
        ("4 KB", Case::new(1000, ROUNDS)),
        ("40 MB", Case::new(BIG, ROUNDS)),
        (
            "4 KB + 40 MB evict",
            Case {
                evict_bytes: BIG * 4,
                ..Case::new(1000, ROUNDS)
            },
        ),
        (
            "4 KB + 15 ms idle",
            Case {
                delay_us: 15_000,
                ..Case::new(1000, ROUNDS)
            },
        ),
        (
            "40 MB not rewritten",
            Case {
                rewrite: false,
                ..Case::new(BIG, ROUNDS)
            },
        ),
    ];
    let mut p50s = Vec::new();
    for (i, (label, case)) in cases.iter().enumerate() {
        let prefix = format!("tdbench/{}/{i}", std::process::id());
        let mut child = Command::new(std::env::current_exe().unwrap());
        child.arg("child");
        let mut f = handoff::measure(case, &prefix, child).unwrap();
        let us = |ns: u64| ns as f64 / 1e3;
        let (t50, t99) = (
            quantile(&mut f.transport, 0.5),
            quantile(&mut f.transport, 0.99),
        );
        let (v50, v99) = (
            quantile(&mut f.validate, 0.5),
            quantile(&mut f.validate, 0.99),
        );
        let (u50, u99) = (quantile(&mut f.uds, 0.5), quantile(&mut f.uds, 0.99));
        // Published -> usable by a route request: transport + the summary half of validation.
        let (r50, r99) = (
            quantile(&mut f.received_usable, 0.5),
            quantile(&mut f.received_usable, 0.99),
        );
        println!(
            "{label:>20}: published -> usable {:>9.1} / {:>9.1}   uds / usable p50 {:>7.1}x",
            us(r50),
            us(r99),
            u50 as f64 / r50.max(1) as f64
        );
        println!(
            "{label:>20}: transport {:>9.1} / {:>9.1}   validate {:>9.1} / {:>9.1}   uds baseline {:>9.1} / {:>9.1}   uds/transport p50 {:>7.1}x   write first {:>8.1} steady {:>8.1}   crc {:>8.1}",
            us(t50), us(t99), us(v50), us(v99), us(u50), us(u99),
            u50 as f64 / t50.max(1) as f64,
            us(f.first_write_ns), us(f.write_ns), us(f.crc_ns),
        );
        p50s.push(t50);
    }
    println!(
        "transport p50 ratio 40 MB / 4 KB: {:.2} (target <= 2); 4 KB after evicting 40 MB / 4 KB: {:.2}; 4 KB after 15 ms idle / 4 KB: {:.2}; 40 MB not rewritten / 4 KB: {:.2}",
        p50s[1] as f64 / p50s[0].max(1) as f64,
        p50s[2] as f64 / p50s[0].max(1) as f64,
        p50s[3] as f64 / p50s[0].max(1) as f64,
        p50s[4] as f64 / p50s[0].max(1) as f64,
    );
}
