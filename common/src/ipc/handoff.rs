//! Snapshot hand-off measurement across two processes, shared by the `ipc_handoff` bench and
//! `tdroute-router measure --bench` (one implementation, two front ends).
//!
//! The measuring process subscribes; a child process (the caller decides how to start it, it
//! must end up in [`publisher_child`]) publishes one snapshot per line it reads on stdin. For
//! every round the child loans a sample, writes the payload into it (`write`), computes the
//! CRC (`crc`), stamps `producer_timestamp_ns` right before `publish`; the parent wakes through
//! a WaitSet, takes the sample (`transport` = producer stamp -> sample held), checks its
//! summaries (`usable`: what a router does before it routes on it) and then its blocks
//! (`validate` = summaries + every block: the whole check, which a router runs later, off its
//! critical path).
//!
//! Control cases explain where the transport time of a big snapshot goes
//! ([`Case::evict_bytes`], [`Case::delay_us`], [`Case::rewrite`]): a small payload after the
//! publisher streamed 40 MB through its caches, a small payload published after as long an
//! idle wait as writing 40 MB takes, and a big payload whose values are not rewritten per round.
#![warn(missing_docs)]

use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::net::UnixStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::{
    create_node, existing_services, now_ns, IpcError, ServiceNames, SnapshotPublisher, SnapshotQos,
    SnapshotSubscriber, Waiter, Wake,
};
use crate::snapshot::{seal_payload, Expected, SnapshotHeader};

const FP: u64 = 0xbe4c_0000_0000_0001;
/// Slots per arc: a 40 MB payload is then 40,000 arcs x 250 slots, a network of cal's size
/// (43,386 arcs) with a long horizon, so its summaries are ~1 % of it as on a real network.
const SLOTS: usize = 250;
/// Network name used in the hand-off's service names (under the caller's prefix).
pub const NETWORK: &str = "handoff";

/// One measured configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Case {
    /// Payload values (`f32`), a multiple of 250 (the header's slots).
    pub n_values: usize,
    /// Rewrite every payload value each round (what the predictor does). `false`: the payload
    /// is written only the first time a sample is loaned (control case).
    pub rewrite: bool,
    /// Bytes of an unrelated buffer the publisher reads and writes after the payload, right
    /// before stamping (control case: evicts caches and TLB like a big payload would).
    pub evict_bytes: usize,
    /// Microseconds the publisher sleeps after writing, right before stamping (control case:
    /// the subscriber's core sits idle as long as while a big payload is written).
    pub delay_us: u64,
    /// Snapshots published.
    pub rounds: usize,
}

impl Case {
    /// `rounds` hand-offs of `n_values` floats, rewriting the payload each time, no eviction.
    pub fn new(n_values: usize, rounds: usize) -> Self {
        Case {
            n_values,
            rewrite: true,
            evict_bytes: 0,
            delay_us: 0,
            rounds,
        }
    }

    /// The child's command-line words (parsed back by [`Case::from_args`]).
    pub fn to_args(&self, prefix: &str) -> Vec<String> {
        vec![
            prefix.to_string(),
            self.n_values.to_string(),
            (self.rewrite as u8).to_string(),
            self.evict_bytes.to_string(),
            self.delay_us.to_string(),
            self.rounds.to_string(),
        ]
    }

    /// `(prefix, case)` from the words of [`Case::to_args`].
    pub fn from_args(a: &[String]) -> Result<(String, Case), String> {
        let num = |i: usize| -> Result<usize, String> {
            a.get(i)
                .ok_or_else(|| format!("hand-off child: argument {i} missing"))?
                .parse()
                .map_err(|e| format!("hand-off child: argument {i}: {e}"))
        };
        Ok((
            a.first().cloned().ok_or("hand-off child: no prefix")?,
            Case {
                n_values: num(1)?,
                rewrite: num(2)? != 0,
                evict_bytes: num(3)?,
                delay_us: num(4)? as u64,
                rounds: num(5)?,
            },
        ))
    }

    /// Payload bytes of one snapshot (header excluded): the values and their summaries.
    pub fn payload_bytes(&self) -> usize {
        header(self.n_values, 0).payload_len() * 4
    }
}

