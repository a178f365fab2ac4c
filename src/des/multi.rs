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
//! deterministic. The composed automaton carries no state names (callers
//! read the tuples instead), which keeps a 10^6-state product cheap.
//!
//! Every component must be deterministic with exactly one initial state
//! (the only case where the tuple of component states is a function of the
//! string); other inputs are determinised first, as `supcon` does.

use super::automaton::{Alphabet, Automaton, AutomatonBuilder, EventId, StateId};
use super::determinize::determinize;
use rustc_hash::FxHashMap;
use std::borrow::Cow;
use std::collections::VecDeque;

/// The composition and, for composed state `k`, the component states
/// `tuples[k * width .. (k + 1) * width]`.
pub struct Joint {
    pub automaton: Automaton,
    pub tuples: Vec<StateId>,
    pub width: usize,
}

impl Joint {
    /// The component states of composed state `k`.
    pub fn tuple(&self, k: StateId) -> &[StateId] {
        let w = self.width;
        &self.tuples[k as usize * w..(k as usize + 1) * w]
    }
}

/// How composed states are looked up: a packed 128-bit key when the
/// components' state counts fit, a boxed tuple otherwise.
enum Index {
    Packed {
        shifts: Vec<u32>,
        map: FxHashMap<u128, StateId>,
    },
    Boxed(FxHashMap<Box<[StateId]>, StateId>),
}

impl Index {
    fn new(components: &[Cow<'_, Automaton>]) -> Index {
        let mut shifts = Vec::with_capacity(components.len());
        let mut total = 0u32;
        for c in components {
            let bits = usize::BITS - c.num_states().leading_zeros();
            shifts.push(total);
            total += bits.max(1);
        }
        if total <= 128 {
            Index::Packed {
                shifts,
                map: FxHashMap::default(),
            }
        } else {
            Index::Boxed(FxHashMap::default())
        }
    }

    /// The id of `t`, inserting it with `fresh` when new; `true` when new.
    fn get_or_insert(&mut self, t: &[StateId], fresh: StateId) -> (StateId, bool) {
        match self {
            Index::Packed { shifts, map } => {
                let key = t
                    .iter()
                    .zip(shifts.iter())
                    .fold(0u128, |k, (&x, &s)| k | (u128::from(x) << s));
                let e = map.entry(key).or_insert(fresh);
                (*e, *e == fresh)
            }
            Index::Boxed(map) => {
                let e = map.entry(t.into()).or_insert(fresh);
                (*e, *e == fresh)
            }
        }
    }
}

/// G1 ‖ G2 ‖ … ‖ Gn in one pass (see the module header). A state is marked
/// when every component is. An empty list is an error of the caller.
pub fn parallel_n(components: &[&Automaton], name: &str) -> Joint {
    assert!(!components.is_empty(), "parallel_n needs an automaton");
    // Only the ceiling of u32 ids limits this subset construction, as in
    // `determinize`: the components are the callers' own small automata.
    let comps: Vec<Cow<'_, Automaton>> = components
        .iter()
        .map(|a| {
            if a.is_language_deterministic() {
                Cow::Borrowed(*a)
            } else {
                Cow::Owned(determinize(a))
            }
        })
        .collect();
    let width = comps.len();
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
    let mut b = AutomatonBuilder::from_parts(name.to_string(), alphabet, Vec::new(), 0);
    let mut tuples: Vec<StateId> = Vec::new();
    if comps.iter().any(|c| c.initial().is_empty()) {
        return Joint {
            automaton: b.build(),
            tuples,
            width,
        };
    }
    let start: Vec<StateId> = comps.iter().map(|c| c.initial()[0]).collect();
    let mut index = Index::new(&comps);
    index.get_or_insert(&start, 0);
    b.add_state();
    b.set_initial(0);
    tuples.extend_from_slice(&start);
    let mut queue = VecDeque::from([0 as StateId]);
    let mut next = start.clone();
    let mut out: Vec<(EventId, StateId)> = Vec::new();
    while let Some(k) = queue.pop_front() {
        let here: Vec<StateId> = tuples[k as usize * width..(k as usize + 1) * width].to_vec();
        if comps.iter().zip(&here).all(|(c, &x)| c.is_marked(x)) {
            b.set_marked(k);
        }
        out.clear();
        for (ci, c) in comps.iter().enumerate() {
            for e in c.edges(here[ci]) {
                let u = local_to_union[ci][e.event as usize];
                let own = &owners[u as usize];
                // Each event is generated once, by its first owner.
                if own[0].0 != ci {
                    continue;
                }
                next.copy_from_slice(&here);
                next[ci] = e.target;
                let mut ok = true;
                for &(oi, local) in &own[1..] {
                    match comps[oi].successor(here[oi], local) {
                        Some(y) => next[oi] = y,
                        None => {
                            ok = false;
                            break;
                        }
                    }
                }
                if !ok {
                    continue;
                }
                let fresh = (tuples.len() / width) as StateId;
                let (id, new) = index.get_or_insert(&next, fresh);
                if new {
                    b.add_state();
                    tuples.extend_from_slice(&next);
                    queue.push_back(id);
                }
                out.push((u, id));
            }
        }
        for &(u, id) in &out {
            b.add_transition(k, u, id);
        }
    }
    Joint {
        automaton: b.build(),
        tuples,
        width,
    }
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
