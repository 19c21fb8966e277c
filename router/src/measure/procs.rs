//! The pipeline's processes as children of the measurement: started with their stderr in a log
//! file, stopped with SIGTERM (their clean shutdown removes their shared memory), killed if
//! anything goes wrong so a failed measurement leaves nothing running.

use std::fs::File;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A started child process.
pub struct Child {
    /// Name used in messages (`predictor`, `router`).
    pub name: String,
    /// File its stderr goes to.
    pub log: PathBuf,
    child: std::process::Child,
}

/// `name` beside the running executable (cargo puts every binary of a workspace into the same
/// `target/<profile>/` folder).
pub fn sibling_binary(name: &str) -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(|d| d.join(name)))
        .unwrap_or_else(|| PathBuf::from(name))
}

impl Child {
    /// Starts `program args` in its own process group, stdin and stdout closed, stderr written
    /// to `log`.
    pub fn spawn(name: &str, program: &Path, args: &[String], log: &Path) -> Result<Child, String> {
        let err = File::create(log).map_err(|e| format!("create {}: {e}", log.display()))?;
        // Own process group: a terminal's Ctrl-C reaches only the measurement, which then stops
        // its children in order (after reading the router's status) instead of all at once.
        let child = Command::new(program)
            .process_group(0)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(err)
            .spawn()
            .map_err(|e| format!("start {name} ({}): {e}", program.display()))?;
        Ok(Child {
            name: name.to_string(),
            log: log.to_path_buf(),
            child,
        })
    }

    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// The exit code if it has ended (`Some(None)`: killed by a signal).
    pub fn exited(&mut self) -> Option<Option<i32>> {
        match self.child.try_wait() {
            Ok(Some(s)) => Some(s.code()),
            _ => None,
        }
    }

    /// SIGTERM, then waits up to `grace` for it to exit (SIGKILL after that). Returns the exit
    /// code, `None` if it had to be killed or died of a signal.
    pub fn terminate(&mut self, grace: Duration) -> Option<i32> {
        if let Some(code) = self.exited() {
            return code;
        }
        // Our own, not yet reaped child: the pid cannot have been reused.
        let _ = tdroute_common::process::terminate(self.child.id());
        let until = Instant::now() + grace;
        while Instant::now() < until {
            if let Some(code) = self.exited() {
                return code;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        None
    }

    /// The last `n` lines of its log (for error messages).
    pub fn log_tail(&self, n: usize) -> String {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        let lines: Vec<&str> = text.lines().collect();
        lines[lines.len().saturating_sub(n)..].join("\n")
    }
}

impl Drop for Child {
    fn drop(&mut self) {
        if self.exited().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}
