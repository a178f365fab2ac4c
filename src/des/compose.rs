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
use super::index::TupleIndex;
use super::limits::{AllocFailed, Cost, Limits, try_extend, try_push, vec_bytes, with_growth};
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
    /// The operand whose transitions these are, when the composition has
    /// exactly its transitions ([`covered`]): `parts` then has no rows.
    pub rows_of: Option<Automaton>,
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
        let labels = StateLabels::tuples(vec![a.labels().clone(), b.labels().clone()], self.tuples);
        match self.rows_of {
            Some(s) => Automaton::with_rows_of(
                &s,
                parts.name,
                parts.alphabet,
                labels,
                parts.initial,
                parts.marked,
            ),
            None => {
                parts.labels = labels;
                parts.into_automaton()
            }
        }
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
/// enough (4 bytes a pair, no hashing), otherwise a [`TupleIndex`], which
/// hashes the pairs until it finds that one side determines the other (a
/// supervisor and its plant), and then looks them up by that side.
enum PairIndex {
    Dense { table: Vec<StateId>, ny: usize },
    Tuples(TupleIndex),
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
        let tuples = || PairIndex::Tuples(TupleIndex::new(&[nx as u64, ny as u64]));
        match nx.checked_mul(ny) {
            Some(n) if n <= DENSE_LIMIT && nx.min(ny) <= DENSE_SMALL_SIDE => {
                let mut table = Vec::new();
                if table.try_reserve_exact(n).is_ok() {
                    table.resize(n, NONE);
                    return PairIndex::Dense { table, ny };
                }
                // No room for the table: the general index, and let the
                // limits speak.
                tuples()
            }
            _ => tuples(),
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
        match self {
            PairIndex::Dense { table, ny } => {
                let next = (tuples.len() / 2) as StateId;
                let slot = &mut table[x as usize * *ny + y as usize];
                if *slot == NONE {
                    *slot = next;
                    try_push(tuples, x)?;
                    try_push(tuples, y)?;
                }
                Ok(*slot)
            }
            PairIndex::Tuples(index) => Ok(index.intern(&[x, y], tuples)?.0),
        }
    }

