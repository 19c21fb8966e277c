//! The `extern "C"` functions: the crate's one unsafe module. Each function turns C's pointers
//! into values with the checks below (NULL, alignment, UTF-8), runs the safe code of
//! `client.rs` / `snapshot.rs` inside [`guard`] (a panic becomes `TDR_ERR_INTERNAL`, never an
//! unwind into C), and writes results through the caller's pointers only on the documented
//! paths. The contract a C caller keeps is in docs/C_API.md and in each function's comment.

#![allow(unsafe_code)]

use std::cell::RefCell;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use tdroute_client::RouterClient;
use tdroute_common::wire::PathList;
use tdroute_common::RoadNetwork;

use crate::client::{self, from_status, millis};
use crate::error::{self, record, Failure};
use crate::registry::{Local, Table};
use crate::snapshot::{self, Reader};
use crate::types::tdr_error::{self, *};
use crate::types::*;

thread_local! {
    static CLIENTS: Local<RouterClient> = RefCell::new(Table::default());
    static READERS: Local<Reader> = RefCell::new(Table::default());
    static NETWORKS: Local<RoadNetwork> = RefCell::new(Table::default());
}

/// Runs `f`, turning a failure into its code (detail kept) and a panic into
/// `TDR_ERR_INTERNAL`: nothing unwinds into C.
fn guard(f: impl FnOnce() -> Result<(), Failure>) -> tdr_error {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => TDR_OK,
        Ok(Err(fail)) => record(fail),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            record(Failure::new(
                TDR_ERR_INTERNAL,
                format!("internal error (a bug in the tdroute library): {what}"),
            ))
        }
    }
}

/// Runs `f` on the object of `handle` in this thread's `table`.
fn with<T, R>(
    table: &'static std::thread::LocalKey<Local<T>>,
    handle: u64,
    f: impl FnOnce(&mut T) -> Result<R, Failure>,
) -> Result<R, Failure> {
    table
        .try_with(|t| {
            let mut t = t
                .try_borrow_mut()
                .map_err(|_| Failure::new(TDR_ERR_INTERNAL, "handle table in use (re-entered)"))?;
            f(t.get(handle)?)
        })
        .map_err(|_| Failure::from(TDR_ERR_BAD_HANDLE))?
}

fn insert<T>(table: &'static std::thread::LocalKey<Local<T>>, value: T) -> Result<u64, Failure> {
    table
        .try_with(|t| t.borrow_mut().insert(value))
        .map_err(|_| Failure::new(TDR_ERR_INTERNAL, "the thread is exiting"))
}

fn remove<T>(table: &'static std::thread::LocalKey<Local<T>>, handle: u64) -> Result<(), Failure> {
    let value = table
        .try_with(|t| t.borrow_mut().remove(handle))
        .map_err(|_| Failure::from(TDR_ERR_BAD_HANDLE))??;
    drop(value); // outside the table's borrow: dropping ports may take a while
    Ok(())
}

/// Writes `value` through `p` (no reference to possibly uninitialised C memory is formed).
///
/// # Safety
/// `p` is NULL or valid for a write of one `T` (the C caller's contract).
unsafe fn write_out<T>(p: *mut T, value: T) -> Result<(), Failure> {
    if p.is_null() {
        return Err(TDR_ERR_NULL.into());
    }
    if !p.is_aligned() {
        return Err(Failure::new(
            TDR_ERR_INVALID_ARGUMENT,
            "a result pointer is misaligned",
        ));
    }
    // SAFETY: not NULL and aligned (checked above); valid for writes by the caller's contract.
    unsafe { p.write(value) };
    Ok(())
}

