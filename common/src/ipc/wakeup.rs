//! A wake-up that threads of this process send to a [`super::Waiter`]: a Unix socket pair
//! (iceoryx2's own `StreamingSocket`), whose receiving end the WaitSet watches like a
//! listener.
//!
//! Why not an iceoryx2 `Notifier`: it would need an event service in shared memory just to
//! talk to ourselves, and iceoryx2 0.10 ports of `ipc::Service` are not meant to be shared
//! between threads. The WaitSet documents that anything implementing
//! `SynchronousMultiplexing` can be attached (`iceoryx2::waitset` module doc); iceoryx2-bb-posix
//! implements it for `StreamingSocket`. The pair is non-blocking: a wake-up never blocks the
//! sender (a full socket buffer already means a wake-up is pending), and draining never
//! blocks the receiver. Neither side allocates.
#![warn(missing_docs)]

use std::fmt::Debug;

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::ipc;
use iceoryx2_bb_posix::file_descriptor_set::SynchronousMultiplexing;
use iceoryx2_bb_posix::socket_pair::StreamingSocket;

use super::IpcError;

/// Something a [`super::Waiter`] can wait on.
pub trait Attachable: SynchronousMultiplexing + Debug {}
impl Attachable for Listener<ipc::Service> {}
impl Attachable for WakeReceiver {}

/// The sending end: `wake()` from any thread (it is `Send`; share it behind a lock).
#[derive(Debug)]
pub struct WakeSender(StreamingSocket);

/// The receiving end, attached to a [`super::Waiter`] with [`super::Waiter::with_wakeup`].
#[derive(Debug)]
pub struct WakeReceiver(StreamingSocket);

/// A connected sender/receiver pair.
pub fn wake_pair() -> Result<(WakeSender, WakeReceiver), IpcError> {
    let (a, b) = StreamingSocket::create_pair()
        .map_err(|e| IpcError::Wait(format!("create wake-up socket pair: {e:?}")))?;
    Ok((WakeSender(a), WakeReceiver(b)))
}

impl WakeSender {
    /// Makes the receiver readable (its waiter wakes). Never blocks; errors are ignored
    /// because the only one possible here, a full buffer, means a wake-up is already pending.
    pub fn wake(&self) {
        let _ = self.0.try_send(&[1]);
    }
}

impl WakeReceiver {
    /// Consumes every pending wake-up without blocking; returns how many there were.
    pub fn drain(&self) -> usize {
        let mut buf = [0u8; 64];
        let mut n = 0;
        while let Ok(k @ 1..) = self.0.try_receive(&mut buf) {
            n += k;
        }
        n
    }
}

impl iceoryx2_bb_posix::file_descriptor::FileDescriptorBased for WakeReceiver {
    fn file_descriptor(&self) -> &iceoryx2_bb_posix::file_descriptor::FileDescriptor {
        self.0.file_descriptor()
    }
}
impl SynchronousMultiplexing for WakeReceiver {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wakes_drain_and_never_block() {
        let (tx, rx) = wake_pair().unwrap();
        assert_eq!(rx.drain(), 0, "nothing pending");
        std::thread::spawn(move || {
            for _ in 0..3 {
                tx.wake();
            }
        })
        .join()
        .unwrap();
        assert_eq!(rx.drain(), 3);
        assert_eq!(rx.drain(), 0);
    }

    /// A WaitSet wakes on a wake-up sent from another thread, and not before.
    #[test]
    fn a_waiter_wakes_on_a_thread_s_wake_up() {
        use super::super::{Waiter, Wake};
        use std::time::{Duration, Instant};
        let (tx, rx) = wake_pair().unwrap();
        let waiter = Waiter::with_wakeup(&[], &rx).unwrap();
        assert_eq!(
            waiter.wait(Some(Duration::from_millis(20))).unwrap(),
            Wake::Timeout
        );
        let t = Instant::now();
        let h = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            tx.wake();
            tx
        });
        let w = waiter.wait(Some(Duration::from_secs(30))).unwrap();
        assert_eq!(w, Wake::Events { fired: 1 });
        assert!(t.elapsed() < Duration::from_secs(30));
        assert_eq!(rx.drain(), 1);
        drop(h.join().unwrap());
    }
}
