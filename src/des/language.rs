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
use super::index::TupleIndex;
use super::limits::{AllocFailed, Limits, try_push, vec_bytes, with_growth};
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
    let (generated, marked) = search(a, b, kind == Lang::Generated, kind == Lang::Marked, limits);
    match kind {
        Lang::Generated => generated,
        Lang::Marked => marked,
    }
}

/// Both inclusions, L(A) ⊆ L(B) and Lm(A) ⊆ Lm(B): `None` for an
/// inclusion that holds, else a shortest witness (over a's alphabet), each
/// exactly what [`included_with`] gives for that language, from one search.
#[derive(Clone, Debug)]
pub struct Inclusions {
    pub generated: Result<Option<Counterexample>, DesError>,
    pub marked: Result<Option<Counterexample>, DesError>,
}

impl Inclusions {
    /// The inclusion of language `kind`.
    pub fn of(&self, kind: Lang) -> &Result<Option<Counterexample>, DesError> {
        match kind {
            Lang::Generated => &self.generated,
            Lang::Marked => &self.marked,
        }
    }
}

/// [`Inclusions`] of `a` in `b` within `limits` (det(B) and the pairs
/// count); a determinisation that meets a limit is the error of both.
pub fn inclusions_with(a: &Automaton, b: &Automaton, limits: &Limits) -> Inclusions {
    match determinize_cow(b, limits) {
        Ok(det_b) => {
            let (generated, marked) = search(a, &det_b, true, true, limits);
            Inclusions { generated, marked }
        }
        Err(e) => Inclusions {
            generated: Err(e.clone()),
            marked: Err(e),
        },
    }
}

/// The breadth-first search over pairs (state of A, state of B or DEAD)
/// of the module header, for the generated language, the marked one, or
/// both at once (`generated`, `marked`); `b` must be deterministic.
///
/// Both at once is the same search as each alone, so each answer is the
/// one its own search gives. The generated search stops at the first edge
/// of A that B lacks, and until then it finds the same pairs in the same
/// order as the marked search (which goes on into DEAD pairs): so the
/// first such edge of the joint search is the generated witness. The
/// marked witness is the first pair found whose A side is marked and B
/// side is not, as in the marked search alone. A language not asked for
/// counts as included; a limit met before a language's answer is known is
/// that language's error.
#[allow(clippy::type_complexity)]
fn search(
    a: &Automaton,
    b: &Automaton,
    generated: bool,
    marked: bool,
    limits: &Limits,
) -> (
    Result<Option<Counterexample>, DesError>,
    Result<Option<Counterexample>, DesError>,
) {
    let what = || format!("the inclusion test of `{}` in `{}`", a.name, b.name);
    // a's events in b (by name), or NONE.
    let map: Vec<EventId> = a
        .alphabet()
        .iter()
        .map(|(_, e)| b.alphabet().get(&e.name).unwrap_or(u32::MAX))
        .collect();
    let b0 = b.initial().first().copied().unwrap_or(DEAD);
    // The pairs, numbered in the order they are found (the search expands
    // them in that order, so the queue is an index into them): B's side
    // DEAD is stored as `nb`, one past B's states.
    let nb = b.num_states() as StateId;
    let mut index = TupleIndex::new(&[a.num_states() as u64, u64::from(nb) + 1]);
    let mut pairs: Vec<StateId> = Vec::new();
    let mut parent: Vec<(u32, EventId)> = Vec::new();
    let add = |index: &mut TupleIndex,
               pairs: &mut Vec<StateId>,
               parent: &mut Vec<(u32, EventId)>,
               (x, y): (StateId, StateId),
               from: (u32, EventId)|
     -> Result<(), AllocFailed> {
        let y = if y == DEAD { nb } else { y };
        if index.intern(&[x, y], pairs)?.1 {
            try_push(parent, from)?;
        }
        Ok(())
    };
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
    // Each language's answer once known; one not asked for is known.
    let mut gen_found: Option<Option<Counterexample>> = (!generated).then_some(None);
    let mut marked_found: Option<Option<Counterexample>> = (!marked).then_some(None);
    let mut run = || -> Result<(), DesError> {
        let oom = |e: AllocFailed, n: usize| e.at(what(), n);
        for &x in a.initial() {
            add(&mut index, &mut pairs, &mut parent, (x, b0), (u32::MAX, 0))
                .map_err(|e| oom(e, parent.len()))?;
        }
        let mut next = 0usize;
        while next < parent.len() {
            let k = next as u32;
            next += 1;
            let bytes = with_growth(&[index.bytes(), vec_bytes(&pairs), vec_bytes(&parent)]);
            limits.check(what, k as usize, parent.len(), 0, bytes)?;
            let x = pairs[2 * k as usize];
            let y = match pairs[2 * k as usize + 1] {
                y if y == nb => DEAD,
                y => y,
            };
            // A dead B side before the generated answer is known can only
            // be an initial pair: B has no initial state, so L(B) lacks
            // even ε.
            if gen_found.is_none() && y == DEAD {
                gen_found = Some(Some(string(&parent, k, None)));
            }
            if marked_found.is_none() && a.is_marked(x) && (y == DEAD || !b.is_marked(y)) {
                marked_found = Some(Some(string(&parent, k, None)));
            }
            if gen_found.is_some() && marked_found.is_some() {
                return Ok(());
            }
            for e in a.edges(x) {
                let ty = if y == DEAD || map[e.event as usize] == u32::MAX {
                    DEAD
                } else {
                    b.successor(y, map[e.event as usize]).unwrap_or(DEAD)
                };
                if ty == DEAD && gen_found.is_none() {
                    gen_found = Some(Some(string(&parent, k, Some(e.event))));
                    if marked_found.is_some() {
                        return Ok(());
                    }
                }
                add(
                    &mut index,
                    &mut pairs,
                    &mut parent,
                    (e.target, ty),
                    (k, e.event),
                )
                .map_err(|e| oom(e, parent.len()))?;
            }
        }
        Ok(())
    };
    let outcome = run();
    let answer = |found: Option<Option<Counterexample>>| match (found, &outcome) {
        (Some(w), _) => Ok(w),
        // The whole search ran: what was not refuted is included.
        (None, Ok(())) => Ok(None),
        (None, Err(e)) => Err(e.clone()),
    };
    (answer(gen_found), answer(marked_found))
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
    relation_of(
        included_in_det(a, det_b, kind, limits),
        included_in_det(b, det_a, kind, limits),
    )
}