/// Reads the `T` at `p`.
///
/// # Safety
/// `p` is NULL or points at an initialised `T` (the C caller's contract).
unsafe fn read_in<T: Copy>(p: *const T) -> Result<T, Failure> {
    if p.is_null() {
        return Err(TDR_ERR_NULL.into());
    }
    if !p.is_aligned() {
        return Err(Failure::new(
            TDR_ERR_INVALID_ARGUMENT,
            "an argument pointer is misaligned",
        ));
    }
    // SAFETY: not NULL and aligned (checked above); points at a valid `T` by contract.
    Ok(unsafe { p.read() })
}

/// The UTF-8 string at `p`, named `what` in errors.
///
/// # Safety
/// `p` is NULL or points at a NUL-terminated string (the C caller's contract).
unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::new(TDR_ERR_NULL, format!("{what} is NULL")));
    }
    // SAFETY: not NULL; NUL-terminated and alive for the call by contract.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str()
        .map_err(|_| Failure::new(TDR_ERR_INVALID_ARGUMENT, format!("{what} is not UTF-8")))
}

/// Copies `path` into the caller's buffer: `BUFFER_TOO_SMALL` when it does not fit (its first
/// `cap` nodes copied). `buf == NULL && cap == 0` asks for no path.
///
/// # Safety
/// `buf` is NULL or valid for writes of `cap` `u32`s (the C caller's contract).
unsafe fn copy_path(path: &PathList, buf: *mut u32, cap: usize) -> Result<(), Failure> {
    let nodes = path.as_slice();
    if buf.is_null() {
        return if cap == 0 {
            Ok(())
        } else {
            Err(Failure::new(
                TDR_ERR_NULL,
                "path buffer is NULL with a capacity above 0",
            ))
        };
    }
    if !buf.is_aligned() {
        return Err(Failure::new(
            TDR_ERR_INVALID_ARGUMENT,
            "the path buffer is misaligned",
        ));
    }
    let n = nodes.len().min(cap);
    // SAFETY: `buf` is valid for `cap >= n` writes by contract, aligned (checked), and cannot
    // overlap `nodes`, which is this library's own copy of the answer.
    unsafe { std::ptr::copy_nonoverlapping(nodes.as_ptr(), buf, n) };
    if nodes.len() > cap {
        return Err(Failure::new(
            TDR_ERR_BUFFER_TOO_SMALL,
            format!(
                "the route has {} nodes, the buffer holds {cap}",
                nodes.len()
            ),
        ));
    }
    Ok(())
}

/// The version of this C ABI (grows when a struct or function changes incompatibly).
#[no_mangle]
pub extern "C" fn tdr_abi_version() -> u32 {
    1
}

/// The fixed English message of an error code (any value; unknown ones get a message saying
/// so). The string is static: never free it.
#[no_mangle]
pub extern "C" fn tdr_error_message(code: i32) -> *const c_char {
    error::message(code).as_ptr()
}

/// The details of the last failure on the calling thread (the service, file, line or value
/// involved), or "" if none. Valid until the next failing call on this thread; never free it.
#[no_mangle]
pub extern "C" fn tdr_last_error_detail() -> *const c_char {
    error::last_detail()
}

/// Opens a client of the router serving `network` under the service-name `prefix` (as
/// `tdroute-router run --prefix P --network N` names them; the network part of a spec, e.g.
/// `city` for `builtin`). With `network == NULL`, connects to the one router running under
/// `prefix`, waiting up to `timeout_ms` for it (`TDR_ERR_SEVERAL_ROUTERS` if more than one
/// runs). `timeout_ms` is also every later call's wait for an answer. On success writes the
/// handle to `*out`; the client belongs to the calling thread. Allocates (once, here).
///
/// # Safety
/// `prefix` is a NUL-terminated string; `network` is NULL or one; `out` is valid for writing a
/// `tdr_client`.
#[no_mangle]
pub unsafe extern "C" fn tdr_client_open(
    prefix: *const c_char,
    network: *const c_char,
    timeout_ms: u32,
    out: *mut tdr_client,
) -> tdr_error {
    guard(|| {
        // SAFETY: the caller's contract above.
        let prefix = unsafe { text(prefix, "prefix") }?;
        let network = if network.is_null() {
            None
        } else {
            // SAFETY: the caller's contract above.
            Some(unsafe { text(network, "network") }?)
        };
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let c = client::open(prefix, network, millis(timeout_ms))?;
        let h = insert(&CLIENTS, c)?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(out, h) }
    })
}

