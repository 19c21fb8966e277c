//! `tdroute-router status`: a running router's counters and latency percentiles.

use clap::Args;
use serde_json::{json, Value};
use tdroute_common::realtime::policy_name;
use tdroute_common::realtime_profile::cpu_ranges;
use tdroute_common::snapshot::Reason;
use tdroute_common::wire::status::stage;
use tdroute_common::wire::status_rt::{capacity_basis, rt_flags, thread_role};
use tdroute_common::wire::{RealtimeStatus, RouterStatus};

use super::target::{exit_code, RouterTarget};
use super::EXIT_OK;

/// The arguments of `status` (docs/CLI.md).
#[derive(Debug, Args)]
pub struct StatusArgs {
    /// Which router (`--network`, `--prefix`, `--timeout-ms`).
    #[command(flatten)]
    pub router: RouterTarget,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The status as JSON (field names documented in docs/CLI.md).
pub fn status_json(s: &RouterStatus) -> Value {
    let rejected: serde_json::Map<String, Value> = Reason::ALL
        .iter()
        .map(|r| (r.name().to_string(), json!(s.rejected(*r))))
        .collect();
    let latency: serde_json::Map<String, Value> = (0..stage::COUNT)
        .map(|i| {
            let l = &s.latency[i];
            (
                stage::NAMES[i].to_string(),
                json!({"count": l.count, "p50_us": l.p50_ns as f64 / 1e3, "p90_us": l.p90_ns as f64 / 1e3,
                       "p99_us": l.p99_ns as f64 / 1e3, "p999_us": l.p999_ns as f64 / 1e3, "max_us": l.max_ns as f64 / 1e3}),
            )
        })
        .collect();
    json!({
        "has_snapshot": s.has_snapshot != 0,
        "snapshot_sequence": s.snapshot_sequence,
        "snapshot_age_ms": if s.snapshot_age_ns == u64::MAX { Value::Null } else { json!(s.snapshot_age_ns as f64 / 1e6) },
        "stale": s.stale != 0,
        "snapshots_accepted": s.snapshots_accepted,
        "snapshots_rejected": rejected,
        "active_routes": s.active_routes,
        "active_capacity": s.active_capacity,
        "requests_answered": s.requests_answered,
        "requests_failed": s.requests_failed,
        "updates_published": s.updates_published,
        "deadline_ms": s.deadline_ns as f64 / 1e6,
        "deadline_misses": s.deadline_misses,
        "latency": latency,
        "stale_events": s.stale_events,
        "publish_failures": s.publish_failures,
        "routes_cancelled": s.routes_cancelled,
        "routes_expired": s.routes_expired,
        "routes_finished": s.routes_finished,
        "max_clients": s.max_clients,
        "connected_clients": s.connected_clients,
        "snapshots_superseded": s.snapshots_superseded,
        "snapshots_withdrawn": s.snapshots_withdrawn,
        "realtime": realtime_json(&s.realtime),
    })
}

/// `"on"`, `"degraded"` or `"off"`.
fn profile_word(rt: &RealtimeStatus) -> &'static str {
    if rt.flags & rt_flags::DEGRADED != 0 {
        "degraded"
    } else if rt.flags & rt_flags::REQUESTED != 0 {
        "on"
    } else {
        "off"
    }
}

/// The real-time block as JSON (field names documented in docs/CLI.md, `status`).
pub fn realtime_json(rt: &RealtimeStatus) -> Value {
    let threads: Vec<Value> = rt
        .threads()
        .iter()
        .map(|t| {
            json!({"role": thread_role::name(t.role), "index": t.index,
                   "policy": policy_name(t.policy), "priority": t.priority, "cpus": t.cpus()})
        })
        .collect();
    let refused: Vec<&str> = [
        (rt_flags::MEMORY_REFUSED, "memory"),
        (rt_flags::PRIORITY_REFUSED, "priority"),
        (rt_flags::AFFINITY_REFUSED, "affinity"),
    ]
    .iter()
    .filter(|(b, _)| rt.flags & b != 0)
    .map(|(_, n)| *n)
    .collect();
    let steady = rt.steady_since_ns != 0;
    json!({
        "profile": profile_word(rt),
        "refused": refused,
        "memory_lock_requested": rt.flags & rt_flags::LOCK_ASKED != 0,
        "memory_locked": rt.flags & rt_flags::LOCKED != 0,
        "locked_bytes": rt.locked_bytes,
        "threads": threads,
        "steady": steady,
        "steady_minor_faults": if steady { json!(rt.steady_minor_faults) } else { Value::Null },
        "steady_major_faults": if steady { json!(rt.steady_major_faults) } else { Value::Null },
        "steady_allocations": if steady && rt.steady_allocations != u64::MAX { json!(rt.steady_allocations) } else { Value::Null },
        "route_capacity": if rt.route_capacity == u32::MAX { Value::Null } else { json!(rt.route_capacity) },
        "replan_us_per_route": rt.replan_ns_per_route as f64 / 1e3,
        "capacity_basis": match rt.capacity_basis {
            capacity_basis::PASSES => "passes",
            capacity_basis::TRACKING => "tracking",
            _ => "none",
        },
        "capacity_refusals": rt.capacity_refusals,
        "late_passes": rt.late_passes,
        "routes_carried": rt.routes_carried,
    })
}

