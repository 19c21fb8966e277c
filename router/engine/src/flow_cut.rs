//! The smallest vertex separator between the two ends of a part (a max flow), which
//! `dissection.rs` takes instead of its straight-line cut when it is smaller.
//!
//! Why: the straight cut through a part crosses every road on its line, and one side's
//! endpoints of those roads become the separator; a separator may instead bend around the
//! part's sparse places. Given the part's nodes sorted along a direction, the first ones as
//! sources and the last ones as sinks, the fewest nodes whose removal disconnects the two
//! (Menger: the most node-disjoint paths between them) is what inertial flow computes (Schild
//! and Sommer; InertialFlowCutter, Gottesbüren et al., refines it further). Here: unit node
//! capacities, one breadth-first augmenting path at a time (each adds one path), stopped as
//! soon as the flow reaches the size the caller already has, so a part costs at most that
//! many searches of it. The answer only changes the order's quality, never a distance.
//!
//! The flow network is the part with each node split in an entry and an exit state joined by
//! an edge of capacity one, and each road an edge of unbounded capacity from one node's exit
//! to the other's entry, both ways; sources and sinks are not split (unbounded).

use crate::chains::NONE;

/// An undirected graph in CSR form: `adj[first[v]..first[v + 1]]` are `v`'s neighbours (no
/// loops; each road in both lists).
#[derive(Clone, Copy)]
pub(crate) struct Roads<'a> {
    pub first: &'a [u32],
    pub adj: &'a [u32],
}

/// Where a node of the part ends up after a [`FlowCut::cut`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    Left,
    Separator,
    Right,
}

/// A node's role in the part being cut.
pub(crate) const OUTSIDE: u8 = 0;
pub(crate) const SOURCE: u8 = 1;
pub(crate) const MIDDLE: u8 = 2;
pub(crate) const SINK: u8 = 3;

/// Buffers of the flow, sized for the whole graph once and reused for every part.
pub(crate) struct FlowCut {
    /// Per adjacency entry: the entry of the same road in the neighbour's list (`NONE` if the
    /// lists do not pair up, then the entry carries no flow).
    rev: Vec<u32>,
    /// Per adjacency entry `u -> w`: the units on the road from `u`'s exit to `w`'s entry
    /// (the other direction is the reverse entry's own edge of the split network).
    flow: Vec<u32>,
    /// Per node: one unit of flow passes through it.
    through: Vec<bool>,
    /// Per state (`2 v` entry, `2 v + 1` exit): reached by the last search iff `seen == stamp`,
    /// with the state and entry it was reached from.
    seen: Vec<u32>,
    parent: Vec<(u32, u32)>,
    stamp: u32,
    queue: Vec<u32>,
}

impl FlowCut {
    /// Buffers for `g` (pairs each adjacency entry with its reverse).
    pub fn new(g: Roads) -> Self {
        let n = g.first.len() - 1;
        let m = g.adj.len();
        // (lower end, higher end, from the lower end, entry): grouped by road, the entries of
        // one road from each side in the same order.
        let mut items: Vec<(u32, u32, bool, u32)> = Vec::with_capacity(m);
        for u in 0..n {
            for e in g.first[u] as usize..g.first[u + 1] as usize {
                let (u, w) = (u as u32, g.adj[e]);
                items.push((u.min(w), u.max(w), u < w, e as u32));
            }
        }
        items.sort_unstable();
        let mut rev = vec![NONE; m];
        let mut i = 0;
        while i < items.len() {
            let (a, b) = (items[i].0, items[i].1);
            let mut j = i;
            while j < items.len() && (items[j].0, items[j].1) == (a, b) {
                j += 1;
            }
            // items[i..j]: from the higher end first (false < true), then from the lower.
            let group = &items[i..j];
            let split = group.partition_point(|x| !x.2);
            let (from_hi, from_lo) = group.split_at(split);
            for (x, y) in from_hi.iter().zip(from_lo) {
                rev[x.3 as usize] = y.3;
                rev[y.3 as usize] = x.3;
            }
            i = j;
        }
        FlowCut {
            rev,
            flow: vec![0; m],
            through: vec![false; n],
            seen: vec![0; 2 * n],
            parent: vec![(NONE, NONE); 2 * n],
            stamp: 0,
            queue: Vec::new(),
        }
    }

