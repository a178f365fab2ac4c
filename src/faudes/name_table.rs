//! Name → state id for the fast reader (`fast.rs`), when the names follow
//! no pattern it can compute: an open-addressing table of ids, keyed by
//! the names in the automaton's own [`StateNames`], with lookups done a
//! batch at a time.
//!
//! Why not a general hash map: resolving a transition's target is three
//! dependent memory accesses (the table slot, the name's offsets, the
//! name's bytes), each a cache miss on a random file, and one lookup at a
//! time the processor waits for each in turn. A batch runs the same step
//! for all its keys before the next step, so the misses of different keys
//! overlap ([`NameTable::find_batch`]). Each slot holds 32 bits of the
//! name's hash beside the id, so the probe (linear; the load is a half
//! when the table is sized from the States section, at most 0.7 before it
//! grows) finds the one candidate without touching any name, and only
//! that candidate's name is compared.

use crate::des::StateId;
use crate::des::automaton::StateNames;
use rustc_hash::FxBuildHasher;
use std::hash::BuildHasher;

/// A slot: the tag (the hash's low 32 bits) above the id; empty is all ones
/// (no state has id `u32::MAX`: the state limit is far below).
const EMPTY: u64 = u64::MAX;

/// The number of keys [`NameTable::find_batch`] takes at once: enough
/// misses in flight to cover the latency, few enough to stay in L1.
pub(super) const BATCH: usize = 64;

/// Byte equality for the short strings state names are, without a call
/// to `memcmp`: two overlapping word loads cover 4 to 16 bytes, three
/// byte loads 1 to 3.
#[inline(always)]
pub(super) fn same(a: &[u8], b: &[u8]) -> bool {
    let n = a.len();
    if n != b.len() {
        return false;
    }
    let w8 = |s: &[u8], i: usize| u64::from_le_bytes(s[i..i + 8].try_into().unwrap_or_default());
    let w4 = |s: &[u8], i: usize| u32::from_le_bytes(s[i..i + 4].try_into().unwrap_or_default());
    match n {
        0 => true,
        // The first, middle and last bytes are all of them.
        1..4 => a[0] == b[0] && a[n / 2] == b[n / 2] && a[n - 1] == b[n - 1],
        4..8 => w4(a, 0) == w4(b, 0) && w4(a, n - 4) == w4(b, n - 4),
        8..=16 => w8(a, 0) == w8(b, 0) && w8(a, n - 8) == w8(b, n - 8),
        _ => a == b,
    }
}

/// The hash of a name. Up to 16 bytes (all a state name usually has), the
/// bytes are read as two overlapping words, which with the length
/// determine the name, and folded by one wide multiplication (as wyhash
/// does); longer names go through FxHash.
#[inline]
fn hash(b: &[u8]) -> u64 {
    let n = b.len();
    let w8 = |i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap_or_default());
    let w4 = |i: usize| {
        u64::from(u32::from_le_bytes(
            b[i..i + 4].try_into().unwrap_or_default(),
        ))
    };
    let (lo, hi) = match n {
        0 => (0, 0),
        1..4 => (
            u64::from(b[0]) | u64::from(b[n / 2]) << 8 | u64::from(b[n - 1]) << 16,
            0,
        ),
        4..8 => (w4(0), w4(n - 4)),
        8..=16 => (w8(0), w8(n - 8)),
        _ => return FxBuildHasher.hash_one(b),
    };
    let m =
        u128::from(lo ^ 0xa076_1d64_78bd_642f) * u128::from(hi ^ 0xe703_7ed1_a0b4_28db ^ n as u64);
    (m as u64) ^ (m >> 64) as u64
}

#[inline]
fn name(names: &StateNames, id: StateId) -> &[u8] {
    names.get_bytes(id as usize).unwrap_or_default()
}

#[inline]
fn tag(h: u64) -> u64 {
    h & 0xffff_ffff
}

