//! Determinisation by subset construction, over the reachable subsets only.
//!
//! The result has one initial state (the set of initial states) and a
//! transition function, and generates and marks the same languages. The
//! paper's plant, whose initial set is every detection state, determinises
//! cheaply: the first observation event already singles out one state.

use super::automaton::{Automaton, BitSet, Edge, RawParts, StateId, StateNames};
use super::control::DesError;
use super::limits::Limits;
use rustc_hash::FxHashMap;
use std::borrow::Cow;

/// A language-equivalent automaton with at most one initial state and a
/// deterministic transition function. Returns a clone when `a` is already so.
pub fn determinize(a: &Automaton) -> Automaton {
    determinize_with(a, &Limits::NONE)
        .expect("a subset construction without limits outgrew u32 state ids")
}

/// [`determinize`] within `limits`: the subset construction can build
/// 2^n subsets of an n-state automaton.
pub fn determinize_with(a: &Automaton, limits: &Limits) -> Result<Automaton, DesError> {
    determinize_cow(a, limits).map(Cow::into_owned)
}

/// [`determinize`] without the copy when `a` is already language-deterministic.
pub(crate) fn determinize_cow<'a>(
    a: &'a Automaton,
    limits: &Limits,
) -> Result<Cow<'a, Automaton>, DesError> {
    if a.is_language_deterministic() {
        return Ok(Cow::Borrowed(a));
    }
    subset_construction(a, limits).map(Cow::Owned)
}

fn subset_construction(a: &Automaton, limits: &Limits) -> Result<Automaton, DesError> {
    let what = || format!("the determinisation of `{}`", a.name);
    let mut index: FxHashMap<Vec<StateId>, StateId> = FxHashMap::default();
    let mut subsets: Vec<Vec<StateId>> = Vec::new();
    let mut offsets = vec![0u32];
    let mut edges = Vec::new();
    let mut initial = Vec::new();
    if !a.initial().is_empty() {
        let init = a.initial().to_vec();
        index.insert(init.clone(), 0);
        subsets.push(init);
        initial.push(0);
    }
    let mut scratch: Vec<Edge> = Vec::new();
    let mut k = 0;
    while k < subsets.len() {
        limits.check(what, k, subsets.len(), edges.len())?;
        scratch.clear();
        for &x in &subsets[k] {
            scratch.extend_from_slice(a.edges(x));
        }
        scratch.sort_unstable();
        scratch.dedup();
        let mut i = 0;
        while i < scratch.len() {
            let ev = scratch[i].event;
            let mut j = i;
            let mut target: Vec<StateId> = Vec::new();
            while j < scratch.len() && scratch[j].event == ev {
                target.push(scratch[j].target);
                j += 1;
            }
            let next = subsets.len() as StateId;
            let t = *index.entry(target).or_insert_with_key(|key| {
                subsets.push(key.clone());
                next
            });
            edges.push(Edge {
                event: ev,
                target: t,
            });
            i = j;
        }
        offsets.push(edges.len() as u32);
        k += 1;
    }
    limits.check(what, 1, subsets.len(), edges.len())?;
    let mut marked = BitSet::new(subsets.len());
    for (k, s) in subsets.iter().enumerate() {
        if s.iter().any(|&x| a.is_marked(x)) {
            marked.insert(k);
        }
    }
    let mut state_names = StateNames::new();
    for (k, s) in subsets.iter().enumerate() {
        state_names.push(&subset_name(a, s, k));
    }
    Ok(RawParts {
        name: a.name.clone(),
        alphabet: a.alphabet_arc().clone(),
        state_names,
        initial,
        marked,
        offsets,
        edges,
    }
    .into_automaton())
}

/// The name of a set of states that becomes state `index`: the member's own
/// name for a singleton, "{a,b,c}" for up to three members, and beyond that
/// "{a,b,c,...+N}#index" — abbreviated so that a subset of half a million
/// detection states does not make a megabyte-long name, and suffixed with
/// its index because two abbreviations can coincide. ASCII only, so that
/// libFAUDES accepts it.
pub fn subset_name(a: &Automaton, members: &[StateId], index: usize) -> String {
    if members.len() == 1 {
        return a.state_name(members[0]);
    }
    let shown: Vec<String> = members.iter().take(3).map(|&x| a.state_name(x)).collect();
    if members.len() > 3 {
        format!("{{{},...+{}}}#{index}", shown.join(","), members.len() - 3)
    } else {
        format!("{{{}}}", shown.join(","))
    }
}
