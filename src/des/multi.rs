//! N-ary parallel composition on the fly, with the component state of every
//! composed state.
//!
//! `parallel_all` folds binary compositions, which builds (and names) every
//! intermediate product; for a team of followers and their supervisors that
//! is up to a dozen automata of 10^5–10^6 states each. This composes all of
//! them in one breadth-first pass: an event is taken when every component
//! that has it in its alphabet can take it, the others keep their state
//! (Def. 5 for N operands). States are numbered in discovery order from the
//! single initial tuple, rows are emitted in state order, so the result is
//! deterministic. The composed states keep their tuples (4 bytes a
//! component) and no names: a name `a|b|…` is built from the components'
//! when shown, which keeps a 10^6-state product cheap.
//!
//! Every component must be deterministic with exactly one initial state
//! (the only case where the tuple of component states is a function of the
//! string); other inputs are determinised first, as `supcon` does.

use super::automaton::{
    Alphabet, Automaton, BitSet, Edge, EventId, RawParts, StateId, StateLabels,
};
use super::control::DesError;
use super::determinize::determinize_cow;
use super::index::TupleIndex;
use super::limits::{AllocFailed, Limits, try_extend, try_push, vec_bytes, with_growth};
use std::borrow::Cow;
use std::sync::Arc;

/// The composition; its states keep their component tuples
/// ([`Automaton::state_tuple`], [`Joint::tuple`]) and are named
/// `a|b|…` from the components' names when shown.
pub struct Joint {
    pub automaton: Automaton,
    pub width: usize,
}

impl Joint {
    /// The component states of composed state `k`, one per component in
    /// the order given to [`parallel_n`].
    pub fn tuple(&self, k: StateId) -> &[StateId] {
        self.automaton
            .state_tuple(k)
            .expect("the states of a joint composition are tuples")
    }
}

/// An upper bound on the states of [`parallel_n`] of `components`, cheap to
/// compute before building it; `None` when a component is not
/// language-deterministic (its determinisation may have more states than
/// it has).
///
/// The product of the state counts is one bound, but a loose one where a
/// small component couples the others (a formation's interlock lets one
/// follower move at a time: its joint plant reaches 7 % of that product).
/// So each small component `h` is tried as a hub: a reachable tuple
/// projects onto a reachable state of `G_i ‖ G_h` for every other `i`, so
/// the tuples whose hub state is `s` number at most the product over `i`
/// of how many states of `G_i` appear with `s` in `G_i ‖ G_h`. The
/// smallest of the sums over `s` is returned (saturating). For a
/// formation's joint plant it is within a few percent of the real size.
pub fn product_bound(components: &[&Automaton]) -> Option<u128> {
    /// Hubs and pairs are composed only while this small: the bound must
    /// cost little next to the composition it guards.
    const HUB_STATES: usize = 256;
    const PAIR_STATES: usize = 1 << 22;
    if components.iter().any(|a| !a.is_language_deterministic()) {
        return None;
    }
    let sizes: Vec<u128> = components.iter().map(|a| a.num_states() as u128).collect();
    let mut best = sizes.iter().fold(1u128, |p, &n| p.saturating_mul(n));
    for (h, hub) in components.iter().enumerate() {
        if hub.num_states() > HUB_STATES || hub.initial().is_empty() {
            continue;
        }
        let mut per_hub_state = vec![1u128; hub.num_states()];
        for (i, c) in components.iter().enumerate() {
            if i == h {
                continue;
            }
            let pair = c.num_states().saturating_mul(hub.num_states());
            let composed = (pair <= PAIR_STATES)
                .then(|| {
                    super::compose::compose_raw(
                        c,
                        hub,
                        super::compose::Sync::Parallel,
                        &Limits::NONE,
                        Default::default(),
                    )
                    .ok()
                })
                .flatten();
            match composed {
                Some(p) => {
                    let mut count = vec![0u128; hub.num_states()];
                    for k in 0..p.tuples.len() / 2 {
                        count[p.pair(k).1 as usize] += 1;
                    }
                    for (b, n) in per_hub_state.iter_mut().zip(count) {
                        *b = b.saturating_mul(n);
                    }
                }
                None => {
                    for b in &mut per_hub_state {
                        *b = b.saturating_mul(sizes[i]);
                    }
                }
            }
        }
        let bound = per_hub_state
            .iter()
            .fold(0u128, |sum, &b| sum.saturating_add(b));
        best = best.min(bound);
    }
    Some(best)
}

