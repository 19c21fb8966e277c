//! One wait primitive for the process loops: a WaitSet over listeners plus an optional
//! deadline (no busy polling).
//!
//! One of the crate's unsafe modules (see the crate docs): the attachment guards borrow the
//! WaitSet that lives beside them in the same struct.
#![warn(missing_docs)]
#![allow(unsafe_code)]

use std::ptr::NonNull;
use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;

use super::wakeup::{Attachable, WakeReceiver};
use super::IpcError;

/// Why [`Waiter::wait`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// At least one attached listener fired; the bits of `fired` say which (attachment order).
    Events {
        /// Bit `i`: listener `i` (in attachment order) fired.
        fired: u32,
    },
    /// The timeout passed with no event.
    Timeout,
    /// SIGINT or SIGTERM arrived: shut down. iceoryx2 installs handlers for both, so a process
    /// that ignores this result can no longer be stopped with Ctrl-C or `kill`/`timeout`.
    Shutdown,
}

/// A WaitSet with up to 32 listeners attached in order; `wait(timeout)` blocks until one of
/// them is notified, the timeout passes, or a termination signal arrives.
///
/// The caller keeps the listeners (they are borrowed for the waiter's lifetime) and, after an
/// `Events` wake-up, drains every fired one and receives all pending data: events coalesce.
///
/// Note: iceoryx2 0.10's `wait_and_process_once_with_timeout` collects the triggered file
/// descriptors in a `Vec` it allocates on each wake-up with events; a loop that must be
/// allocation-free cannot use a WaitSet (a single `Listener::timed_wait` does not allocate).
pub struct Waiter<'l> {
    /// Borrow `*waitset` (their `'static` is nominal: they never leave this struct, and
    /// [`Drop`] drops them before it frees the WaitSet).
    guards: Vec<WaitSetGuard<'static, 'l, ipc::Service>>,
    /// From `Box::leak`, freed in [`Drop`] (`Box::from_raw`). A raw pointer rather than a
    /// `Box`: moving a `Box` asserts unique access to its contents, which would invalidate the
    /// guards' shared borrows of it; moving a raw pointer asserts nothing, and the WaitSet
    /// itself never moves.
    waitset: NonNull<WaitSet<ipc::Service>>,
}

impl Drop for Waiter<'_> {
    fn drop(&mut self) {
        // Every borrow of the WaitSet ends here, before it is freed.
        self.guards.clear();
        // SAFETY: `waitset` came from `Box::leak` in `attach_all` and is freed only here,
        // once; no guard (the only borrowers) is left.
        drop(unsafe { Box::from_raw(self.waitset.as_ptr()) });
    }
}

impl<'l> Waiter<'l> {
    /// A waiter on `listeners` (1 to 32): bit `i` of [`Wake::Events`] is `listeners[i]`.
    pub fn new(listeners: &[&'l Listener<ipc::Service>]) -> Result<Self, IpcError> {
        let mut all: [Option<&'l dyn Attachable>; 32] = [None; 32];
        for (a, l) in all.iter_mut().zip(listeners) {
            *a = Some(*l);
        }
        Self::attach_all(&all[..listeners.len().min(32)], listeners.len())
    }

    /// Like [`Self::new`] (0 to 31 listeners), plus `wake` attached last: its bit in `fired` is
    /// `1 << listeners.len()`. Threads of this process wake the waiter through the paired
    /// [`super::wakeup::WakeSender`]; the caller drains `wake` after such a wake-up.
    pub fn with_wakeup(
        listeners: &[&'l Listener<ipc::Service>],
        wake: &'l WakeReceiver,
    ) -> Result<Self, IpcError> {
        let mut all: [Option<&'l dyn Attachable>; 32] = [None; 32];
        let n = listeners.len();
        if n >= 32 {
            return Err(IpcError::Wait(format!(
                "need 1..=31 listeners besides the wake-up, got {n}"
            )));
        }
        for (a, l) in all.iter_mut().zip(listeners) {
            *a = Some(*l);
        }
        all[n] = Some(wake);
        Self::attach_all(&all[..n + 1], n + 1)
    }

    /// `n_listeners` is what the caller asked for (checked here, so `new(&[])` is refused).
    fn attach_all(
        items: &[Option<&'l dyn Attachable>],
        n_listeners: usize,
    ) -> Result<Self, IpcError> {
        if n_listeners == 0 || n_listeners > 32 {
            return Err(IpcError::Wait(format!(
                "need 1..=32 listeners, got {n_listeners}"
            )));
        }
        let waitset = WaitSetBuilder::new()
            .create::<ipc::Service>()
            .map_err(|e| IpcError::Wait(format!("create WaitSet: {e:?}")))?;
        // Built before the first attachment, so an error below frees the WaitSet (Drop).
        let mut waiter = Waiter {
            guards: Vec::with_capacity(items.len()),
            waitset: NonNull::from(Box::leak(Box::new(waitset))),
        };
        // SAFETY: the pointer is valid until `Drop` frees it, which first drops every guard,
        // and nothing mutates the WaitSet; so a shared borrow of it that only the guards keep
        // (never handed out of this struct) is valid for as long as any guard exists.
        let ws: &'static WaitSet<ipc::Service> = unsafe { waiter.waitset.as_ref() };
        for a in items.iter().flatten() {
            let guard = ws
                .attach_notification(*a)
                .map_err(|e| IpcError::Wait(format!("attach listener: {e:?}")))?;
            waiter.guards.push(guard);
        }
        Ok(waiter)
    }

    fn waitset(&self) -> &WaitSet<ipc::Service> {
        // SAFETY: valid from `attach_all` until `Drop` (see the field), and only ever borrowed
        // shared.
        unsafe { self.waitset.as_ref() }
    }

    /// Blocks until an event, the timeout (`None`: wait forever) or a termination signal.
    pub fn wait(&self, timeout: Option<Duration>) -> Result<Wake, IpcError> {
        let mut fired = 0u32;
        let guards = &self.guards;
        let on_event = |id: WaitSetAttachmentId<ipc::Service>| {
            for (i, g) in guards.iter().enumerate() {
                if id.has_event_from(g) {
                    fired |= 1 << i;
                }
            }
            CallbackProgression::Continue
        };
        let r = self
            .waitset()
            .wait_and_process_once_with_timeout(on_event, timeout.unwrap_or(Duration::MAX))
            .map_err(|e| IpcError::Wait(format!("{e:?}")))?;
        Ok(match r {
            WaitSetRunResult::TerminationRequest | WaitSetRunResult::Interrupt => Wake::Shutdown,
            _ if fired != 0 => Wake::Events { fired },
            _ => Wake::Timeout,
        })
    }
}
