//! The real-time profile with real processes (docs/CLI.md, "Real-time profile"): refused
//! without the privileges, with a message that says what and how to allow it, exit 5; run
//! degraded with `--rt-best-effort`, reported in `status`; in force when allowed.
//!
//! Unprivileged runs use `setpriv`: as the user `nobody` with `RLIMIT_MEMLOCK` 64 KiB and
//! `RLIMIT_RTPRIO` 0 (the refusal happens before any shared memory is touched), or as root
//! without `CAP_SYS_NICE` and `CAP_IPC_LOCK` (so iceoryx2's root-owned directories stay
//! usable and the router can run degraded). Run as another user than root, the test needs no
//! `setpriv` for the first case and skips the others.

use std::process::Command;
use std::time::Duration;

use tdroute_common::wire::status_rt::rt_flags;
use tdroute_common::wire::RouterStatus;
use tdroute_tests::{
    assert_no_services_left, bin, code, eventually, prefix, run_with_timeout, stderr, Proc,
};

const NET: &str = "builtin:city";

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Uid:"))
                .map(|u| u.split_whitespace().next() == Some("0"))
        })
        .unwrap_or(false)
}

/// `program args` as an unprivileged user with tight limits: `nobody` through `setpriv` when
/// we are root, else ourselves.
fn unprivileged(program: &std::path::Path, args: &[&str]) -> Command {
    let mut line = String::from("ulimit -l 64; ulimit -r 0; exec ");
    if is_root() {
        line += "setpriv --reuid=nobody --regid=nogroup --clear-groups ";
    }
    line += &shell_words(program.to_str().unwrap(), args);
    let mut c = Command::new("sh");
    c.args(["-c", &line]);
    c
}

/// Root without the two capabilities the profile needs, `RLIMIT_RTPRIO` 0 and an
/// `RLIMIT_MEMLOCK` of 8 MiB (below the router's size).
fn root_without_caps(program: &std::path::Path, args: &[&str]) -> Vec<String> {
    let line = format!(
        "ulimit -l 8192; ulimit -r 0; exec setpriv --bounding-set=-sys_nice,-ipc_lock \
         --inh-caps=-sys_nice,-ipc_lock {}",
        shell_words(program.to_str().unwrap(), args)
    );
    vec!["-c".into(), line]
}

fn shell_words(program: &str, args: &[&str]) -> String {
    std::iter::once(program)
        .chain(args.iter().copied())
        .map(|a| format!("'{}'", a.replace('\'', "'\\''")))
        .collect::<Vec<_>>()
        .join(" ")
}

fn assert_says(e: &str, wanted: &[&str]) {
    for want in wanted {
        assert!(e.contains(want), "missing {want:?} in:\n{e}");
    }
}

fn refused(program: &str, args: &[&str]) -> (i32, String) {
    let o = run_with_timeout(
        &mut unprivileged(&bin(program), args),
        Duration::from_secs(60),
    );
    (code(&o), stderr(&o))
}

