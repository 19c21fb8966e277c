//! Running a binary as a careless user's input would: under a memory limit (`RLIMIT_AS`, set in
//! the child between fork and exec) and the timeout of `tdroute_test_support::run_with_timeout`.
//! An allocation beyond the limit then fails (and a process that aborts on it shows as SIGABRT)
//! instead of swapping the machine, and a hang fails the test instead of stalling it.

// Each test binary uses a different subset.
#![allow(dead_code)]

use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

pub use tdroute_test_support::Scratch;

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
    pub stderr: String,
    pub elapsed: Duration,
}

impl Outcome {
    /// Ended by itself with one of `codes`, without a panic, an abort or an internal error.
    pub fn clean(&self, codes: &[i32]) -> Result<(), String> {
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

/// Runs `bin args` (stdin empty) with at most `memory` bytes of address space; panics (with the
/// command and its output) if it has not exited after `wall`. `dir` is where it runs.
pub fn run_limited(bin: &str, args: &[&str], dir: &Path, memory: u64, wall: Duration) -> Outcome {
    let mut cmd = Command::new(bin);
    cmd.args(args).current_dir(dir);
    // SAFETY: the closure runs in the forked child before exec and makes one system call,
    // setrlimit, which is async-signal-safe; it allocates nothing and takes no lock.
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
    let out = tdroute_test_support::run_with_timeout(&mut cmd, wall);
    Outcome {
        code: out.status.code(),
        signal: out.status.signal(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        elapsed: start.elapsed(),
    }
}