    /// The smallest vertex separator of `part` (roles in `role`, per node of the graph)
    /// between its sources and sinks, if it has fewer than `limit` nodes ([`Self::side`] then
    /// tells each node's side).
    pub fn cut(&mut self, g: Roads, part: &[u32], role: &[u8], limit: usize) -> Option<Vec<u32>> {
        for &v in part {
            self.through[v as usize] = false;
            let es = g.first[v as usize] as usize..g.first[v as usize + 1] as usize;
            self.flow[es].fill(0);
        }
        let mut paths = 0;
        while let Some(end) = self.search(g, part, role) {
            paths += 1;
            if paths >= limit {
                return None;
            }
            self.augment(end);
        }
        // The last search's reach: a middle node whose entry was reached and exit not is
        // cut (the unit through it is saturated).
        let sep = part
            .iter()
            .copied()
            .filter(|&v| {
                role[v as usize] == MIDDLE && self.reached(2 * v) && !self.reached(2 * v + 1)
            })
            .collect();
        Some(sep)
    }

    /// Where node `v` of the part (with role `role`) lies after the last [`Self::cut`] that
    /// returned a separator.
    pub fn side(&self, v: u32, role: u8) -> Side {
        match role {
            SOURCE => Side::Left,
            MIDDLE if self.reached(2 * v + 1) => Side::Left,
            MIDDLE if self.reached(2 * v) => Side::Separator,
            _ => Side::Right,
        }
    }

    fn reached(&self, state: u32) -> bool {
        self.seen[state as usize] == self.stamp
    }

    fn visit(&mut self, state: u32, from: u32, entry: u32) {
        if self.seen[state as usize] != self.stamp {
            self.seen[state as usize] = self.stamp;
            self.parent[state as usize] = (from, entry);
            self.queue.push(state);
        }
    }

    /// One breadth-first search for an augmenting path from the sources: the sink entry
    /// state that ends it (its parent the road into the sink), `None` if there is none.
    fn search(&mut self, g: Roads, part: &[u32], role: &[u8]) -> Option<u32> {
        self.stamp = self.stamp.wrapping_add(1);
        if self.stamp == 0 {
            self.seen.fill(0);
            self.stamp = 1;
        }
        self.queue.clear();
        // The sources' exits (a source is not split: its entry is never needed).
        for &v in part {
            if role[v as usize] == SOURCE {
                self.visit(2 * v + 1, NONE, NONE);
            }
        }
        let mut head = 0;
        while head < self.queue.len() {
            let s = self.queue[head];
            head += 1;
            let v = s / 2;
            let es = g.first[v as usize] as usize..g.first[v as usize + 1] as usize;
            if s % 2 == 1 {
                // Exit: along every road to a neighbour's entry (unbounded), and back
                // through the node if a unit passes it.
                for e in es {
                    let w = g.adj[e];
                    let rw = role[w as usize];
                    if rw == OUTSIDE || rw == SOURCE || self.rev[e] == NONE {
                        continue;
                    }
                    if rw == SINK {
                        self.parent[2 * w as usize] = (s, e as u32);
                        return Some(2 * w);
                    }
                    self.visit(2 * w, s, e as u32);
                }
                if role[v as usize] == MIDDLE && self.through[v as usize] {
                    self.visit(2 * v, s, NONE);
                }
            } else if !self.through[v as usize] {
                // Entry of a free node: through it.
                self.visit(2 * v + 1, s, NONE);
            } else {
                // Entry of a used node: back along the road its unit came in on.
                for f in es {
                    let (u, e) = (g.adj[f], self.rev[f]);
                    if e != NONE && self.flow[e as usize] > 0 && role[u as usize] == MIDDLE {
                        self.visit(2 * u + 1, s, e);
                    }
                }
            }
        }
        None
    }

