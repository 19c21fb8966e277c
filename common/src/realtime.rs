//! The system calls of the real-time profile (docs/CLI.md, "Real-time profile"), behind safe
//! functions: lock the process's memory, put the calling thread in `SCHED_FIFO` and on a set of
//! CPUs, and read back what is in force (policy, priority, affinity, page faults, locked
//! bytes). What to ask for and how to report a refusal is [`crate::realtime_profile`]'s; this
//! module only talks to the kernel.
//!
//! Every setter acts on the **calling thread** (Linux `tid 0`), never on another one: a thread
//! applies its own part of the profile, so no thread id crosses threads.
//!
//! One of the crate's unsafe modules (see the crate docs): `mlockall`, `mallopt`,
//! `sched_setscheduler`/`sched_getscheduler`/`sched_getparam`, `sched_setaffinity`/
//! `sched_getaffinity` and the `CPU_*` helpers, `getrusage`, `getrlimit`.
#![allow(unsafe_code)]

use std::io;

/// Highest CPU number a CPU list may name (the size of the kernel's default `cpu_set_t`).
pub const MAX_CPU: usize = 1023;

/// `SCHED_OTHER`, as [`ThreadState::policy`] reports it.
pub const POLICY_OTHER: u32 = libc::SCHED_OTHER as u32;
/// `SCHED_FIFO`, as [`ThreadState::policy`] reports it.
pub const POLICY_FIFO: u32 = libc::SCHED_FIFO as u32;
/// `SCHED_RR`, as [`ThreadState::policy`] reports it.
pub const POLICY_RR: u32 = libc::SCHED_RR as u32;

/// Stable short name of a scheduling policy number (`sched_getscheduler`'s).
pub fn policy_name(policy: u32) -> &'static str {
    match policy as i32 {
        libc::SCHED_OTHER => "other",
        libc::SCHED_FIFO => "fifo",
        libc::SCHED_RR => "rr",
        libc::SCHED_BATCH => "batch",
        libc::SCHED_IDLE => "idle",
        _ => "unknown",
    }
}

/// Puts the calling thread in `SCHED_FIFO` at `priority` (1..=99), or back in `SCHED_OTHER`
/// with `priority` 0. Needs `CAP_SYS_NICE` or an `RLIMIT_RTPRIO` of at least `priority`
/// (EPERM otherwise); a priority outside 0..=99 is refused with `InvalidInput` before the call.
pub fn set_thread_fifo(priority: u8) -> io::Result<()> {
    if priority > 99 {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("priority {priority}: expected 0..=99"),
        ));
    }
    let policy = if priority == 0 {
        libc::SCHED_OTHER
    } else {
        libc::SCHED_FIFO
    };
    let param = libc::sched_param {
        sched_priority: i32::from(priority),
    };
    // SAFETY: `param` is a valid, initialised `sched_param` that outlives the call, which only
    // reads it; pid 0 is the calling thread.
    let rc = unsafe { libc::sched_setscheduler(0, policy, &param) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// Binds the calling thread to `cpus` (each at most [`MAX_CPU`]; an empty list is refused).
/// A CPU that is not online (or not allowed to this process) makes the kernel refuse with
/// EINVAL.
pub fn set_thread_affinity(cpus: &[usize]) -> io::Result<()> {
    if cpus.is_empty() || cpus.iter().any(|&c| c > MAX_CPU) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("CPU list {cpus:?}: expected 1 or more CPUs in 0..={MAX_CPU}"),
        ));
    }
    // SAFETY: `cpu_set_t` is a plain bit array, for which all-zero bytes are the empty set.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    for &c in cpus {
        // SAFETY: `c <= MAX_CPU < CPU_SETSIZE` (checked above), so the bit is inside `set`.
        unsafe { libc::CPU_SET(c, &mut set) };
    }
    // SAFETY: `set` is an initialised `cpu_set_t` of the size passed; the kernel only reads it;
    // pid 0 is the calling thread.
    let rc = unsafe { libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// What the kernel says of the calling thread's scheduling.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ThreadState {
    /// `sched_getscheduler(0)`: one of `POLICY_*` (or another `SCHED_*` number).
    pub policy: u32,
    /// `sched_getparam(0).sched_priority` (0 in the normal classes).
    pub priority: u32,
    /// The CPUs the thread may run on, ascending.
    pub cpus: Vec<usize>,
}

/// Reads the calling thread's policy, priority and affinity.
pub fn thread_state() -> io::Result<ThreadState> {
    // SAFETY: takes a pid only; 0 is the calling thread.
    let policy = unsafe { libc::sched_getscheduler(0) };
    if policy < 0 {
        return Err(io::Error::last_os_error());
    }
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: `param` is a valid out-pointer for the call's duration.
    if unsafe { libc::sched_getparam(0, &mut param) } != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(ThreadState {
        policy: policy as u32,
        priority: param.sched_priority.max(0) as u32,
        cpus: thread_cpus()?,
    })
}

