//! Parallel composition (Def. 5 of the paper) and product, built on the fly
//! over the reachable part only.
//!
//! The state space is explored breadth-first from the product of the
//! initial sets; a pair gets its index when first seen, so the numbering is
//! deterministic and rows are emitted in index order straight into CSR form.

use super::automaton::{
    Alphabet, Automaton, BitSet, Edge, EventId, RawParts, StateId, StateLabels,
};
use super::control::DesError;
use super::limits::{
    AllocFailed, Cost, Limits, map_bytes, try_extend, try_push, try_room, vec_bytes, with_growth,
};
use rustc_hash::FxHashMap;
use std::sync::Arc;

const NONE: u32 = u32::MAX;

/// Which events may occur in the composition.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Sync {
    /// Shared events synchronise, private events interleave (‖).
    Parallel,
    /// Only shared events, and only when both can take them (×, the meet).
    Product,
}

/// A composed automaton together with the component states of every
/// product state: `(tuples[2k], tuples[2k + 1])` for state `k`.
pub(crate) struct Composed {
    pub parts: RawParts,
    pub tuples: Vec<StateId>,
}

impl Composed {
    /// The component states of product state `k`.
    #[inline]
    pub(crate) fn pair(&self, k: usize) -> (StateId, StateId) {
        (self.tuples[2 * k], self.tuples[2 * k + 1])
    }

    /// The automaton, its states labelled by their component tuples (named
    /// `x|y` from `a`'s and `b`'s names when shown).
    pub(crate) fn into_automaton(self, a: &Automaton, b: &Automaton) -> Automaton {
        let mut parts = self.parts;
        parts.labels =
            StateLabels::tuples(vec![a.labels().clone(), b.labels().clone()], self.tuples);
        parts.into_automaton()
    }
}

/// The union alphabet (events of `a` first, in order, then the new ones of
/// `b`) and, for each event of `b`, its index in the union. Attributes of an
/// event present in both come from `a`. When `b` adds nothing (a spec over
/// the plant's events, the common case) the union is `a`'s alphabet itself.
pub(crate) fn union_alphabet(a: &Arc<Alphabet>, b: &Alphabet) -> (Arc<Alphabet>, Vec<EventId>) {
    let in_a: Option<Vec<EventId>> = b.iter().map(|(_, e)| a.get(&e.name)).collect();
    if let Some(map_b) = in_a {
        return (a.clone(), map_b);
    }
    let mut u = Alphabet::clone(a);
    let map_b = b
        .iter()
        .map(|(_, e)| u.insert(&e.name, e.controllable))
        .collect();
    (Arc::new(u), map_b)
}

/// The edges of an automaton split by whether their event is shared with
/// the other operand, each part in CSR form with its events renumbered.
/// Splitting once up front keeps every product state's work proportional to
/// the edges it can actually use: without it, a spec state with one edge
/// per observation event would be rescanned for private events at every
/// product state it appears in. When no renumbering is needed and one part
/// is empty (a plant whose events the spec all mentions), the automaton's
/// own rows are used and nothing is copied.
enum SplitRows<'a> {
    /// Every edge is shared (`shared == true`) or every edge is private.
    Whole { a: &'a Automaton, shared: bool },
    Split {
        shared_off: Vec<u32>,
        shared: Vec<Edge>,
        private_off: Vec<u32>,
        private: Vec<Edge>,
    },
}

