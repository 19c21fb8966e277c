//! Test publisher: publishes snapshots of a network on the snapshot service, good ones whose
//! travel times change with the sequence number (so routes get replanned), or one bad kind.
//! Runs until SIGINT/SIGTERM (or `--exit` after the last one), answering late subscribers.
#![forbid(unsafe_code)]
use std::process::exit;
use std::time::{Duration, Instant};

use clap::Parser;
use tdroute_common::ipc::{
    create_node, set_log_level_warn, ServiceNames, SnapshotPublisher, SnapshotQos,
};
use tdroute_common::{CategoryTable, NetworkSpec};
use tdroute_tests::{fill_varying, Kind};

#[derive(Parser)]
struct Args {
    #[arg(long)]
    network: NetworkSpec,
    #[arg(long)]
    prefix: String,
    /// Wall-clock ms between snapshots.
    #[arg(long, default_value_t = 200)]
    period_ms: u64,
    /// Snapshots to publish (then keep serving late subscribers).
    #[arg(long, default_value_t = u64::MAX)]
    count: u64,
    /// good, checksum, network, size, nan, negative.
    #[arg(long, default_value = "good")]
    kind: Kind,
    /// Sequence of the first snapshot.
    #[arg(long, default_value_t = 1)]
    first_sequence: u64,
    /// Simulation seconds per snapshot (t0 advances by this much).
    #[arg(long, default_value_t = 60.0)]
    sim_step_s: f64,
    /// Exit after the last snapshot instead of waiting for a signal.
    #[arg(long)]
    exit: bool,
}

fn main() {
    let a = Args::parse();
    set_log_level_warn();
    let net = a
        .network
        .load(&CategoryTable::default())
        .unwrap_or_else(|e| {
            eprintln!("error: {e}");
            exit(2)
        });
    let names = ServiceNames::for_spec(&a.prefix, &a.network).unwrap();
    let node = create_node(&format!("td-test-publisher-{}", std::process::id())).unwrap();
    let n_slots = 12;
    let max = tdroute_common::snapshot::PayloadLayout {
        n_arcs: net.n_arcs(),
        n_slots,
    }
    .words()
        + 16;
    let publisher = match SnapshotPublisher::create(&node, &names, max, &SnapshotQos::default()) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            exit(3)
        }
    };
    println!("ready {}", a.network.name());
    let mut next = Instant::now();
    let mut sent = 0u64;
    loop {
        if sent < a.count && Instant::now() >= next {
            let seq = a.first_sequence + sent;
            let t0 = (seq as f64) * a.sim_step_s;
            let loan = tdroute_tests::publish_one(
                &publisher,
                &net,
                n_slots,
                seq,
                t0,
                a.kind,
                fill_varying,
            );
            if let Err(e) = loan {
                eprintln!("error: {e}");
                exit(3);
            }
            println!("published {seq}");
            sent += 1;
            next += Duration::from_millis(a.period_ms);
            if sent == a.count && a.exit {
                // Give subscribers a moment to take it before the publisher (and history) go.
                std::thread::sleep(Duration::from_millis(300));
                return;
            }
        }
        let _ = publisher.handle_events();
        if node.wait(Duration::from_millis(5)).is_err() {
            return;
        }
    }
}
