//! Chains contracted into shortcuts, built once per network.
//!
//! Most of a road network's nodes only continue a road: on cal about 19,000 of 21,048 nodes have
//! two neighbours and nothing else. A search that labels every one of them spends most of its
//! time there, so here each maximal run of them is precomputed as one **chain**.
//!
//! A node is **interior** if it has exactly two distinct neighbours `p` and `q`, no self loop, at
//! most one arc each way to each of them, and a way on for every way in (`p -> x` exists iff
//! `x -> q` does, and `q -> x` iff `x -> p`). Then a vehicle entering it can only go on to the
//! other neighbour (a U-turn returns later under FIFO), so its route is fixed until the next
//! non-interior (**core**) node. A chain is the arcs from a core node through interior nodes to
//! the next core node; every arc touching an interior node lies on exactly one chain, except on a
//! closed ring of interior nodes, which no core node reaches.
//!
//! A label-setting search relaxes a chain as one time-dependent arc (a composition of FIFO arc
//! functions, itself FIFO, so Dijkstra stays exact) and labels only its end. Evaluating it
//! still walks the arcs while the vehicle is inside the snapshot's horizon; past the start of the
//! last slot every arc costs its last-slot value (the snapshot contract: the last value holds),
//! so the rest of the chain is one addition of a per-snapshot suffix sum
//! ([`crate::PreparedSnapshot`] keeps them). The same sums make the **core graph** (core nodes,
//! arcs between them, chains; `core_graph.rs`) on which the per-snapshot landmarks are built
//! (`horizon.rs`).

use tdroute_common::RoadNetwork;

use crate::cost::ArcCost;
use crate::landmarks::ReverseGraph;

/// "No chain" in the per-arc and per-node tables.
pub(crate) const NONE: u32 = u32::MAX;

/// Every chain of a network.
#[derive(Debug, Default)]
pub(crate) struct Chains {
    /// Per node: interior (see the module doc).
    pub interior: Vec<bool>,
    /// For each arc: the chain it is the first arc of, or [`NONE`].
    pub start_of: Vec<u32>,
    /// For each arc: the chain it is the last arc of, or [`NONE`].
    pub end_of: Vec<u32>,
    /// Chain `c`'s arcs, in driving order: `arcs[first[c]..first[c + 1]]`.
    pub first: Vec<u32>,
    pub arcs: Vec<u32>,
    /// Chain `c`'s first and last node (core nodes).
    pub start: Vec<u32>,
    pub end: Vec<u32>,
    /// The chains running through each interior node:
    /// `through[through_first[v]..through_first[v + 1]]`. A query to such a node must not
    /// jump over it, so it walks these chains node by node.
    pub through_first: Vec<u32>,
    pub through: Vec<u32>,
}

impl Chains {
    /// Finds the interior nodes and the chains leaving every core node.
    pub fn build(net: &RoadNetwork, rev: &ReverseGraph) -> Self {
        let (n, m) = (net.n_nodes(), net.n_arcs());
        let mut ch = Chains {
            interior: vec![false; n],
            start_of: vec![NONE; m],
            end_of: vec![NONE; m],
            first: vec![0],
            through_first: vec![0; n + 1],
            ..Chains::default()
        };
        if m >= (u32::MAX / 2) as usize {
            // The search tells arcs and chains apart by `pred < n_arcs`; so many arcs never
            // fit in memory anyway, but stay correct: no chains.
            return ch;
        }
        for x in 0..n as u32 {
            ch.interior[x as usize] = is_interior(net, rev, x);
        }
        // The way on from interior `x` entered by `arc`: its only out-arc not back to the tail.
        let next = |arc: usize| {
            let (from, x) = (net.tail(arc), net.head(arc));
            net.out_arcs(x)
                .find(|&b| net.head(b) != from)
                .expect("an interior node has a way on for every way in")
        };
        let mut on: Vec<(u32, u32)> = Vec::new(); // (interior node, chain) pairs
        for a in 0..m {
            if ch.interior[net.tail(a) as usize] || !ch.interior[net.head(a) as usize] {
                continue;
            }
            let c = ch.end.len() as u32;
            let mut cur = a;
            ch.arcs.push(cur as u32);
            while ch.interior[net.head(cur) as usize] {
                on.push((net.head(cur), c));
                cur = next(cur);
                ch.arcs.push(cur as u32);
                debug_assert!(ch.arcs.len() <= m, "a chain from a core node ends at one");
            }
            ch.start_of[a] = c;
            ch.end_of[cur] = c;
            ch.first.push(ch.arcs.len() as u32);
            ch.start.push(net.tail(a));
            ch.end.push(net.head(cur));
        }
        on.sort_unstable();
        for &(v, _) in &on {
            ch.through_first[v as usize + 1] += 1;
        }
        for v in 0..n {
            ch.through_first[v + 1] += ch.through_first[v];
        }
        ch.through = on.iter().map(|&(_, c)| c).collect();
        ch
    }