impl<'a> SplitRows<'a> {
    /// `shared_id[e]` is the event's id in the shared numbering or NONE;
    /// `private_id[e]` its id in the union alphabet.
    fn new(a: &'a Automaton, shared_id: &[EventId], private_id: &[EventId]) -> Self {
        let identity = |ids: &[EventId]| ids.iter().enumerate().all(|(i, &id)| id == i as u32);
        if identity(shared_id) {
            return SplitRows::Whole { a, shared: true };
        }
        if shared_id.iter().all(|&id| id == NONE) && identity(private_id) {
            return SplitRows::Whole { a, shared: false };
        }
        let n = a.num_states();
        let (mut shared_off, mut private_off) =
            (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
        let (mut shared, mut private) = (Vec::new(), Vec::new());
        shared_off.push(0);
        private_off.push(0);
        for x in 0..n as StateId {
            let (s0, p0) = (shared.len(), private.len());
            for e in a.edges(x) {
                let sid = shared_id[e.event as usize];
                if sid != NONE {
                    shared.push(Edge {
                        event: sid,
                        target: e.target,
                    });
                } else {
                    private.push(Edge {
                        event: private_id[e.event as usize],
                        target: e.target,
                    });
                }
            }
            shared[s0..].sort_unstable();
            private[p0..].sort_unstable();
            shared_off.push(shared.len() as u32);
            private_off.push(private.len() as u32);
        }
        SplitRows::Split {
            shared_off,
            shared,
            private_off,
            private,
        }
    }

    #[inline]
    fn shared(&self, x: StateId) -> &[Edge] {
        match self {
            SplitRows::Whole { a, shared: true } => a.edges(x),
            SplitRows::Whole { .. } => &[],
            SplitRows::Split {
                shared_off, shared, ..
            } => &shared[shared_off[x as usize] as usize..shared_off[x as usize + 1] as usize],
        }
    }

    #[inline]
    fn private(&self, x: StateId) -> &[Edge] {
        match self {
            SplitRows::Whole { a, shared: false } => a.edges(x),
            SplitRows::Whole { .. } => &[],
            SplitRows::Split {
                private_off,
                private,
                ..
            } => &private[private_off[x as usize] as usize..private_off[x as usize + 1] as usize],
        }
    }
}

/// Product state numbering: a dense table when the full product is small
/// enough (4 bytes a pair, no hashing), a hash map otherwise.
enum PairIndex {
    Dense { table: Vec<StateId>, ny: usize },
    Hash(FxHashMap<u64, StateId>),
}

/// Largest |X|·|Y| for the dense table: 2^25 entries are 128 MiB.
const DENSE_LIMIT: usize = 1 << 25;

/// The dense table only when one side is this small: a plant against a
/// spec of a few states fills most of its |X|·|Y| pairs, two automata of
/// thousands of states each usually reach a sliver of theirs, and a table
/// of |X|·|Y| entries made the composition of two 5 000-state automata
/// cost 100 MB and time quadratic in their size, whatever they reach.
const DENSE_SMALL_SIDE: usize = 256;

impl PairIndex {
    fn new(nx: usize, ny: usize) -> Self {
        match nx.checked_mul(ny) {
            Some(n) if n <= DENSE_LIMIT && nx.min(ny) <= DENSE_SMALL_SIDE => {
                let mut table = Vec::new();
                if table.try_reserve_exact(n).is_ok() {
                    table.resize(n, NONE);
                    return PairIndex::Dense { table, ny };
                }
                // No room for the table: hash, and let the limits speak.
                PairIndex::Hash(FxHashMap::default())
            }
            _ => PairIndex::Hash(FxHashMap::default()),
        }
    }

    /// The id of pair (x, y), numbering it `tuples.len() / 2` (appending
    /// it to `tuples`) when it is new.
    #[inline]
    fn intern(
        &mut self,
        x: StateId,
        y: StateId,
        tuples: &mut Vec<StateId>,
    ) -> Result<StateId, AllocFailed> {
        let next = (tuples.len() / 2) as StateId;
        let slot = match self {
            PairIndex::Dense { table, ny } => &mut table[x as usize * *ny + y as usize],
            PairIndex::Hash(map) => {
                try_room(map)?;
                map.entry((x as u64) << 32 | y as u64).or_insert(NONE)
            }
        };
        if *slot == NONE {
            *slot = next;
            try_push(tuples, x)?;
            try_push(tuples, y)?;
        }
        Ok(*slot)
    }

