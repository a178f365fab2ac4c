//! The numbering of composed states: tuples of component states, numbered
//! in the order they are found, looked up once per transition of a
//! composition (N-ary and binary compositions, the inclusion test).
//!
//! A hash map of every tuple is the general answer, and it was most of the
//! time of a large composition: a random access into a table of 10^6
//! entries per transition, and a rehash of all of them at every doubling.
//! Most large compositions have more structure than that: a part of the
//! tuple determines the rest. A supervisor synthesised from a plant
//! determines the plant's state in their closed loop; the followers'
//! states of a formation determine its interlock's; the modules of a
//! modular supervisor are determined by a few of them. So the index looks
//! for such a *key*: a set of positions whose values, in mixed radix, fit a
//! dense table of moderate size, and which takes distinct values on a
//! sample of the tuples found so far. The table maps a key to the first
//! tuple found with it; a lookup compares the whole tuple with that one,
//! and a tuple that shares its key with a different one goes to the hash
//! map (the *overflow*). Nothing is assumed: a key that is not injective
//! only costs the overflow, and the numbering is the same whatever the
//! key, since ids are given in the order tuples are first looked up.
//!
//! The key is chosen after [`SAMPLE`] tuples (smaller compositions stay
//! hashed, as before) and looked at again each time the tuple count
//! doubles while the overflow took more than an eighth of the new tuples;
//! the dense table is then rebuilt from the tuples, linear in their number,
//! so the rebuilds cost at most about one more pass over the tuples. The
//! table is at most [`TABLE_PER_TUPLE`] entries per tuple found when it is
//! chosen, and at most [`MAX_TABLE`] entries, so that two large automata
//! reaching a sliver of their product never pay for a table of the whole.

use super::automaton::StateId;
use super::limits::{AllocFailed, map_bytes, try_extend, try_room, vec_bytes};
use rustc_hash::FxHashMap;

/// Tuples found before a key is first chosen, and the size of the sample
/// it is chosen on.
const SAMPLE: usize = 4096;

/// The dense table has at most this many entries per tuple found when its
/// key is chosen (4 bytes each).
const TABLE_PER_TUPLE: usize = 128;

/// And at most this many entries (64 MiB).
const MAX_TABLE: usize = 1 << 24;

/// The hash map of tuples: packed into 64 or 128 bits when the positions'
/// value counts fit, boxed otherwise.
enum Hashed {
    P64 {
        shifts: Vec<u32>,
        map: FxHashMap<u64, StateId>,
    },
    P128 {
        shifts: Vec<u32>,
        map: FxHashMap<u128, StateId>,
    },
    Boxed(FxHashMap<Box<[StateId]>, StateId>),
}

impl Hashed {
    fn new(sizes: &[u64]) -> Hashed {
        let mut shifts = Vec::with_capacity(sizes.len());
        let mut total = 0u32;
        for &n in sizes {
            let bits = u64::BITS - n.saturating_sub(1).leading_zeros();
            shifts.push(total);
            total += bits.max(1);
        }
        if total <= 64 {
            Hashed::P64 {
                shifts,
                map: FxHashMap::default(),
            }
        } else if total <= 128 {
            Hashed::P128 {
                shifts,
                map: FxHashMap::default(),
            }
        } else {
            Hashed::Boxed(FxHashMap::default())
        }
    }

    /// The id of `t`, inserting it as `fresh` when new; `true` when new.
    #[inline]
    fn get_or_insert(
        &mut self,
        t: &[StateId],
        fresh: StateId,
    ) -> Result<(StateId, bool), AllocFailed> {
        let e = match self {
            Hashed::P64 { shifts, map } => {
                let key = t
                    .iter()
                    .zip(shifts.iter())
                    .fold(0u64, |k, (&x, &s)| k | (u64::from(x) << s));
                try_room(map)?;
                *map.entry(key).or_insert(fresh)
            }
            Hashed::P128 { shifts, map } => {
                let key = t
                    .iter()
                    .zip(shifts.iter())
                    .fold(0u128, |k, (&x, &s)| k | (u128::from(x) << s));
                try_room(map)?;
                *map.entry(key).or_insert(fresh)
            }
            Hashed::Boxed(map) => {
                try_room(map)?;
                *map.entry(t.into()).or_insert(fresh)
            }
        };
        Ok((e, e == fresh))
    }