/// The relation of two languages from the two inclusions (A in B, B in A).
pub fn relation_of(
    a_in_b: Result<Option<Counterexample>, DesError>,
    b_in_a: Result<Option<Counterexample>, DesError>,
) -> Result<Relation, DesError> {
    Ok(match (a_in_b?, b_in_a?) {
        (None, None) => Relation::Equal,
        (None, Some(w)) => Relation::Subset { witness: w },
        (Some(w), None) => Relation::Superset { witness: w },
        (Some(wa), Some(wb)) => Relation::Incomparable {
            only_in_a: wa,
            only_in_b: wb,
        },
    })
}

pub fn compare(a: &Automaton, b: &Automaton) -> LanguageRelation {
    compare_with(a, b, &Limits::NONE).expect(super::compose::UNLIMITED)
}

/// [`compare`] within `limits`: each side determinised once, and each
/// direction one search for both languages ([`relations_with`]).
pub fn compare_with(
    a: &Automaton,
    b: &Automaton,
    limits: &Limits,
) -> Result<LanguageRelation, DesError> {
    let (generated, marked) = relations_with(a, b, limits);
    Ok(LanguageRelation {
        generated: generated?,
        marked: marked?,
    })
}

/// [`relation_with`] for L and for Lm, each exactly what it gives (the
/// same errors too), from one search each way.
pub fn relations_with(
    a: &Automaton,
    b: &Automaton,
    limits: &Limits,
) -> (Result<Relation, DesError>, Result<Relation, DesError>) {
    let dets = determinize_cow(a, limits).and_then(|da| Ok((da, determinize_cow(b, limits)?)));
    let (det_a, det_b) = match dets {
        Ok(d) => d,
        Err(e) => return (Err(e.clone()), Err(e)),
    };
    let (ab_gen, ab_marked) = search(a, &det_b, true, true, limits);
    let (ba_gen, ba_marked) = search(b, &det_a, true, true, limits);
    (
        relation_of(ab_gen, ba_gen),
        relation_of(ab_marked, ba_marked),
    )
}