    pub fn len(&self) -> usize {
        self.end.len()
    }

    /// Chain `c`'s arcs in driving order.
    #[inline]
    pub fn arcs_of(&self, c: u32) -> &[u32] {
        &self.arcs[self.first[c as usize] as usize..self.first[c as usize + 1] as usize]
    }

    /// Arrival at chain `c`'s end when entering its first arc at `t`: arc by arc while the cost
    /// depends on time, then one addition of the remaining sum (see the module doc).
    #[inline]
    pub fn arrival<C: ArcCost>(&self, cost: &C, c: u32, t: f64) -> f64 {
        let lo = self.first[c as usize] as usize;
        let tail = cost.static_tail();
        if tail.is_none_or(|(from, _)| t < from) {
            cost.prefetch(self.arcs_of(c), t);
        }
        let (mut t, mut slot) = (t, 0);
        for (i, &a) in self.arcs_of(c).iter().enumerate() {
            if let Some((from, tails)) = tail {
                if t >= from {
                    return t + tails[lo + i];
                }
            }
            t = cost.arrival_seq(a as usize, t, &mut slot);
        }
        t
    }

    /// Where interior node `t` lies on chain `c`: the position (in `arcs`) of the chain's arc
    /// into `t`, and the sum of `w(arc)` over the chain's arcs up to and including it; `None`
    /// if `t` is not on the chain. A path to or from an interior node runs along one of its
    /// chains, so this is how far `t` is from the chain's start, and the rest is to its end.
    pub fn reach(
        &self,
        net: &RoadNetwork,
        c: u32,
        t: u32,
        w: impl Fn(usize) -> f64,
    ) -> Option<(usize, f64)> {
        let lo = self.first[c as usize] as usize;
        let mut acc = 0.0f64;
        for (i, &a) in self.arcs_of(c).iter().enumerate() {
            acc += w(a as usize);
            if net.head(a as usize) == t {
                return Some((lo + i, acc));
            }
        }
        None
    }

    /// For each chain arc position `j`, the sum of `per_arc` from arc `j` to the end of its
    /// chain, summed from the end (so `out[j] = per_arc[arc_j] + out[j + 1]` within a chain):
    /// with the last slot's values, the time to drive the rest of a chain past the horizon.
    /// Reuses `out`'s room.
    pub fn suffix_sums(&self, per_arc: &[f32], mut out: Vec<f64>) -> Vec<f64> {
        out.clear();
        out.resize(self.arcs.len(), 0.0);
        for c in 0..self.len() {
            let (lo, hi) = (self.first[c] as usize, self.first[c + 1] as usize);
            let mut sum = 0.0f64;
            for j in (lo..hi).rev() {
                sum += per_arc[self.arcs[j] as usize] as f64;
                out[j] = sum;
            }
        }
        out
    }

    /// Per chain: the sum of `per_arc` over its arcs. Reuses `out`'s room.
    pub fn sums(&self, per_arc: &[f32], mut out: Vec<f64>) -> Vec<f64> {
        out.clear();
        out.extend((0..self.len() as u32).map(|c| {
            let arcs = self.arcs_of(c).iter();
            arcs.map(|&a| f64::from(per_arc[a as usize])).sum::<f64>()
        }));
        out
    }

    /// The chains running through pass-through node `v`.
    pub fn through(&self, v: u32) -> &[u32] {
        let r =
            self.through_first[v as usize] as usize..self.through_first[v as usize + 1] as usize;
        &self.through[r]
    }
}

