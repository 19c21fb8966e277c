//! Handles instead of pointers: every open object lives in a table of the thread that opened
//! it, and C holds a 64-bit handle (thread tag, generation, slot). A closed, never-opened or
//! foreign handle is then an error code, never a read of freed memory, and an object is never
//! touched from another thread (iceoryx2 ports are single-threaded).
//!
//! Handle bits: 63..48 the owning thread's tag (never 0), 47..32 the slot's generation (bumped
//! on every close, so an old handle to a reused slot is refused), 31..0 the slot index + 1.

use std::cell::RefCell;
use std::sync::atomic::{AtomicU16, Ordering};

use crate::types::tdr_error;

static NEXT_TAG: AtomicU16 = AtomicU16::new(1);

thread_local! {
    /// This thread's tag, assigned on first use (wraps after 65,535 threads; a tag is only
    /// compared against handles, so a wrapped tag at worst reports a foreign handle as closed).
    static TAG: u16 = loop {
        let t = NEXT_TAG.fetch_add(1, Ordering::Relaxed);
        if t != 0 {
            break t;
        }
    };
}

/// This thread's tag.
fn this_tag() -> u16 {
    TAG.with(|t| *t)
}

struct Slot<T> {
    generation: u16,
    value: Option<T>,
}

/// One kind of object's table, kept per thread (see `thread_local!` uses in `api.rs`).
pub struct Table<T> {
    slots: Vec<Slot<T>>,
}

impl<T> Default for Table<T> {
    fn default() -> Self {
        Table { slots: Vec::new() }
    }
}

impl<T> Table<T> {
    /// Stores `value` and returns its handle.
    pub fn insert(&mut self, value: T) -> u64 {
        let index = match self.slots.iter().position(|s| s.value.is_none()) {
            Some(i) => i,
            None => {
                self.slots.push(Slot {
                    generation: 0,
                    value: None,
                });
                self.slots.len() - 1
            }
        };
        let slot = &mut self.slots[index];
        slot.value = Some(value);
        encode(this_tag(), slot.generation, index)
    }

    /// The object of `handle`, or why there is none.
    pub fn get(&mut self, handle: u64) -> Result<&mut T, tdr_error> {
        let index = self.check(handle)?;
        self.slots[index]
            .value
            .as_mut()
            .ok_or(tdr_error::TDR_ERR_BAD_HANDLE)
    }

    /// Takes the object of `handle` out (to drop it); the slot's generation moves on.
    pub fn remove(&mut self, handle: u64) -> Result<T, tdr_error> {
        let index = self.check(handle)?;
        let slot = &mut self.slots[index];
        let value = slot.value.take().ok_or(tdr_error::TDR_ERR_BAD_HANDLE)?;
        slot.generation = slot.generation.wrapping_add(1);
        Ok(value)
    }

    fn check(&self, handle: u64) -> Result<usize, tdr_error> {
        if handle == 0 {
            return Err(tdr_error::TDR_ERR_INVALID_ARGUMENT);
        }
        let (tag, generation, index) = decode(handle);
        if tag != this_tag() {
            return Err(tdr_error::TDR_ERR_WRONG_THREAD);
        }
        match self.slots.get(index) {
            Some(s) if s.generation == generation && s.value.is_some() => Ok(index),
            _ => Err(tdr_error::TDR_ERR_BAD_HANDLE),
        }
    }
}

/// A table of this thread, for `thread_local!`.
pub type Local<T> = RefCell<Table<T>>;

fn encode(tag: u16, generation: u16, index: usize) -> u64 {
    (u64::from(tag) << 48) | (u64::from(generation) << 32) | (index as u64 + 1)
}

fn decode(handle: u64) -> (u16, u16, usize) {
    let tag = (handle >> 48) as u16;
    let generation = (handle >> 32) as u16;
    let index = (handle & 0xFFFF_FFFF) as usize;
    (tag, generation, index.wrapping_sub(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_reused_and_foreign_handles_are_refused() {
        let mut t = Table::<u32>::default();
        let a = t.insert(7);
        assert_eq!(*t.get(a).unwrap(), 7);
        assert_eq!(t.remove(a), Ok(7));
        assert_eq!(t.get(a).err(), Some(tdr_error::TDR_ERR_BAD_HANDLE));
        assert_eq!(t.remove(a).err(), Some(tdr_error::TDR_ERR_BAD_HANDLE));
        // The slot is reused under a new generation: the old handle stays refused.
        let b = t.insert(8);
        assert_ne!(a, b);
        assert_eq!(t.get(a).err(), Some(tdr_error::TDR_ERR_BAD_HANDLE));
        assert_eq!(*t.get(b).unwrap(), 8);
        assert_eq!(t.get(0).err(), Some(tdr_error::TDR_ERR_INVALID_ARGUMENT));
        assert_eq!(t.get(b + 5).err(), Some(tdr_error::TDR_ERR_BAD_HANDLE));
        // Another thread's handle (another tag).
        let foreign = std::thread::spawn(|| Table::<u32>::default().insert(1))
            .join()
            .unwrap();
        assert_eq!(t.get(foreign).err(), Some(tdr_error::TDR_ERR_WRONG_THREAD));
    }
}