#[test]
fn refused_profiles_say_what_and_how_to_allow_it_and_exit_5() {
    let p = prefix("rt-refused");
    let base = ["run", "--network", NET, "--prefix", &p];
    let with = |extra: &[&'static str]| -> Vec<&str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    let (c, e) = refused("td-router", &with(&["--lock-memory"]));
    assert_eq!(c, 5, "{e}");
    assert_says(
        &e,
        &[
            "error: cannot lock memory: mlockall(MCL_CURRENT|MCL_FUTURE) failed",
            "RLIMIT_MEMLOCK",
            "(now 64 KiB)",
            "ulimit -l unlimited",
            "CAP_IPC_LOCK",
            "refusing to start",
            "--rt-best-effort",
        ],
    );
    let (c, e) = refused("td-router", &with(&["--rt-priority", "50"]));
    assert_eq!(c, 5, "{e}");
    assert_says(
        &e,
        &[
            "cannot run the event loop thread at SCHED_FIFO priority 50",
            "Operation not permitted",
            "RLIMIT_RTPRIO of at least 50 (now 0)",
            "ulimit -r 50",
            "CAP_SYS_NICE",
        ],
    );
    let (c, e) = refused("td-router", &with(&["--worker-priority", "40"]));
    assert_eq!(c, 5, "{e}");
    assert!(
        e.contains("replan-0 thread at SCHED_FIFO priority 40"),
        "{e}"
    );
    // The predictor: memory and the rollout's priority, both named.
    let (c, e) = refused("td-predictor", &with(&["--realtime"]));
    assert_eq!(c, 5, "{e}");
    assert!(e.contains("cannot lock memory"), "{e}");
    assert!(
        e.contains("cannot run the rollout thread at SCHED_FIFO priority 60"),
        "{e}"
    );
    assert!(e.contains("refusing to start"), "{e}");
    // Bad input is not a refusal: exit 2, before anything runs.
    let (c, e) = refused("td-router", &with(&["--cpus", "1023"]));
    assert_eq!(c, 2, "{e}");
    assert!(
        e.contains("--cpus (or event_loop_cpus) 1023: CPU 1023 is not online"),
        "{e}"
    );
    let (c, e) = refused("td-router", &with(&["--rt-priority", "100"]));
    assert_eq!(c, 2, "{e}");
    assert!(e.contains("'100'") && e.contains("--rt-priority"), "{e}");
    assert_no_services_left(&p, "city");
}

fn status(p: &str) -> Option<RouterStatus> {
    let mut c = tdroute_client::RouterClient::connect(p, "city").ok()?;
    c.set_timeout(Duration::from_millis(500));
    c.status().ok()
}

#[test]
fn best_effort_runs_degraded_and_status_says_what_was_refused() {
    if !is_root() {
        eprintln!("skipped: needs root to drop capabilities with setpriv");
        return;
    }
    tdroute_common::ipc::set_log_level_warn();
    let p = prefix("rt-degraded");
    let args = root_without_caps(
        &bin("td-router"),
        &[
            "run",
            "--network",
            NET,
            "--prefix",
            &p,
            "--realtime",
            "--rt-best-effort",
        ],
    );
    let mut r = Proc::spawn("sh", &args);
    let st = eventually(Duration::from_secs(20), || status(&p)).expect("the router answers status");
    let rt = st.realtime;
    for (bit, what) in [
        (rt_flags::REQUESTED, "requested"),
        (rt_flags::DEGRADED, "degraded"),
        (rt_flags::LOCK_ASKED, "lock asked"),
        (rt_flags::MEMORY_REFUSED, "memory refused"),
        (rt_flags::PRIORITY_REFUSED, "priority refused"),
    ] {
        assert_ne!(rt.flags & bit, 0, "{what}: {rt:?}");
    }
    assert_eq!(rt.flags & rt_flags::LOCKED, 0, "{rt:?}");
    assert_eq!(rt.n_threads, 4, "event loop, 2 workers and the preparer");
    assert!(
        rt.threads()
            .iter()
            .all(|t| t.policy == 0 && t.priority == 0),
        "{rt:?}"
    );
    // The CLI says the same.
    let o = run_with_timeout(
        Command::new(bin("td-router")).args(["status", "--network", NET, "--prefix", &p, "--json"]),
        Duration::from_secs(20),
    );
    let j: serde_json::Value = serde_json::from_str(&tdroute_tests::stdout(&o)).unwrap();
    assert_eq!(j["realtime"]["profile"], "degraded", "{j}");
    assert_eq!(
        j["realtime"]["refused"],
        serde_json::json!(["memory", "priority"]),
        "{j}"
    );
    assert_eq!(j["realtime"]["threads"][1]["role"], "worker", "{j}");
    assert_eq!(r.terminate(Duration::from_secs(10)), Some(0));
    assert_no_services_left(&p, "city");
}

#[test]
fn the_profile_is_in_force_when_allowed() {
    if !is_root() {
        eprintln!("skipped: needs the privileges of root");
        return;
    }
    tdroute_common::ipc::set_log_level_warn();
    let p = prefix("rt-on");
    let mut r = Proc::start(
        "td-router",
        &[
            "run",
            "--network",
            NET,
            "--prefix",
            &p,
            "--realtime",
            "--cpus",
            "0",
            "--worker-cpus",
            "0",
            "--threads",
            "1",
        ],
    );
    let st = eventually(Duration::from_secs(20), || status(&p)).expect("the router answers status");
    let rt = st.realtime;
    assert_eq!(rt.flags & rt_flags::DEGRADED, 0, "{rt:?}");
    assert_ne!(rt.flags & rt_flags::LOCKED, 0, "{rt:?}");
    let t = rt.threads();
    assert_eq!(t.len(), 3, "event loop, 1 worker, the preparer");
    assert_eq!(
        (t[0].policy, t[0].priority, t[0].cpu_mask),
        (1, 80, 1),
        "{t:?}"
    );
    // The worker and the preparer (the bulk work) run at the workers' priority.
    for w in &t[1..] {
        assert_eq!((w.policy, w.priority, w.cpu_mask), (1, 70, 1), "{t:?}");
    }
    assert_eq!(
        t[2].role,
        tdroute_common::wire::status_rt::thread_role::PREPARE,
        "{t:?}"
    );
    assert_eq!(r.terminate(Duration::from_secs(10)), Some(0));
    assert_no_services_left(&p, "city");
}
