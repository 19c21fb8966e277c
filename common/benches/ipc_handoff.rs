//! Snapshot hand-off across processes: `cargo bench -p tdroute-common --bench ipc_handoff`.
//!
//! The bench re-runs itself as the publisher child. For a 4 KB and a 40 MB payload it measures
//! the transport part (producer timestamp taken right before `publish` -> subscriber holds the
//! sample, woken through the WaitSet), the time to write the payload into a loaned sample, the
//! first write after `SnapshotPublisher::create` (whose prefault should make it as fast as the
//! rest), and validation. Baseline in the same run: the same bytes through a Unix domain socket
//! (write all -> read all). Prints p50/p99 and the ratios.

use std::io::{Read, Write};
use std::os::unix::net::UnixStream;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use tdroute_common::ipc::{
    create_node, existing_services, now_ns, set_log_level_warn, ServiceNames, SnapshotPublisher,
    SnapshotQos, SnapshotSubscriber, Waiter, Wake,
};
use tdroute_common::snapshot::{Expected, SnapshotHeader};

const ROUNDS: usize = 200;
const FP: u64 = 0xbe4c_0000_0000_0001;
const SLOTS: usize = 10;

fn names(prefix: &str) -> ServiceNames {
    ServiceNames::new(prefix, "bench").unwrap()
}

fn header(n_values: usize, seq: u64) -> SnapshotHeader {
    let mut h = SnapshotHeader::new(FP, (n_values / SLOTS) as u32, SLOTS as u32, 0.0, 60.0);
    h.sequence = seq;
    h
}

/// Child: publish ROUNDS snapshots of `n_values`, one per line read from stdin (the parent's
/// "ready for the next"), stamping the producer time right before the send. Prints the write
/// times (first, then steady-state median) at the end.
fn child(prefix: &str, n_values: usize) {
    set_log_level_warn();
    let node = create_node(&format!("bench-pub-{}", std::process::id())).unwrap();
    let p = SnapshotPublisher::create(&node, &names(prefix), n_values, &SnapshotQos::default())
        .unwrap();
    println!("ready");
    // What the predictor writes: here a precomputed payload, so "write" is loan + memcpy.
    let source: Vec<f32> = (0..n_values).map(|i| 1.0 + (i % 7) as f32).collect();
    let mut writes = Vec::with_capacity(ROUNDS);
    let mut crcs = Vec::with_capacity(ROUNDS);
    let mut line = String::new();
    let stdin = std::io::stdin();
    let waiter = Waiter::new(&[p.listener()]).unwrap();
    for seq in 1..=ROUNDS as u64 {
        line.clear();
        stdin.read_line(&mut line).unwrap();
        match waiter.wait(Some(Duration::ZERO)).unwrap() {
            Wake::Shutdown => std::process::exit(130),
            Wake::Events { .. } => {
                p.handle_events().unwrap();
            }
            Wake::Timeout => {}
        }
        let t = Instant::now();
        let mut loan = p.loan(header(n_values, seq)).unwrap();
        let (h, tt) = loan.parts();
        tt.copy_from_slice(&source);
        writes.push(t.elapsed());
        let t = Instant::now();
        h.checksum = tdroute_common::snapshot::checksum(tt);
        crcs.push(t.elapsed());
        loan.header_mut().producer_timestamp_ns = now_ns();
        p.publish(loan).unwrap();
    }
    let first = writes[0];
    let mut rest = writes[1..].to_vec();
    rest.sort();
    crcs.sort();
    println!(
        "write {} {} {}",
        first.as_nanos(),
        rest[rest.len() / 2].as_nanos(),
        crcs[crcs.len() / 2].as_nanos()
    );
}

fn pct(v: &mut [u64], q: f64) -> u64 {
    v.sort_unstable();
    v[((v.len() - 1) as f64 * q).round() as usize]
}

struct Figures {
    transport: Vec<u64>,
    validate: Vec<u64>,
    uds: Vec<u64>,
    first_write_ns: u64,
    write_ns: u64,
    crc_ns: u64,
}

