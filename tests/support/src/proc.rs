//! Long-running child processes (router, predictor, publishers) that a failing test cannot
//! leave behind.

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

/// A child process killed (SIGKILL) and reaped when dropped, so a failing test leaves nothing
/// running.
pub struct Proc {
    /// The process (e.g. to `wait` for it or read its stdout).
    pub child: Child,
    /// What was started, for messages.
    pub name: String,
}

impl Proc {
    /// Starts the binary `name` of the package under test ([`crate::bin`]) with `args`,
    /// stdout piped (tests read it), stderr inherited.
    pub fn start(name: &str, args: &[&str]) -> Proc {
        Self::spawn(crate::bin(name), args)
    }

    /// Starts the program at `path` with `args`, stdout piped, stderr inherited.
    pub fn spawn<S: AsRef<OsStr>>(path: impl AsRef<Path>, args: &[S]) -> Proc {
        let path = path.as_ref();
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |f| f.to_string_lossy().into(),
        );
        let child = Command::new(path)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap_or_else(|e| panic!("start {}: {e}", path.display()));
        Proc { child, name }
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// kill -9 and reap: the process gets no chance to clean up (what a crash looks like).
    pub fn kill9(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// SIGTERM, then waits up to `timeout` for the exit code (SIGKILL and `None` if it does not
    /// stop, or if a signal ended it).
    pub fn terminate(&mut self, timeout: Duration) -> Option<i32> {
        // Our own child, not reaped yet (only `kill9` and this function reap it), so the id
        // cannot name another process. An error means it has exited already.
        let _ = tdroute_common::process::terminate(self.child.id());
        let until = Instant::now() + timeout;
        while Instant::now() < until {
            if let Ok(Some(s)) = self.child.try_wait() {
                return s.code();
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        self.kill9();
        None
    }

    /// Whether it is still running.
    pub fn alive(&mut self) -> bool {
        matches!(self.child.try_wait(), Ok(None))
    }

    /// Reads stdout lines in a background thread, forwarding them to a channel. Panics if
    /// stdout was taken already.
    pub fn lines(&mut self) -> Receiver<String> {
        use std::io::BufRead;
        let out = self
            .child
            .stdout
            .take()
            .expect("stdout piped and not taken yet");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for l in std::io::BufReader::new(out).lines().map_while(Result::ok) {
                if tx.send(l).is_err() {
                    break;
                }
            }
        });
        rx
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if self.alive() {
            self.kill9();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminate_gives_the_exit_code_and_drop_kills() {
        let mut p = Proc::spawn(
            "sh",
            &[
                "-c",
                "trap 'exit 7' TERM; echo up; while :; do sleep 0.05; done",
            ],
        );
        let up = p.lines().recv_timeout(Duration::from_secs(10)).unwrap();
        assert_eq!(up, "up");
        assert_eq!(p.terminate(Duration::from_secs(10)), Some(7));
        let mut q = Proc::spawn("sleep", &["30"]);
        assert!(q.alive());
        let pid = q.pid();
        drop(q);
        // Reaped, so its /proc entry is gone (a zombie would still have one).
        let gone = !std::path::Path::new(&format!("/proc/{pid}")).exists();
        assert!(gone, "dropped child {pid} still exists");
    }
}