    fn bytes(&self, width: usize) -> usize {
        match self {
            Hashed::P64 { map, .. } => map_bytes(map),
            Hashed::P128 { map, .. } => map_bytes(map),
            Hashed::Boxed(map) => map_bytes(map) + map.len() * 4 * width,
        }
    }
}

/// The dense table of a key: `table[Σ t[p]·mult[p]]` is 1 + the id of the
/// first tuple found with that key, 0 when there is none.
struct Keyed {
    positions: Vec<usize>,
    mult: Vec<u64>,
    table: Vec<u32>,
}

impl Keyed {
    #[inline]
    fn slot(&self, t: &[StateId]) -> usize {
        self.positions
            .iter()
            .zip(&self.mult)
            .map(|(&p, &m)| u64::from(t[p]) * m)
            .sum::<u64>() as usize
    }
}

/// Numbers tuples of `width` component states in the order they are first
/// looked up (module header).
pub(crate) struct TupleIndex {
    width: usize,
    /// Per position, how many values it takes: the radix of a key.
    sizes: Vec<u64>,
    hashed: Hashed,
    keyed: Option<Keyed>,
    /// The tuple count at which the key is looked at next.
    review_at: usize,
    /// The tuple count at the last review, and the tuples that went to the
    /// overflow since.
    reviewed: usize,
    overflow: usize,
}

impl TupleIndex {
    /// An index of tuples whose position `p` takes values `0..sizes[p]`.
    pub(crate) fn new(sizes: &[u64]) -> TupleIndex {
        TupleIndex {
            width: sizes.len(),
            sizes: sizes.to_vec(),
            hashed: Hashed::new(sizes),
            keyed: None,
            review_at: SAMPLE,
            reviewed: 0,
            overflow: 0,
        }
    }

    /// The id of tuple `t`: its position in `tuples` (a flat list of
    /// `width` states per tuple, each id's at `id * width`), appending it
    /// there when it is new; `true` when new.
    #[inline]
    pub(crate) fn intern(
        &mut self,
        t: &[StateId],
        tuples: &mut Vec<StateId>,
    ) -> Result<(StateId, bool), AllocFailed> {
        let w = self.width;
        debug_assert_eq!(t.len(), w);
        debug_assert!(t.iter().zip(&self.sizes).all(|(&x, &n)| u64::from(x) < n));
        let n = tuples.len() / w;
        if let Some(k) = &mut self.keyed {
            let slot = k.slot(t);
            match k.table[slot] {
                0 => {
                    try_extend(tuples, t)?;
                    k.table[slot] = n as u32 + 1;
                    self.after_insert(tuples);
                    return Ok((n as StateId, true));
                }
                v => {
                    let id = (v - 1) as usize;
                    // Elementwise: a call of `memcmp` costs more than the
                    // comparison of a few ids.
                    let found = &tuples[id * w..(id + 1) * w];
                    if found.iter().zip(t).all(|(a, b)| a == b) {
                        return Ok((id as StateId, false));
                    }
                }
            }
        }
        let (id, new) = self.hashed.get_or_insert(t, n as StateId)?;
        if new {
            try_extend(tuples, t)?;
            if self.keyed.is_some() {
                self.overflow += 1;
            }
            self.after_insert(tuples);
        }
        Ok((id, new))
    }

    #[inline]
    fn after_insert(&mut self, tuples: &[StateId]) {
        if tuples.len() / self.width >= self.review_at {
            self.review(tuples);
        }
    }

    /// Chooses the key again when there is none or the overflow took more
    /// than an eighth of the tuples found since the last review, and
    /// rebuilds the table when the key changes (module header).
    #[cold]
    fn review(&mut self, tuples: &[StateId]) {
        let n = tuples.len() / self.width;
        let added = n - self.reviewed;
        let poor = self.keyed.is_none() || self.overflow * 8 > added;
        self.review_at = n.saturating_mul(2);
        self.reviewed = n;
        if !poor {
            self.overflow = 0;
            return;
        }
        let max_entries = n.saturating_mul(TABLE_PER_TUPLE).min(MAX_TABLE) as u64;
        let Some(positions) = choose_key(tuples, self.width, &self.sizes, max_entries) else {
            self.overflow = 0;
            return;
        };
        if self
            .keyed
            .as_ref()
            .is_some_and(|k| k.positions == positions)
        {
            self.overflow = 0;
            return;
        }
        let mut mult = vec![0u64; positions.len()];
        let mut m = 1u64;
        for (i, &p) in positions.iter().enumerate().rev() {
            mult[i] = m;
            m *= self.sizes[p];
        }
        let entries = m as usize;
        let mut table: Vec<u32> = Vec::new();
        // No room for the table: keep what there is.
        if table.try_reserve_exact(entries).is_err() {
            self.overflow = 0;
            return;
        }
        table.resize(entries, 0);
        let mut keyed = Keyed {
            positions,
            mult,
            table,
        };
        let mut hashed = Hashed::new(&self.sizes);
        let w = self.width;
        for id in 0..n {
            let t = &tuples[id * w..(id + 1) * w];
            let slot = keyed.slot(t);
            if keyed.table[slot] == 0 {
                keyed.table[slot] = id as u32 + 1;
            } else if hashed.get_or_insert(t, id as StateId).is_err() {
                // No room for the overflow: keep the old index.
                return;
            }
        }
        self.hashed = hashed;
        self.keyed = Some(keyed);
        self.overflow = 0;
    }

