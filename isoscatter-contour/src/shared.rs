//! Values computed once per run and shared by the blocks of the mesh pass.
//!
//! Each block tracks the surface over its *reach* (its owned cells grown by a margin), so
//! neighbouring blocks need many of the same lattice nodes (the reaches of the head analog's
//! blocks visit 4.6 times the cells they own) and the vertices of the lattice edges on their
//! common faces. A [`OnceMap`] holds these by key, each computed by the first block that
//! needs it and read by the others.
//!
//! # Determinism
//! A value is a pure function of its key (a node's `F` is computed from the node's position,
//! given by one formula; a vertex from its edge alone), so which block computes it changes
//! no bit of any output. Each key is computed *exactly once* while it is held (a block that
//! needs a key another worker is computing waits for it), so the total number of evaluations
//! is the number of distinct keys the run needs — independent of the number of threads and
//! of timing — plus the recomputations of keys dropped by [`OnceMap::forget_below`], which
//! the driver calls between batches only (they depend on the batch size, not on timing).
//!
//! # Memory
//! The blocks come in layers of `z`; between batches the driver drops every key whose `z`
//! lies below the reach of every block still to come, so the map holds about one layer of
//! blocks' reaches (as the weld does for the vertices).

use crate::lattice;
use rustc_hash::FxHashMap;
use std::sync::Mutex;

/// Number of independently locked parts (a power of two).
const SHARDS: usize = 64;

/// One locked part of a [`OnceMap`]: `None` while a worker computes the value.
type Shard<V> = Mutex<FxHashMap<u64, Option<V>>>;

/// A map from key to value where each value is computed once (see the module docs). Keys are
/// node keys ([`lattice::key`]) or edge keys ([`lattice::edge_key`]), told apart by `shift`:
/// the key shifted right by it is the node key whose `z` decides [`OnceMap::forget_below`].
#[derive(Debug)]
pub struct OnceMap<V> {
    shards: Box<[Shard<V>]>,
    shift: u32,
}

impl<V: Copy> OnceMap<V> {
    /// An empty map of node keys.
    pub fn nodes() -> Self {
        Self::with_shift(0)
    }

    /// An empty map of edge keys.
    pub fn edges() -> Self {
        Self::with_shift(3)
    }

    fn with_shift(shift: u32) -> Self {
        Self {
            shards: (0..SHARDS)
                .map(|_| Mutex::new(FxHashMap::default()))
                .collect(),
            shift,
        }
    }

    #[inline]
    fn shard(&self, key: u64) -> &Shard<V> {
        // Fibonacci hashing: the top bits of the product mix all of the key's bits.
        let h = key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - SHARDS.trailing_zeros());
        &self.shards[h as usize]
    }

    /// The value of `key`, computed by `compute` if no block has computed it (then the second
    /// element is `true`). When another worker is computing it, waits for its value.
    pub fn get_or_compute(&self, key: u64, compute: impl FnOnce() -> V) -> (V, bool) {
        let shard = self.shard(key);
        loop {
            // A poisoned lock means a worker panicked: the run is failing anyway; compute.
            let Ok(mut m) = shard.lock() else {
                return (compute(), true);
            };
            match m.get(&key) {
                Some(Some(v)) => return (*v, false),
                Some(None) => {
                    drop(m);
                    std::thread::yield_now();
                }
                None => {
                    m.insert(key, None);
                    break;
                }
            }
        }
        let v = compute();
        if let Ok(mut m) = shard.lock() {
            m.insert(key, Some(v));
        }
        (v, true)
    }

    /// Drops every key whose node lies below cell layer `z0` (between batches: no worker may
    /// be computing).
    pub fn forget_below(&mut self, z0: u32) {
        let shift = self.shift;
        for s in self.shards.iter_mut() {
            if let Ok(m) = s.get_mut() {
                m.retain(|&k, _| lattice::unkey(k >> shift)[2] >= z0);
            }
        }
    }

    /// The number of keys held.
    #[cfg(test)]
    pub fn len(&mut self) -> usize {
        self.shards
            .iter_mut()
            .map(|s| s.get_mut().map_or(0, |m| m.len()))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicU64, Ordering};

    #[test]
    fn each_key_is_computed_once_whatever_the_threads() {
        let map = OnceMap::<f64>::nodes();
        let calls = AtomicU64::new(0);
        let keys: Vec<u64> = (0..20_000u64)
            .map(|i| lattice::key([(i % 37) as u32, (i % 11) as u32, (i % 5) as u32]))
            .collect();
        let got: Vec<f64> = keys
            .par_iter()
            .map(|&k| {
                map.get_or_compute(k, || {
                    calls.fetch_add(1, Ordering::Relaxed);
                    k as f64 * 0.5
                })
                .0
            })
            .collect();
        let distinct: std::collections::BTreeSet<u64> = keys.iter().copied().collect();
        assert_eq!(calls.load(Ordering::Relaxed), distinct.len() as u64);
        let want: Vec<f64> = keys.iter().map(|&k| k as f64 * 0.5).collect();
        assert_eq!(got, want);
    }

    #[test]
    fn forgetting_drops_the_layers_below() {
        let mut nodes = OnceMap::<f64>::nodes();
        let mut edges = OnceMap::<u8>::edges();
        for z in 0..4 {
            nodes.get_or_compute(lattice::key([1, 2, z]), || 1.0);
            edges.get_or_compute(lattice::edge_key([1, 2, z], 6), || 1);
        }
        nodes.forget_below(2);
        edges.forget_below(3);
        assert_eq!(nodes.len(), 2);
        assert_eq!(edges.len(), 1);
        let (_, computed) = nodes.get_or_compute(lattice::key([1, 2, 1]), || 2.0);
        assert!(computed);
        let (v, computed) = nodes.get_or_compute(lattice::key([1, 2, 3]), || 2.0);
        assert!(!computed && v == 1.0);
    }
}