/// Closes a client (its tracked routes expire at the router once it notices the client is
/// gone; cancel them first to free their slots at once). The handle is invalid afterwards.
#[no_mangle]
pub extern "C" fn tdr_client_close(client: tdr_client) -> tdr_error {
    guard(|| remove(&CLIENTS, client))
}

/// How long each later call of `client` waits for the router's answer.
#[no_mangle]
pub extern "C" fn tdr_client_set_timeout(client: tdr_client, timeout_ms: u32) -> tdr_error {
    guard(|| {
        with(&CLIENTS, client, |c| {
            c.set_timeout(millis(timeout_ms));
            Ok(())
        })
    })
}

/// Shared body of ask and track.
///
/// # Safety
/// As `tdr_ask`.
unsafe fn route_call(
    client: tdr_client,
    query: *const tdr_query,
    out: *mut tdr_route,
    path: *mut u32,
    path_capacity: usize,
    track: bool,
) -> tdr_error {
    guard(|| {
        // SAFETY: the caller's contract (`tdr_ask`).
        let q = unsafe { read_in(query) }?;
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let (r, nodes) = with(&CLIENTS, client, |c| client::route(c, &q, track))?;
        // SAFETY: the caller's contract (`tdr_ask`).
        unsafe { write_out(out, r) }?;
        let code = from_status(r.router_status);
        if code == TDR_OK || code == TDR_ERR_PATH_TOO_LONG {
            // SAFETY: the caller's contract (`tdr_ask`).
            unsafe { copy_path(&nodes, path, path_capacity) }?;
        }
        if code == TDR_OK {
            Ok(())
        } else {
            Err(code.into())
        }
    })
}

/// Asks the router for one route and waits for the answer (up to the client's timeout).
/// Whenever the router answered, `*out` is filled (with `router_status` and, for a route, its
/// times); the first `min(path_len, path_capacity)` nodes go to `path` (source first). Returns
/// `TDR_OK`, `TDR_ERR_BUFFER_TOO_SMALL` (route found, path cut), the router's refusal
/// (`TDR_ERR_UNREACHABLE`, `TDR_ERR_UNKNOWN_NODE`, ...) or a local error. No allocation.
///
/// # Safety
/// `query` points at a `tdr_query`; `out` is valid for writing a `tdr_route`; `path` is NULL
/// (then `path_capacity` must be 0: no path wanted) or valid for writing `path_capacity` nodes.
#[no_mangle]
pub unsafe extern "C" fn tdr_ask(
    client: tdr_client,
    query: *const tdr_query,
    out: *mut tdr_route,
    path: *mut u32,
    path_capacity: usize,
) -> tdr_error {
    // SAFETY: the same contract.
    unsafe { route_call(client, query, out, path, path_capacity, false) }
}

/// As `tdr_ask`, and the router keeps the route active: it replans it on every new snapshot
/// and sends updates (`tdr_next_update`) until it is finished or cancelled. `out->route_id` is
/// the route's id. `TDR_ERR_CAPACITY` when the router tracks as many routes as it can.
///
/// # Safety
/// As `tdr_ask`.
#[no_mangle]
pub unsafe extern "C" fn tdr_track(
    client: tdr_client,
    query: *const tdr_query,
    out: *mut tdr_route,
    path: *mut u32,
    path_capacity: usize,
) -> tdr_error {
    // SAFETY: the same contract.
    unsafe { route_call(client, query, out, path, path_capacity, true) }
}

