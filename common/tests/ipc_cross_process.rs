//! Snapshots across real processes: the test binary re-runs itself as a publisher child
//! (`ipc_cross_process child-publish PREFIX FIRST_SEQ PERIOD_MS`) or a subscriber child
//! (`child-subscribe PREFIX`), kills it with SIGKILL, and a new child takes over with no manual
//! cleanup. Own main (harness = false); prints `N passed, N failed`.

mod ipc_common;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use ipc_common::{pattern_snapshot, payload, words};
use tdroute_common::ipc::{
    cleanup_dead_nodes, create_node, existing_services, set_log_level_warn, ServiceNames,
    SnapshotPublisher, SnapshotQos, SnapshotSample, SnapshotSubscriber, Waiter, Wake,
};
use tdroute_common::snapshot::Expected;

const FP: u64 = 0xfeed_beef_0000_0001;
const ARCS: usize = 2000;
const SLOTS: usize = 24;
/// A child never outlives this, even if the parent dies without killing it.
const CHILD_LIFETIME: Duration = Duration::from_secs(30);

fn names(prefix: &str) -> ServiceNames {
    ServiceNames::new(prefix, "city").unwrap()
}

/// Child: publish `first_seq, first_seq+1, ...` every `period_ms` (0: once), answer connect
/// events, print `published N` after the first publish.
fn child(prefix: &str, first_seq: u64, period_ms: u64) -> i32 {
    set_log_level_warn();
    let node = create_node(&format!("tdtest-child-{}", std::process::id())).unwrap();
    let names = names(prefix);
    let publisher =
        match SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &SnapshotQos::default())
        {
            Ok(p) => p,
            Err(e) => {
                eprintln!("child: {e}");
                return 2;
            }
        };
    let waiter = Waiter::new(&[publisher.listener()]).unwrap();
    let start = Instant::now();
    let mut seq = first_seq;
    let mut announced = false;
    while start.elapsed() < CHILD_LIFETIME {
        if !announced || period_ms > 0 {
            let s = pattern_snapshot(FP, ARCS, SLOTS, seq);
            let mut loan = publisher.loan(s.header).unwrap();
            loan.payload_mut().copy_from_slice(&payload(&s));
            loan.seal();
            publisher.publish(loan).unwrap();
            seq += 1;
            if !announced {
                println!("published {first_seq}");
                announced = true;
            }
        }
        let period = if period_ms > 0 { period_ms } else { 100 };
        if waiter.wait(Some(Duration::from_millis(period))).unwrap() == Wake::Shutdown {
            return 0; // iceoryx2 caught SIGINT/SIGTERM
        }
        publisher.handle_events().unwrap();
    }
    0
}

/// Child: subscribe, print `got N` for every snapshot received (payload checked), hold the
/// latest (a router keeps its current snapshot) until killed.
fn child_subscriber(prefix: &str) -> i32 {
    set_log_level_warn();
    let node = create_node(&format!("tdtest-childsub-{}", std::process::id())).unwrap();
    let sub = SnapshotSubscriber::open(&node, &names(prefix), &SnapshotQos::default()).unwrap();
    let start = Instant::now();
    let mut _held = None;
    while start.elapsed() < CHILD_LIFETIME {
        if let Some(s) = sub.wait_latest(Duration::from_millis(200)).unwrap() {
            let seq = s.header().sequence;
            if s.payload() != &payload(&pattern_snapshot(FP, ARCS, SLOTS, seq))[..] {
                println!("bad payload {seq}");
                return 3;
            }
            println!("got {seq}");
            _held = Some(s);
        }
    }
    0
}

/// Spawns a subscriber child; its `got N` lines arrive on the returned channel.
fn spawn_subscriber(prefix: &str) -> Result<(Child, std::sync::mpsc::Receiver<String>), String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut child = Command::new(exe)
        .args(["child-subscribe", prefix])
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("spawn: {e}"))?;
    let out = BufReader::new(child.stdout.take().unwrap());
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in out.lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    Ok((child, rx))
}

