//! Inclusion and equality of generated and marked languages, with a
//! shortest distinguishing string when they fail.
//!
//! Inclusion L(A) ⊆ L(B) is decided by a breadth-first search over pairs
//! (state of A, state of det(B)); B's side may also be "dead" (no state),
//! which matters for the marked language, where a string can leave L(B)
//! and come back into Lm(A) later. Breadth-first order makes the first
//! witness a shortest one. Events are matched by name, so the two automata
//! may have different alphabets. An automaton without an initial state
//! generates the empty language, not {ε}: when only B has none, ε itself
//! is the shortest string of L(A) that L(B) lacks.

use super::automaton::{Automaton, EventId, StateId};
use super::control::{Counterexample, DesError};
use super::determinize::determinize_cow;
use super::limits::{AllocFailed, Limits, map_bytes, try_push, try_room, vec_bytes, with_growth};
use rustc_hash::FxHashMap;
use serde::Serialize;

/// Which language of an automaton.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Lang {
    /// L(G), the generated (prefix-closed) language.
    Generated,
    /// Lm(G), the marked language.
    Marked,
}

const DEAD: StateId = u32::MAX;

/// Ok when `kind`(a) ⊆ `kind`(b); otherwise a shortest string of a's
/// language that b's lacks.
pub fn included(a: &Automaton, b: &Automaton, kind: Lang) -> Result<(), Counterexample> {
    match included_with(a, b, kind, &Limits::NONE).expect(super::compose::UNLIMITED) {
        None => Ok(()),
        Some(w) => Err(w),
    }
}

/// [`included`] within `limits` (det(B) and the pairs both count): `None`
/// when included, else a shortest witness (over a's alphabet).
pub fn included_with(
    a: &Automaton,
    b: &Automaton,
    kind: Lang,
    limits: &Limits,
) -> Result<Option<Counterexample>, DesError> {
    included_in_det(a, &*determinize_cow(b, limits)?, kind, limits)
}

/// [`included_with`] with `b` already deterministic (as `determinize_cow`
/// gives it), so that a comparison determinises each side once.
fn included_in_det(
    a: &Automaton,
    b: &Automaton,
    kind: Lang,
    limits: &Limits,
) -> Result<Option<Counterexample>, DesError> {
    let what = || format!("the inclusion test of `{}` in `{}`", a.name, b.name);
    // a's events in b (by name), or NONE.
    let map: Vec<EventId> = a
        .alphabet()
        .iter()
        .map(|(_, e)| b.alphabet().get(&e.name).unwrap_or(u32::MAX))
        .collect();
    let b0 = b.initial().first().copied().unwrap_or(DEAD);
    let mut index: FxHashMap<(StateId, StateId), u32> = FxHashMap::default();
    let mut nodes: Vec<(StateId, StateId)> = Vec::new();
    let mut parent: Vec<(u32, EventId)> = Vec::new();
    // Nodes are expanded in the order they are found, so the queue is an
    // index into `nodes`.
    let mut next = 0usize;
    let add = |index: &mut FxHashMap<(StateId, StateId), u32>,
               nodes: &mut Vec<(StateId, StateId)>,
               parent: &mut Vec<(u32, EventId)>,
               key: (StateId, StateId),
               from: (u32, EventId)|
     -> Result<(), AllocFailed> {
        try_room(index)?;
        if let std::collections::hash_map::Entry::Vacant(v) = index.entry(key) {
            v.insert(nodes.len() as u32);
            try_push(nodes, key)?;
            try_push(parent, from)?;
        }
        Ok(())
    };
    let oom = |e: AllocFailed, n: usize| e.at(what(), n);
    for &x in a.initial() {
        add(&mut index, &mut nodes, &mut parent, (x, b0), (u32::MAX, 0))
            .map_err(|e| oom(e, nodes.len()))?;
    }
    let string = |nodes_parent: &[(u32, EventId)], mut k: u32, last: Option<EventId>| {
        let mut s: Vec<EventId> = last.into_iter().collect();
        while nodes_parent[k as usize].0 != u32::MAX {
            let (p, e) = nodes_parent[k as usize];
            s.push(e);
            k = p;
        }
        s.reverse();
        Counterexample::of(a, s)
    };
    while next < nodes.len() {
        let k = next as u32;
        next += 1;
        let bytes = with_growth(&[map_bytes(&index), vec_bytes(&nodes), vec_bytes(&parent)]);
        limits.check(what, k as usize, nodes.len(), 0, bytes)?;
        let (x, y) = nodes[k as usize];
        // Only an initial pair can have a dead B side here (later ones
        // return below): B has no initial state, so L(B) lacks even ε.
        if kind == Lang::Generated && y == DEAD {
            return Ok(Some(string(&parent, k, None)));
        }
        if kind == Lang::Marked && a.is_marked(x) && (y == DEAD || !b.is_marked(y)) {
            return Ok(Some(string(&parent, k, None)));
        }
        for e in a.edges(x) {
            let ty = if y == DEAD || map[e.event as usize] == u32::MAX {
                DEAD
            } else {
                b.successor(y, map[e.event as usize]).unwrap_or(DEAD)
            };
            if ty == DEAD && kind == Lang::Generated {
                return Ok(Some(string(&parent, k, Some(e.event))));
            }
            add(
                &mut index,
                &mut nodes,
                &mut parent,
                (e.target, ty),
                (k, e.event),
            )
            .map_err(|e| oom(e, nodes.len()))?;
        }
    }
    Ok(None)
}

