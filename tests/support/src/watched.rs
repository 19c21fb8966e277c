//! A long-running child whose stderr lines are collected as they come: for tests that wait for
//! a log line (a start line, a progress message) and then signal the process.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A child (stdin and stdout null, stderr collected line by line), SIGKILLed and reaped when
/// dropped, so a failing test leaves nothing running.
pub struct Watched {
    /// The process.
    pub child: Child,
    lines: Arc<Mutex<Vec<String>>>,
    /// When it was started.
    pub started: Instant,
}

impl Watched {
    /// Starts `program` with `args`; panics if it cannot be started.
    pub fn start(program: &str, args: &[&str]) -> Self {
        let mut child = Command::new(program)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|e| panic!("start {program}: {e}"));
        let lines = Arc::new(Mutex::new(Vec::new()));
        let sink = lines.clone();
        let stderr = child.stderr.take().expect("stderr piped");
        std::thread::spawn(move || {
            for l in BufReader::new(stderr).lines().map_while(Result::ok) {
                sink.lock()
                    .expect("no panic while holding the lines")
                    .push(l);
            }
        });
        Watched {
            child,
            lines,
            started: Instant::now(),
        }
    }

    /// Everything printed on stderr so far, one line per line.
    pub fn stderr(&self) -> String {
        self.lines.lock().expect("lines").join("\n")
    }

    /// Sends SIGTERM; panics if the process is gone.
    pub fn term(&self) {
        tdroute_common::process::terminate(self.child.id()).expect("SIGTERM to a live child");
    }

    /// Waits until a stderr line contains `needle`, at most `limit` from the start; panics
    /// (with stderr) if the process exits first or the time runs out.
    pub fn wait_line(&mut self, needle: &str, limit: Duration) {
        while self.started.elapsed() < limit {
            if self
                .lines
                .lock()
                .expect("lines")
                .iter()
                .any(|l| l.contains(needle))
            {
                return;
            }
            if let Some(st) = self.child.try_wait().expect("try_wait") {
                panic!("exited ({st}) before '{needle}':\n{}", self.stderr());
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        panic!("'{needle}' not seen in {limit:?}:\n{}", self.stderr());
    }

    /// The exit code (`None` for a signal), which must come within `limit` of now; panics
    /// (with stderr) otherwise. Waits a moment after the exit for the last stderr lines.
    pub fn exit_within(&mut self, limit: Duration) -> Option<i32> {
        let t = Instant::now();
        while t.elapsed() < limit {
            if let Some(st) = self.child.try_wait().expect("try_wait") {
                std::thread::sleep(Duration::from_millis(50));
                return st.code();
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        panic!("did not exit within {limit:?}:\n{}", self.stderr());
    }
}

impl Drop for Watched {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