#[inline]
fn slot(tag: u64, id: StateId) -> u64 {
    tag << 32 | u64::from(id)
}

/// State ids in open addressing, keyed by their names in a [`StateNames`]
/// that the caller passes to every call (the table holds ids and tags).
pub(super) struct NameTable {
    slots: Vec<u64>,
    len: usize,
}

impl NameTable {
    /// A table with room for `n` names before it grows.
    pub(super) fn with_capacity(n: usize) -> Self {
        NameTable {
            slots: vec![EMPTY; (2 * n).max(16)],
            len: 0,
        }
    }

    /// The home slot of a hash: the high bits of its product with the
    /// table's size (any size, no power of two needed), independent of
    /// the tag's low bits.
    #[inline]
    fn home(&self, h: u64) -> usize {
        ((u128::from(h.wrapping_mul(0x9e37_79b9_7f4a_7c15)) * self.slots.len() as u128) >> 64)
            as usize
    }

    #[inline]
    fn next(&self, i: usize) -> usize {
        if i + 1 == self.slots.len() { 0 } else { i + 1 }
    }

    /// Probes from the home slot of hash `h`: the first slot holding `h`'s
    /// tag and a state that `accept` takes (`Some` of it), or else the
    /// first empty slot (`None`, and where to insert).
    #[inline]
    fn probe(&self, h: u64, mut accept: impl FnMut(StateId) -> bool) -> (usize, Option<StateId>) {
        let t = tag(h);
        let mut i = self.home(h);
        loop {
            let s = self.slots[i];
            if s == EMPTY {
                return (i, None);
            }
            if s >> 32 == t && accept(s as StateId) {
                return (i, Some(s as StateId));
            }
            i = self.next(i);
        }
    }

    /// The table of all `names` (state `k` named `names[k]`); `None` when
    /// two states share a name. Built after the names are read, in one
    /// loop whose slot misses overlap, rather than between lexing them.
    pub(super) fn build(names: &StateNames) -> Option<Self> {
        let mut t = NameTable::with_capacity(names.len());
        for start in (0..names.len()).step_by(BATCH) {
            let ids = start..names.len().min(start + BATCH);
            // Load each name's home slot before any insertion waits on
            // one, so that the misses overlap (the loads feed a value the
            // optimiser cannot drop).
            let touched = ids.clone().fold(0, |acc, k| {
                acc | t.slots[t.home(hash(name(names, k as StateId)))]
            });
            std::hint::black_box(touched);
            for k in ids {
                if !t.insert(names, k as StateId, name(names, k as StateId)) {
                    return None;
                }
            }
        }
        Some(t)
    }

    /// Adds state `id`, named `key`; `false`, leaving the table as it was,
    /// when a state of that name is already there. `names` holds the names
    /// of the states added so far (`key` need not be among them yet).
    pub(super) fn insert(&mut self, names: &StateNames, id: StateId, key: &[u8]) -> bool {
        if 10 * (self.len + 1) > 7 * self.slots.len() {
            self.grow(names);
        }
        let h = hash(key);
        match self.probe(h, |s| same(name(names, s), key)) {
            (_, Some(_)) => false,
            (i, None) => {
                self.slots[i] = slot(tag(h), id);
                self.len += 1;
                true
            }
        }
    }

    /// Doubles the table, placing the ids again (all are in `names`).
    #[cold]
    fn grow(&mut self, names: &StateNames) {
        let size = 2 * self.slots.len();
        let old = std::mem::replace(&mut self.slots, vec![EMPTY; size]);
        for s in old.into_iter().filter(|&s| s != EMPTY) {
            let h = hash(name(names, s as StateId));
            let (i, _) = self.probe(h, |_| false);
            self.slots[i] = s;
        }
    }

    /// The state named `key`.
    #[inline]
    pub(super) fn find(&self, names: &StateNames, key: &[u8]) -> Option<StateId> {
        self.probe(hash(key), |s| same(name(names, s), key)).1
    }

