//! Running a binary as a careless user's input would: under a memory limit (`RLIMIT_AS`, set in
//! the child between fork and exec) and a wall-clock limit, with its exit code, the signal that
//! ended it if any, and its stderr. An allocation beyond the limit then fails (and a process
//! that aborts on it shows as SIGABRT) instead of swapping the machine, and a hang shows as a
//! timeout instead of a stuck test.

// Each test binary uses a different subset.
#![allow(dead_code)]

use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Address space a child may map: far more than any small input needs, far less than the
/// machine has, so "sized by a number in the file" shows up as a failed allocation.
pub const MEMORY_LIMIT: u64 = 1 << 30;

/// How one run ended.
#[derive(Debug)]
pub struct Outcome {
    /// Exit status, `None` when a signal ended the process.
    pub code: Option<i32>,
    /// The signal that ended it, if any.
    pub signal: Option<i32>,
    /// Killed by us after the wall-clock limit.
    pub timed_out: bool,
    pub stderr: String,
    pub elapsed: Duration,
}

impl Outcome {
    /// Ended by itself with one of `codes`, without a panic or an internal error message.
    pub fn clean(&self, codes: &[i32]) -> Result<(), String> {
        if self.timed_out {
            return Err(format!(
                "no exit within the time limit ({:?})",
                self.elapsed
            ));
        }
        if let Some(s) = self.signal {
            return Err(format!("killed by signal {s}: {}", self.stderr));
        }
        match self.code {
            Some(c) if codes.contains(&c) => {}
            c => {
                return Err(format!(
                    "exit {c:?}, expected one of {codes:?}: {}",
                    self.stderr
                ))
            }
        }
        for bad in ["panicked", "internal error", "memory allocation of"] {
            if self.stderr.contains(bad) {
                return Err(format!("stderr says '{bad}': {}", self.stderr));
            }
        }
        Ok(())
    }
}

/// A unique scratch folder, removed on drop.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(tag: &str) -> Self {
        let d = std::env::temp_dir().join(format!("tdroute-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `bin args` with stdin closed, at most `memory` bytes of address space and `wall` of
/// time; stderr goes through a file in `dir` (no pipe to fill up).
pub fn run_limited(bin: &str, args: &[&str], dir: &Path, memory: u64, wall: Duration) -> Outcome {
    let err_path = dir.join(format!(
        "stderr-{}.txt",
        std::thread::current()
            .name()
            .unwrap_or("t")
            .replace("::", "-")
    ));
    let err_file = std::fs::File::create(&err_path).unwrap();
    let mut cmd = Command::new(bin);
    cmd.args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::from(err_file));
    // SAFETY: the closure runs in the forked child before exec and makes one system call,
    // setrlimit, which is async-signal-safe; it allocates nothing and touches no lock.
    unsafe {
        cmd.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: memory as libc::rlim_t,
                rlim_max: memory as libc::rlim_t,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = cmd.spawn().expect("spawn the binary under test");
    let mut timed_out = false;
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > wall {
            timed_out = true;
            let _ = child.kill();
            break child.wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let elapsed = start.elapsed();
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let _ = std::fs::remove_file(&err_path);
    Outcome {
        code: status.code(),
        signal: if timed_out { None } else { status.signal() },
        timed_out,
        stderr,
        elapsed,
    }
}