/// Serves connect events of `p` until the child reports `got {seq}` (or gives up).
fn serve_until_child_got(
    p: &SnapshotPublisher,
    rx: &std::sync::mpsc::Receiver<String>,
    seq: u64,
    timeout: Duration,
) -> Result<Duration, String> {
    let t0 = Instant::now();
    let waiter = Waiter::new(&[p.listener()]).unwrap();
    while t0.elapsed() < timeout {
        waiter.wait(Some(Duration::from_millis(10))).unwrap();
        p.handle_events().map_err(|e| e.to_string())?;
        while let Ok(line) = rx.try_recv() {
            if line == format!("got {seq}") {
                return Ok(t0.elapsed());
            }
            if line.starts_with("bad") {
                return Err(format!("child: {line}"));
            }
        }
    }
    Err(format!(
        "child did not report snapshot {seq} within {timeout:?}"
    ))
}

fn publish_seq(p: &SnapshotPublisher, seq: u64) -> Result<(), String> {
    let s = pattern_snapshot(FP, ARCS, SLOTS, seq);
    let mut loan = p.loan(s.header).map_err(|e| format!("loan {seq}: {e}"))?;
    loan.payload_mut().copy_from_slice(&payload(&s));
    loan.seal();
    p.publish(loan).map_err(|e| format!("publish {seq}: {e}"))?;
    Ok(())
}

fn publisher_survives_subscriber_kill(prefix: &str) -> Result<(), String> {
    let node = create_node(&format!("tdtest-pub-{}", std::process::id())).unwrap();
    let names = names(prefix);
    let p = SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &SnapshotQos::default())
        .map_err(|e| e.to_string())?;
    publish_seq(&p, 1)?;
    let (a, rx_a) = spawn_subscriber(prefix)?;
    serve_until_child_got(&p, &rx_a, 1, Duration::from_secs(10))?;
    for seq in 2..=40 {
        publish_seq(&p, seq)?;
        std::thread::sleep(Duration::from_millis(2));
    }
    kill9(a)?;
    // The dead subscriber still holds samples; the publisher must keep going regardless.
    for seq in 41..=100 {
        publish_seq(&p, seq)?;
    }
    // A restarted subscriber gets the latest snapshot at once (history), with no new publish.
    let (b, rx_b) = spawn_subscriber(prefix)?;
    let took = serve_until_child_got(&p, &rx_b, 100, Duration::from_secs(10));
    kill9(b)?;
    let took = took?;
    check(
        took < Duration::from_secs(5),
        format!("history took {took:?}"),
    )?;
    drop(p);
    cleanup_dead_nodes(&node);
    drop(node);
    let left = existing_services(&names).map_err(|e| e.to_string())?;
    check(left.is_empty(), format!("services left behind: {left:?}"))
}

fn spawn_child(prefix: &str, first_seq: u64, period_ms: u64) -> Result<Child, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut child = Command::new(exe)
        .args([
            "child-publish",
            prefix,
            &first_seq.to_string(),
            &period_ms.to_string(),
        ])
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("spawn: {e}"))?;
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .map_err(|e| e.to_string())?;
    if line.trim() != format!("published {first_seq}") {
        let status = child.wait().map_err(|e| e.to_string())?;
        return Err(format!(
            "child did not start publishing: {line:?}, exit {status}"
        ));
    }
    Ok(child)
}

fn kill9(mut child: Child) -> Result<(), String> {
    child.kill().map_err(|e| e.to_string())?; // SIGKILL
    let status = child.wait().map_err(|e| e.to_string())?;
    use std::os::unix::process::ExitStatusExt;
    if status.signal() != Some(9) {
        return Err(format!("child was not killed by SIGKILL: {status}"));
    }
    Ok(())
}

fn check(cond: bool, what: impl Into<String>) -> Result<(), String> {
    if cond {
        Ok(())
    } else {
        Err(what.into())
    }
}

/// Waits for a sample with `sequence >= min_seq` and checks it is byte-identical and valid.
fn expect_snapshot(
    sub: &SnapshotSubscriber,
    min_seq: u64,
    timeout: Duration,
) -> Result<SnapshotSample, String> {
    let deadline = Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(format!(
                "no snapshot with sequence >= {min_seq} within {timeout:?}"
            ));
        }
        if let Some(s) = sub.wait_latest(left).map_err(|e| e.to_string())? {
            if s.header().sequence < min_seq {
                continue;
            }
            let seq = s.header().sequence;
            check(
                s.payload() == &payload(&pattern_snapshot(FP, ARCS, SLOTS, seq))[..],
                format!("payload of sequence {seq} differs"),
            )?;
            s.view()
                .validate(&Expected {
                    fingerprint: FP,
                    n_arcs: ARCS as u32,
                })
                .map_err(|e| format!("sequence {seq} invalid: {e}"))?;
            return Ok(s);
        }
    }
}