/// How one language of A relates to the same language of B.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "relation", rename_all = "snake_case")]
pub enum Relation {
    Equal,
    /// A's language is a proper subset of B's; `witness` is in B's only
    /// (over B's alphabet).
    Subset {
        witness: Counterexample,
    },
    /// A's language is a proper superset of B's; `witness` is in A's only
    /// (over A's alphabet).
    Superset {
        witness: Counterexample,
    },
    /// Neither includes the other.
    Incomparable {
        only_in_a: Counterexample,
        only_in_b: Counterexample,
    },
}

impl Relation {
    pub fn symbol(&self) -> &'static str {
        match self {
            Relation::Equal => "=",
            Relation::Subset { .. } => "⊂",
            Relation::Superset { .. } => "⊃",
            Relation::Incomparable { .. } => "incomparable",
        }
    }
}

/// Both language relations between A and B.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct LanguageRelation {
    pub generated: Relation,
    pub marked: Relation,
}

/// Computes how L(A) relates to L(B) and Lm(A) to Lm(B).
pub fn relation(a: &Automaton, b: &Automaton, kind: Lang) -> Relation {
    relation_with(a, b, kind, &Limits::NONE).expect(super::compose::UNLIMITED)
}

/// [`relation`] within `limits`.
pub fn relation_with(
    a: &Automaton,
    b: &Automaton,
    kind: Lang,
    limits: &Limits,
) -> Result<Relation, DesError> {
    let (det_a, det_b) = (determinize_cow(a, limits)?, determinize_cow(b, limits)?);
    relation_det(a, &det_a, b, &det_b, kind, limits)
}

/// [`relation_with`] given each side's determinisation.
fn relation_det(
    a: &Automaton,
    det_a: &Automaton,
    b: &Automaton,
    det_b: &Automaton,
    kind: Lang,
    limits: &Limits,
) -> Result<Relation, DesError> {
    Ok(
        match (
            included_in_det(a, det_b, kind, limits)?,
            included_in_det(b, det_a, kind, limits)?,
        ) {
            (None, None) => Relation::Equal,
            (None, Some(w)) => Relation::Subset { witness: w },
            (Some(w), None) => Relation::Superset { witness: w },
            (Some(wa), Some(wb)) => Relation::Incomparable {
                only_in_a: wa,
                only_in_b: wb,
            },
        },
    )
}

pub fn compare(a: &Automaton, b: &Automaton) -> LanguageRelation {
    compare_with(a, b, &Limits::NONE).expect(super::compose::UNLIMITED)
}

/// [`compare`] within `limits`.
pub fn compare_with(
    a: &Automaton,
    b: &Automaton,
    limits: &Limits,
) -> Result<LanguageRelation, DesError> {
    // Each side is determinised once for all four inclusion tests.
    let (det_a, det_b) = (determinize_cow(a, limits)?, determinize_cow(b, limits)?);
    Ok(LanguageRelation {
        generated: relation_det(a, &det_a, b, &det_b, Lang::Generated, limits)?,
        marked: relation_det(a, &det_a, b, &det_b, Lang::Marked, limits)?,
    })
}
