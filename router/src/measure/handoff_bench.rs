//! The snapshot hand-off part of `measure --bench`: 4 KB and 40 MB snapshots between two
//! processes (this executable re-run as `tdroute-router handoff-child`), a Unix-socket
//! baseline in the same run, and control cases that say where a big snapshot's time goes.
//!
//! Why a paced 4 KB case: a waiting subscriber whose core has been idle for the ~15 ms a
//! 40 MB snapshot takes to write needs tens of microseconds more to wake up on this VM than
//! one that was idle for microseconds (measured: 4 KB after a 15 ms pause ~= 40 MB). Comparing
//! 40 MB against back-to-back 4 KB therefore measures the idle wake-up, not the transport; the
//! like-for-like ratio publishes the 4 KB snapshot after the same pause as the 40 MB one.

use std::process::Command;

use serde_json::{json, Value};
use tdroute_common::ipc::handoff::{self, quantile, Case, Figures};

/// 40 MB of `f32`.
pub const BIG: usize = 10_000_000;
/// 4 KB of `f32`.
pub const SMALL: usize = 1_000;

/// p50/p99 (ns) of every series of one case.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// Name of the case in the table, CSV and JSON.
    pub label: String,
    /// Its settings.
    pub case: Case,
    /// Producer stamp -> subscriber holds the sample.
    pub transport: (u64, u64),
    /// Validation of the received sample.
    pub validate: (u64, u64),
    /// Producer stamp -> validated.
    pub received_validated: (u64, u64),
    /// The summary half of validation (what a router does before it routes on a snapshot).
    pub usable: (u64, u64),
    /// Producer stamp -> usable by a route request.
    pub received_usable: (u64, u64),
    /// The same bytes through a Unix domain socket (the baseline).
    pub uds: (u64, u64),
    /// Median loan + write of a snapshot (ns).
    pub write_ns: u64,
    /// Median CRC of the payload on the publisher (ns).
    pub crc_ns: u64,
    /// Loan + write of the first snapshot after the publisher was created (ns).
    pub first_write_ns: u64,
}

impl CaseResult {
    fn new(label: &str, case: Case, mut f: Figures) -> Self {
        let pq = |v: &mut Vec<u64>| (quantile(v, 0.5), quantile(v, 0.99));
        CaseResult {
            label: label.into(),
            case,
            transport: pq(&mut f.transport),
            validate: pq(&mut f.validate),
            received_validated: pq(&mut f.received_validated),
            usable: pq(&mut f.usable),
            received_usable: pq(&mut f.received_usable),
            uds: pq(&mut f.uds),
            write_ns: f.write_ns,
            crc_ns: f.crc_ns,
            first_write_ns: f.first_write_ns,
        }
    }

    /// The case as one JSON object (microseconds).
    pub fn to_json(&self) -> Value {
        let us = |ns: u64| ns as f64 / 1e3;
        json!({
            "case": self.label, "payload_bytes": self.case.payload_bytes(), "rounds": self.case.rounds,
            "rewrite": self.case.rewrite, "evict_bytes": self.case.evict_bytes, "pause_us": self.case.delay_us,
            "transport_p50_us": us(self.transport.0), "transport_p99_us": us(self.transport.1),
            "validate_p50_us": us(self.validate.0), "validate_p99_us": us(self.validate.1),
            "received_validated_p50_us": us(self.received_validated.0), "received_validated_p99_us": us(self.received_validated.1),
            "usable_p50_us": us(self.usable.0), "usable_p99_us": us(self.usable.1),
            "received_usable_p50_us": us(self.received_usable.0), "received_usable_p99_us": us(self.received_usable.1),
            "uds_p50_us": us(self.uds.0), "uds_p99_us": us(self.uds.1),
            "write_p50_us": us(self.write_ns), "first_write_us": us(self.first_write_ns), "crc_p50_us": us(self.crc_ns),
        })
    }
}

/// The cases and the target checks.
#[derive(Debug, Clone)]
pub struct HandoffResult {
    /// Every case, in the order run.
    pub cases: Vec<CaseResult>,
}

impl HandoffResult {
    fn find(&self, label: &str) -> &CaseResult {
        self.cases
            .iter()
            .find(|c| c.label == label)
            .expect("case measured")
    }

    /// 40 MB / back-to-back 4 KB transport p50.
    pub fn ratio_raw(&self) -> f64 {
        self.find("40MB").transport.0 as f64 / self.find("4KB").transport.0.max(1) as f64
    }

    /// 40 MB / 4 KB transport p50 with the same pause before each publish.
    pub fn ratio_paced(&self) -> f64 {
        self.find("40MB").transport.0 as f64 / self.find("4KB_paced").transport.0.max(1) as f64
    }

    /// Unix-socket 40 MB p50 / shared-memory 40 MB transport p50.
    pub fn uds_speedup(&self) -> f64 {
        let b = self.find("40MB");
        b.uds.0 as f64 / b.transport.0.max(1) as f64
    }

    /// Unix-socket 40 MB p50 / shared-memory 40 MB published -> validated p50.
    pub fn uds_speedup_validated(&self) -> f64 {
        let b = self.find("40MB");
        b.uds.0 as f64 / b.received_validated.0.max(1) as f64
    }

    /// Unix-socket 40 MB p50 / shared-memory 40 MB published -> usable p50.
    pub fn uds_speedup_usable(&self) -> f64 {
        let b = self.find("40MB");
        b.uds.0 as f64 / b.received_usable.0.max(1) as f64
    }

