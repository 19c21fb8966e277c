//! The on-disk cache of a large core's nested-dissection order, so that a router's second
//! start on a network skips computing it (on Maine `RoutingNetwork::new` takes 0.5 s with it
//! instead of 1.2 s; the contraction and the landmarks are recomputed, they are fast).
//!
//! **Where**: the folder of the OpenStreetMap cache (`$TDROUTE_CACHE_DIR`, `off` or empty: no
//! cache; else `$XDG_CACHE_HOME/tdroute` or `$HOME/.cache/tdroute`), file
//! `cch-order-KEY.order`, KEY the hash of the core graph the order was computed for. Only cores
//! above [`MIN_CORE`] nodes use it: below, computing the order takes milliseconds.
//!
//! **When it is trusted**: the file's length must be exactly what its node count implies, its
//! magic and [`ORDER_VERSION`] this engine's, its key and node count those of the core graph
//! at hand (its nodes' positions and edges, hashed), its trailing hash that of its bytes, and
//! the order a permutation of the core's nodes. Anything else (stale, corrupt, truncated,
//! another version) is recomputed and the file overwritten (atomically: a temporary file
//! renamed over it), never used. Any order gives exact distances; a wrong one would only
//! make the hierarchy larger, but a permutation that is not one would be a panic, which the
//! last check rules out.
//!
//! Layout (little-endian): magic `TDRCCHO\x01`, u32 version, u64 key, u32 node count, the
//! order (u32 each), u64 hash of everything before it.

use std::path::{Path, PathBuf};

use tdroute_common::load::osm::cache::{content_hash, write_atomic};
pub use tdroute_common::load::osm::cache::{default_dir, CacheDir};

/// Bumped whenever the order's computation changes, so older caches are recomputed.
pub const ORDER_VERSION: u32 = 1;

/// Cores at most this large are ordered without the cache.
pub const MIN_CORE: usize = 8_192;

const MAGIC: &[u8; 8] = b"TDRCCHO\x01";

/// How [`crate::RoutingNetwork::with_order_cache`] used the cache.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OrderCacheUse {
    /// The network has no CCH, or its core is small ([`MIN_CORE`]): no order was cached.
    NotNeeded,
    /// The cache is off ([`CacheDir::Off`]).
    Off,
    /// The order came from this file.
    Hit(PathBuf),
    /// The order was computed and written to this file; `why` says why the file was not used.
    Written {
        /// The cache file.
        path: PathBuf,
        /// Why it was not used (`missing`, `stale`, `corrupt`, ...).
        why: &'static str,
    },
    /// The order was computed; writing it failed (the network is fine).
    NotWritten {
        /// The cache file.
        path: PathBuf,
        /// The I/O error.
        error: String,
    },
}

impl std::fmt::Display for OrderCacheUse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OrderCacheUse::NotNeeded => write!(f, "no order cache needed"),
            OrderCacheUse::Off => write!(f, "order cache off"),
            OrderCacheUse::Hit(p) => write!(f, "order from cache {}", p.display()),
            OrderCacheUse::Written { path, why } => {
                write!(
                    f,
                    "order computed (cache {why}), written to {}",
                    path.display()
                )
            }
            OrderCacheUse::NotWritten { path, error } => {
                write!(
                    f,
                    "order computed, cache {} not written: {error}",
                    path.display()
                )
            }
        }
    }
}

/// The key of the core graph on `xy.len()` nodes at positions `xy` with `edges`: what the
/// order depends on.
pub(crate) fn key(xy: &[(f64, f64)], edges: &[(u32, u32)]) -> u64 {
    let mut bytes = Vec::with_capacity(16 * xy.len() + 8 * edges.len() + 8);
    bytes.extend_from_slice(&(xy.len() as u64).to_le_bytes());
    for &(x, y) in xy {
        bytes.extend_from_slice(&x.to_bits().to_le_bytes());
        bytes.extend_from_slice(&y.to_bits().to_le_bytes());
    }
    for &(u, v) in edges {
        bytes.extend_from_slice(&u.to_le_bytes());
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    content_hash(&bytes) ^ u64::from(ORDER_VERSION)
}

/// The cache file for `key` in `dir`.
pub(crate) fn path(dir: &Path, key: u64) -> PathBuf {
    dir.join(format!("cch-order-{key:016x}.order"))
}

/// The file's bytes for `order` under `key`.
pub(crate) fn encode(key: u64, order: &[u32]) -> Vec<u8> {
    let mut w = Vec::with_capacity(32 + 4 * order.len());
    w.extend_from_slice(MAGIC);
    w.extend_from_slice(&ORDER_VERSION.to_le_bytes());
    w.extend_from_slice(&key.to_le_bytes());
    w.extend_from_slice(&(order.len() as u32).to_le_bytes());
    for &v in order {
        w.extend_from_slice(&v.to_le_bytes());
    }
    let h = content_hash(&w);
    w.extend_from_slice(&h.to_le_bytes());
    w
}

/// The order in `bytes` if they are intact and made for `key` on `n` nodes, else why not.
pub(crate) fn decode(bytes: &[u8], key: u64, n: usize) -> Result<Vec<u32>, &'static str> {
    let head = MAGIC.len() + 4 + 8 + 4;
    if bytes.len() < head + 8 || bytes[..MAGIC.len()] != MAGIC[..] {
        return Err("corrupt");
    }
    let u32_at =
        |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let u64_at = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&bytes[i..i + 8]);
        u64::from_le_bytes(b)
    };
    if u32_at(8) != ORDER_VERSION {
        return Err("from another version");
    }
    let count = u32_at(20) as usize;
    if bytes.len() != head + 4 * count + 8 {
        return Err("corrupt");
    }
    let body = bytes.len() - 8;
    if content_hash(&bytes[..body]) != u64_at(body) {
        return Err("corrupt");
    }
    if u64_at(12) != key || count != n {
        return Err("stale");
    }
    let order: Vec<u32> = (0..n).map(|i| u32_at(head + 4 * i)).collect();
    let mut seen = vec![false; n];
    for &v in &order {
        match seen.get_mut(v as usize) {
            Some(s) if !*s => *s = true,
            _ => return Err("corrupt"),
        }
    }
    Ok(order)
}