/// Refuses the composition `what` of `components` before it is built when
/// [`product_bound`] says it has more states than `limits` allow: a
/// product that is known to be too large fails at once, not after it has
/// been built up to the limit.
pub fn check_bound(components: &[&Automaton], what: &str, limits: &Limits) -> Result<(), DesError> {
    match product_bound(components) {
        Some(b) if b > limits.max_states as u128 => Err(DesError::TooLarge {
            what: what.to_string(),
            states: b,
            limit: limits.max_states,
        }),
        _ => Ok(()),
    }
}

/// The largest successor table of a component (entries of 4 bytes).
const SUCCESSOR_TABLE: usize = 1 << 16;

/// G1 ‖ G2 ‖ … ‖ Gn in one pass (see the module header). A state is marked
/// when every component is. An empty list is an error of the caller.
pub fn parallel_n(components: &[&Automaton], name: &str) -> Joint {
    parallel_n_with(components, name, &Limits::NONE).expect(super::compose::UNLIMITED)
}

/// [`parallel_n`] within `limits`: the states and the memory of the
/// composition (its tuples, index and rows) count, and a component that
/// must be determinised first counts too.
pub fn parallel_n_with(
    components: &[&Automaton],
    name: &str,
    limits: &Limits,
) -> Result<Joint, DesError> {
    assert!(!components.is_empty(), "parallel_n needs an automaton");
    let comps: Vec<Cow<'_, Automaton>> = components
        .iter()
        .map(|a| determinize_cow(a, limits))
        .collect::<Result<_, _>>()?;
    let width = comps.len();
    let what = || format!("the composition `{name}` of {width} automata");
    // Union alphabet in component order; for each union event, the
    // components that have it and its local id there.
    let mut alphabet = Alphabet::new();
    let mut local_to_union: Vec<Vec<EventId>> = Vec::with_capacity(width);
    for c in &comps {
        let ids = c
            .alphabet()
            .iter()
            .map(|(_, e)| alphabet.insert(&e.name, e.controllable))
            .collect();
        local_to_union.push(ids);
    }
    let mut owners: Vec<Vec<(usize, EventId)>> = vec![Vec::new(); alphabet.len()];
    for (ci, ids) in local_to_union.iter().enumerate() {
        for (local, &u) in ids.iter().enumerate() {
            owners[u as usize].push((ci, local as EventId));
        }
    }
    // Each event is generated once, by its first owner: per component and
    // local event, the union event and the other owners it must be taken
    // by (`NO_EVENT` where the component is not the first owner). A
    // component that generates nothing (a supervisor over its plants'
    // events, an interlock) is not scanned at all.
    const NO_EVENT: u32 = u32::MAX;
    let generated: Vec<Vec<u32>> = local_to_union
        .iter()
        .enumerate()
        .map(|(ci, ids)| {
            ids.iter()
                .map(|&u| {
                    if owners[u as usize][0].0 == ci {
                        u
                    } else {
                        NO_EVENT
                    }
                })
                .collect()
        })
        .collect();
    let generates: Vec<bool> = generated
        .iter()
        .map(|g| g.iter().any(|&u| u != NO_EVENT))
        .collect();
    // A small component's successors as a table (state × event; `NO_EVENT`
    // where there is none): an interlock or a follower's plant is asked for
    // a successor at almost every transition of the composition, and a
    // table lookup beats a search of its row.
    let succ_tables: Vec<Option<Vec<StateId>>> = comps
        .iter()
        .map(|c| {
            let events = c.alphabet().len();
            (c.num_states().saturating_mul(events) <= SUCCESSOR_TABLE).then(|| {
                let mut t = vec![NO_EVENT; c.num_states() * events];
                for (x, e, y) in c.transitions() {
                    t[x as usize * events + e as usize] = y;
                }
                t
            })
        })
        .collect();
    let alphabet: Arc<Alphabet> = Arc::new(alphabet);
    if let Some(j) = covered_n(&comps, name, &alphabet, &local_to_union, &owners, limits) {
        return j;
    }
    let parts: Vec<StateLabels> = comps.iter().map(|c| c.labels().clone()).collect();
    let mut tuples: Vec<StateId> = Vec::new();
    let mut offsets: Vec<u32> = vec![0];
    let mut edges: Vec<Edge> = Vec::new();
    let mut initial = Vec::new();
    let sizes: Vec<u64> = comps.iter().map(|c| c.num_states() as u64).collect();
    let mut index = TupleIndex::new(&sizes);
    let mut build = |tuples: &mut Vec<StateId>,
                     offsets: &mut Vec<u32>,
                     edges: &mut Vec<Edge>|
     -> Result<Result<(), DesError>, AllocFailed> {
        if comps.iter().any(|c| c.initial().is_empty()) {
            return Ok(Ok(()));
        }
        let start: Vec<StateId> = comps.iter().map(|c| c.initial()[0]).collect();
        index.intern(&start, tuples)?;
        initial.push(0);
        let mut here = start.clone();
        let mut next = start;
        let mut row: Vec<Edge> = Vec::new();
        let mut k = 0usize;
        while k < tuples.len() / width {
            let n = tuples.len() / width;
            let bytes = with_growth(&[
                vec_bytes(tuples),
                index.bytes(),
                vec_bytes(offsets),
                vec_bytes(edges),
            ]) + n / 8;
            if let Err(e) = limits.check(what, k, n, edges.len(), bytes) {
                return Ok(Err(e));
            }
            here.copy_from_slice(&tuples[k * width..(k + 1) * width]);
            row.clear();
            for (ci, c) in comps.iter().enumerate() {
                if !generates[ci] {
                    continue;
                }
                for e in c.edges(here[ci]) {
                    let u = generated[ci][e.event as usize];
                    if u == NO_EVENT {
                        continue;
                    }
                    let own = &owners[u as usize];
                    next.copy_from_slice(&here);
                    next[ci] = e.target;
                    let mut ok = true;
                    for &(oi, local) in &own[1..] {
                        let y = match &succ_tables[oi] {
                            Some(t) => {
                                t[here[oi] as usize * local_to_union[oi].len() + local as usize]
                            }
                            None => comps[oi].successor(here[oi], local).unwrap_or(NO_EVENT),
                        };
                        if y == NO_EVENT {
                            ok = false;
                            break;
                        }
                        next[oi] = y;
                    }
                    if !ok {
                        continue;
                    }
                    let (id, _) = index.intern(&next, tuples)?;
                    try_push(
                        &mut row,
                        Edge {
                            event: u,
                            target: id,
                        },
                    )?;
                }
            }
            row.sort_unstable();
            row.dedup();
            try_extend(edges, &row)?;
            try_push(offsets, edges.len() as u32)?;
            k += 1;
        }
        Ok(Ok(()))
    };
    match build(&mut tuples, &mut offsets, &mut edges) {
        Ok(r) => r?,
        Err(e) => return Err(e.at(what(), tuples.len() / width)),
    }
    drop(index);
    let n = tuples.len() / width;
    limits.check(what, 1, n, edges.len(), 0)?;
    let mut marked = BitSet::new(n);
    for k in 0..n {
        let t = &tuples[k * width..(k + 1) * width];
        if comps.iter().zip(t).all(|(c, &x)| c.is_marked(x)) {
            marked.insert(k);
        }
    }
    // A composition of automata without an initial state has no states.
    if offsets.len() < n + 1 {
        offsets.resize(n + 1, edges.len() as u32);
    }
    edges.shrink_to_fit();
    tuples.shrink_to_fit();
    let automaton = RawParts {
        name: name.to_string(),
        alphabet,
        labels: StateLabels::tuples(parts, tuples),
        initial,
        marked,
        offsets,
        edges,
    }
    .into_automaton();
    Ok(Joint { automaton, width })
}