fn print_realtime(s: &RouterStatus) {
    let rt = &s.realtime;
    let threads: Vec<String> = rt
        .threads()
        .iter()
        .map(|t| {
            let name = match t.role {
                thread_role::EVENT_LOOP => "event loop".to_string(),
                thread_role::PREPARE => "prepare".to_string(),
                _ => format!("replan-{}", t.index),
            };
            format!(
                "{name} {} {} on CPUs {}",
                policy_name(t.policy),
                t.priority,
                cpu_ranges(&t.cpus())
            )
        })
        .collect();
    say!(
        "real-time profile: {}, memory {}{}; threads: {}",
        profile_word(rt),
        if rt.flags & rt_flags::LOCKED != 0 {
            "locked"
        } else {
            "not locked"
        },
        if rt.flags & rt_flags::LOCKED != 0 {
            format!(" ({:.1} MB)", rt.locked_bytes as f64 / 1e6)
        } else {
            String::new()
        },
        threads.join(", ")
    );
    if rt.steady_since_ns == 0 {
        say!("steady state: not yet (begins when the first replanning pass ends)");
    } else {
        let allocs = if rt.steady_allocations == u64::MAX {
            "not counted".to_string()
        } else {
            rt.steady_allocations.to_string()
        };
        say!(
            "steady state for {:.1} s: page faults minor {} major {}, heap allocations {allocs}",
            s.router_timestamp_ns.saturating_sub(rt.steady_since_ns) as f64 / 1e9,
            rt.steady_minor_faults,
            rt.steady_major_faults
        );
    }
    let cap = if rt.route_capacity == u32::MAX {
        "not measured yet".to_string()
    } else {
        format!(
            "{} tracked routes ({:.1} us per route, from {})",
            rt.route_capacity,
            rt.replan_ns_per_route as f64 / 1e3,
            if rt.capacity_basis == capacity_basis::PASSES {
                "the passes"
            } else {
                "the tracking searches"
            }
        )
    };
    say!(
        "admission: capacity within the deadline {cap}; refused {}, late passes {} (routes carried {})",
        rt.capacity_refusals,
        rt.late_passes,
        rt.routes_carried
    );
}

fn print_human(s: &RouterStatus) {
    let age = if s.snapshot_age_ns == u64::MAX {
        "-".to_string()
    } else {
        format!("{:.1} ms", s.snapshot_age_ns as f64 / 1e6)
    };
    say!(
        "snapshot: {} (sequence {}, age {age}{}), turned stale {} times",
        if s.has_snapshot != 0 { "yes" } else { "none" },
        s.snapshot_sequence,
        if s.stale != 0 { ", STALE" } else { "" },
        s.stale_events
    );
    let rej: Vec<String> = Reason::ALL
        .iter()
        .map(|r| format!("{} {}", r.name(), s.rejected(*r)))
        .collect();
    say!(
        "snapshots: accepted {} (superseded while waiting {}), withdrawn after a block check {}, rejected: {}",
        s.snapshots_accepted,
        s.snapshots_superseded,
        s.snapshots_withdrawn,
        rej.join(", ")
    );
    say!(
        "routes: active {}/{}, requests {} ({} failed), updates {}, deadline {:.1} ms missed {}",
        s.active_routes,
        s.active_capacity,
        s.requests_answered,
        s.requests_failed,
        s.updates_published,
        s.deadline_ns as f64 / 1e6,
        s.deadline_misses
    );
    say!(
        "tracked routes ended: finished {}, cancelled {}, expired {}; updates not published {}; clients {}/{}",
        s.routes_finished,
        s.routes_cancelled,
        s.routes_expired,
        s.publish_failures,
        s.connected_clients,
        s.max_clients
    );
    print_realtime(s);
    say!(
        "{:<20} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "latency (us)",
        "count",
        "p50",
        "p90",
        "p99",
        "p99.9",
        "max"
    );
    for i in 0..stage::COUNT {
        let l = &s.latency[i];
        let us = |ns: u64| format!("{:.1}", ns as f64 / 1e3);
        say!(
            "{:<20} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10}",
            stage::NAMES[i],
            l.count,
            us(l.p50_ns),
            us(l.p90_ns),
            us(l.p99_ns),
            us(l.p999_ns),
            us(l.max_ns)
        );
    }
}

/// Runs `status`; returns the exit code (0, 2 bad input, 3 no router).
pub fn run(args: &StatusArgs) -> i32 {
    let status = args.router.connect().and_then(|mut c| c.status());
    match status {
        Ok(s) => {
            if args.json {
                say!("{}", status_json(&s));
            } else {
                print_human(&s);
            }
            EXIT_OK
        }
        Err(e) => {
            eprintln!("error: {e}");
            exit_code(&e)
        }
    }
}