/// Stops tracking `route_id` of this client. After `TDR_OK` no update of it is returned any
/// more. `TDR_ERR_NOT_FOUND` if it is not tracked (finished, cancelled, expired, never).
#[no_mangle]
pub extern "C" fn tdr_cancel(client: tdr_client, route_id: u64) -> tdr_error {
    guard(|| with(&CLIENTS, client, |c| client::cancel(c, route_id)))
}

/// The next replan update of this client's tracked routes, waiting up to `timeout_ms` (0: do
/// not wait). `TDR_ERR_TIMEOUT` when none arrived; otherwise `*out` is filled and the remaining
/// path copied as in `tdr_ask`. No allocation.
///
/// # Safety
/// `out` is valid for writing a `tdr_update`; `path`/`path_capacity` as in `tdr_ask`.
#[no_mangle]
pub unsafe extern "C" fn tdr_next_update(
    client: tdr_client,
    timeout_ms: u32,
    out: *mut tdr_update,
    path: *mut u32,
    path_capacity: usize,
) -> tdr_error {
    guard(|| {
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let (u, nodes) = with(&CLIENTS, client, |c| {
            client::next_update(c, millis(timeout_ms))
        })?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(out, u) }?;
        // SAFETY: the caller's contract above.
        unsafe { copy_path(&nodes, path, path_capacity) }
    })
}

/// A file descriptor for the application's own `poll`/`epoll`/`select`: readable when an
/// update may be waiting. After it wakes, call `tdr_next_update(client, 0, ...)` until it
/// returns `TDR_ERR_TIMEOUT` (one wake-up can stand for several updates; route answers wake it
/// too). Valid until the client is closed; never close or read it yourself.
///
/// # Safety
/// `fd` is valid for writing an `int`.
#[no_mangle]
pub unsafe extern "C" fn tdr_update_fd(client: tdr_client, fd: *mut i32) -> tdr_error {
    guard(|| {
        if fd.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let n = with(&CLIENTS, client, |c| Ok(c.update_fd()?))?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(fd, n) }
    })
}

/// The router's status (waits up to the client's timeout). No allocation.
///
/// # Safety
/// `out` is valid for writing a `tdr_router_status`.
#[no_mangle]
pub unsafe extern "C" fn tdr_status(client: tdr_client, out: *mut tdr_router_status) -> tdr_error {
    guard(|| {
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let s = with(&CLIENTS, client, client::status)?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(out, s) }
    })
}

/// Opens a reader of the snapshots of `network` under `prefix` (as `tdr_client_open` names
/// them; `network` is required here). Works before the predictor starts. Allocates (here).
///
/// # Safety
/// `prefix` and `network` are NUL-terminated strings; `out` is valid for writing a handle.
#[no_mangle]
pub unsafe extern "C" fn tdr_snapshot_reader_open(
    prefix: *const c_char,
    network: *const c_char,
    out: *mut tdr_snapshot_reader,
) -> tdr_error {
    guard(|| {
        // SAFETY: the caller's contract above.
        let prefix = unsafe { text(prefix, "prefix") }?;
        // SAFETY: the caller's contract above.
        let network = unsafe { text(network, "network") }?;
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let h = insert(&READERS, Reader::open(prefix, network)?)?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(out, h) }
    })
}

/// Closes a reader (and releases the snapshot it holds: its view is invalid afterwards).
#[no_mangle]
pub extern "C" fn tdr_snapshot_reader_close(reader: tdr_snapshot_reader) -> tdr_error {
    guard(|| remove(&READERS, reader))
}

/// Borrows the newest snapshot, zero-copy: `*out` describes it and points into shared memory.
/// Releases the one held before (its view's pointers are then invalid). Waits up to
/// `timeout_ms` when nothing new has arrived; with nothing new, the one held stays and is
/// described again, and `TDR_ERR_TIMEOUT` is returned only when none was ever received. The
/// values are the producer's as published: the router validates before it uses them
/// (docs/WIRE.md); check `fingerprint` and `n_arcs` against your network. No allocation.
///
/// # Safety
/// `out` is valid for writing a `tdr_snapshot_view`.
#[no_mangle]
pub unsafe extern "C" fn tdr_snapshot_acquire(
    reader: tdr_snapshot_reader,
    timeout_ms: u32,
    out: *mut tdr_snapshot_view,
) -> tdr_error {
    guard(|| {
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let v = with(&READERS, reader, |r| r.acquire(millis(timeout_ms)))?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(out, v) }
    })
}