/// [`parallel_n_with`] when one component already determines the
/// composition: a supervisor composed with the components of its plant
/// (the closed loop of a formation). As `compose`'s covered case, checked
/// state by state: the component `S` has every event of the composition,
/// numbered as in it, and one initial state, as has every component; walking
/// `S` from its initial state in its own order, each edge must be taken by
/// every other component that has the event, in exactly one way, from the
/// states `S`'s state stands for, and a state of `S` reached twice must
/// stand for the same tuple. The composition is then `S`'s states and
/// transitions with those tuples, numbered as the general construction
/// numbers them (it finds a state's successors in the order of their union
/// ids, which is `S`'s row order), and it shares `S`'s transitions. `None`
/// when anything differs.
fn covered_n(
    comps: &[Cow<'_, Automaton>],
    name: &str,
    alphabet: &Arc<Alphabet>,
    local_to_union: &[Vec<EventId>],
    owners: &[Vec<(usize, EventId)>],
    limits: &Limits,
) -> Option<Result<Joint, DesError>> {
    let width = comps.len();
    if comps.iter().any(|c| c.initial().len() != 1) {
        return None;
    }
    // Each component with every event, numbered as in the union, the last
    // first (a supervisor is written after its plant).
    (0..width)
        .rev()
        .filter(|&i| {
            local_to_union[i].len() == alphabet.len()
                && local_to_union[i]
                    .iter()
                    .enumerate()
                    .all(|(l, &u)| u == l as EventId)
        })
        .find_map(|si| follow_n(comps, si, name, alphabet, owners, limits))
}

/// [`covered_n`] with component `si` as the one that determines the rest.
fn follow_n(
    comps: &[Cow<'_, Automaton>],
    si: usize,
    name: &str,
    alphabet: &Arc<Alphabet>,
    owners: &[Vec<(usize, EventId)>],
    limits: &Limits,
) -> Option<Result<Joint, DesError>> {
    let width = comps.len();
    let s = &comps[si];
    let n = s.num_states();
    if s.initial()[0] != 0 {
        return None;
    }
    let what = || format!("the composition `{name}` of {width} automata");
    let mut tuples: Vec<StateId> = Vec::new();
    tuples.try_reserve_exact(width.checked_mul(n)?).ok()?;
    tuples.extend(comps.iter().map(|c| c.initial()[0]));
    let mut next: Vec<StateId> = vec![0; width];
    // The small components' targets as tables, as in `parallel_n_with`
    // (`NO_TARGET`: none, `MANY`: more than one); each of S's transitions
    // asks them, 10^6–10^7 times for a formation's closed loop.
    const NO_TARGET: StateId = StateId::MAX;
    const MANY: StateId = StateId::MAX - 1;
    let tables: Vec<Option<Vec<StateId>>> = comps
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let events = c.alphabet().len();
            (i != si && c.num_states().saturating_mul(events) <= SUCCESSOR_TABLE).then(|| {
                let mut t = vec![NO_TARGET; c.num_states() * events];
                for (x, e, y) in c.transitions() {
                    let slot = &mut t[x as usize * events + e as usize];
                    *slot = if *slot == NO_TARGET { y } else { MANY };
                }
                t
            })
        })
        .collect();
    let mut found = 1usize;
    for k in 0..n {
        if k >= found {
            return None;
        }
        let transitions = s.edges_before(k as StateId);
        let bytes = vec_bytes(&tuples) + n / 8;
        if let Err(e) = limits.check(what, k, found, transitions, bytes) {
            return Some(Err(e));
        }
        let mut last = u32::MAX;
        for e in s.edges(k as StateId) {
            if e.event == last {
                return None; // S is nondeterministic
            }
            last = e.event;
            next.copy_from_slice(&tuples[k * width..(k + 1) * width]);
            for &(oi, local) in &owners[e.event as usize] {
                if oi == si {
                    continue;
                }
                next[oi] = match &tables[oi] {
                    Some(t) => {
                        let events = comps[oi].alphabet().len();
                        match t[next[oi] as usize * events + local as usize] {
                            NO_TARGET | MANY => return None,
                            y => y,
                        }
                    }
                    None => {
                        let [step] = comps[oi].targets(next[oi], local) else {
                            return None;
                        };
                        step.target
                    }
                };
            }
            next[si] = e.target;
            let t = e.target as usize;
            if t == found {
                tuples.extend_from_slice(&next);
                found += 1;
            } else if t > found
                || !tuples[t * width..(t + 1) * width]
                    .iter()
                    .zip(&next)
                    .all(|(a, b)| a == b)
            {
                return None;
            }
        }
    }
    let transitions = s.num_transitions();
    if let Err(e) = limits.check(what, 1, n, transitions, vec_bytes(&tuples) + n / 8) {
        return Some(Err(e));
    }
    let mut marked = BitSet::new(n);
    for k in 0..n {
        let t = &tuples[k * width..(k + 1) * width];
        if comps.iter().zip(t).all(|(c, &x)| c.is_marked(x)) {
            marked.insert(k);
        }
    }
    let parts: Vec<StateLabels> = comps.iter().map(|c| c.labels().clone()).collect();
    let automaton = Automaton::with_rows_of(
        s,
        name.to_string(),
        alphabet.clone(),
        StateLabels::tuples(parts, tuples),
        vec![0],
        marked,
    );
    Some(Ok(Joint { automaton, width }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::{parallel, random};

    #[test]
    fn agrees_with_folded_parallel_on_random_automata() {
        for seed in 0..30 {
            let (a, b) = random::random_instance(seed, &random::InstanceParams::default());
            let folded = parallel(&crate::des::determinize(&a), &crate::des::determinize(&b));
            let joint = parallel_n(&[&a, &b], "j");
            let j = &joint.automaton;
            assert_eq!(j.num_states(), folded.num_states(), "seed {seed}");
            assert_eq!(j.num_transitions(), folded.num_transitions(), "seed {seed}");
            assert_eq!(j.num_marked(), folded.num_marked(), "seed {seed}");
            let rel = crate::des::compare(j, &folded);
            assert_eq!(rel.generated, crate::des::Relation::Equal, "seed {seed}");
            assert_eq!(rel.marked, crate::des::Relation::Equal, "seed {seed}");
        }
    }
}