/// See the module doc.
fn is_interior(net: &RoadNetwork, rev: &ReverseGraph, x: u32) -> bool {
    if net.undirected_degree(x) != 2 {
        return false;
    }
    let ins = &rev.arc[rev.first_in[x as usize] as usize..rev.first_in[x as usize + 1] as usize];
    let outs = net.out_arcs(x);
    if ins.len() > 2 || outs.len() > 2 {
        return false;
    }
    let out_to: Vec<u32> = outs.map(|b| net.head(b)).collect();
    let in_from: Vec<u32> = ins.iter().map(|&a| net.tail(a as usize)).collect();
    let distinct = |v: &[u32]| v.len() < 2 || v[0] != v[1];
    if out_to.contains(&x) || !distinct(&out_to) || !distinct(&in_from) {
        return false;
    }
    // The two neighbours (degree 2, no self loop): every way in needs the way on to the other.
    let mut nb: Vec<u32> = out_to.iter().chain(&in_from).copied().collect();
    nb.sort_unstable();
    nb.dedup();
    let [p, q] = nb[..] else { return false };
    in_from.contains(&p) == out_to.contains(&q) && in_from.contains(&q) == out_to.contains(&p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tdroute_common::{CategoryTable, CoordSystem, NetworkBuilder};

    /// A network and its chains.
    struct Fixture {
        net: RoadNetwork,
        chains: Chains,
    }

    impl Fixture {
        fn network(&self) -> &RoadNetwork {
            &self.net
        }
    }

    /// Two-way roads 0 - 1 - 2 - 3, a spur 3 - 4, a triangle 3 - 5 - 6 - 3, a spur 0 - 9 and
    /// 0 => 7 - 8 where 0 -> 7 has a parallel arc.
    fn net() -> Fixture {
        let mut b = NetworkBuilder::new("chains");
        for i in 0..10 {
            b.add_node(i as f64 * 100.0, (i % 3) as f64 * 50.0);
        }
        let two_way = |b: &mut NetworkBuilder, u, v| {
            b.add_arc(u, v, 100.0, 0);
            b.add_arc(v, u, 100.0, 0);
        };
        for (u, v) in [
            (0, 1),
            (1, 2),
            (2, 3),
            (3, 4),
            (3, 5),
            (5, 6),
            (6, 3),
            (0, 7),
            (7, 8),
            (0, 9),
        ] {
            two_way(&mut b, u, v);
        }
        b.add_arc(0, 7, 120.0, 0);
        let net = b.build(
            CoordSystem::Planar {
                metres_per_unit: 1.0,
            },
            CategoryTable::default(),
        );
        let chains = Chains::build(&net, &ReverseGraph::of(&net));
        Fixture { net, chains }
    }

    fn nodes(rn: &Fixture, c: u32) -> Vec<u32> {
        let net = rn.network();
        let arcs = rn.chains.arcs_of(c);
        let mut v = vec![net.tail(arcs[0] as usize)];
        v.extend(arcs.iter().map(|&a| net.head(a as usize)));
        v
    }

    #[test]
    fn finds_the_regular_runs_between_core_nodes() {
        let rn = net();
        let mut found: Vec<Vec<u32>> = (0..rn.chains.len() as u32).map(|c| nodes(&rn, c)).collect();
        found.sort();
        // 0 and 3 are core (3 and 4 neighbours). 0-1-2-3 both ways; the triangle both ways
        // round to 3 again; the spurs 3-4, 0-9 and 0 => 7-8 end in dead ends: no chain.
        assert_eq!(
            found,
            vec![
                vec![0, 1, 2, 3],
                vec![3, 2, 1, 0],
                vec![3, 5, 6, 3],
                vec![3, 6, 5, 3],
            ]
        );
        for c in 0..rn.chains.len() as u32 {
            let arcs = rn.chains.arcs_of(c);
            assert_eq!(rn.chains.start_of[arcs[0] as usize], c);
            assert_eq!(*nodes(&rn, c).last().unwrap(), rn.chains.end[c as usize]);
        }
        let mut through1: Vec<Vec<u32>> = rn
            .chains
            .through(1)
            .iter()
            .map(|&c| nodes(&rn, c))
            .collect();
        through1.sort();
        assert_eq!(through1, vec![vec![0, 1, 2, 3], vec![3, 2, 1, 0]]);
        assert!(
            rn.chains.through(3).is_empty(),
            "chains end at 3, none runs through"
        );
    }
}
