//! The real-time profile of `tdroute-router run` and `tdroute-predictor run` (docs/CLI.md,
//! "Real-time profile"; docs/CONFIG.md, `[realtime]`): what a process asks for (memory locked,
//! a scheduling class and a CPU list per thread role), the `[realtime]` table of the shared
//! config file, and applying it with a message for every part the system refuses that says
//! what was refused and how to allow it.
//!
//! Why a profile at all: the pipeline's latencies hold on an idle machine only if nothing else
//! competes for the cores and no page is faulted in on the request path. Locked memory removes
//! the faults, `SCHED_FIFO` puts the deadline work ahead of every normal-class task, and a CPU
//! list keeps the threads where the integrator wants them. Without the privileges a process
//! either refuses to start or, with an explicit best-effort choice, runs and reports itself as
//! degraded. The system calls themselves are in [`crate::realtime`].

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use serde::Deserialize;

use crate::realtime::{self, Limit, ThreadState};
use crate::LoadError;

/// A set of CPU numbers as the user writes it: `0`, `0-1`, `0,2-3`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CpuList(Vec<usize>);

impl CpuList {
    /// The CPUs, ascending, without repeats.
    pub fn cpus(&self) -> &[usize] {
        &self.0
    }

    /// Every CPU must be online (`0..online_cpus()`): the message names the first that is not.
    pub fn check_online(&self, online: usize) -> Result<(), String> {
        match self.0.iter().find(|&&c| c >= online) {
            Some(c) => Err(format!(
                "CPU {c} is not online: this machine has CPUs 0-{}",
                online.saturating_sub(1)
            )),
            None => Ok(()),
        }
    }
}

impl FromStr for CpuList {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let what = || {
            format!(
                "expected CPU numbers 0..={} as a list like 0,2-3, found {s:?}",
                realtime::MAX_CPU
            )
        };
        let num = |t: &str| -> Result<usize, String> {
            t.trim()
                .parse::<usize>()
                .ok()
                .filter(|&c| c <= realtime::MAX_CPU)
                .ok_or_else(what)
        };
        let mut cpus = Vec::new();
        for part in s.split(',') {
            match part.split_once('-') {
                Some((a, b)) => {
                    let (a, b) = (num(a)?, num(b)?);
                    if a > b {
                        return Err(what());
                    }
                    cpus.extend(a..=b);
                }
                None => cpus.push(num(part)?),
            }
        }
        cpus.sort_unstable();
        cpus.dedup();
        Ok(CpuList(cpus))
    }
}

impl fmt::Display for CpuList {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", cpu_ranges(&self.0))
    }
}

/// `cpus` (ascending) in list notation: `0-1,3`; `-` for none.
pub fn cpu_ranges(cpus: &[usize]) -> String {
    if cpus.is_empty() {
        return "-".into();
    }
    let mut parts = Vec::new();
    let mut i = 0;
    while i < cpus.len() {
        let mut j = i;
        while j + 1 < cpus.len() && cpus[j + 1] == cpus[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            cpus[i].to_string()
        } else {
            format!("{}-{}", cpus[i], cpus[j])
        });
        i = j + 1;
    }
    parts.join(",")
}

/// What one thread role asks for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ThreadPlan {
    /// `SCHED_FIFO` priority 1..=99; `Some(0)`: explicitly the normal class; `None`: as
    /// inherited.
    pub priority: Option<u8>,
    /// CPUs the thread is bound to (`None`: as inherited).
    pub cpus: Option<CpuList>,
}

impl ThreadPlan {
    /// Asks for nothing.
    pub fn is_empty(&self) -> bool {
        self.priority.is_none() && self.cpus.is_none()
    }
}