    /// The heap bytes of the table.
    fn bytes(&self) -> usize {
        match self {
            PairIndex::Dense { table, .. } => vec_bytes(table),
            PairIndex::Tuples(index) => index.bytes(),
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
    if let Some(c) = covered(a, b, limits, after, &mut |_, _, _| false) {
        return c;
    }
    compose_pruned(a, b, mode, limits, after, |_, _, _| false)
}

/// The composition when one operand already determines it, built without
/// an index: a supervisor synthesised from its plant (or any automaton `S`
/// whose states follow the other's, `G`) composed with that plant.
///
/// It applies when both have the same events and one initial state each,
/// and `S`'s events are numbered as in the composition; it is *checked*,
/// state by state, never assumed: walking `S` from its initial state, each
/// edge must be one `G` takes from the state that `S`'s state stands for
/// (`φ(s)`), and a state reached twice must stand for the same state of
/// `G` both times. Then the reachable pairs are exactly `(s, φ(s))` and the
/// transitions exactly `S`'s. And when `S`'s states are numbered in the
/// order the composition finds them (breadth first, rows in event order,
/// which is how compositions and supcon number theirs), its numbering is
/// the composition's, and the result shares `S`'s transitions instead of
/// copying them. `None` as soon as anything differs: the general
/// construction then runs, and gives the same automaton by another route.
///
/// `give_up(k, x, y)` is asked of every state (k, its pair): true ends the
/// attempt (supcon asks whether the general construction would prune the
/// state, which this one cannot).
pub(crate) fn covered(
    a: &Automaton,
    b: &Automaton,
    limits: &Limits,
    after: Cost,
    give_up: &mut dyn FnMut(usize, StateId, StateId) -> bool,
) -> Option<Result<Composed, DesError>> {
    let (alphabet, map_b) = union_alphabet(a.alphabet_arc(), b.alphabet());
    if !Arc::ptr_eq(&alphabet, a.alphabet_arc())
        || a.alphabet().len() != b.alphabet().len()
        || a.initial().len() != 1
        || b.initial().len() != 1
    {
        return None;
    }
    // b's events are numbered as in the union (a's): S may be b.
    let b_as_union = map_b.iter().enumerate().all(|(i, &u)| u == i as EventId);
    if b_as_union && let Some(r) = follow(a, b, &map_b, true, limits, after, give_up) {
        return Some(r);
    }
    // S = a: its events are the union's; G = b is looked up by b's ids.
    let mut a_to_b = vec![NONE; a.alphabet().len()];
    for (i, &u) in map_b.iter().enumerate() {
        a_to_b[u as usize] = i as EventId;
    }
    follow(b, a, &a_to_b, false, limits, after, give_up)
}

/// [`covered`] with `s` the determining operand (`b` when `s_is_b`, else
/// `a`) and `g` the other; `to_g[e]` is `g`'s id of `s`'s event `e`.
fn follow(
    g: &Automaton,
    s: &Automaton,
    to_g: &[EventId],
    s_is_b: bool,
    limits: &Limits,
    after: Cost,
    give_up: &mut dyn FnMut(usize, StateId, StateId) -> bool,
) -> Option<Result<Composed, DesError>> {
    let (a, b) = if s_is_b { (g, s) } else { (s, g) };
    let what = || format!("the composition of `{}` and `{}`", a.name, b.name);
    let n = s.num_states();
    if s.initial()[0] != 0 {
        return None;
    }
    // The pairs, in (a, b) order; which side is S.
    let (si, gi) = if s_is_b { (1, 0) } else { (0, 1) };
    let mut tuples: Vec<StateId> = Vec::new();
    tuples.try_reserve_exact(2 * n).ok()?;
    let mut pair = [0; 2];
    pair[si] = 0;
    pair[gi] = g.initial()[0];
    tuples.extend_from_slice(&pair);
    let mut found = 1usize;
    for k in 0..n {
        // A state not found before its turn: S has states the walk does
        // not reach in this order.
        if k >= found {
            return None;
        }
        let transitions = s.edges_before(k as StateId);
        let bytes = vec_bytes(&tuples) + n / 8 + after.of(found, transitions);
        if let Err(e) = limits.check(what, k, found, transitions, bytes) {
            return Some(Err(e));
        }
        if give_up(k, tuples[2 * k], tuples[2 * k + 1]) {
            return None;
        }
        let x = tuples[2 * k + gi];
        let mut last = NONE;
        for e in s.edges(k as StateId) {
            if e.event == last {
                return None; // S is nondeterministic
            }
            last = e.event;
            let step = g.targets(x, to_g[e.event as usize]);
            // G must take the edge, and only one way.
            let [step] = step else {
                return None;
            };
            let t = e.target as usize;
            if t == found {
                pair[si] = e.target;
                pair[gi] = step.target;
                tuples.extend_from_slice(&pair);
                found += 1;
            } else if t > found || tuples[2 * t + gi] != step.target {
                return None;
            }
        }
    }
    let transitions = s.num_transitions();
    let bytes = vec_bytes(&tuples) + n / 8 + after.of(n, transitions);
    if let Err(e) = limits.check(what, 1, n, transitions, bytes) {
        return Some(Err(e));
    }
    let mut marked = BitSet::new(n);
    for k in 0..n {
        if a.is_marked(tuples[2 * k]) && b.is_marked(tuples[2 * k + 1]) {
            marked.insert(k);
        }
    }
    Some(Ok(Composed {
        parts: RawParts {
            name: format!("{}||{}", a.name, b.name),
            alphabet: a.alphabet_arc().clone(),
            labels: StateLabels::Anonymous,
            initial: vec![0],
            marked,
            offsets: Vec::new(),
            edges: Vec::new(),
        },
        tuples,
        rows_of: Some(s.clone()),
    }))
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
        rows_of: None,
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
