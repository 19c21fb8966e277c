//! Running a binary as a careless user's input or a full machine would: under a memory limit
//! (`ulimit -v`) or a file-size limit (`ulimit -f`), set by a `sh -c` wrapper that then `exec`s
//! the binary, and within the timeout of [`crate::run_with_timeout`]. An allocation beyond the
//! memory limit then fails (and a process that aborts on it shows as SIGABRT) instead of
//! swapping the machine; a write beyond the file-size limit fails with `EFBIG` as a full disk
//! fails with `ENOSPC` (SIGXFSZ is ignored, as the disk sends no signal); a hang fails the test
//! instead of stalling it.

use std::os::unix::process::ExitStatusExt;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// Address space a child may map by default: far more than any small input needs, far less
/// than the machine has, so "sized by a number in the file" shows up as a failed allocation.
pub const MEMORY_LIMIT: u64 = 1 << 30;

/// The limits a child runs under; `None` leaves one as inherited.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Limits {
    /// Address space (bytes, rounded down to KiB): `ulimit -v`.
    pub memory: Option<u64>,
    /// Largest file the child may write (bytes, rounded down to 512-byte blocks): `ulimit -f`.
    pub file_size: Option<u64>,
}

impl Limits {
    /// Only the address space limited, to `bytes`.
    pub fn memory(bytes: u64) -> Self {
        Limits {
            memory: Some(bytes),
            file_size: None,
        }
    }

    /// The default memory limit and files of at most `bytes`: a disk that fills up.
    pub fn full_disk(bytes: u64) -> Self {
        Limits {
            memory: Some(MEMORY_LIMIT),
            file_size: Some(bytes),
        }
    }

    /// The shell commands that set the limits, before `exec`.
    fn script(&self) -> String {
        let mut s = String::new();
        if let Some(m) = self.memory {
            s += &format!("ulimit -v {} && ", m / 1024);
        }
        if let Some(f) = self.file_size {
            // POSIX sh counts -f in 512-byte blocks.
            s += &format!("ulimit -f {} && trap '' XFSZ && ", f / 512);
        }
        s + "exec \"$0\" \"$@\""
    }
}

/// How one run ended.
#[derive(Debug)]
pub struct Outcome {
    /// Exit status, `None` when a signal ended the process.
    pub code: Option<i32>,
    /// The signal that ended it, if any.
    pub signal: Option<i32>,
    /// What it printed on stdout.
    pub stdout: String,
    /// What it printed on stderr.
    pub stderr: String,
    /// Wall time from start to exit.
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

/// Runs `bin args` (stdin empty) in `dir` under `limits`; panics (with the command and its
/// output) if it has not exited after `wall`.
pub fn run_with_limits(
    bin: &str,
    args: &[&str],
    dir: &Path,
    limits: Limits,
    wall: Duration,
) -> Outcome {
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(limits.script())
        .arg(bin)
        .args(args)
        .current_dir(dir);
    let start = Instant::now();
    let out = crate::run_with_timeout(&mut cmd, wall);
    Outcome {
        code: out.status.code(),
        signal: out.status.signal(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        elapsed: start.elapsed(),
    }
}

/// [`run_with_limits`] with at most `memory` bytes of address space.
pub fn run_limited(bin: &str, args: &[&str], dir: &Path, memory: u64, wall: Duration) -> Outcome {
    run_with_limits(bin, args, dir, Limits::memory(memory), wall)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limits_reach_the_child() {
        let dir = std::env::temp_dir();
        let o = run_with_limits(
            "sh",
            &[
                "-c",
                "ulimit -v; ulimit -f; echo \"$1\"",
                "x",
                "arg with spaces",
            ],
            &dir,
            Limits {
                memory: Some(512 << 20),
                file_size: Some(8 * 512),
            },
            Duration::from_secs(30),
        );
        o.clean(&[0]).unwrap();
        assert_eq!(o.stdout, "524288\n8\narg with spaces\n");
    }

    #[test]
    fn a_write_beyond_the_file_size_limit_fails_instead_of_killing() {
        let dir = crate::Scratch::new("limited-fsize");
        let o = run_with_limits(
            "sh",
            &["-c", "head -c 100000 /dev/zero > big; echo exit $?"],
            dir.dir(),
            Limits::full_disk(4096),
            Duration::from_secs(30),
        );
        o.clean(&[0]).unwrap();
        assert!(
            o.stdout.starts_with("exit ") && o.stdout != "exit 0\n",
            "{o:?}"
        );
        assert_eq!(std::fs::metadata(dir.path("big")).unwrap().len(), 4096);
    }
}