/// Raw samples (ns) of one case.
#[derive(Debug, Clone, Default)]
pub struct Figures {
    /// Producer stamp (right before publish) -> subscriber holds the sample.
    pub transport: Vec<u64>,
    /// Validation of the received sample (format, sizes, fingerprint, summaries, every block's
    /// checksum and values).
    pub validate: Vec<u64>,
    /// Producer stamp -> validated (`transport + validate` per round).
    pub received_validated: Vec<u64>,
    /// The summary half of validation alone (`ValidView` usable by a search; `O(n_arcs)`).
    pub usable: Vec<u64>,
    /// Producer stamp -> usable (`transport + usable` per round).
    pub received_usable: Vec<u64>,
    /// The same bytes through a Unix domain socket (write all -> read all).
    pub uds: Vec<u64>,
    /// Loan + write of the first snapshot after `SnapshotPublisher::create` (ns).
    pub first_write_ns: u64,
    /// Median loan + write of the others (ns).
    pub write_ns: u64,
    /// Median CRC of the payload on the publisher (ns).
    pub crc_ns: u64,
}

fn header(n_values: usize, seq: u64) -> SnapshotHeader {
    let mut h = SnapshotHeader::new(FP, (n_values / SLOTS) as u32, SLOTS as u32, 0.0, 60.0);
    h.sequence = seq;
    h
}

/// The publisher side; run it in the child process. Prints `ready`, then publishes one
/// snapshot per stdin line, and at the end prints `write FIRST MEDIAN CRC_MEDIAN` (ns).
pub fn publisher_child(prefix: &str, case: &Case) -> Result<(), IpcError> {
    let node = create_node(&format!("handoff-pub-{}", std::process::id()))?;
    let names = ServiceNames::new(prefix, NETWORK)?;
    let words = header(case.n_values, 0).payload_len();
    let p = SnapshotPublisher::create(&node, &names, words, &SnapshotQos::default())?;
    println!("ready");
    // What the predictor writes: here a precomputed payload, so "write" is loan + memcpy.
    let mut sealed = header(case.n_values, 0);
    let mut source: Vec<f32> = (0..words).map(|i| 1.0 + (i % 7) as f32).collect();
    seal_payload(&mut sealed, &mut source);
    let crc = sealed.checksum;
    let mut evict = vec![1u8; case.evict_bytes];
    // Samples (payload addresses) already written once, for `rewrite == false`.
    let mut written = std::collections::HashSet::new();
    let (mut writes, mut crcs) = (Vec::new(), Vec::new());
    let mut line = String::new();
    let stdin = std::io::stdin();
    let waiter = Waiter::new(&[p.listener()])?;
    for seq in 1..=case.rounds as u64 {
        line.clear();
        if stdin.read_line(&mut line).unwrap_or(0) == 0 {
            break; // parent gone
        }
        match waiter.wait(Some(Duration::ZERO))? {
            Wake::Shutdown => std::process::exit(130),
            Wake::Events { .. } => {
                p.handle_events()?;
            }
            Wake::Timeout => {}
        }
        let t = Instant::now();
        let mut loan = p.loan(header(case.n_values, seq))?;
        let (h, tt) = loan.parts();
        if case.rewrite || written.insert(tt.as_ptr() as usize) {
            tt.copy_from_slice(&source);
        }
        writes.push(t.elapsed());
        let t = Instant::now();
        if case.rewrite {
            // The producer's seal: summaries and block checksums from the values.
            seal_payload(h, tt);
        } else {
            h.checksum = crc;
        }
        crcs.push(t.elapsed());
        if !evict.is_empty() {
            for b in evict.iter_mut().step_by(64) {
                *b = b.wrapping_add(1);
            }
            std::hint::black_box(&evict);
        }
        if case.delay_us > 0 {
            std::thread::sleep(Duration::from_micros(case.delay_us));
        }
        loan.header_mut().producer_timestamp_ns = now_ns();
        p.publish(loan)?;
    }
    let first = writes.first().copied().unwrap_or_default();
    let mut rest = writes.get(1..).unwrap_or_default().to_vec();
    rest.sort();
    crcs.sort();
    let med = |v: &[Duration]| v.get(v.len() / 2).copied().unwrap_or_default().as_nanos();
    println!("write {} {} {}", first.as_nanos(), med(&rest), med(&crcs));
    Ok(())
}

/// Kills the child if the measurement fails half-way.
struct ChildGuard(Child);
impl Drop for ChildGuard {
    fn drop(&mut self) {
        if matches!(self.0.try_wait(), Ok(None)) {
            let _ = self.0.kill();
        }
        let _ = self.0.wait();
    }
}