/// Gives the held snapshot back (its view's pointers are invalid afterwards), so the producer
/// can reuse its memory. Holding one for long is allowed but keeps that sample from the
/// producer's pool.
#[no_mangle]
pub extern "C" fn tdr_snapshot_release(reader: tdr_snapshot_reader) -> tdr_error {
    guard(|| {
        with(&READERS, reader, |r| {
            r.release();
            Ok(())
        })
    })
}

/// Writes the held snapshot to the file `path` in the snapshot file format (atomically: a
/// temporary file, then a rename), e.g. to reproduce an answer offline with `tdroute-router
/// route --snapshot`. A copy: not for the steady-state path.
///
/// # Safety
/// `path` is a NUL-terminated string.
#[no_mangle]
pub unsafe extern "C" fn tdr_snapshot_save(
    reader: tdr_snapshot_reader,
    path: *const c_char,
) -> tdr_error {
    guard(|| {
        // SAFETY: the caller's contract above.
        let path = unsafe { text(path, "path") }?;
        with(&READERS, reader, |r| r.save(Path::new(path)))
    })
}

/// Loads a road network from a spec as the commands take it (`builtin`, `builtin:small`,
/// `sstd:PREFIX`, `dimacs:PREFIX`; docs/NETWORKS.md), to map roads to snapshot columns.
/// Allocates (here).
///
/// # Safety
/// `spec` is a NUL-terminated string; `out` is valid for writing a handle.
#[no_mangle]
pub unsafe extern "C" fn tdr_network_open(spec: *const c_char, out: *mut tdr_network) -> tdr_error {
    guard(|| {
        // SAFETY: the caller's contract above.
        let spec = unsafe { text(spec, "spec") }?;
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let h = insert(&NETWORKS, snapshot::load_network(spec)?)?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(out, h) }
    })
}

/// Frees a network.
#[no_mangle]
pub extern "C" fn tdr_network_close(network: tdr_network) -> tdr_error {
    guard(|| remove(&NETWORKS, network))
}

/// The network's node and arc counts and its fingerprint.
///
/// # Safety
/// `out` is valid for writing a `tdr_network_get_info`.
#[no_mangle]
pub unsafe extern "C" fn tdr_network_get_info(
    network: tdr_network,
    out: *mut tdr_network_info,
) -> tdr_error {
    guard(|| {
        if out.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let i = with(&NETWORKS, network, |n| Ok(snapshot::info(n)))?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(out, i) }
    })
}

