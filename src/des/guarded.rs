//! N-ary parallel composition with guarded edges, on the fly, within
//! [`Limits`]: the engine behind model files whose edges and requirements
//! depend on where the other automata are (CIF's `when` guards over
//! locations, state and state-event requirements).
//!
//! The caller says which edges are enabled in a given tuple of component
//! states (`enabled`), which tuples are initial and which are marked. An
//! event is taken when every component with it in its alphabet has an
//! enabled edge for it; components may be nondeterministic, and then every
//! combination of enabled targets is a transition. States are numbered in
//! breadth-first discovery order from the initial tuples in the order
//! given, so the result is deterministic. The composed automaton carries
//! no state names: callers read the tuples (`Joint::tuple`).

use super::automaton::{Alphabet, Automaton, AutomatonBuilder, EventId, StateId, StateLabels};
use super::control::DesError;
use super::limits::{Limits, vec_bytes, with_growth};
use super::multi::Joint;
use rustc_hash::FxHashMap;
use std::collections::VecDeque;

/// What the composition asks of its caller.
pub trait Guards {
    /// Whether component `c`'s edge `source -event-> target` (its local
    /// event id) may be taken in the composed state `tuple`.
    fn enabled(
        &self,
        c: usize,
        source: StateId,
        event: EventId,
        target: StateId,
        tuple: &[StateId],
    ) -> bool;
    /// Whether the composed state `tuple` is marked.
    fn marked(&self, tuple: &[StateId]) -> bool;
}

/// Tuples to ids: a packed key when the components' state counts fit in
/// 128 bits, the tuple itself otherwise.
enum TupleIndex {
    Packed(Vec<u32>, FxHashMap<u128, StateId>),
    Boxed(FxHashMap<Box<[StateId]>, StateId>),
}

impl TupleIndex {
    fn new(components: &[&Automaton]) -> Self {
        let mut shifts = Vec::with_capacity(components.len());
        let mut total = 0u32;
        for c in components {
            shifts.push(total);
            total += (usize::BITS - c.num_states().leading_zeros()).max(1);
        }
        if total <= 128 {
            TupleIndex::Packed(shifts, FxHashMap::default())
        } else {
            TupleIndex::Boxed(FxHashMap::default())
        }
    }

    fn id(&mut self, t: &[StateId], fresh: StateId) -> (StateId, bool) {
        let id = match self {
            TupleIndex::Packed(shifts, map) => {
                let key = t
                    .iter()
                    .zip(shifts.iter())
                    .fold(0u128, |k, (&x, &s)| k | (u128::from(x) << s));
                *map.entry(key).or_insert(fresh)
            }
            TupleIndex::Boxed(map) => *map.entry(t.into()).or_insert(fresh),
        };
        (id, id == fresh)
    }
}