    /// The heap bytes of the table.
    fn bytes(&self) -> usize {
        match self {
            PairIndex::Dense { table, .. } => vec_bytes(table),
            PairIndex::Hash(map) => map_bytes(map),
        }
    }
}

/// The run of edges with event `ev` in a row sorted by event.
#[inline]
fn run(row: &[Edge], ev: EventId) -> &[Edge] {
    let lo = row.partition_point(|e| e.event < ev);
    let hi = lo + row[lo..].partition_point(|e| e.event == ev);
    &row[lo..hi]
}

pub(crate) fn compose_raw(
    a: &Automaton,
    b: &Automaton,
    mode: Sync,
    limits: &Limits,
    after: Cost,
) -> Result<Composed, DesError> {
    compose_pruned(a, b, mode, limits, after, |_, _, _| false)
}

/// The composition, except that a state for which `leaf(index, x, y)` says
/// true is not expanded: it gets no outgoing edges, and states reachable
/// only through it are never built. supcon uses this for states it already
/// knows must go, which is what keeps it cheap when most of the product is
/// uncontrollable. `after` is what the caller will hold per state and
/// transition of the result besides it, counted against the memory limit
/// as the product grows.
pub(crate) fn compose_pruned(
    a: &Automaton,
    b: &Automaton,
    mode: Sync,
    limits: &Limits,
    after: Cost,
    mut leaf: impl FnMut(usize, StateId, StateId) -> bool,
) -> Result<Composed, DesError> {
    let what = || format!("the composition of `{}` and `{}`", a.name, b.name);
    let (alphabet, map_b) = union_alphabet(a.alphabet_arc(), b.alphabet());
    // Shared events are numbered by their id in the union (= their id in `a`).
    let shared_a: Vec<EventId> = a
        .alphabet()
        .iter()
        .map(|(id, e)| {
            if b.alphabet().contains(&e.name) {
                id
            } else {
                NONE
            }
        })
        .collect();
    let shared_b: Vec<EventId> = b
        .alphabet()
        .iter()
        .map(|(_, e)| a.alphabet().get(&e.name).unwrap_or(NONE))
        .collect();
    let identity: Vec<EventId> = (0..a.alphabet().len() as EventId).collect();
    let ra = SplitRows::new(a, &shared_a, &identity);
    let rb = SplitRows::new(b, &shared_b, &map_b);

    let mut index = PairIndex::new(a.num_states(), b.num_states());
    let mut tuples: Vec<StateId> = Vec::new();
    let mut initial = Vec::new();
    let mut offsets: Vec<u32> = vec![0];
    let mut edges: Vec<Edge> = Vec::new();
    let mut row: Vec<Edge> = Vec::new();
    let mut k = 0usize;
    // The loop's body as a closure returning a refused allocation, so that
    // `?` stays cheap in the hot loop and the error is built once, below.
    let mut build = |index: &mut PairIndex,
                     tuples: &mut Vec<StateId>,
                     offsets: &mut Vec<u32>,
                     edges: &mut Vec<Edge>,
                     k: &mut usize|
     -> Result<Result<(), DesError>, AllocFailed> {
        for &x in a.initial() {
            for &y in b.initial() {
                try_push(&mut initial, index.intern(x, y, tuples)?)?;
            }
        }
        while *k < tuples.len() / 2 {
            // Once a row: a row adds at most its length in states, so the
            // overshoot is bounded and the hot loop stays free of checks.
            let n = tuples.len() / 2;
            let bytes = with_growth(&[
                vec_bytes(tuples),
                vec_bytes(offsets),
                vec_bytes(edges),
                index.bytes(),
            ]) + after.of(n, edges.len());
            if let Err(e) = limits.check(what, *k, n, edges.len(), bytes) {
                return Ok(Err(e));
            }
            let (x, y) = (tuples[2 * *k], tuples[2 * *k + 1]);
            if leaf(*k, x, y) {
                try_push(offsets, edges.len() as u32)?;
                *k += 1;
                continue;
            }
            row.clear();
            let (sa, sb) = (ra.shared(x), rb.shared(y));
            // Walk the shorter shared row and look events up in the longer
            // one, so a state with thousands of edges costs nothing when
            // paired with a state with a few.
            let (short, long, a_is_short) = if sa.len() <= sb.len() {
                (sa, sb, true)
            } else {
                (sb, sa, false)
            };
            let mut i = 0;
            while i < short.len() {
                let ev = short[i].event;
                let mut j = i + 1;
                while j < short.len() && short[j].event == ev {
                    j += 1;
                }
                let other = run(long, ev);
                for s in &short[i..j] {
                    for o in other {
                        let (ta, tb) = if a_is_short {
                            (s.target, o.target)
                        } else {
                            (o.target, s.target)
                        };
                        let t = index.intern(ta, tb, tuples)?;
                        try_push(
                            &mut row,
                            Edge {
                                event: ev,
                                target: t,
                            },
                        )?;
                    }
                }
                i = j;
            }
            if mode == Sync::Parallel {
                for e in ra.private(x) {
                    let t = index.intern(e.target, y, tuples)?;
                    try_push(
                        &mut row,
                        Edge {
                            event: e.event,
                            target: t,
                        },
                    )?;
                }
                for e in rb.private(y) {
                    let t = index.intern(x, e.target, tuples)?;
                    try_push(
                        &mut row,
                        Edge {
                            event: e.event,
                            target: t,
                        },
                    )?;
                }
            }
            row.sort_unstable();
            try_extend(edges, &row)?;
            try_push(offsets, edges.len() as u32)?;
            *k += 1;
        }
        Ok(Ok(()))
    };
    match build(&mut index, &mut tuples, &mut offsets, &mut edges, &mut k) {
        Ok(r) => r?,
        Err(e) => return Err(e.at(what(), tuples.len() / 2)),
    }
    drop(index);
    let n = tuples.len() / 2;
    let mut marked = BitSet::new(n);
    for k in 0..n {
        if a.is_marked(tuples[2 * k]) && b.is_marked(tuples[2 * k + 1]) {
            marked.insert(k);
        }
    }
    let bytes =
        vec_bytes(&tuples) + vec_bytes(&offsets) + vec_bytes(&edges) + after.of(n, edges.len());
    limits.check(what, 1, n, edges.len(), bytes)?;
    edges.shrink_to_fit();
    Ok(Composed {
        parts: RawParts {
            name: format!("{}||{}", a.name, b.name),
            alphabet,
            labels: StateLabels::Anonymous,
            initial,
            marked,
            offsets,
            edges,
        },
        tuples,
    })
}

/// G1 ‖ G2 per Def. 5: shared events synchronise, private ones interleave,
/// the initial set is the product of the initial sets, a state is marked
/// when both components are. Only the reachable part is built. A state of
/// the result keeps its component states ([`Automaton::state_tuple`]); its
/// name `x|y` is built from theirs when shown.
pub fn parallel(a: &Automaton, b: &Automaton) -> Automaton {
    parallel_with(a, b, &Limits::NONE).expect(UNLIMITED)
}

/// What an unlimited construction can only fail on: more than 2^32 - 1
/// states or transitions, which no machine sctc runs on can hold anyway,
/// or memory the system refuses.
pub(crate) const UNLIMITED: &str =
    "a construction without limits outgrew u32 state ids or the memory of the machine";

/// [`parallel`] within `limits`.
pub fn parallel_with(a: &Automaton, b: &Automaton, limits: &Limits) -> Result<Automaton, DesError> {
    parallel_keeping(a, b, limits, Cost::default())
}

/// [`parallel_with`] for a caller that holds `kept` bytes besides (an
/// earlier product it folds into this one).
fn parallel_keeping(
    a: &Automaton,
    b: &Automaton,
    limits: &Limits,
    kept: Cost,
) -> Result<Automaton, DesError> {
    let c = compose_raw(a, b, Sync::Parallel, limits, kept)?;
    Ok(c.into_automaton(a, b))
}

/// [`parallel`], together with the component states of every product
/// state: `pairs[k] = (x, y)` for product state `k`. Checks that ask
/// "does the closed loop reach plant state x" should test these, not the
/// rendered names.
pub fn parallel_with_pairs(a: &Automaton, b: &Automaton) -> (Automaton, Vec<(StateId, StateId)>) {
    let c = compose_raw(a, b, Sync::Parallel, &Limits::NONE, Cost::default()).expect(UNLIMITED);
    let pairs = (0..c.tuples.len() / 2).map(|k| c.pair(k)).collect();
    (c.into_automaton(a, b), pairs)
}

/// G1 ‖ G2 ‖ … folded left to right. An empty list is an error of the caller.
pub fn parallel_all(components: &[&Automaton]) -> Automaton {
    parallel_all_with(components, &Limits::NONE).expect(UNLIMITED)
}

/// [`parallel_all`] within `limits` (each intermediate product counts, and
/// the one it is folded from is kept alive while it is built). The states
/// of the result keep their tuples nested, one pair per fold: 8 bytes a
/// state and level, where a flat tuple would cost 4 per component.
pub fn parallel_all_with(
    components: &[&Automaton],
    limits: &Limits,
) -> Result<Automaton, DesError> {
    let (first, rest) = components
        .split_first()
        .expect("parallel_all needs at least one automaton");
    let mut acc = (*first).clone();
    for c in rest {
        let kept = Cost {
            fixed: acc.heap_bytes(),
            ..Cost::default()
        };
        acc = parallel_keeping(&acc, c, limits, kept)?;
    }
    Ok(acc)
}

/// G1 × G2: only events both can take at once; L(G1 × G2) = L(G1) ∩ L(G2)
/// and likewise for the marked languages.
pub fn product(a: &Automaton, b: &Automaton) -> Automaton {
    let c = compose_raw(a, b, Sync::Product, &Limits::NONE, Cost::default()).expect(UNLIMITED);
    c.into_automaton(a, b)
        .named(format!("{}x{}", a.name, b.name))
}
