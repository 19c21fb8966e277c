//! tdroute-capi: the C ABI of tdroute's client, for in-vehicle software written in C or C++
//! (`libtdroute.a` / `libtdroute.so` with the header `include/tdroute.h`; docs/C_API.md).
//!
//! It is a thin layer over `tdroute-client` (ask, track, cancel, replan updates, status) and
//! the snapshot subscriber of `tdroute-common` (the latest snapshot as a borrowed zero-copy
//! view, and the road -> arc map of a network). It must not depend on the routing engine, the
//! service or any command-line, plotting or progress crate: it adds nothing to the client's
//! dependency tree but `cbindgen` for the header check, a dev-dependency.
//!
//! Rules the C side can rely on:
//! - every function returns a `tdr_error`; none panics across the boundary (a caught panic is
//!   `TDR_ERR_INTERNAL`), none blocks longer than its timeout;
//! - objects are handles, not pointers: a closed or foreign handle is an error code, never a
//!   use of freed memory; each handle belongs to the thread that opened it;
//! - NULL pointers, misaligned pointers, non-UTF-8 strings and too-small path buffers are
//!   reported; nothing is written through a pointer on a failed argument check;
//! - after a client is opened, asking, tracking, polling updates, status and snapshot views do
//!   not allocate (only failures do, to describe themselves).
//!
//! The `unsafe` code is all in `api.rs` (the `extern "C"` functions and their pointer checks);
//! everything else denies it.

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod api;
mod client;
mod error;
mod registry;
mod snapshot;
pub mod types;

pub use types::*;
