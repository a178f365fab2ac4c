//! Language inclusion and equality of two compositions on decision
//! diagrams: L(A₁ ‖ … ‖ Aₙ) against L(B₁ ‖ … ‖ Bₘ), and Lm, without
//! building either product; the answer is `des::language`'s
//! ([`LanguageRelation`], a shortest witness each way).
//!
//! The explicit engine searches pairs (state of A, state of det(B) or
//! DEAD), the DEAD side standing for "the string has left L(B)"; a string
//! of Lm(A) may leave L(B) and only later reach a marked state of A. Here
//! the same search runs over both directions at once, by completing every
//! operand: each gets a dead state, unmarked, that every (state, event)
//! without a transition goes to and that loops on every event (an operand
//! with no initial state starts there: its languages are empty). A side is
//! dead when one of its operands is, which is exactly when the string has
//! left its language, since a string is in L(A₁ ‖ … ‖ Aₙ) exactly when
//! each projection is in its operand's language. Events one side lacks
//! altogether are given to it by one more completed operand of no
//! transitions (a "blocker"), which dies on them.
//!
//! The product of the completed operands, minus the states where both
//! sides are dead, is then the explicit search of both directions in one:
//! its reachable states are reached by the strings of L(A) ∪ L(B), and
//! - L(A) ⊄ L(B) exactly when a reachable state has B dead,
//! - Lm(A) ⊄ Lm(B) exactly when one has A marked and B not (dead states
//!   are unmarked),
//!
//! and the other way round. Breadth-first layers of the same search make
//! each witness a shortest one. Operands are determinised first; controllability
//! plays no part in a language, so every event is encoded uncontrollable
//! and witnesses carry the operands' own flags.

use super::dd::Bdd;
use super::fixpoint::{Events, Phases};
use super::system::{Options, Predicate, Problem, Role, SymbolicError, System};
use crate::des::automaton::Alphabet;
use crate::des::language::{LanguageRelation, relation_of};
use crate::des::{Automaton, AutomatonBuilder, Counterexample, DesError, Limits, StateId};
use std::sync::Arc;

/// [`compare`]'s answer.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LanguageComparison {
    /// How L(A) relates to L(B) and Lm(A) to Lm(B), with shortest witnesses
    /// (over both sides' events).
    pub relation: LanguageRelation,
    /// States of the search (module header): pairs reached by the strings
    /// of L(A) ∪ L(B), a side dead once the string has left its language.
    pub searched_states: f64,
    pub peak_nodes: usize,
    pub phases: Phases,
}

/// Compares the languages of `a[0] ‖ a[1] ‖ …` and `b[0] ‖ b[1] ‖ …`
/// (module header); `limits` bound the determinisations and completions.
pub fn compare(
    a: &[&Automaton],
    b: &[&Automaton],
    options: Options,
    limits: &Limits,
) -> Result<LanguageComparison, SymbolicError> {
    let mut phases = Phases::default();
    let problem = phases.time("complete", || completed_problem(a, b, limits))?;
    let sys = phases.time("encode", || System::new(&problem, options))?;
    let dd = sys.dd();
    let dead = |role: Role| -> Result<Bdd, SymbolicError> {
        let parts = problem
            .components
            .iter()
            .enumerate()
            .filter(|(_, (r, _))| *r == role)
            .map(|(c, (_, x))| Predicate::In {
                component: c,
                states: vec![dead_state(x)],
            })
            .collect();
        sys.predicate_bdd(&Predicate::Or(parts))
    };
    let (a_dead, b_dead) = (dead(Role::Plant)?, dead(Role::Requirement)?);
    let within = dd.and_not(&sys.valid, &dd.and(&a_dead, &b_dead)?)?;
    let reach = phases.time("reach", || sys.forward(&sys.initial, &within, false))?;
    let reach = reach.set;
    let (a_marked, b_marked) = (&sys.plant_marked, &sys.requirement_marked);
    // Only in A, only in B: generated, then marked.
    let targets = [
        dd.and(&reach, &b_dead)?,
        dd.and(&reach, &a_dead)?,
        dd.and(&reach, &dd.and_not(a_marked, b_marked)?)?,
        dd.and(&reach, &dd.and_not(b_marked, a_marked)?)?,
    ];
    let alphabet = witness_alphabet(&sys, a, b);
    let mut witnesses: [Option<Counterexample>; 4] = Default::default();
    if targets.iter().any(|t| !super::dd::is_false(t)) {
        let layers = phases.time("witnesses", || sys.forward(&sys.initial, &within, true))?;
        for (t, w) in targets.iter().zip(&mut witnesses) {
            *w = sys
                .shortest_to(&layers.layers, t, Events::All)?
                .map(|(string, _)| Counterexample {
                    alphabet: alphabet.clone(),
                    string,
                    uncontrollable_event: None,
                    state: None,
                    cycle: None,
                });
        }
    }
    let [ga, gb, ma, mb] = witnesses;
    let relation = LanguageRelation {
        generated: relation_of(Ok(ga), Ok(gb))?,
        marked: relation_of(Ok(ma), Ok(mb))?,
    };
    dd.sample();
    Ok(LanguageComparison {
        relation,
        searched_states: sys.count(&reach),
        peak_nodes: dd.peak_nodes(),
        phases,
    })
}

