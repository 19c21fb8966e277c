//! A compact binary min-heap of `(key, node)` with lazy deletion.
//!
//! Lazy deletion (push again on improvement, skip outdated entries on pop) is what Algorithm 1
//! does literally, and it is fast for label setting too. The vector is kept between queries, so
//! after warm-up a query never allocates.

/// The queue of every Dijkstra loop of the engine: `(key, node)` entries, smallest key first.
/// Growable, not fixed-capacity: it grows to the largest frontier seen and keeps that room.
#[derive(Debug, Default, Clone)]
pub struct MinHeap {
    items: Vec<(f64, u32)>,
}

impl MinHeap {
    /// Empties the heap, keeping its room (so the next query allocates nothing).
    pub fn clear(&mut self) {
        self.items.clear();
    }
    /// Whether no entry is queued.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
    /// Entries queued (outdated ones included: deletion is lazy).
    pub fn len(&self) -> usize {
        self.items.len()
    }
    /// Entries it can hold without allocating.
    pub fn capacity(&self) -> usize {
        self.items.capacity()
    }

    /// The smallest key, if any.
    pub fn peek_key(&self) -> Option<f64> {
        self.items.first().map(|e| e.0)
    }

    /// Queues `node` with `key` (a node may be queued several times; see the module doc).
    #[inline]
    pub fn push(&mut self, key: f64, node: u32) {
        let mut i = self.items.len();
        self.items.push((key, node));
        while i > 0 {
            let parent = (i - 1) / 2;
            if self.items[parent].0 <= key {
                break;
            }
            self.items[i] = self.items[parent];
            i = parent;
        }
        self.items[i] = (key, node);
    }

    /// Takes an entry with the smallest key out, if any.
    #[inline]
    pub fn pop(&mut self) -> Option<(f64, u32)> {
        let last = self.items.pop()?;
        if self.items.is_empty() {
            return Some(last);
        }
        let top = self.items[0];
        let n = self.items.len();
        let mut i = 0;
        loop {
            let l = 2 * i + 1;
            if l >= n {
                break;
            }
            let r = l + 1;
            let c = if r < n && self.items[r].0 < self.items[l].0 {
                r
            } else {
                l
            };
            if self.items[c].0 >= last.0 {
                break;
            }
            self.items[i] = self.items[c];
            i = c;
        }
        self.items[i] = last;
        Some(top)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn pops_in_key_order() {
        let mut h = MinHeap::default();
        let keys = [5.0, 1.0, 9.0, 3.0, 3.0, 0.5, 7.0, 2.0];
        for (i, &k) in keys.iter().enumerate() {
            h.push(k, i as u32);
        }
        let mut out = Vec::new();
        while let Some((k, _)) = h.pop() {
            out.push(k);
        }
        let mut sorted = keys.to_vec();
        sorted.sort_by(f64::total_cmp);
        assert_eq!(out, sorted);
    }
}
