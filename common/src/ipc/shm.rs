//! Free-space check of /dev/shm before creating a big service.
//!
//! tmpfs allocates pages lazily: a publisher whose data segment does not fit gets created fine
//! and is then killed by SIGBUS on its first write. Checking `statvfs` against the service's
//! worst-case size first turns that into a clear error.
//!
//! One of the crate's unsafe modules (see the crate docs): the `statvfs` call.
#![warn(missing_docs)]
#![allow(unsafe_code)]

use super::IpcError;

/// Where iceoryx2 (POSIX shared memory on Linux) keeps its segments.
pub const SHM_PATH: &str = "/dev/shm";

/// Bytes free for an unprivileged writer on the filesystem holding `path`.
pub fn free_bytes(path: &str) -> Result<u64, IpcError> {
    let c = std::ffi::CString::new(path).map_err(|e| IpcError::ShmQuery {
        path: path.into(),
        err: e.to_string(),
    })?;
    // SAFETY: `statvfs` is a C struct of integers, for which all-zero bytes are a valid value.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `c` is a NUL-terminated string alive for the call, `st` a live out-struct; the
    // call keeps no pointer to either.
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
    if rc != 0 {
        return Err(IpcError::ShmQuery {
            path: path.into(),
            err: std::io::Error::last_os_error().to_string(),
        });
    }
    Ok(st.f_bavail as u64 * st.f_frsize as u64)
}

/// Fails with [`IpcError::ShmTooSmall`] unless `path` has at least `needed` bytes free.
pub fn check_space(path: &str, service: &str, needed: u64) -> Result<u64, IpcError> {
    let available = free_bytes(path)?;
    if needed > available {
        return Err(IpcError::ShmTooSmall {
            service: service.into(),
            path: path.into(),
            needed,
            needed_mib: needed.div_ceil(1 << 20),
            available,
        });
    }
    Ok(available)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_free_space_and_refuses_absurd_sizes() {
        let free = free_bytes(SHM_PATH).unwrap();
        assert!(free > 0);
        assert!(check_space(SHM_PATH, "svc", 1).is_ok());
        let e = check_space(SHM_PATH, "tdroute/x/snapshot", u64::MAX).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, IpcError::ShmTooSmall { .. }));
        assert!(
            msg.contains("tdroute/x/snapshot") && msg.contains("/dev/shm"),
            "{msg}"
        );
        assert!(free_bytes("/definitely/not/here").is_err());
    }
}