    /// Every case and the ratios against their targets, for `latency.json`.
    pub fn to_json(&self) -> Value {
        json!({
            "cases": self.cases.iter().map(CaseResult::to_json).collect::<Vec<_>>(),
            "transport_ratio_40MB_over_4KB": self.ratio_raw(),
            "transport_ratio_40MB_over_4KB_paced": self.ratio_paced(),
            "uds_over_transport_40MB": self.uds_speedup(),
            "uds_over_received_validated_40MB": self.uds_speedup_validated(),
            "uds_over_received_usable_40MB": self.uds_speedup_usable(),
            "targets": {"ratio_max": 2.0, "uds_speedup_min": 50.0, "received_usable_40MB_p50_us_max": 1000.0,
                "received_usable_40MB_p99_us_max": 2000.0, "uds_over_received_usable_min": 10.0},
        })
    }

    /// One CSV row per case (`handoff.csv`).
    pub fn csv(&self) -> String {
        let mut s = String::from("case,payload_bytes,rounds,pause_us,transport_p50_us,transport_p99_us,validate_p50_us,validate_p99_us,received_validated_p50_us,received_validated_p99_us,uds_p50_us,uds_p99_us,write_p50_us,crc_p50_us,received_usable_p50_us,received_usable_p99_us\n");
        let us = |ns: u64| format!("{:.3}", ns as f64 / 1e3);
        for c in &self.cases {
            s += &format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                c.label,
                c.case.payload_bytes(),
                c.case.rounds,
                c.case.delay_us,
                us(c.transport.0),
                us(c.transport.1),
                us(c.validate.0),
                us(c.validate.1),
                us(c.received_validated.0),
                us(c.received_validated.1),
                us(c.uds.0),
                us(c.uds.1),
                us(c.write_ns),
                us(c.crc_ns),
                us(c.received_usable.0),
                us(c.received_usable.1)
            );
        }
        s
    }

    /// The table printed at the end of `measure --bench`.
    pub fn table(&self) -> String {
        let us = |ns: u64| format!("{:.1}", ns as f64 / 1e3);
        let mut s = format!(
            "{:<16} {:>10} {:>21} {:>21} {:>21} {:>21} {:>21}\n",
            "hand-off (us)",
            "bytes",
            "transport p50/p99",
            "pub->usable p50/99",
            "validate p50/p99",
            "pub->validated p50/99",
            "unix socket p50/p99"
        );
        for c in &self.cases {
            s += &format!(
                "{:<16} {:>10} {:>21} {:>21} {:>21} {:>21} {:>21}\n",
                c.label,
                c.case.payload_bytes(),
                format!("{} / {}", us(c.transport.0), us(c.transport.1)),
                format!("{} / {}", us(c.received_usable.0), us(c.received_usable.1)),
                format!("{} / {}", us(c.validate.0), us(c.validate.1)),
                format!(
                    "{} / {}",
                    us(c.received_validated.0),
                    us(c.received_validated.1)
                ),
                format!("{} / {}", us(c.uds.0), us(c.uds.1)),
            );
        }
        let mark = |ok: bool| if ok { "met" } else { "MISSED" };
        let big = self.find("40MB");
        s += &format!(
            "40 MB published -> usable by a route request: p50 {} / p99 {} us (targets <= 1000 / <= 2000: {} / {}); unix socket / published->usable: {:.1}x (target >= 10x: {})\n",
            us(big.received_usable.0),
            us(big.received_usable.1),
            mark(big.received_usable.0 <= 1_000_000),
            mark(big.received_usable.1 <= 2_000_000),
            self.uds_speedup_usable(),
            mark(self.uds_speedup_usable() >= 10.0),
        );
        s += &format!(
            "transport p50 40 MB / 4 KB: {:.2} back-to-back, {:.2} with the same pause (target <= 2: {}); unix socket / transport (40 MB p50): {:.0}x (target >= 50x: {}); unix socket / published->validated: {:.1}x\n",
            self.ratio_raw(),
            self.ratio_paced(),
            mark(self.ratio_paced() <= 2.0),
            self.uds_speedup(),
            mark(self.uds_speedup() >= 50.0),
            self.uds_speedup_validated(),
        );
        s
    }
}

/// Runs the hand-off cases; `prefix` is this run's service prefix. Progress lines go to stderr.
pub fn run(prefix: &str, rounds: usize) -> Result<HandoffResult, String> {
    let exe = std::env::current_exe().map_err(|e| format!("own executable: {e}"))?;
    let mut cases = Vec::new();
    let one = |label: &str, case: Case| -> Result<CaseResult, String> {
        eprintln!(
            "hand-off {label}: {} rounds of {} bytes",
            case.rounds,
            case.payload_bytes()
        );
        let mut cmd = Command::new(&exe);
        cmd.arg("handoff-child");
        let p = format!("{prefix}/handoff-{}", label.to_ascii_lowercase());
        handoff::measure(&case, &p, cmd).map(|f| CaseResult::new(label, case, f))
    };
    let small = one("4KB", Case::new(SMALL, rounds))?;
    let big = one("40MB", Case::new(BIG, rounds))?;
    // The same idle pause before each 4 KB publish as writing + sealing 40 MB took.
    let pause = (big.write_ns + big.crc_ns) / 1000;
    let paced = one(
        "4KB_paced",
        Case {
            delay_us: pause,
            ..Case::new(SMALL, rounds)
        },
    )?;
    let evicted = one(
        "4KB_evict40MB",
        Case {
            evict_bytes: BIG * 4,
            ..Case::new(SMALL, rounds)
        },
    )?;
    let kept = one(
        "40MB_kept",
        Case {
            rewrite: false,
            ..Case::new(BIG, rounds)
        },
    )?;
    cases.extend([small, big, paced, evicted, kept]);
    Ok(HandoffResult { cases })
}