/// The order of the core graph (`xy`, `edges`) from the cache in `dir`, or computed by
/// `compute` and written there.
pub(crate) fn order_with(
    dir: &CacheDir,
    xy: &[(f64, f64)],
    edges: &[(u32, u32)],
    compute: impl FnOnce() -> Vec<u32>,
) -> (Vec<u32>, OrderCacheUse) {
    let CacheDir::Dir(dir) = dir else {
        return (compute(), OrderCacheUse::Off);
    };
    let k = key(xy, edges);
    let file = path(dir, k);
    let why = match std::fs::read(&file) {
        Ok(bytes) => match decode(&bytes, k, xy.len()) {
            Ok(order) => return (order, OrderCacheUse::Hit(file)),
            Err(why) => why,
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => "missing",
        Err(_) => "unreadable",
    };
    let order = compute();
    let used = match write_atomic(&file, &encode(k, &order)) {
        Ok(()) => OrderCacheUse::Written { path: file, why },
        Err(e) => OrderCacheUse::NotWritten {
            path: file,
            error: e.to_string(),
        },
    };
    (order, used)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stale_corrupt_or_truncated_file_is_refused() {
        let order = vec![2u32, 0, 3, 1];
        let k = 77;
        let good = encode(k, &order);
        assert_eq!(decode(&good, k, 4), Ok(order.clone()));
        assert_eq!(decode(&good, k + 1, 4), Err("stale"));
        assert_eq!(decode(&good, k, 5), Err("stale"));
        for i in 0..good.len() {
            let mut bad = good.clone();
            bad[i] ^= 0x10;
            assert!(decode(&bad, k, 4).is_err(), "flipped byte {i} accepted");
        }
        for len in 0..good.len() {
            assert!(
                decode(&good[..len], k, 4).is_err(),
                "truncated to {len} accepted"
            );
        }
        // A file whose hash is right but whose order is not a permutation.
        assert_eq!(decode(&encode(k, &[0, 0, 3, 1]), k, 4), Err("corrupt"));
        assert_eq!(decode(&encode(k, &[0, 9, 3, 1]), k, 4), Err("corrupt"));
    }

    #[test]
    fn the_key_follows_positions_and_edges() {
        let xy = [(0.0, 0.0), (1.0, 0.5)];
        let k = key(&xy, &[(0, 1)]);
        assert_eq!(k, key(&xy, &[(0, 1)]));
        assert_ne!(k, key(&xy, &[(1, 0)]));
        assert_ne!(k, key(&[(0.0, 0.0), (1.0, 0.25)], &[(0, 1)]));
    }

    #[test]
    fn a_second_order_comes_from_the_file_and_a_spoiled_file_is_rewritten() {
        let dir = std::env::temp_dir().join(format!("tdroute-order-cache-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let cache = CacheDir::Dir(dir.clone());
        let xy = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)];
        let edges = [(0, 1), (1, 2)];
        let (o, used) = order_with(&cache, &xy, &edges, || vec![0, 2, 1]);
        assert_eq!(o, [0, 2, 1]);
        let file = match used {
            OrderCacheUse::Written { path, why } => {
                assert_eq!(why, "missing");
                path
            }
            other => panic!("{other:?}"),
        };
        let (o, used) = order_with(&cache, &xy, &edges, || unreachable!("computed again"));
        assert_eq!((o, used), (vec![0, 2, 1], OrderCacheUse::Hit(file.clone())));
        // Spoiled: recomputed, rewritten, then trusted again.
        let mut bytes = std::fs::read(&file).unwrap();
        let last = bytes.len() - 9;
        bytes[last] ^= 1;
        std::fs::write(&file, &bytes).unwrap();
        let (o, used) = order_with(&cache, &xy, &edges, || vec![1, 0, 2]);
        assert_eq!(o, [1, 0, 2]);
        assert!(
            matches!(used, OrderCacheUse::Written { why: "corrupt", .. }),
            "{used:?}"
        );
        let (o, _) = order_with(&cache, &xy, &edges, || unreachable!("computed again"));
        assert_eq!(o, [1, 0, 2]);
        // Another graph: its own file.
        let (_, used) = order_with(&cache, &xy, &[(0, 1)], || vec![0, 1, 2]);
        assert!(
            matches!(used, OrderCacheUse::Written { why: "missing", .. }),
            "{used:?}"
        );
        assert_eq!(
            order_with(&CacheDir::Off, &xy, &edges, || vec![2, 1, 0]),
            (vec![2, 1, 0], OrderCacheUse::Off)
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
