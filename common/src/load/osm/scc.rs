//! Strongly connected components (Tarjan's algorithm, iterative so a long road chain cannot
//! overflow the stack), for keeping the part of an imported network where every node reaches
//! every other.

/// The component of every node of the directed graph `first_out`/`head` (CSR: the arcs of
/// `u` are `head[first_out[u]..first_out[u + 1]]`), numbered `0..count`, and `count`.
pub fn components(first_out: &[usize], head: &[u32]) -> (Vec<u32>, usize) {
    let n = first_out.len().saturating_sub(1);
    const NONE: u32 = u32::MAX;
    let mut index = vec![NONE; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut comp = vec![NONE; n];
    let mut stack: Vec<u32> = Vec::new();
    // (node, next arc to look at)
    let mut call: Vec<(u32, usize)> = Vec::new();
    let mut next_index = 0u32;
    let mut count = 0usize;
    for root in 0..n {
        if index[root] != NONE {
            continue;
        }
        call.push((root as u32, first_out[root]));
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root as u32);
        on_stack[root] = true;
        while let Some(&mut (u, ref mut arc)) = call.last_mut() {
            let u = u as usize;
            if *arc < first_out[u + 1] {
                let v = head[*arc] as usize;
                *arc += 1;
                if index[v] == NONE {
                    index[v] = next_index;
                    low[v] = next_index;
                    next_index += 1;
                    stack.push(v as u32);
                    on_stack[v] = true;
                    call.push((v as u32, first_out[v]));
                } else if on_stack[v] {
                    low[u] = low[u].min(index[v]);
                }
                continue;
            }
            call.pop();
            if let Some(&(parent, _)) = call.last() {
                let p = parent as usize;
                low[p] = low[p].min(low[u]);
            }
            if low[u] == index[u] {
                while let Some(w) = stack.pop() {
                    on_stack[w as usize] = false;
                    comp[w as usize] = count as u32;
                    if w as usize == u {
                        break;
                    }
                }
                count += 1;
            }
        }
    }
    (comp, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csr(n: usize, arcs: &[(u32, u32)]) -> (Vec<usize>, Vec<u32>) {
        let mut first = vec![0usize; n + 1];
        for &(u, _) in arcs {
            first[u as usize + 1] += 1;
        }
        for i in 0..n {
            first[i + 1] += first[i];
        }
        let mut next = first.clone();
        let mut head = vec![0u32; arcs.len()];
        for &(u, v) in arcs {
            head[next[u as usize]] = v;
            next[u as usize] += 1;
        }
        (first, head)
    }

    /// Reachability by plain search, the obvious way, for the differential test.
    fn reach(first: &[usize], head: &[u32], s: usize) -> Vec<bool> {
        let mut seen = vec![false; first.len() - 1];
        let mut todo = vec![s];
        seen[s] = true;
        while let Some(u) = todo.pop() {
            for &v in &head[first[u]..first[u + 1]] {
                if !seen[v as usize] {
                    seen[v as usize] = true;
                    todo.push(v as usize);
                }
            }
        }
        seen
    }

    #[test]
    fn matches_mutual_reachability_on_random_graphs() {
        let mut x: u64 = 12345;
        let mut rnd = |m: u64| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x % m
        };
        for _ in 0..200 {
            let n = 1 + rnd(30) as usize;
            let m = rnd(3 * n as u64) as usize;
            let arcs: Vec<(u32, u32)> = (0..m)
                .map(|_| (rnd(n as u64) as u32, rnd(n as u64) as u32))
                .collect();
            let (first, head) = csr(n, &arcs);
            let (comp, count) = components(&first, &head);
            assert!(comp.iter().all(|&c| (c as usize) < count));
            let r: Vec<Vec<bool>> = (0..n).map(|s| reach(&first, &head, s)).collect();
            for a in 0..n {
                for b in 0..n {
                    let same = r[a][b] && r[b][a];
                    assert_eq!(comp[a] == comp[b], same, "{arcs:?} {a} {b}");
                }
            }
        }
    }

    #[test]
    fn a_long_chain_does_not_overflow() {
        let n = 200_000u32;
        let mut arcs: Vec<(u32, u32)> = (0..n - 1).map(|i| (i, i + 1)).collect();
        arcs.push((n - 1, 0));
        let (first, head) = csr(n as usize, &arcs);
        assert_eq!(components(&first, &head).1, 1);
    }
}