/// The CPUs the calling thread may run on, ascending.
pub fn thread_cpus() -> io::Result<Vec<usize>> {
    // SAFETY: all-zero bytes are a valid (empty) `cpu_set_t`.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    // SAFETY: `set` is a valid out-buffer of the size passed; pid 0 is the calling thread.
    let rc =
        unsafe { libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok((0..=MAX_CPU)
        // SAFETY: every `c <= MAX_CPU < CPU_SETSIZE` is inside `set`.
        .filter(|&c| unsafe { libc::CPU_ISSET(c, &set) })
        .collect())
}

/// Locks every page the process has mapped now and will map later (`mlockall(MCL_CURRENT |
/// MCL_FUTURE)`), after telling glibc's allocator to keep freed memory and to serve large
/// blocks from the locked heap instead of fresh `mmap`s (`M_TRIM_THRESHOLD`, `M_MMAP_MAX`), so
/// no allocation or free after this point maps or unmaps pages. Locking faults in every
/// mapped page first, which is the pre-faulting of everything allocated so far. Needs
/// `CAP_IPC_LOCK` or an `RLIMIT_MEMLOCK` above the process's size (ENOMEM or EPERM otherwise).
pub fn lock_all_memory() -> io::Result<()> {
    // SAFETY: mallopt takes two integers; these two parameters are documented glibc knobs
    // whose only effect is the allocator's trimming and mmap threshold.
    unsafe {
        libc::mallopt(libc::M_TRIM_THRESHOLD, -1);
        libc::mallopt(libc::M_MMAP_MAX, 0);
    }
    // SAFETY: takes flags only.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// Minor and major page faults of the whole process so far (`getrusage(RUSAGE_SELF)`).
pub fn page_faults() -> (u64, u64) {
    // SAFETY: all-zero bytes are a valid `rusage` (integers and timevals).
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `ru` is a valid out-pointer for the call's duration.
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut ru) } != 0 {
        return (0, 0);
    }
    (ru.ru_minflt.max(0) as u64, ru.ru_majflt.max(0) as u64)
}

/// A resource limit the profile depends on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// `RLIMIT_MEMLOCK` (bytes): what `mlockall` may lock without `CAP_IPC_LOCK`.
    MemLock,
    /// `RLIMIT_RTPRIO`: the highest real-time priority allowed without `CAP_SYS_NICE`.
    RtPrio,
}

/// The soft limit of `which` (`None`: unlimited or unreadable).
pub fn soft_limit(which: Limit) -> Option<u64> {
    let res = match which {
        Limit::MemLock => libc::RLIMIT_MEMLOCK,
        Limit::RtPrio => libc::RLIMIT_RTPRIO,
    };
    let mut rl = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: `rl` is a valid out-pointer for the call's duration.
    if unsafe { libc::getrlimit(res, &mut rl) } != 0 || rl.rlim_cur == libc::RLIM_INFINITY {
        return None;
    }
    Some(rl.rlim_cur)
}

/// CPUs online now (at least 1).
pub fn online_cpus() -> usize {
    // SAFETY: takes a constant only.
    let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) };
    n.max(1) as usize
}

/// Bytes of this process locked in memory (`VmLck` of /proc/self/status; 0 if unreadable).
pub fn locked_bytes() -> u64 {
    let Ok(text) = std::fs::read_to_string("/proc/self/status") else {
        return 0;
    };
    text.lines()
        .find_map(|l| l.strip_prefix("VmLck:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_calling_thread_can_be_read_and_rebound() {
        // Run on a thread of our own: the affinity must not leak into other tests.
        std::thread::spawn(|| {
            let st = thread_state().unwrap();
            assert_eq!(policy_name(st.policy), "other");
            assert!(!st.cpus.is_empty());
            let first = st.cpus[0];
            set_thread_affinity(&[first]).unwrap();
            assert_eq!(thread_cpus().unwrap(), vec![first]);
            // Back to SCHED_OTHER is always allowed.
            set_thread_fifo(0).unwrap();
        })
        .join()
        .unwrap();
    }

    #[test]
    fn out_of_range_requests_are_refused_before_the_kernel() {
        assert_eq!(
            set_thread_fifo(100).unwrap_err().kind(),
            io::ErrorKind::InvalidInput
        );
        for bad in [&[][..], &[MAX_CPU + 1][..], &[usize::MAX][..]] {
            assert_eq!(
                set_thread_affinity(bad).unwrap_err().kind(),
                io::ErrorKind::InvalidInput,
                "{bad:?}"
            );
        }
    }

    #[test]
    fn a_cpu_that_is_not_online_is_refused_by_the_kernel() {
        std::thread::spawn(|| {
            let e = set_thread_affinity(&[MAX_CPU]).unwrap_err();
            assert_eq!(e.raw_os_error(), Some(libc::EINVAL), "{e}");
        })
        .join()
        .unwrap();
    }

    #[test]
    fn counters_move_forward() {
        let (minor0, _) = page_faults();
        // Touch fresh pages: each first touch is a minor fault.
        let v = std::hint::black_box(vec![1u8; 8 << 20]);
        let (minor1, _) = page_faults();
        assert!(minor1 > minor0, "{minor0} -> {minor1}");
        drop(v);
        assert!(online_cpus() >= 1);
    }
}
