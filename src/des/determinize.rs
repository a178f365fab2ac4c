//! Determinisation by subset construction, over the reachable subsets only.
//!
//! The result has one initial state (the set of initial states) and a
//! transition function, and generates and marks the same languages. The
//! paper's plant, whose initial set is every detection state, determinises
//! cheaply: the first observation event already singles out one state.
//!
//! The subsets are stored once, end to end in one buffer, and looked up
//! through a table of their ids hashed by their members (a map keyed by
//! `Vec`s held every subset twice, with an allocation each). A state of the
//! result is named from its members only when shown
//! ([`StateLabels::Subsets`]).

use super::automaton::{Automaton, BitSet, Edge, RawParts, StateId, StateLabels, Subsets};
use super::control::DesError;
use super::limits::{AllocFailed, Limits, try_extend, try_push, vec_bytes, with_growth};
use hashbrown::HashTable;
use rustc_hash::FxBuildHasher;
use std::borrow::Cow;
use std::hash::BuildHasher;
use std::sync::Arc;

/// A language-equivalent automaton with at most one initial state and a
/// deterministic transition function. Returns a clone when `a` is already so.
pub fn determinize(a: &Automaton) -> Automaton {
    determinize_with(a, &Limits::NONE).expect(super::compose::UNLIMITED)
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

/// The subsets found so far: subset `k` is `members[starts[k]..starts[k + 1]]`.
struct Sets {
    members: Vec<StateId>,
    starts: Vec<usize>,
    index: HashTable<StateId>,
}

impl Sets {
    fn get(&self, k: StateId) -> &[StateId] {
        &self.members[self.starts[k as usize]..self.starts[k as usize + 1]]
    }

    fn len(&self) -> usize {
        self.starts.len() - 1
    }

    /// The id of `set`, adding it when new.
    fn intern(&mut self, set: &[StateId]) -> Result<StateId, AllocFailed> {
        let hash = FxBuildHasher.hash_one(set);
        let Sets {
            members,
            starts,
            index,
        } = self;
        let get = |k: StateId| &members[starts[k as usize]..starts[k as usize + 1]];
        if let Some(&k) = index.find(hash, |&k| get(k) == set) {
            return Ok(k);
        }
        let k = (starts.len() - 1) as StateId;
        if index.len() == index.capacity() {
            let more = index.len().max(16);
            index
                .try_reserve(more, |&j| {
                    FxBuildHasher.hash_one(&members[starts[j as usize]..starts[j as usize + 1]])
                })
                .map_err(|_| AllocFailed { bytes: 5 * more })?;
        }
        try_extend(members, set)?;
        try_push(starts, members.len())?;
        index.insert_unique(hash, k, |&j| {
            FxBuildHasher.hash_one(&members[starts[j as usize]..starts[j as usize + 1]])
        });
        Ok(k)
    }

    fn index_bytes(&self) -> usize {
        (self.index.capacity() * 8 / 7).next_power_of_two() * 5
    }
}

fn subset_construction(a: &Automaton, limits: &Limits) -> Result<Automaton, DesError> {
    let what = || format!("the determinisation of `{}`", a.name);
    let mut sets = Sets {
        members: Vec::new(),
        starts: vec![0],
        index: HashTable::new(),
    };
    let mut offsets = vec![0u32];
    let mut edges = Vec::new();
    let mut initial = Vec::new();
    let mut labels = Subsets::new(a.labels().clone());
    let mut scratch: Vec<Edge> = Vec::new();
    let mut target: Vec<StateId> = Vec::new();
    let mut k = 0;
    let mut build = |sets: &mut Sets,
                     offsets: &mut Vec<u32>,
                     edges: &mut Vec<Edge>,
                     k: &mut usize|
     -> Result<Result<(), DesError>, AllocFailed> {
        if !a.initial().is_empty() {
            initial.push(sets.intern(a.initial())?);
        }
        while *k < sets.len() {
            // The marked bit and the labels of each state come later.
            let bytes = with_growth(&[
                vec_bytes(&sets.members),
                vec_bytes(&sets.starts),
                sets.index_bytes(),
                vec_bytes(offsets),
                vec_bytes(edges),
            ]) + 20 * sets.len()
                + sets.len() / 8;
            if let Err(e) = limits.check(what, *k, sets.len(), edges.len(), bytes) {
                return Ok(Err(e));
            }
            scratch.clear();
            for &x in sets.get(*k as StateId) {
                try_extend(&mut scratch, a.edges(x))?;
            }
            scratch.sort_unstable();
            scratch.dedup();
            let mut i = 0;
            while i < scratch.len() {
                let ev = scratch[i].event;
                let mut j = i;
                target.clear();
                while j < scratch.len() && scratch[j].event == ev {
                    try_push(&mut target, scratch[j].target)?;
                    j += 1;
                }
                let t = sets.intern(&target)?;
                try_push(
                    edges,
                    Edge {
                        event: ev,
                        target: t,
                    },
                )?;
                i = j;
            }
            try_push(offsets, edges.len() as u32)?;
            *k += 1;
        }
        for s in 0..sets.len() {
            labels.try_push(sets.get(s as StateId))?;
        }
        Ok(Ok(()))
    };
    match build(&mut sets, &mut offsets, &mut edges, &mut k) {
        Ok(r) => r?,
        Err(e) => return Err(e.at(what(), sets.len())),
    }
    let n = sets.len();
    limits.check(what, 1, n, edges.len(), 0)?;
    let mut marked = BitSet::new(n);
    for s in 0..n {
        if sets.get(s as StateId).iter().any(|&x| a.is_marked(x)) {
            marked.insert(s);
        }
    }
    drop(sets);
    Ok(RawParts {
        name: a.name.clone(),
        alphabet: a.alphabet_arc().clone(),
        labels: StateLabels::Subsets(Arc::new(labels)),
        initial,
        marked,
        offsets,
        edges,
    }
    .into_automaton())
}