/// The reachable part of the guarded composition of `components` from
/// `initial` (tuples of component states), named `name`.
pub fn compose_guarded(
    components: &[&Automaton],
    initial: &[Vec<StateId>],
    guards: &impl Guards,
    name: &str,
    limits: &Limits,
) -> Result<Joint, DesError> {
    let width = components.len();
    let mut alphabet = Alphabet::new();
    let mut to_union: Vec<Vec<EventId>> = Vec::with_capacity(width);
    for c in components {
        to_union.push(
            c.alphabet()
                .iter()
                .map(|(_, e)| alphabet.insert(&e.name, e.controllable))
                .collect(),
        );
    }
    let mut owners: Vec<Vec<(usize, EventId)>> = vec![Vec::new(); alphabet.len()];
    for (ci, ids) in to_union.iter().enumerate() {
        for (local, &u) in ids.iter().enumerate() {
            owners[u as usize].push((ci, local as EventId));
        }
    }
    let mut b = AutomatonBuilder::from_parts(name.to_string(), alphabet, Vec::new(), 0);
    let mut tuples: Vec<StateId> = Vec::new();
    let mut index = TupleIndex::new(components);
    let mut queue = VecDeque::new();
    for t in initial {
        let fresh = (tuples.len() / width.max(1)) as StateId;
        let (id, new) = index.id(t, fresh);
        if new {
            b.add_state();
            tuples.extend_from_slice(t);
            queue.push_back(id);
        }
        b.set_initial(id);
    }
    let what = || format!("the composition `{name}`");
    // What the construction holds: the tuples, their index (a key and an
    // id a state, or a boxed tuple) and the builder's transitions (a
    // triple each), with room for the next growth of the largest.
    let held = |tuples: &Vec<StateId>, transitions: usize| {
        let states = tuples.len() / width.max(1);
        with_growth(&[
            vec_bytes(tuples),
            states.saturating_mul(24 + 4 * width),
            transitions.saturating_mul(12),
        ])
    };
    let mut transitions = 0usize;
    let mut here: Vec<StateId> = Vec::with_capacity(width);
    // Per owner of the event at hand, its enabled targets.
    let mut choices: Vec<Vec<StateId>> = vec![Vec::new(); width];
    let mut next: Vec<StateId> = vec![0; width];
    let mut out: Vec<(EventId, StateId)> = Vec::new();
    let mut expanded = 0usize;
    while let Some(k) = queue.pop_front() {
        expanded += 1;
        limits.check(
            what,
            expanded,
            b.num_states(),
            transitions,
            held(&tuples, transitions),
        )?;
        here.clear();
        here.extend_from_slice(&tuples[k as usize * width..(k as usize + 1) * width]);
        if guards.marked(&here) {
            b.set_marked(k);
        }
        out.clear();
        for (ci, c) in components.iter().enumerate() {
            let row = c.edges(here[ci]);
            let mut i = 0;
            while i < row.len() {
                let local = row[i].event;
                let mut j = i;
                while j < row.len() && row[j].event == local {
                    j += 1;
                }
                let group = &row[i..j];
                i = j;
                let u = to_union[ci][local as usize];
                let own = &owners[u as usize];
                // Each event is generated once, by its first owner.
                if own[0].0 != ci {
                    continue;
                }
                let mut blocked = false;
                for &(oi, ol) in own {
                    let targets: &[super::Edge] = if oi == ci {
                        group
                    } else {
                        components[oi].targets(here[oi], ol)
                    };
                    let ch = &mut choices[oi];
                    ch.clear();
                    ch.extend(
                        targets
                            .iter()
                            .filter(|e| guards.enabled(oi, here[oi], ol, e.target, &here))
                            .map(|e| e.target),
                    );
                    if ch.is_empty() {
                        blocked = true;
                        break;
                    }
                }
                if blocked {
                    continue;
                }
                // Every combination of the owners' enabled targets.
                let mut pick = vec![0usize; own.len()];
                loop {
                    next.copy_from_slice(&here);
                    for (p, &(oi, _)) in pick.iter().zip(own) {
                        next[oi] = choices[oi][*p];
                    }
                    let fresh = (tuples.len() / width) as StateId;
                    let (id, new) = index.id(&next, fresh);
                    if new {
                        b.add_state();
                        tuples.extend_from_slice(&next);
                        queue.push_back(id);
                        limits.check(
                            what,
                            expanded,
                            b.num_states(),
                            transitions,
                            held(&tuples, transitions),
                        )?;
                    }
                    out.push((u, id));
                    let mut d = 0;
                    while d < own.len() {
                        pick[d] += 1;
                        if pick[d] < choices[own[d].0].len() {
                            break;
                        }
                        pick[d] = 0;
                        d += 1;
                    }
                    if d == own.len() {
                        break;
                    }
                }
            }
        }
        transitions += out.len();
        for &(u, id) in &out {
            b.add_transition(k, u, id);
        }
    }
    let parts = components.iter().map(|c| c.labels().clone()).collect();
    Ok(Joint {
        automaton: b.build().with_labels(StateLabels::tuples(parts, tuples)),
        width,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::{multi::parallel_n, random};

    struct Plain<'a>(&'a [&'a Automaton]);
    impl Guards for Plain<'_> {
        fn enabled(&self, _: usize, _: StateId, _: EventId, _: StateId, _: &[StateId]) -> bool {
            true
        }
        fn marked(&self, t: &[StateId]) -> bool {
            self.0.iter().zip(t).all(|(c, &x)| c.is_marked(x))
        }
    }

    #[test]
    fn without_guards_it_is_parallel_n() {
        for seed in 0..30 {
            let (a, b) = random::random_instance(seed, &random::InstanceParams::default());
            let (a, b) = (crate::des::determinize(&a), crate::des::determinize(&b));
            if a.initial().is_empty() || b.initial().is_empty() {
                continue;
            }
            let comps = [&a, &b];
            let init = vec![vec![a.initial()[0], b.initial()[0]]];
            let g = compose_guarded(&comps, &init, &Plain(&comps), "g", &Limits::NONE).unwrap();
            let n = parallel_n(&comps, "n");
            let tuples = |j: &Joint| {
                (0..j.automaton.num_states() as StateId)
                    .map(|k| j.tuple(k).to_vec())
                    .collect::<Vec<_>>()
            };
            assert_eq!(tuples(&g), tuples(&n), "seed {seed}");
            assert_eq!(
                g.automaton.transitions().collect::<Vec<_>>(),
                n.automaton.transitions().collect::<Vec<_>>()
            );
            assert_eq!(g.automaton.num_marked(), n.automaton.num_marked());
        }
    }

    #[test]
    fn stops_at_the_limit() {
        // The first seed whose product is big enough to cut.
        let (a, b) = (0..)
            .map(|seed| random::random_instance(seed, &random::InstanceParams::default()))
            .map(|(a, b)| (crate::des::determinize(&a), crate::des::determinize(&b)))
            .find(|(a, b)| {
                !a.initial().is_empty()
                    && !b.initial().is_empty()
                    && crate::des::parallel(a, b).num_states() > 2
            })
            .expect("some seed");
        let comps = [&a, &b];
        let init = vec![vec![a.initial()[0], b.initial()[0]]];
        let all = compose_guarded(&comps, &init, &Plain(&comps), "g", &Limits::NONE).unwrap();
        let n = all.automaton.num_states();
        assert!(n > 2);
        let r = compose_guarded(&comps, &init, &Plain(&comps), "g", &Limits::new(n - 1));
        assert!(matches!(r, Err(DesError::StateLimit { .. })));
        assert!(compose_guarded(&comps, &init, &Plain(&comps), "g", &Limits::new(n)).is_ok());
    }
}
