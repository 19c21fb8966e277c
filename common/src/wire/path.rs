//! A fixed-capacity list of node ids, the path part of route answers and replan updates.

use iceoryx2::prelude::ZeroCopySend;

/// Most nodes a [`PathList`] carries. 2048 covers every shortest path on the networks in
/// `data/` with room to spare (a path visits each node at most once, and the longest
/// cross-network paths on `cal` are a few hundred nodes) while keeping a route answer at 8 KiB.
/// A longer path is **truncated**: the first `MAX_PATH_NODES` nodes are sent, `len` is
/// `MAX_PATH_NODES`, `total_len` is the real node count, and the answer carries
/// [`crate::wire::response::flags::PATH_TRUNCATED`]. Arrival and travel time are always those of
/// the full path.
pub const MAX_PATH_NODES: usize = 2048;

/// `len` valid node ids in `nodes[..len]`; the rest of the array is zero.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[type_name("tdroute::PathList")]
pub struct PathList {
    /// Number of valid entries in `nodes` (<= [`MAX_PATH_NODES`]).
    pub len: u32,
    /// Node count of the whole path; larger than `len` only when the path was truncated.
    pub total_len: u32,
    /// Node ids from the source to the target, source first.
    pub nodes: [u32; MAX_PATH_NODES],
}

const _: () = assert!(std::mem::size_of::<PathList>() == 8 + 4 * MAX_PATH_NODES);
const _: () = assert!(std::mem::align_of::<PathList>() == 4);

impl Default for PathList {
    fn default() -> Self {
        PathList {
            len: 0,
            total_len: 0,
            nodes: [0; MAX_PATH_NODES],
        }
    }
}

impl PathList {
    /// Stores `path`, truncating to [`MAX_PATH_NODES`]; returns whether it was truncated.
    pub fn set(&mut self, path: &[u32]) -> bool {
        let n = path.len().min(MAX_PATH_NODES);
        self.nodes[..n].copy_from_slice(&path[..n]);
        self.nodes[n..self.len.max(n as u32) as usize].fill(0);
        self.len = n as u32;
        self.total_len = path.len().min(u32::MAX as usize) as u32;
        path.len() > MAX_PATH_NODES
    }

    /// The valid node ids.
    pub fn as_slice(&self) -> &[u32] {
        &self.nodes[..(self.len as usize).min(MAX_PATH_NODES)]
    }

    /// Whether nodes were cut off.
    pub fn is_truncated(&self) -> bool {
        self.total_len > self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_keeps_short_paths_and_truncates_long_ones() {
        let mut p = PathList::default();
        assert!(!p.set(&[5, 7, 9]));
        assert_eq!(p.as_slice(), &[5, 7, 9]);
        assert!(!p.is_truncated());
        let long: Vec<u32> = (0..MAX_PATH_NODES as u32 + 10).collect();
        assert!(p.set(&long));
        assert_eq!(p.as_slice(), &long[..MAX_PATH_NODES]);
        assert_eq!(p.total_len as usize, MAX_PATH_NODES + 10);
        assert!(p.is_truncated());
        // Shrinking again clears the tail so the bytes on the wire do not leak an old path.
        assert!(!p.set(&[1]));
        assert_eq!(p.as_slice(), &[1]);
        assert!(p.nodes[1..].iter().all(|&v| v == 0));
    }
}