fn run_size(n_values: usize) -> Figures {
    let prefix = format!("tdbench/{}/{n_values}", std::process::id());
    let node = create_node(&format!("bench-sub-{}", std::process::id())).unwrap();
    let sub = SnapshotSubscriber::open(&node, &names(&prefix), &SnapshotQos::default()).unwrap();
    let waiter = Waiter::new(&[sub.listener()]).unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["child", &prefix, &n_values.to_string()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut to_child = child.stdin.take().unwrap();
    let mut from_child = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut from_child, &mut line).unwrap();
    assert_eq!(line.trim(), "ready");
    let expected = Expected {
        fingerprint: FP,
        n_arcs: (n_values / SLOTS) as u32,
    };
    let (mut transport, mut validate) = (Vec::new(), Vec::new());
    let mut current = None;
    for seq in 1..=ROUNDS as u64 {
        writeln!(to_child).unwrap();
        let give_up = Instant::now() + Duration::from_secs(10);
        let s = loop {
            if let Some(s) = sub.latest().unwrap() {
                break s;
            }
            assert!(
                Instant::now() < give_up,
                "publisher child sent nothing for 10 s"
            );
            // iceoryx2 catches SIGINT/SIGTERM: honour them or the bench cannot be stopped.
            if waiter.wait(Some(Duration::from_secs(1))).unwrap() == Wake::Shutdown {
                let _ = child.kill();
                std::process::exit(130);
            }
        };
        assert_eq!(s.header().sequence, seq);
        transport.push(
            s.received_ns()
                .saturating_sub(s.header().producer_timestamp_ns),
        );
        let t = now_ns();
        s.view().validate(&expected).unwrap();
        validate.push(now_ns() - t);
        current = Some(s);
    }
    drop(current);
    line.clear();
    std::io::BufRead::read_line(&mut from_child, &mut line).unwrap();
    let w: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    child.wait().unwrap();
    drop(waiter);
    drop(sub);
    node.try_cleanup_dead_nodes();
    drop(node);
    assert!(existing_services(&names(&prefix)).unwrap().is_empty());
    Figures {
        transport,
        validate,
        uds: uds_baseline(n_values * 4 + 128),
        first_write_ns: w[0],
        write_ns: w[1],
        crc_ns: w[2],
    }
}

/// The same bytes over a Unix domain socket pair between two threads of this process (the
/// kernel copy path is the same as between processes): writer stamps, writes everything, reader
/// stamps when it has read everything.
fn uds_baseline(bytes: usize) -> Vec<u64> {
    let (mut a, mut b) = UnixStream::pair().unwrap();
    let rounds = if bytes > 1 << 20 { 20 } else { ROUNDS };
    let writer = std::thread::spawn(move || {
        let buf = vec![7u8; bytes];
        let mut go = [0u8; 1];
        let mut stamps = Vec::with_capacity(rounds);
        for _ in 0..rounds {
            a.read_exact(&mut go).unwrap();
            stamps.push(now_ns());
            a.write_all(&buf).unwrap();
        }
        stamps
    });
    let mut buf = vec![0u8; bytes];
    let mut done = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        b.write_all(&[1]).unwrap();
        b.read_exact(&mut buf).unwrap();
        done.push(now_ns());
    }
    let stamps = writer.join().unwrap();
    stamps.iter().zip(&done).map(|(s, d)| d - s).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("child") {
        child(&args[2], args[3].parse().unwrap());
        return;
    }
    set_log_level_warn();
    println!("snapshot hand-off, {ROUNDS} rounds per size (p50 / p99, microseconds)");
    let mut p50s = Vec::new();
    for (label, n_values) in [("4 KB", 1000usize), ("40 MB", 10_000_000)] {
        let mut f = run_size(n_values);
        let us = |ns: u64| ns as f64 / 1e3;
        let (t50, t99) = (pct(&mut f.transport, 0.5), pct(&mut f.transport, 0.99));
        let (v50, v99) = (pct(&mut f.validate, 0.5), pct(&mut f.validate, 0.99));
        let (u50, u99) = (pct(&mut f.uds, 0.5), pct(&mut f.uds, 0.99));
        println!(
            "{label:>6}: transport {:>9.1} / {:>9.1}   validate {:>9.1} / {:>9.1}   uds baseline {:>9.1} / {:>9.1}   uds/transport p50 {:>7.1}x   write first {:>8.1} steady {:>8.1}   crc {:>8.1}",
            us(t50), us(t99), us(v50), us(v99), us(u50), us(u99),
            u50 as f64 / t50.max(1) as f64,
            us(f.first_write_ns), us(f.write_ns), us(f.crc_ns),
        );
        p50s.push(t50);
    }
    println!(
        "transport p50 ratio 40 MB / 4 KB: {:.2} (target <= 2)",
        p50s[1] as f64 / p50s[0].max(1) as f64
    );
}