/// The `[realtime]` table of the config file (docs/CONFIG.md). Router and predictor read the
/// same file; each takes the keys of its own threads. Command-line options win over it.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RealtimeToml {
    /// Lock all memory after start-up (both processes).
    pub lock_memory: Option<bool>,
    /// Run even if a part of the profile is refused, reported as degraded.
    pub best_effort: Option<bool>,
    /// Router event loop: `SCHED_FIFO` priority (0: normal class).
    pub event_loop_priority: Option<u8>,
    /// Router event loop: CPU list.
    pub event_loop_cpus: Option<String>,
    /// Router replanning workers: `SCHED_FIFO` priority (0: normal class).
    pub worker_priority: Option<u8>,
    /// Router replanning workers: CPU list.
    pub worker_cpus: Option<String>,
    /// Predictor rollout thread: `SCHED_FIFO` priority (0: normal class).
    pub rollout_priority: Option<u8>,
    /// Predictor rollout thread: CPU list.
    pub rollout_cpus: Option<String>,
}

impl RealtimeToml {
    /// The `[realtime]` table of `path` (other tables are other components' and not read
    /// here); `None` if the file has none. Errors name the file and the key.
    pub fn from_config_file(path: &Path) -> Result<Option<Self>, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|e| LoadError::io(path, &e))?;
        Self::from_toml_str(&text, path)
    }

    /// [`Self::from_config_file`] on text; `origin` names the file in errors.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Option<Self>, LoadError> {
        let mut table: toml::Table = text
            .parse()
            .map_err(|e| LoadError::file(origin, format!("invalid TOML: {e}")))?;
        let Some(v) = table.remove("realtime") else {
            return Ok(None);
        };
        let t: RealtimeToml = v
            .try_into()
            .map_err(|e| LoadError::file(origin, format!("[realtime]: {e}")))?;
        for (key, p) in [
            ("event_loop_priority", t.event_loop_priority),
            ("worker_priority", t.worker_priority),
            ("rollout_priority", t.rollout_priority),
        ] {
            if let Some(p) = p.filter(|&p| p > 99) {
                return Err(LoadError::file(
                    origin,
                    format!("[realtime]: {key} = {p}: expected 0 (normal class) to 99"),
                ));
            }
        }
        for (key, c) in [
            ("event_loop_cpus", &t.event_loop_cpus),
            ("worker_cpus", &t.worker_cpus),
            ("rollout_cpus", &t.rollout_cpus),
        ] {
            if let Some(c) = c {
                c.parse::<CpuList>().map_err(|e| {
                    LoadError::file(origin, format!("[realtime]: {key} = {c:?}: {e}"))
                })?;
            }
        }
        Ok(Some(t))
    }

    /// `key`'s CPU list, parsed (checked when the table was read).
    pub fn cpus(value: &Option<String>) -> Option<CpuList> {
        value.as_deref().and_then(|s| s.parse().ok())
    }
}

/// Exit status of `tdroute-router run` and `tdroute-predictor run` when a part of the profile
/// is refused and no best-effort choice was given (docs/CLI.md).
pub const EXIT_PROFILE_REFUSED: i32 = 5;

/// Which part of the profile the system refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// `mlockall`.
    Memory,
    /// `SCHED_FIFO` for a thread.
    Priority,
    /// A thread's CPU list.
    Affinity,
}

/// A part of the profile the system refused, with the message for the user.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    /// What was refused.
    pub part: Part,
    /// What was asked, the system's answer and how to allow it.
    pub message: String,
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

fn limit_text(which: Limit) -> String {
    match (which, realtime::soft_limit(which)) {
        (_, None) => "unlimited".into(),
        (Limit::MemLock, Some(b)) => format!("{} KiB", b / 1024),
        (Limit::RtPrio, Some(p)) => p.to_string(),
    }
}

/// Bytes of stack the calling thread touches before locking (so its first deep calls after
/// start fault nothing in; `mlockall` locks what is mapped, and a stack grows on first touch).
pub const PREFAULT_STACK_BYTES: usize = 256 * 1024;

/// Touches [`PREFAULT_STACK_BYTES`] of the calling thread's stack.
#[inline(never)]
pub fn prefault_stack() {
    let mut buf = [0u8; PREFAULT_STACK_BYTES];
    std::hint::black_box(&mut buf);
}

