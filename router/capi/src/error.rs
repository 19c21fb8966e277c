//! Error texts: a fixed message per code, and the detail of the last failure on this thread
//! (what the Rust layers said: the service name, the file and line, the value refused).

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};

use crate::types::tdr_error::{self, *};

/// A failure: the code C sees and the detail kept for `tdr_last_error_detail`.
#[derive(Debug)]
pub struct Failure {
    /// The code returned.
    pub code: tdr_error,
    /// What happened, in words; `None`: the code's fixed message says it all (and recording
    /// it allocates nothing, as a timeout on a poll must not).
    pub detail: Option<String>,
}

impl Failure {
    /// A failure with a detail.
    pub fn new(code: tdr_error, detail: impl Into<String>) -> Self {
        Failure {
            code,
            detail: Some(detail.into()),
        }
    }

    /// The detail as text (the fixed message when there is none).
    #[cfg(test)]
    pub fn text(&self) -> String {
        match &self.detail {
            Some(d) => d.clone(),
            None => message(self.code as i32).to_string_lossy().into_owned(),
        }
    }
}

impl From<tdr_error> for Failure {
    fn from(code: tdr_error) -> Self {
        Failure { code, detail: None }
    }
}

/// The last failure's detail on a thread: a fixed message or a text of its own.
enum Detail {
    Fixed(&'static CStr),
    Owned(CString),
}

thread_local! {
    static DETAIL: RefCell<Detail> = const { RefCell::new(Detail::Fixed(c"")) };
}

/// Keeps `f`'s detail for `tdr_last_error_detail` and returns its code.
pub fn record(f: Failure) -> tdr_error {
    let detail = match f.detail {
        None => Detail::Fixed(message(f.code as i32)),
        Some(text) => {
            // An interior NUL cannot reach C: cut the text there.
            let cut = text.split('\0').next().unwrap_or_default().to_string();
            Detail::Owned(CString::new(cut).unwrap_or_default())
        }
    };
    // If the thread is exiting the detail is lost; the code still reaches C.
    let _ = DETAIL.try_with(|d| *d.borrow_mut() = detail);
    f.code
}

/// The detail of the last failure on this thread (empty if none), valid until the next
/// failing call on this thread.
pub fn last_detail() -> *const c_char {
    DETAIL
        .try_with(|d| match &*d.borrow() {
            Detail::Fixed(m) => m.as_ptr(),
            Detail::Owned(s) => s.as_ptr(),
        })
        .unwrap_or(c"".as_ptr())
}

/// The fixed message of a code (any integer: codes this library does not know get a message
/// saying so).
pub fn message(code: i32) -> &'static CStr {
    let known = [
        (TDR_OK, c"ok"),
        (TDR_ERR_NULL, c"a required pointer argument is NULL"),
        (TDR_ERR_INVALID_ARGUMENT, c"an argument is out of its range"),
        (
            TDR_ERR_BAD_HANDLE,
            c"the handle is not open (closed already, or never opened)",
        ),
        (
            TDR_ERR_WRONG_THREAD,
            c"the handle belongs to another thread",
        ),
        (TDR_ERR_NO_ROUTER, c"no router answered within the timeout"),
        (
            TDR_ERR_SEVERAL_ROUTERS,
            c"several routers run under the prefix: name the network",
        ),
        (
            TDR_ERR_BUFFER_TOO_SMALL,
            c"the path buffer is too small for the route",
        ),
        (
            TDR_ERR_UNKNOWN_NODE,
            c"a node of the query is not in the router's network",
        ),
        (TDR_ERR_UNREACHABLE, c"no path between the nodes"),
        (TDR_ERR_NO_SNAPSHOT, c"the router has no snapshot yet"),
        (
            TDR_ERR_CAPACITY,
            c"the router tracks as many routes as it can",
        ),
        (
            TDR_ERR_BAD_REQUEST,
            c"the router refused the request as invalid",
        ),
        (TDR_ERR_PATH_TOO_LONG, c"the route is too long to track"),
        (TDR_ERR_NOT_FOUND, c"no such tracked route for this client"),
        (
            TDR_ERR_NOT_OWNER,
            c"the route is tracked for another client",
        ),
        (
            TDR_ERR_ROUTER_INTERNAL,
            c"the router failed internally (see its log)",
        ),
        (
            TDR_ERR_ROUTER_STATUS,
            c"the router answered with a status this library does not know",
        ),
        (TDR_ERR_TIMEOUT, c"nothing arrived within the timeout"),
        (TDR_ERR_IPC, c"the shared-memory transport failed"),
        (TDR_ERR_INTERRUPTED, c"interrupted by SIGINT or SIGTERM"),
        (TDR_ERR_NETWORK, c"the network could not be loaded"),
        (TDR_ERR_NO_ARC, c"there is no road between the two nodes"),
        (
            TDR_ERR_INTERNAL,
            c"internal error in the tdroute library (caught at the boundary)",
        ),
    ];
    known
        .iter()
        .find(|(c, _)| *c as i32 == code)
        .map(|(_, m)| *m)
        .unwrap_or(c"unknown tdroute error code")
}

/// Every code in order (for the tests).
#[cfg(test)]
pub const ALL: [tdr_error; 24] = [
    TDR_OK,
    TDR_ERR_NULL,
    TDR_ERR_INVALID_ARGUMENT,
    TDR_ERR_BAD_HANDLE,
    TDR_ERR_WRONG_THREAD,
    TDR_ERR_NO_ROUTER,
    TDR_ERR_SEVERAL_ROUTERS,
    TDR_ERR_BUFFER_TOO_SMALL,
    TDR_ERR_UNKNOWN_NODE,
    TDR_ERR_UNREACHABLE,
    TDR_ERR_NO_SNAPSHOT,
    TDR_ERR_CAPACITY,
    TDR_ERR_BAD_REQUEST,
    TDR_ERR_PATH_TOO_LONG,
    TDR_ERR_NOT_FOUND,
    TDR_ERR_NOT_OWNER,
    TDR_ERR_ROUTER_INTERNAL,
    TDR_ERR_ROUTER_STATUS,
    TDR_ERR_TIMEOUT,
    TDR_ERR_IPC,
    TDR_ERR_INTERRUPTED,
    TDR_ERR_NETWORK,
    TDR_ERR_NO_ARC,
    TDR_ERR_INTERNAL,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_has_its_own_message_and_codes_are_dense() {
        let mut seen = std::collections::HashSet::new();
        for (i, c) in ALL.iter().enumerate() {
            assert_eq!(*c as i32, i as i32, "{c:?}");
            let m = message(*c as i32);
            assert_ne!(m, c"unknown tdroute error code", "{c:?}");
            assert!(seen.insert(m), "{c:?} repeats a message");
        }
        assert_eq!(message(-1), c"unknown tdroute error code");
        assert_eq!(message(ALL.len() as i32), c"unknown tdroute error code");
    }

    #[test]
    fn a_detail_with_a_nul_is_cut_there() {
        record(Failure::new(TDR_ERR_IPC, "a\0b"));
        DETAIL.with(|d| match &*d.borrow() {
            Detail::Owned(s) => assert_eq!(s.as_c_str(), c"a"),
            Detail::Fixed(m) => panic!("fixed {m:?}"),
        });
        record(Failure::from(TDR_ERR_TIMEOUT));
        DETAIL.with(|d| {
            assert!(
                matches!(&*d.borrow(), Detail::Fixed(m) if *m == message(TDR_ERR_TIMEOUT as i32))
            )
        });
    }
}