    /// Pushes one unit along the path ending at `end` (see [`Self::search`]).
    fn augment(&mut self, end: u32) {
        let mut s = end;
        loop {
            let (from, e) = self.parent[s as usize];
            if from == NONE {
                return;
            }
            if e == NONE {
                // Through a node: forward (entry to exit) or back (exit to entry).
                self.through[(s / 2) as usize] = s % 2 == 1;
            } else if s.is_multiple_of(2) {
                // Along road `e` (an exit to an entry).
                self.flow[e as usize] += 1;
            } else {
                // Back against road `e`'s unit (an entry to the exit it came from).
                self.flow[e as usize] -= 1;
            }
            s = from;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Whether some sink is reachable from the sources without entering `removed` (nodes of
    /// the part only).
    fn connected(g: Roads, role: &[u8], removed: &[bool]) -> bool {
        let n = role.len();
        let mut seen = vec![false; n];
        let mut stack: Vec<usize> = (0..n).filter(|&v| role[v] == SOURCE).collect();
        for &v in &stack {
            seen[v] = true;
        }
        while let Some(v) = stack.pop() {
            if role[v] == SINK {
                return true;
            }
            for &w in &g.adj[g.first[v] as usize..g.first[v + 1] as usize] {
                let w = w as usize;
                if role[w] != OUTSIDE && !removed[w] && !seen[w] {
                    seen[w] = true;
                    stack.push(w);
                }
            }
        }
        false
    }

    /// On random graphs (parallel roads, isolated nodes, sources next to sinks), the cut
    /// separates the sources from the sinks, no road joins its two sides, and it is as small
    /// as the smallest separator found by trying every set of middle nodes by size; with
    /// `limit` at that size it gives up.
    #[test]
    fn the_cut_is_a_smallest_separator() {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut cut_some = 0;
        for case in 0..1000 {
            let n = rng.gen_range(2..14);
            let mut lists = vec![Vec::new(); n];
            for _ in 0..rng.gen_range(0..4 * n) {
                let (u, v) = (rng.gen_range(0..n), rng.gen_range(0..n));
                if u != v {
                    lists[u].push(v as u32);
                    lists[v].push(u as u32);
                }
            }
            let mut first = vec![0u32];
            let mut adj = Vec::new();
            for l in &lists {
                adj.extend_from_slice(l);
                first.push(adj.len() as u32);
            }
            let g = Roads {
                first: &first,
                adj: &adj,
            };
            let role: Vec<u8> = (0..n)
                .map(|_| [OUTSIDE, SOURCE, MIDDLE, MIDDLE, SINK][rng.gen_range(0..5)])
                .collect();
            let part: Vec<u32> = (0..n as u32)
                .filter(|&v| role[v as usize] != OUTSIDE)
                .collect();
            let middle: Vec<usize> = (0..n).filter(|&v| role[v] == MIDDLE).collect();
            // The smallest separator by brute force (`None`: sources next to sinks).
            let mut best = None;
            for mask in 0u32..1 << middle.len() {
                let k = mask.count_ones() as usize;
                if best.is_some_and(|b| k >= b) {
                    continue;
                }
                let mut removed = vec![false; n];
                for (i, &v) in middle.iter().enumerate() {
                    removed[v] = mask >> i & 1 == 1;
                }
                if !connected(g, &role, &removed) {
                    best = Some(k);
                }
            }
            let mut fc = FlowCut::new(g);
            let got = fc.cut(g, &part, &role, n + 1);
            match (best, got) {
                (None, got) => assert!(got.is_none(), "case {case}: no separator exists"),
                (Some(b), None) => panic!("case {case}: a separator of {b} exists"),
                (Some(b), Some(sep)) => {
                    assert_eq!(sep.len(), b, "case {case}: {sep:?}");
                    cut_some += usize::from(b > 0);
                    let mut removed = vec![false; n];
                    for &v in &sep {
                        assert_eq!(fc.side(v, role[v as usize]), Side::Separator);
                        removed[v as usize] = true;
                    }
                    assert!(!connected(g, &role, &removed), "case {case}: not separated");
                    for &v in &part {
                        let sv = fc.side(v, role[v as usize]);
                        for &w in &adj[first[v as usize] as usize..first[v as usize + 1] as usize] {
                            if role[w as usize] != OUTSIDE {
                                let sw = fc.side(w, role[w as usize]);
                                assert!(
                                    !matches!((sv, sw), (Side::Left, Side::Right)),
                                    "case {case}: road {v}-{w} joins the sides"
                                );
                            }
                        }
                    }
                    if b > 0 {
                        assert!(fc.cut(g, &part, &role, b).is_none(), "case {case}: limit");
                    }
                }
            }
        }
        assert!(cut_some > 50, "{cut_some}");
    }
}
