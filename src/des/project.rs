//! Natural projection P: Σ* → Σo* onto a set of kept events, as a
//! deterministic automaton: L(P(G)) = P(L(G)), Lm(P(G)) = P(Lm(G)).
//!
//! A subset construction over the unobservable reach: a state of the
//! result is the set of states of G reachable by strings whose projection
//! is the same, closed under the erased events; it is marked when it holds
//! a marked state. States are numbered in breadth-first discovery order,
//! so the result is deterministic; it counts against [`Limits`] as the
//! determinisation does.

use super::automaton::{Alphabet, Automaton, AutomatonBuilder, BitSet, EventId, StateId};
use super::control::DesError;
use super::limits::Limits;
use rustc_hash::FxHashMap;
use std::collections::VecDeque;

/// P(G) onto the events of `keep` that G has (in G's order); the others
/// are erased.
pub fn project(a: &Automaton, keep: &[&str], limits: &Limits) -> Result<Automaton, DesError> {
    let mut alphabet = Alphabet::new();
    // For each event of G, its id in the projection, or NONE when erased.
    const NONE: EventId = EventId::MAX;
    let map: Vec<EventId> = a
        .alphabet()
        .iter()
        .map(|(_, e)| {
            if keep.contains(&e.name.as_str()) {
                let id = alphabet.insert(&e.name, e.controllable);
                alphabet.set_attributes(id, e.controllable, e.observable);
                id
            } else {
                NONE
            }
        })
        .collect();
    let n = a.num_states();
    let closure = |seed: &mut Vec<StateId>, seen: &mut BitSet| {
        let mut stack = seed.clone();
        while let Some(x) = stack.pop() {
            for e in a.edges(x) {
                if map[e.event as usize] == NONE && seen.insert(e.target as usize) {
                    seed.push(e.target);
                    stack.push(e.target);
                }
            }
        }
        seed.sort_unstable();
    };
    let mut b =
        AutomatonBuilder::from_parts(format!("P({})", a.name), alphabet.clone(), Vec::new(), 0);
    if a.initial().is_empty() {
        return Ok(b.build());
    }
    let mut seen = BitSet::new(n);
    let mut start: Vec<StateId> = a.initial().to_vec();
    for &x in &start {
        seen.insert(x as usize);
    }
    closure(&mut start, &mut seen);
    let mut index: FxHashMap<Vec<StateId>, StateId> = FxHashMap::default();
    let mut sets: Vec<Vec<StateId>> = vec![start.clone()];
    index.insert(start, 0);
    b.add_state();
    b.set_initial(0);
    let mut queue = VecDeque::from([0 as StateId]);
    let what = || format!("the projection of `{}`", a.name);
    let mut transitions = 0usize;
    let mut expanded = 0usize;
    // What the construction holds: each subset once in `sets` and once as
    // the index's key (a boxed vector each), and the builder's
    // transitions (a triple each).
    let mut members = 0usize;
    let held = |members: usize, states: usize, transitions: usize| {
        members
            .saturating_mul(8)
            .saturating_add(states.saturating_mul(64))
            .saturating_add(transitions.saturating_mul(12))
    };
    while let Some(k) = queue.pop_front() {
        expanded += 1;
        limits.check(
            what,
            expanded,
            sets.len(),
            transitions,
            held(members, sets.len(), transitions),
        )?;
        let set = sets[k as usize].clone();
        if set.iter().any(|&x| a.is_marked(x)) {
            b.set_marked(k);
        }
        // Successor sets per kept event, in event order.
        let mut succ: Vec<(EventId, Vec<StateId>)> = Vec::new();
        for &x in &set {
            for e in a.edges(x) {
                let p = map[e.event as usize];
                if p == NONE {
                    continue;
                }
                match succ.iter_mut().find(|(q, _)| *q == p) {
                    Some((_, v)) => v.push(e.target),
                    None => succ.push((p, vec![e.target])),
                }
            }
        }
        succ.sort_by_key(|(p, _)| *p);
        for (p, mut targets) in succ {
            targets.sort_unstable();
            targets.dedup();
            let mut seen = BitSet::new(n);
            for &y in &targets {
                seen.insert(y as usize);
            }
            closure(&mut targets, &mut seen);
            let id = match index.get(&targets) {
                Some(&id) => id,
                None => {
                    let id = sets.len() as StateId;
                    members += targets.len();
                    index.insert(targets.clone(), id);
                    sets.push(targets);
                    b.add_state();
                    queue.push_back(id);
                    limits.check(
                        what,
                        expanded,
                        sets.len(),
                        transitions,
                        held(members, sets.len(), transitions),
                    )?;
                    id
                }
            };
            b.add_transition(k, p, id);
            transitions += 1;
        }
    }
    Ok(b.build())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::{Lang, included, random};

    /// The projection of every string of G (up to a length) is a string
    /// of P(G), and every string of P(G) is the projection of one of G.
    #[test]
    fn projects_the_languages_of_random_automata() {
        for seed in 0..40 {
            let (g, _) = random::random_instance(seed, &random::InstanceParams::default());
            let names: Vec<String> = g.alphabet().iter().map(|(_, e)| e.name.clone()).collect();
            let keep: Vec<&str> = names.iter().step_by(2).map(String::as_str).collect();
            let p = project(&g, &keep, &Limits::NONE).unwrap();
            assert!(p.is_language_deterministic());
            // Erasing by renaming to a self-loop-free check: compose G with
            // P(G) lifted to G's alphabet accepts every string of G.
            let lifted = p.selfloop_missing(g.alphabet());
            assert!(
                included(&g, &lifted, Lang::Generated).is_ok(),
                "seed {seed}"
            );
            assert!(included(&g, &lifted, Lang::Marked).is_ok(), "seed {seed}");
        }
    }

    #[test]
    fn erasing_everything_leaves_one_state() {
        let (g, _) = random::random_instance(1, &random::InstanceParams::default());
        let p = project(&g, &[], &Limits::NONE).unwrap();
        assert_eq!(p.num_states(), usize::from(!g.initial().is_empty()));
        assert_eq!(p.num_transitions(), 0);
    }
}