fn survives_publisher_kill(prefix: &str) -> Result<(), String> {
    let node = create_node(&format!("tdtest-parent-{}", std::process::id())).unwrap();
    let names = names(prefix);
    let sub = SnapshotSubscriber::open(&node, &names, &SnapshotQos::default()).unwrap();

    let a = spawn_child(prefix, 1, 20)?;
    let held = expect_snapshot(&sub, 1, Duration::from_secs(10))?;
    let held_seq = held.header().sequence;
    kill9(a)?;

    // The publisher is gone; the sample we hold is still mapped and intact.
    check(
        held.payload() == &payload(&pattern_snapshot(FP, ARCS, SLOTS, held_seq))[..],
        "held sample changed after the publisher died",
    )?;
    let _ = sub.latest().map_err(|e| e.to_string())?; // anything sent just before the kill
    check(
        sub.wait_latest(Duration::from_millis(300))
            .map_err(|e| e.to_string())?
            .is_none(),
        "a snapshot arrived from a dead publisher",
    )?;

    // A new publisher process starts with no manual cleanup (its node creation removes the
    // dead one) and the old subscriber takes its snapshots.
    let b = spawn_child(prefix, 1000, 20)?;
    let fresh = expect_snapshot(&sub, 1000, Duration::from_secs(10))?;
    check(
        fresh.header().sequence >= 1000,
        "not the new publisher's snapshot",
    )?;
    kill9(b)?;

    drop((held, fresh, sub));
    cleanup_dead_nodes(&node);
    drop(node);
    let left = existing_services(&names).map_err(|e| e.to_string())?;
    check(left.is_empty(), format!("services left behind: {left:?}"))
}

fn late_subscriber_gets_history_from_another_process(prefix: &str) -> Result<(), String> {
    // The child publishes once and then only reacts to connect events.
    let child = spawn_child(prefix, 5, 0)?;
    let node = create_node(&format!("tdtest-late-{}", std::process::id())).unwrap();
    let names = names(prefix);
    let t0 = Instant::now();
    let sub = SnapshotSubscriber::open(&node, &names, &SnapshotQos::default()).unwrap();
    let got = expect_snapshot(&sub, 5, Duration::from_secs(5));
    let took = t0.elapsed();
    kill9(child)?;
    let got = got?;
    check(got.header().sequence == 5, "wrong snapshot")?;
    // The child's loop wakes on the connect event; its 100 ms timeout would also do, but a
    // real period (seconds) would not: the point is it does not wait for the next publish.
    check(
        took < Duration::from_secs(2),
        format!("history took {took:?}"),
    )?;
    drop((got, sub));
    cleanup_dead_nodes(&node);
    drop(node);
    let left = existing_services(&names).map_err(|e| e.to_string())?;
    check(left.is_empty(), format!("services left behind: {left:?}"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("child-publish") {
        let seq = args[3].parse().unwrap();
        let period = args[4].parse().unwrap();
        std::process::exit(child(&args[2], seq, period));
    }
    if args.get(1).map(String::as_str) == Some("child-subscribe") {
        std::process::exit(child_subscriber(&args[2]));
    }
    set_log_level_warn();
    let pid = std::process::id();
    type TestFn = fn(&str) -> Result<(), String>;
    let tests: [(&str, TestFn); 3] = [
        ("survives_publisher_kill", survives_publisher_kill),
        (
            "publisher_survives_subscriber_kill",
            publisher_survives_subscriber_kill,
        ),
        (
            "late_subscriber_gets_history_from_another_process",
            late_subscriber_gets_history_from_another_process,
        ),
    ];
    let filter: Vec<&String> = args[1..].iter().filter(|a| !a.starts_with('-')).collect();
    let (mut passed, mut failed) = (0, 0);
    for (name, f) in tests {
        if !filter.is_empty() && !filter.iter().any(|x| name.contains(x.as_str())) {
            continue;
        }
        let prefix = format!("tdtest/{pid}/{name}");
        match f(&prefix) {
            Ok(()) => {
                println!("test {name} ... ok");
                passed += 1;
            }
            Err(e) => {
                println!("test {name} ... FAILED: {e}");
                failed += 1;
            }
        }
    }
    println!("{passed} passed, {failed} failed");
    if failed > 0 {
        std::process::exit(1);
    }
}
