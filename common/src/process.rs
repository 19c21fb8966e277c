//! The process system calls the tools and the tests need, behind safe functions: ending a
//! child process with SIGTERM (the router's `measure` and the process tests stop what they
//! started), killing a child's whole process group (a test's command that hangs, with whatever
//! it started) and lowering this process's priority (`tdroute-predictor run --nice`).
//!
//! One of the crate's unsafe modules (see the crate docs): the `kill` and `setpriority` calls.
#![allow(unsafe_code)]

use std::io;

/// Sends SIGTERM to process `pid`: meant for a child the caller started and has not reaped
/// yet (so the pid cannot have been reused). `pid` 0, or one above `i32::MAX`, would address a
/// process group or every process: refused with `InvalidInput`.
pub fn terminate(pid: u32) -> io::Result<()> {
    let pid = match i32::try_from(pid) {
        Ok(p) if p > 0 => p,
        _ => {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("pid {pid} is not a single process"),
            ))
        }
    };
    // SAFETY: kill(2) takes two integers and touches no memory of ours; `pid > 0` names one
    // process.
    let rc = unsafe { libc::kill(pid, libc::SIGTERM) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// Sends SIGKILL to every process of the process group `pgid`: meant for a child the caller
/// started as the leader of a group of its own (`CommandExt::process_group(0)`, so the group id
/// is its pid) and has not reaped yet, so the id cannot have been reused. 0 and 1 (the caller's
/// own group, init's) and ids above `i32::MAX` (which would turn into "every process") are
/// refused with `InvalidInput`.
pub fn kill_group(pgid: u32) -> io::Result<()> {
    let pgid = match i32::try_from(pgid) {
        Ok(p) if p > 1 => p,
        _ => {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("{pgid} is not the group of a child process"),
            ))
        }
    };
    // SAFETY: kill(2) takes two integers and touches no memory of ours; `-pgid` with
    // `pgid > 1` names exactly one process group, never the caller's (0) or every process (-1).
    let rc = unsafe { libc::kill(-pgid, libc::SIGKILL) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// Sets the niceness of this process (on Linux: of the calling thread, which threads started
/// later inherit, so call it before starting any). `nice` outside -20..=19 is clamped by the
/// kernel; lowering it below the current value needs privileges.
pub fn set_niceness(nice: i32) -> io::Result<()> {
    // SAFETY: setpriority(2) takes integers only and touches no memory of ours.
    let rc = unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, nice) };
    if rc != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_and_broadcast_pids_are_refused() {
        for pid in [0, u32::MAX, i32::MAX as u32 + 1] {
            let e = terminate(pid).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "pid {pid}");
        }
    }

    #[test]
    fn a_child_group_is_killed_and_other_groups_refused() {
        for pgid in [0, 1, u32::MAX, i32::MAX as u32 + 1] {
            let e = kill_group(pgid).unwrap_err();
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "group {pgid}");
        }
        use std::os::unix::process::{CommandExt, ExitStatusExt};
        // A shell that starts a grandchild: both die with the group.
        let mut child = std::process::Command::new("sh")
            .args(["-c", "sleep 30 & wait"])
            .process_group(0)
            .spawn()
            .unwrap();
        kill_group(child.id()).unwrap();
        assert_eq!(child.wait().unwrap().signal(), Some(libc::SIGKILL));
    }

    #[test]
    fn a_child_is_terminated() {
        let mut child = std::process::Command::new("sleep")
            .arg("30")
            .spawn()
            .unwrap();
        terminate(child.id()).unwrap();
        let status = child.wait().unwrap();
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(status.signal(), Some(libc::SIGTERM));
    }
}