    /// The heap bytes of the index.
    pub(crate) fn bytes(&self) -> usize {
        self.hashed.bytes(self.width) + self.keyed.as_ref().map_or(0, |k| vec_bytes(&k.table))
    }
}

/// A key for the tuples: positions chosen greedily, each time the one that
/// makes the most sampled tuples distinct (ties: the smaller table), while
/// the table stays within `max_entries`; `None` unless the key tells at
/// least 7/8 of the sample apart.
fn choose_key(
    tuples: &[StateId],
    width: usize,
    sizes: &[u64],
    max_entries: u64,
) -> Option<Vec<usize>> {
    let n = tuples.len() / width;
    let m = n.min(SAMPLE);
    if m == 0 {
        return None;
    }
    // A sample spread evenly over the tuples found so far: the first ones
    // alone (a breadth-first search's first layers) can be more uniform
    // than the rest.
    let sample: Vec<usize> = (0..m).map(|i| i * n / m).collect();
    let mut keys = vec![0u64; m];
    let mut chosen: Vec<usize> = Vec::new();
    let mut entries = 1u64;
    let mut distinct = 1usize;
    let mut buf: Vec<u64> = Vec::with_capacity(m);
    while distinct < m {
        let mut best: Option<(usize, u64, usize)> = None;
        for p in 0..width {
            let size = sizes[p];
            if size < 2 || chosen.contains(&p) {
                continue;
            }
            let Some(e) = entries.checked_mul(size).filter(|&e| e <= max_entries) else {
                continue;
            };
            buf.clear();
            buf.extend(
                sample
                    .iter()
                    .zip(&keys)
                    .map(|(&id, &k)| k * size + u64::from(tuples[id * width + p])),
            );
            buf.sort_unstable();
            buf.dedup();
            let d = buf.len();
            if best.is_none_or(|(bd, be, _)| d > bd || (d == bd && e < be)) {
                best = Some((d, e, p));
            }
        }
        match best {
            Some((d, e, p)) if d > distinct => {
                for (k, &id) in keys.iter_mut().zip(&sample) {
                    *k = *k * sizes[p] + u64::from(tuples[id * width + p]);
                }
                chosen.push(p);
                entries = e;
                distinct = d;
            }
            _ => break,
        }
    }
    (!chosen.is_empty() && distinct * 8 >= m * 7).then_some(chosen)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whatever the key (none, a poor one, a good one), ids are given in
    /// the order tuples are first seen and every tuple keeps its id.
    #[test]
    fn numbers_in_discovery_order_whatever_the_key() {
        // Position 0 determines position 2; position 1 is noise.
        let sizes = [5000u64, 7, 5000];
        let mut idx = TupleIndex::new(&sizes);
        let mut tuples = Vec::new();
        let mut seen: std::collections::HashMap<Vec<u32>, u32> = Default::default();
        let mut x = 12345u64;
        for _ in 0..60_000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let a = ((x >> 33) % 5000) as u32;
            let b = ((x >> 20) % 7) as u32;
            let t = [a, b, (a * 7 + 3) % 5000];
            let fresh = seen.len() as u32;
            let want = *seen.entry(t.to_vec()).or_insert(fresh);
            let (id, new) = idx.intern(&t, &mut tuples).unwrap();
            assert_eq!(id, want);
            assert_eq!(new, want == fresh);
        }
        assert_eq!(tuples.len() / 3, seen.len());
        assert!(idx.keyed.is_some(), "(0, 1) is an injective key");
    }
}