/// The dead state of a completed operand: its last.
fn dead_state(a: &Automaton) -> StateId {
    (a.num_states() - 1) as StateId
}

/// The completed operands (module header): A's as plants, B's as
/// requirements, each side with a blocker for the events only the other
/// has.
fn completed_problem(
    a: &[&Automaton],
    b: &[&Automaton],
    limits: &Limits,
) -> Result<Problem, SymbolicError> {
    let events = |side: &[&Automaton]| -> Vec<String> {
        let mut v: Vec<String> = side
            .iter()
            .flat_map(|x| x.alphabet().iter().map(|(_, e)| e.name.clone()))
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let (ea, eb) = (events(a), events(b));
    let mut components = Vec::with_capacity(a.len() + b.len() + 2);
    for (role, side, other) in [(Role::Plant, a, &eb), (Role::Requirement, b, &ea)] {
        let mine = events(side);
        for x in side {
            components.push((role, completed(x, limits)?));
        }
        let missing: Vec<&String> = other.iter().filter(|e| !mine.contains(e)).collect();
        if !missing.is_empty() {
            let mut blocker = AutomatonBuilder::new("blocker");
            for e in missing {
                blocker.add_event(e, false);
            }
            let s = blocker.add_state();
            blocker.set_initial(s);
            blocker.set_marked(s);
            components.push((role, completed(&blocker.build(), limits)?));
        }
    }
    Ok(Problem {
        components,
        invariants: Vec::new(),
        feedback: Vec::new(),
    })
}

/// `a` deterministic and complete over its own events, all uncontrollable,
/// with a last, unmarked dead state (module header).
fn completed(a: &Automaton, limits: &Limits) -> Result<Automaton, DesError> {
    let det;
    let a = if a.is_language_deterministic() {
        a
    } else {
        det = crate::des::determinize_with(a, limits)?;
        &det
    };
    let n = a.num_states();
    let events = a.alphabet().len();
    let edges = (n + 1).saturating_mul(events);
    limits.check(
        || format!("the completion of `{}` for a language comparison", a.name),
        0,
        n + 1,
        edges,
        // The builder's list and the packed rows.
        (2 * std::mem::size_of::<(StateId, crate::des::automaton::Edge)>()).saturating_mul(edges),
    )?;
    let mut alphabet = Alphabet::with_capacity(events);
    for (_, e) in a.alphabet().iter() {
        alphabet.insert(&e.name, false);
    }
    let mut out = AutomatonBuilder::from_parts(a.name.clone(), alphabet, Vec::new(), n + 1);
    let dead = n as StateId;
    for x in 0..n as StateId {
        for e in 0..events as crate::des::EventId {
            out.add_transition(x, e, a.successor(x, e).unwrap_or(dead));
        }
        if a.is_marked(x) {
            out.set_marked(x);
        }
    }
    for e in 0..events as crate::des::EventId {
        out.add_transition(dead, e, dead);
    }
    out.set_initial(a.initial().first().copied().unwrap_or(dead));
    Ok(out.build())
}

/// The system's events with the operands' controllability (A's first),
/// for witnesses: the encoding made them all uncontrollable.
fn witness_alphabet(sys: &System, a: &[&Automaton], b: &[&Automaton]) -> Arc<Alphabet> {
    let mut out = Alphabet::with_capacity(sys.alphabet().len());
    for (_, e) in sys.alphabet().iter() {
        let controllable = a
            .iter()
            .chain(b)
            .find_map(|x| {
                x.alphabet()
                    .get(&e.name)
                    .map(|id| x.alphabet().is_controllable(id))
            })
            .unwrap_or(false);
        out.insert(&e.name, controllable);
    }
    Arc::new(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::random::{self, RandomParams, SplitMix64};
    use crate::des::{self, Relation};

    fn explicit(a: &[&Automaton], b: &[&Automaton]) -> LanguageRelation {
        let dets = |s: &[&Automaton]| -> Automaton {
            let d: Vec<Automaton> = s.iter().map(|x| des::determinize(x)).collect();
            let r: Vec<&Automaton> = d.iter().collect();
            des::parallel_all(&r)
        };
        des::compare(&dets(a), &dets(b))
    }

    /// Same relation, and witnesses of the same length, each in the
    /// language it is claimed to be in and not in the other.
    fn same(sym: &Relation, ex: &Relation, what: &str) {
        use Relation::*;
        let len = |w: &Counterexample| w.string.len();
        match (sym, ex) {
            (Equal, Equal) => {}
            (Subset { witness: s }, Subset { witness: e })
            | (Superset { witness: s }, Superset { witness: e }) => {
                assert_eq!(len(s), len(e), "{what}: witness length")
            }
            (
                Incomparable {
                    only_in_a: sa,
                    only_in_b: sb,
                },
                Incomparable {
                    only_in_a: ea,
                    only_in_b: eb,
                },
            ) => {
                assert_eq!(len(sa), len(ea), "{what}: witness in A");
                assert_eq!(len(sb), len(eb), "{what}: witness in B");
            }
            _ => panic!("{what}: symbolic {sym:?}, explicit {ex:?}"),
        }
    }

    fn in_lang(parts: &[&Automaton], w: &Counterexample, marked: bool) -> bool {
        let names = w.names();
        let dets: Vec<Automaton> = parts.iter().map(|x| des::determinize(x)).collect();
        let mut all_marked = true;
        for d in &dets {
            let Some(&start) = d.initial().first() else {
                return false;
            };
            let mut x = start;
            for n in &names {
                if let Some(e) = d.alphabet().get(n) {
                    match d.successor(x, e) {
                        Some(y) => x = y,
                        None => return false,
                    }
                }
            }
            all_marked &= d.is_marked(x);
        }
        // A string with an event this side lacks is not in its language.
        let known = |n: &String| parts.iter().any(|p| p.alphabet().contains(n));
        names.iter().all(known) && (!marked || all_marked)
    }

    fn check_witnesses(a: &[&Automaton], b: &[&Automaton], r: &Relation, marked: bool, what: &str) {
        let (only_a, only_b) = match r {
            Relation::Equal => (None, None),
            Relation::Superset { witness } => (Some(witness), None),
            Relation::Subset { witness } => (None, Some(witness)),
            Relation::Incomparable {
                only_in_a,
                only_in_b,
            } => (Some(only_in_a), Some(only_in_b)),
        };
        if let Some(w) = only_a {
            assert!(
                in_lang(a, w, marked) && !in_lang(b, w, marked),
                "{what}: {w}"
            );
        }
        if let Some(w) = only_b {
            assert!(
                in_lang(b, w, marked) && !in_lang(a, w, marked),
                "{what}: {w}"
            );
        }
    }

    #[test]
    fn random_compositions_relate_as_the_explicit_engine_says() {
        let mut seen = std::collections::BTreeSet::new();
        for seed in 0..150u64 {
            let mut rng = SplitMix64::new(77 + seed);
            let alphabet = random::random_alphabet(&mut rng, 5, 0.5);
            let p = RandomParams {
                states: 3,
                density: 0.5,
                marked: 0.5,
                nondeterminism: if seed % 5 == 0 { 0.3 } else { 0.0 },
                initial_states: if seed % 17 == 3 { 0 } else { 1 },
                ..RandomParams::default()
            };
            let side = |rng: &mut SplitMix64, k: usize, tag: &str| -> Vec<Automaton> {
                (0..k)
                    .map(|i| {
                        let sub = random::random_subalphabet(rng, &alphabet, 0.6);
                        random::random_automaton(rng, &format!("{tag}{i}"), &sub, &p)
                    })
                    .collect()
            };
            let a = side(&mut rng, 1 + (seed % 3) as usize, "A");
            // Every fourth pair compares a composition with itself
            // recomposed, so that equality is exercised too.
            let b = if seed % 4 == 0 {
                a.iter().rev().cloned().collect()
            } else {
                side(&mut rng, 1 + (seed % 2) as usize, "B")
            };
            let (ar, br): (Vec<&Automaton>, Vec<&Automaton>) =
                (a.iter().collect(), b.iter().collect());
            let sym = compare(&ar, &br, Options::default(), &Limits::NONE).unwrap();
            let ex = explicit(&ar, &br);
            let what = format!("seed {seed}");
            same(&sym.relation.generated, &ex.generated, &format!("{what} L"));
            same(&sym.relation.marked, &ex.marked, &format!("{what} Lm"));
            check_witnesses(&ar, &br, &sym.relation.generated, false, &what);
            check_witnesses(&ar, &br, &sym.relation.marked, true, &what);
            seen.insert(sym.relation.generated.symbol());
            seen.insert(sym.relation.marked.symbol());
        }
        // Every relation occurs.
        assert_eq!(seen.len(), 4, "{seen:?}");
    }
}