/// Measures `case`: `child` must be a command that runs [`publisher_child`] with
/// `case.to_args(prefix)` (the caller appends them). `prefix` must be unique to this run.
pub fn measure(case: &Case, prefix: &str, mut child: Command) -> Result<Figures, String> {
    let err = |e: IpcError| e.to_string();
    let names = ServiceNames::new(prefix, NETWORK).map_err(err)?;
    let node = create_node(&format!("handoff-sub-{}", std::process::id())).map_err(err)?;
    let sub = SnapshotSubscriber::open(&node, &names, &SnapshotQos::default()).map_err(err)?;
    let waiter = Waiter::new(&[sub.listener()]).map_err(err)?;
    let mut child = ChildGuard(
        child
            .args(case.to_args(prefix))
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("start hand-off publisher: {e}"))?,
    );
    let mut to_child = child.0.stdin.take().ok_or("child stdin")?;
    let mut from_child = BufReader::new(child.0.stdout.take().ok_or("child stdout")?);
    let mut line = String::new();
    from_child.read_line(&mut line).map_err(|e| e.to_string())?;
    if line.trim() != "ready" {
        return Err(format!("hand-off publisher did not start: {line:?}"));
    }
    let expected = Expected {
        fingerprint: FP,
        n_arcs: (case.n_values / SLOTS) as u32,
    };
    let mut f = Figures::default();
    let mut current = None;
    for seq in 1..=case.rounds as u64 {
        writeln!(to_child).map_err(|e| e.to_string())?;
        let give_up = Instant::now() + Duration::from_secs(10);
        let s = loop {
            if let Some(s) = sub.latest().map_err(err)? {
                break s;
            }
            if Instant::now() >= give_up {
                return Err("hand-off publisher sent nothing for 10 s".into());
            }
            // iceoryx2 catches SIGINT/SIGTERM: honour them or the run cannot be stopped.
            if waiter.wait(Some(Duration::from_secs(1))).map_err(err)? == Wake::Shutdown {
                return Err("interrupted".into());
            }
        };
        if s.header().sequence != seq {
            return Err(format!(
                "expected snapshot {seq}, got {}",
                s.header().sequence
            ));
        }
        let transport = s
            .received_ns()
            .saturating_sub(s.header().producer_timestamp_ns);
        let t = now_ns();
        s.view()
            .validate_usable(&expected)
            .map_err(|e| format!("snapshot {seq}: {e}"))?;
        let usable = now_ns() - t;
        let t = now_ns();
        s.view()
            .validate(&expected)
            .map_err(|e| format!("snapshot {seq}: {e}"))?;
        let validate = now_ns() - t;
        f.usable.push(usable);
        f.received_usable.push(transport + usable);
        f.transport.push(transport);
        f.validate.push(validate);
        f.received_validated.push(transport + validate);
        current = Some(s);
    }
    drop(current);
    line.clear();
    from_child.read_line(&mut line).map_err(|e| e.to_string())?;
    let w: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .filter_map(|x| x.parse().ok())
        .collect();
    if w.len() != 3 {
        return Err(format!("hand-off publisher summary: {line:?}"));
    }
    drop(to_child);
    let _ = child.0.wait();
    drop(waiter);
    drop(sub);
    node.try_cleanup_dead_nodes();
    drop(node);
    let left = existing_services(&names).map_err(err)?;
    if !left.is_empty() {
        return Err(format!("hand-off left services behind: {left:?}"));
    }
    f.first_write_ns = w[0];
    f.write_ns = w[1];
    f.crc_ns = w[2];
    let uds_rounds = if case.payload_bytes() > 1 << 20 {
        20
    } else {
        case.rounds
    };
    f.uds = uds_baseline(case.payload_bytes() + 128, uds_rounds);
    Ok(f)
}

/// The same bytes over a Unix domain socket pair between two threads of this process (the
/// kernel copy path is the same as between processes): the writer stamps and writes everything,
/// the reader stamps when it has read everything. Returns one duration (ns) per round.
pub fn uds_baseline(bytes: usize, rounds: usize) -> Vec<u64> {
    let Ok((mut a, mut b)) = UnixStream::pair() else {
        return Vec::new();
    };
    let writer = std::thread::spawn(move || {
        let buf = vec![7u8; bytes];
        let mut go = [0u8; 1];
        let mut stamps = Vec::with_capacity(rounds);
        for _ in 0..rounds {
            if a.read_exact(&mut go).is_err() {
                break;
            }
            stamps.push(now_ns());
            if a.write_all(&buf).is_err() {
                break;
            }
        }
        stamps
    });
    let mut buf = vec![0u8; bytes];
    let mut done = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        if b.write_all(&[1]).is_err() || b.read_exact(&mut buf).is_err() {
            break;
        }
        done.push(now_ns());
    }
    drop(b);
    let stamps = writer.join().unwrap_or_default();
    stamps.iter().zip(&done).map(|(s, d)| d - s).collect()
}

/// The `q` quantile (0..=1) of `v` (sorted in place); 0 for an empty slice.
pub fn quantile(v: &mut [u64], q: f64) -> u64 {
    if v.is_empty() {
        return 0;
    }
    v.sort_unstable();
    v[((v.len() - 1) as f64 * q).round() as usize]
}
