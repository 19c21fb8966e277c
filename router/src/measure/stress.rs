//! `measure --stress`: the pipeline twice in one invocation, next to a competing load, first
//! without and then with the real-time profile (docs/BENCHMARKS.md, "Under load"), and the
//! comparison of the two: per stage p50, p99, p99.9 and max, deadline misses, steady-state
//! page faults, capacity refusals, predictor overruns.
//!
//! The competing load is either outside (`launch_scripts/latency.sh --stress` runs `stress-ng`
//! on every core) or the built-in [`Burner`] (`--burn N`): N threads of this process in the
//! normal class that spin on arithmetic and sweep a buffer, so they compete for the cores and
//! the memory bandwidth.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

use serde_json::{json, Value};

use super::pipeline::PipelineResult;
use super::report::StageRow;

/// Bytes each burner thread sweeps (larger than the caches, so it competes for memory too).
pub const BURN_BYTES: usize = 64 << 20;

/// CPU and memory burner threads, stopped and joined when dropped.
pub struct Burner {
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl Burner {
    /// Starts `n` burner threads (0: none). Each allocates [`BURN_BYTES`] once.
    pub fn start(n: usize) -> Burner {
        let stop = Arc::new(AtomicBool::new(false));
        let threads = (0..n)
            .filter_map(|i| {
                let stop = stop.clone();
                std::thread::Builder::new()
                    .name(format!("burn-{i}"))
                    .spawn(move || burn(&stop))
                    .ok()
            })
            .collect();
        Burner { stop, threads }
    }

    /// Threads running.
    pub fn threads(&self) -> usize {
        self.threads.len()
    }
}

fn burn(stop: &AtomicBool) {
    let mut buf = vec![1u8; BURN_BYTES];
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    while !stop.load(Ordering::Relaxed) {
        // A sweep of the buffer (one write per cache line), then some arithmetic.
        for i in (0..buf.len()).step_by(64) {
            buf[i] = buf[i].wrapping_add(x as u8);
        }
        for _ in 0..100_000 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
    }
    std::hint::black_box(&buf);
}

impl Drop for Burner {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// The stages compared, in report order.
pub const COMPARED: [&str; 11] = [
    "snapshot_transport",
    "snapshot_usable",
    "replan",
    "replan_steady",
    "request_transport",
    "c_request_transport",
    "c_round_trip",
    "c_update_delivery",
    "route_compute",
    "predictor_rollout",
    "predictor_publish",
];

fn row<'a>(r: &'a PipelineResult, name: &str) -> Option<&'a StageRow> {
    r.rows.iter().find(|s| s.name == name)
}

/// The counters that matter under load, for one run.
pub fn counters(r: &PipelineResult) -> Value {
    let rt = &r.status.realtime;
    json!({
        "deadline_misses": r.status.deadline_misses,
        "replan_steady_deadline_misses": r.steady_misses,
        "steady_minor_faults": rt.steady_minor_faults,
        "steady_major_faults": rt.steady_major_faults,
        "steady_allocations": if rt.steady_allocations == u64::MAX { Value::Null } else { json!(rt.steady_allocations) },
        "capacity_refusals": rt.capacity_refusals,
        "route_capacity": if rt.route_capacity == u32::MAX { Value::Null } else { json!(rt.route_capacity) },
        "late_passes": rt.late_passes,
        "routes_carried": rt.routes_carried,
        "tracked": r.load.tracked,
        "active_routes_max": r.load.active_max,
        "predictor_overruns": r.predictor_overruns,
        "predictor_published": r.predictor_published,
        "profile": crate::cli::status::realtime_json(rt)["profile"].clone(),
        "memory_locked": rt.flags & tdroute_common::wire::status_rt::rt_flags::LOCKED != 0,
    })
}

/// The comparison as text: one line per stage with both runs' p50 / p99 / p99.9 / max (us),
/// then the counters side by side.
pub fn table(runs: &[(&str, &PipelineResult)]) -> String {
    let us = |ns: Option<u64>| ns.map_or("-".to_string(), |v| format!("{:.1}", v as f64 / 1e3));
    let mut out = format!("{:<22}", "stage (us)");
    for (label, _) in runs {
        out += &format!(" | {:^43}", format!("{label}: p50 / p99 / p99.9 / max"));
    }
    out.push('\n');
    for name in COMPARED {
        out += &format!("{name:<22}");
        for (_, r) in runs {
            let cell = match row(r, name) {
                Some(s) => format!(
                    "{} / {} / {} / {}",
                    us(Some(s.p50_ns)),
                    us(Some(s.p99_ns)),
                    us(s.p999_ns),
                    us(Some(s.max_ns))
                ),
                None => "-".into(),
            };
            out += &format!(" | {cell:>43}");
        }
        out.push('\n');
    }
    for key in [
        "deadline_misses",
        "replan_steady_deadline_misses",
        "steady_minor_faults",
        "steady_major_faults",
        "steady_allocations",
        "capacity_refusals",
        "route_capacity",
        "late_passes",
        "routes_carried",
        "predictor_overruns",
        "profile",
    ] {
        out += &format!("{key:<30}");
        for (_, r) in runs {
            out += &format!(" {:>20}", counters(r)[key].to_string());
        }
        out.push('\n');
    }
    out
}

/// The comparison as JSON: per run its stages (every row) and counters.
pub fn to_json(runs: &[(&str, &PipelineResult)]) -> Value {
    Value::Object(
        runs.iter()
            .map(|(label, r)| {
                (
                    label.to_string(),
                    json!({
                        "stages": r.rows.iter().map(|s| s.to_json()).collect::<Vec<_>>(),
                        "counters": counters(r),
                    }),
                )
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_burner_runs_and_stops() {
        let b = Burner::start(2);
        assert_eq!(b.threads(), 2);
        std::thread::sleep(std::time::Duration::from_millis(20));
        let t = std::time::Instant::now();
        drop(b);
        assert!(
            t.elapsed().as_secs() < 10,
            "stopping took {:?}",
            t.elapsed()
        );
        assert_eq!(Burner::start(0).threads(), 0);
    }
}