/// Pre-faults the calling thread's stack, then locks all memory, now and future. Call it once
/// everything the steady state uses is allocated (locking faults in every mapped page).
pub fn lock_memory() -> Result<(), Refusal> {
    prefault_stack();
    realtime::lock_all_memory().map_err(|e| Refusal {
        part: Part::Memory,
        message: format!(
            "cannot lock memory: mlockall(MCL_CURRENT|MCL_FUTURE) failed: {e}. It needs \
             CAP_IPC_LOCK or an RLIMIT_MEMLOCK above the process's size (now {}): allow it with \
             `ulimit -l unlimited` in the shell that starts it, LimitMEMLOCK=infinity in a \
             systemd unit, or `setcap cap_ipc_lock+ep BINARY`",
            limit_text(Limit::MemLock)
        ),
    })
}

/// Applies `plan` to the calling thread (`role` names it in messages: `event loop`,
/// `replan-0`, `rollout`): first its CPU list, then its priority. Returns what is in force
/// afterwards and every refusal.
pub fn apply_thread(role: &str, plan: &ThreadPlan) -> (ThreadState, Vec<Refusal>) {
    let mut refused = Vec::new();
    if let Some(cpus) = &plan.cpus {
        if let Err(e) = realtime::set_thread_affinity(cpus.cpus()) {
            refused.push(Refusal {
                part: Part::Affinity,
                message: format!(
                    "cannot bind the {role} thread to CPUs {cpus}: sched_setaffinity failed: {e} \
                     (CPUs this process may use: {}; a container or `taskset` may restrict them)",
                    cpu_ranges(&realtime::thread_cpus().unwrap_or_default())
                ),
            });
        }
    }
    if let Some(p) = plan.priority {
        if let Err(e) = realtime::set_thread_fifo(p) {
            refused.push(Refusal {
                part: Part::Priority,
                message: format!(
                    "cannot run the {role} thread at SCHED_FIFO priority {p}: sched_setscheduler \
                     failed: {e}. It needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least {p} (now \
                     {}): allow it with `ulimit -r {p}` in the shell that starts it, \
                     LimitRTPRIO={p} in a systemd unit, or `setcap cap_sys_nice+ep BINARY` (in a \
                     container the cgroup also needs a real-time budget)",
                    limit_text(Limit::RtPrio)
                ),
            });
        }
    }
    (realtime::thread_state().unwrap_or_default(), refused)
}

/// Whether the calling process may put a thread in `SCHED_FIFO` at `priority`, tried on a
/// short-lived thread of its own (so no thread of the caller changes): lets a process refuse
/// to start before its long set-up when it would be refused later.
pub fn probe_priority(role: &str, priority: u8) -> Result<(), Refusal> {
    let plan = ThreadPlan {
        priority: Some(priority),
        cpus: None,
    };
    let role = role.to_string();
    let refused = std::thread::Builder::new()
        .name("rt-probe".into())
        .spawn(move || apply_thread(&role, &plan).1)
        .ok()
        .and_then(|t| t.join().ok())
        .unwrap_or_default();
    refused.into_iter().next().map_or(Ok(()), Err)
}

/// The line printed after the refusals when the process will not start without them.
pub fn refusing_to_start(option: &str) -> String {
    format!(
        "refusing to start without the real-time profile asked for; fix the above, or pass \
         {option} (or `best_effort = true` in [realtime]) to run without what was refused, \
         reported as degraded"
    )
}

/// Fault and allocation counters at one moment, to report what happened since.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Minor page faults of the process (`getrusage`).
    pub minor_faults: u64,
    /// Major page faults of the process.
    pub major_faults: u64,
    /// Heap allocations of the process ([`crate::alloc_count::all_threads`]; 0 when the
    /// counting allocator is not installed).
    pub allocations: u64,
}

impl Counters {
    /// Now.
    pub fn now() -> Self {
        let (minor_faults, major_faults) = realtime::page_faults();
        Counters {
            minor_faults,
            major_faults,
            allocations: crate::alloc_count::all_threads(),
        }
    }