    /// The states named `keys` (at most [`BATCH`]) into `out`, step by step
    /// across the batch (see the module header); `None` when a key names
    /// no state. An empty key (no state has an empty name) is skipped,
    /// leaving its place in `out` as it was.
    #[inline]
    pub(super) fn find_batch(
        &self,
        names: &StateNames,
        keys: &[&[u8]],
        out: &mut [StateId; BATCH],
    ) -> Option<()> {
        let n = keys.len().min(BATCH);
        // Step 1: each key's home slot, a plain load (no branch on what it
        // holds, so the misses of the whole batch are in flight at once).
        let mut hashes = [0u64; BATCH];
        let mut home = [0usize; BATCH];
        let mut first = [EMPTY; BATCH];
        for i in 0..n {
            hashes[i] = hash(keys[i]);
            home[i] = self.home(hashes[i]);
            first[i] = self.slots[home[i]];
        }
        // Step 2: the candidate by tag, mostly the home slot; a displaced
        // key's probe continues in the line just loaded.
        let mut candidate = [None; BATCH];
        for i in 0..n {
            candidate[i] = if first[i] != EMPTY && first[i] >> 32 == tag(hashes[i]) {
                Some(first[i] as StateId)
            } else {
                self.probe(hashes[i], |_| true).1
            };
        }
        // Step 3: its name (the offsets).
        let mut held: [&[u8]; BATCH] = [&[]; BATCH];
        for (h, c) in held.iter_mut().zip(&candidate[..n]) {
            *h = c.map_or(&[][..], |s| name(names, s));
        }
        // Step 4: compare (the bytes); on a tag shared by two names, the
        // probe that compares names decides.
        for i in 0..n {
            let key = keys[i];
            if key.is_empty() {
                continue;
            }
            out[i] = match candidate[i] {
                Some(s) if same(held[i], key) => s,
                Some(_) => self.find(names, key)?,
                None => return None,
            };
        }
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inserts_finds_and_refuses_a_second_state_of_one_name() {
        let mut names = StateNames::new();
        let mut t = NameTable::with_capacity(2);
        let words: Vec<String> = (0..1000)
            .map(|i| format!("s{}x{}", i * 7919 % 1000, i))
            .collect();
        for (id, w) in words.iter().enumerate() {
            assert!(t.insert(&names, id as StateId, w.as_bytes()));
            names.push(w);
        }
        assert!(!t.insert(&names, 1000, words[17].as_bytes()));
        for (id, w) in words.iter().enumerate() {
            assert_eq!(t.find(&names, w.as_bytes()), Some(id as StateId));
        }
        assert_eq!(t.find(&names, b"nowhere"), None);
        let keys: Vec<&[u8]> = words
            .iter()
            .rev()
            .take(BATCH)
            .map(|w| w.as_bytes())
            .collect();
        let mut out = [0; BATCH];
        assert!(t.find_batch(&names, &keys, &mut out).is_some());
        for (k, &id) in keys.iter().zip(&out) {
            assert_eq!(words[id as usize].as_bytes(), *k);
        }
        let missing: [&[u8]; 2] = [b"s1x1", b"s1x2"];
        assert!(t.find_batch(&names, &missing, &mut out).is_none());
    }

    #[test]
    fn short_comparisons_agree_with_slice_equality() {
        // Each length, and the same bytes with one changed: first, middle, last.
        let all: Vec<Vec<u8>> = (0..40u8)
            .flat_map(|n| {
                let base: Vec<u8> = (0..n).collect();
                let changed = [0, n / 2, n.saturating_sub(1)].map(|k| {
                    let mut v = base.clone();
                    if let Some(b) = v.get_mut(k as usize) {
                        *b ^= 0x80;
                    }
                    v
                });
                std::iter::once(base).chain(changed)
            })
            .collect();
        for a in &all {
            for b in &all {
                assert_eq!(same(a, b), a == b, "{a:?} {b:?}");
            }
        }
    }
}
