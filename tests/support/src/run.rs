//! Running a binary to the end, with a timeout, so a hanging command fails its test (naming the
//! command and what it printed) instead of hanging the suite.

use std::ffi::OsStr;
use std::io::Read;
use std::os::unix::process::CommandExt;
use std::process::{Command, Output, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

/// How long [`run`] lets a command take: generous for a debug build on a loaded machine, short
/// against a hang.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_secs(120);

/// Runs `program` with `args` (stdin empty, stdout and stderr captured) within
/// [`DEFAULT_TIMEOUT`].
pub fn run<S: AsRef<OsStr>>(program: impl AsRef<OsStr>, args: &[S]) -> Output {
    let mut cmd = Command::new(program);
    cmd.args(args);
    run_with_timeout(&mut cmd, DEFAULT_TIMEOUT)
}

/// Reads `pipe` to its end in a thread; the bytes arrive on the channel.
fn drain(pipe: Option<impl Read + Send + 'static>) -> Receiver<Vec<u8>> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let mut buf = Vec::new();
        if let Some(mut p) = pipe {
            let _ = p.read_to_end(&mut buf);
        }
        let _ = tx.send(buf);
    });
    rx
}

/// Runs `cmd` (stdin empty, stdout and stderr captured) and returns its output; if it has not
/// exited after `timeout`, kills it and every process it started (SIGKILL to its process
/// group) and panics with the command and what it printed.
pub fn run_with_timeout(cmd: &mut Command, timeout: Duration) -> Output {
    let what = format!("{cmd:?}");
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        // Its own process group, so a hang in a grandchild (`measure` starts processes) can be
        // ended with it: otherwise the grandchild would keep the pipes open.
        .process_group(0)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    // Read both pipes while waiting, so a command that prints much does not block on a full one.
    let out = drain(child.stdout.take());
    let err = drain(child.stderr.take());
    let until = Instant::now() + timeout;
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if Instant::now() < until => std::thread::sleep(Duration::from_millis(10)),
            Ok(None) => break None,
            Err(e) => panic!("waiting for {what}: {e}"),
        }
    };
    let Some(status) = status else {
        // The group id is our child's pid (`process_group(0)` above), and the child is not
        // reaped yet, so the id cannot have been reused by another group.
        let _ = tdroute_common::process::kill_group(child.id());
        let _ = child.kill();
        let _ = child.wait();
        // A descendant that left the group could still hold a pipe: do not wait for it long.
        let grace = Duration::from_secs(5);
        let stdout = out.recv_timeout(grace).unwrap_or_default();
        let stderr = err.recv_timeout(grace).unwrap_or_default();
        panic!(
            "{what} did not finish within {timeout:?} (killed)\nstdout:\n{}\nstderr:\n{}",
            String::from_utf8_lossy(&stdout),
            String::from_utf8_lossy(&stderr)
        );
    };
    // The command exited; a process it left running may still hold the pipes open.
    let grace = Duration::from_secs(30);
    Output {
        status,
        stdout: out.recv_timeout(grace).unwrap_or_default(),
        stderr: err.recv_timeout(grace).unwrap_or_default(),
    }
}

/// The exit code; panics if a signal ended the process (a crash is never an expected outcome).
pub fn code(o: &Output) -> i32 {
    o.status
        .code()
        .unwrap_or_else(|| panic!("killed by a signal: {o:?}"))
}

/// Stdout as text (lossy: a test that checks bytes reads `o.stdout`).
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn captures_output_and_exit_code() {
        let o = run("sh", &["-c", "echo out; echo err >&2; exit 3"]);
        assert_eq!(code(&o), 3);
        assert_eq!(stdout(&o), "out\n");
        assert_eq!(stderr(&o), "err\n");
    }

    #[test]
    fn a_hanging_command_is_killed_and_reported() {
        let t = Instant::now();
        let r = std::panic::catch_unwind(|| {
            run_with_timeout(
                Command::new("sh").args(["-c", "echo started; sleep 30"]),
                Duration::from_millis(200),
            )
        });
        let msg = r.expect_err("timed out").downcast::<String>().unwrap();
        assert!(
            msg.contains("did not finish") && msg.contains("started"),
            "{msg}"
        );
        assert!(t.elapsed() < Duration::from_secs(10));
    }
}