    /// `self - earlier`, per counter (saturating).
    pub fn since(&self, earlier: &Counters) -> Counters {
        Counters {
            minor_faults: self.minor_faults.saturating_sub(earlier.minor_faults),
            major_faults: self.major_faults.saturating_sub(earlier.major_faults),
            allocations: self.allocations.saturating_sub(earlier.allocations),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_lists_parse_and_print_back() {
        for (text, cpus, shown) in [
            ("0", vec![0], "0"),
            ("0-1", vec![0, 1], "0-1"),
            ("3,0-1,1", vec![0, 1, 3], "0-1,3"),
            (" 2 , 4-5 ", vec![2, 4, 5], "2,4-5"),
            ("1023", vec![1023], "1023"),
        ] {
            let l: CpuList = text.parse().unwrap();
            assert_eq!(l.cpus(), &cpus[..], "{text}");
            assert_eq!(l.to_string(), shown);
        }
        for bad in [
            "",
            "-",
            "a",
            "1-0",
            "1024",
            "-1",
            "0,,1",
            "1e3",
            "18446744073709551616",
        ] {
            let e = bad.parse::<CpuList>().unwrap_err();
            assert!(e.contains("expected CPU numbers"), "{bad}: {e}");
        }
        let l: CpuList = "0,3".parse().unwrap();
        assert!(l.check_online(4).is_ok());
        let e = l.check_online(2).unwrap_err();
        assert_eq!(e, "CPU 3 is not online: this machine has CPUs 0-1");
    }

    #[test]
    fn the_table_is_read_and_checked_with_the_file_and_key() {
        let p = Path::new("c.toml");
        assert_eq!(RealtimeToml::from_toml_str("alpha = 0.1", p).unwrap(), None);
        let t = RealtimeToml::from_toml_str(
            "alpha = 0.1\n[realtime]\nlock_memory = true\nworker_priority = 70\nworker_cpus = \"0-1\"\n",
            p,
        )
        .unwrap()
        .unwrap();
        assert_eq!(t.lock_memory, Some(true));
        assert_eq!(t.worker_priority, Some(70));
        assert_eq!(RealtimeToml::cpus(&t.worker_cpus).unwrap().cpus(), &[0, 1]);
        for (text, want) in [
            ("[realtime]\nbogus = 1\n", "unknown field"),
            (
                "[realtime]\nrollout_priority = 100\n",
                "rollout_priority = 100: expected 0",
            ),
            ("[realtime]\nworker_priority = -1\n", "[realtime]"),
            (
                "[realtime]\nevent_loop_cpus = \"9999\"\n",
                "event_loop_cpus = \"9999\"",
            ),
        ] {
            let e = RealtimeToml::from_toml_str(text, p)
                .unwrap_err()
                .to_string();
            assert!(e.contains("c.toml") && e.contains(want), "{text}: {e}");
        }
    }

    #[test]
    fn the_example_in_config_md_is_a_valid_table() {
        let doc = include_str!("../../docs/CONFIG.md");
        let start = doc
            .find("```toml\n[realtime]")
            .expect("CONFIG.md has a [realtime] example")
            + 8;
        let end = start + doc[start..].find("```").unwrap();
        let t = RealtimeToml::from_toml_str(&doc[start..end], Path::new("CONFIG.md"))
            .unwrap()
            .unwrap();
        assert_eq!(t.lock_memory, Some(true));
        assert_eq!(
            (t.event_loop_priority, t.worker_priority, t.rollout_priority),
            (Some(80), Some(70), Some(60))
        );
        assert_eq!(RealtimeToml::cpus(&t.worker_cpus).unwrap().cpus(), &[0, 1]);
    }

    #[test]
    fn an_empty_plan_changes_nothing() {
        std::thread::spawn(|| {
            let before = realtime::thread_state().unwrap();
            let (after, refused) = apply_thread("test", &ThreadPlan::default());
            assert!(refused.is_empty());
            assert_eq!(before, after);
        })
        .join()
        .unwrap();
    }

    #[test]
    fn counters_subtract() {
        let a = Counters {
            minor_faults: 5,
            major_faults: 1,
            allocations: 10,
        };
        let b = Counters {
            minor_faults: 7,
            major_faults: 1,
            allocations: 9,
        };
        assert_eq!(
            b.since(&a),
            Counters {
                minor_faults: 2,
                major_faults: 0,
                allocations: 0
            }
        );
    }
}