/// The arc index of the road `u -> v` (its column in a snapshot: `values[arc * n_slots + k]`);
/// the lowest one if parallel roads exist. `TDR_ERR_NO_ARC` if there is none,
/// `TDR_ERR_INVALID_ARGUMENT` if a node is out of range. No allocation on success.
///
/// # Safety
/// `arc` is valid for writing a `uint32_t`.
#[no_mangle]
pub unsafe extern "C" fn tdr_network_arc(
    network: tdr_network,
    u: u32,
    v: u32,
    arc: *mut u32,
) -> tdr_error {
    guard(|| {
        if arc.is_null() {
            return Err(TDR_ERR_NULL.into());
        }
        let a = with(&NETWORKS, network, |n| snapshot::arc(n, u, v))?;
        // SAFETY: the caller's contract above.
        unsafe { write_out(arc, a) }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_that_does_not_fit_is_cut_and_reported() {
        let mut p = PathList::default();
        p.set(&[4, 5, 6]);
        let mut two = [0u32; 2];
        // SAFETY (test): the buffers are valid for their lengths.
        let e = unsafe { copy_path(&p, two.as_mut_ptr(), 2) }.unwrap_err();
        assert_eq!(e.code, TDR_ERR_BUFFER_TOO_SMALL);
        assert_eq!(two, [4, 5]);
        let mut three = [0u32; 3];
        // SAFETY (test): as above.
        unsafe { copy_path(&p, three.as_mut_ptr(), 3) }.unwrap();
        assert_eq!(three, [4, 5, 6]);
        // SAFETY (test): NULL is allowed with capacity 0, refused otherwise.
        unsafe { copy_path(&p, std::ptr::null_mut(), 0) }.unwrap();
        // SAFETY (test): as above.
        let e = unsafe { copy_path(&p, std::ptr::null_mut(), 3) }.unwrap_err();
        assert_eq!(e.code, TDR_ERR_NULL);
    }

    #[test]
    fn null_pointers_and_bad_handles_are_codes_not_crashes() {
        let mut h: tdr_client = 0;
        // SAFETY (test): every pointer is NULL or valid.
        unsafe {
            assert_eq!(
                tdr_client_open(std::ptr::null(), std::ptr::null(), 0, &mut h),
                TDR_ERR_NULL
            );
            assert_eq!(
                tdr_client_open(c"p".as_ptr(), c"city".as_ptr(), 0, std::ptr::null_mut()),
                TDR_ERR_NULL
            );
            let q = tdr_query {
                from: 0,
                to: 1,
                depart_s: 0.0,
                depart_now: 1,
                mode: 0,
            };
            let mut r = tdr_route::default();
            assert_eq!(
                tdr_ask(0, &q, &mut r, std::ptr::null_mut(), 0),
                TDR_ERR_INVALID_ARGUMENT
            );
            assert_eq!(
                tdr_ask(12345, &q, &mut r, std::ptr::null_mut(), 0),
                TDR_ERR_WRONG_THREAD
            );
            assert_eq!(
                tdr_ask(h, std::ptr::null(), &mut r, std::ptr::null_mut(), 0),
                TDR_ERR_NULL
            );
            let mut fd = 0;
            assert_eq!(tdr_update_fd(7, &mut fd), TDR_ERR_WRONG_THREAD);
            let bad = [0xffu8, 0];
            assert_eq!(
                tdr_network_open(bad.as_ptr().cast(), &mut h),
                TDR_ERR_INVALID_ARGUMENT
            );
        }
        assert_eq!(tdr_client_close(0), TDR_ERR_INVALID_ARGUMENT);
    }

    #[test]
    fn networks_open_map_and_close_through_the_c_surface() {
        let mut n: tdr_network = 0;
        let mut info = tdr_network_info::default();
        let mut arc = u32::MAX;
        // SAFETY (test): every pointer is valid.
        unsafe {
            assert_eq!(tdr_network_open(c"builtin:small".as_ptr(), &mut n), TDR_OK);
            assert_eq!(tdr_network_get_info(n, &mut info), TDR_OK);
            assert_eq!((info.n_nodes, info.n_arcs), (29, 88));
            assert_eq!(tdr_network_arc(n, 0, 0, &mut arc), TDR_ERR_NO_ARC);
            let detail = CStr::from_ptr(tdr_last_error_detail()).to_str().unwrap();
            assert_eq!(detail, "no road 0 -> 0");
            assert_eq!(
                tdr_network_arc(n, 99, 0, &mut arc),
                TDR_ERR_INVALID_ARGUMENT
            );
        }
        assert_eq!(tdr_network_close(n), TDR_OK);
        assert_eq!(tdr_network_close(n), TDR_ERR_BAD_HANDLE);
        // SAFETY (test): as above.
        assert_eq!(
            unsafe { tdr_network_get_info(n, &mut info) },
            TDR_ERR_BAD_HANDLE
        );
    }
}
