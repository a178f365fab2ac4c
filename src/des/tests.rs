//! Tests of the DES algorithms against known answers (Wonham & Cai's
//! textbook examples) and against brute-force string enumeration on random
//! small automata. The comparison with libFAUDES lives in the integration
//! tests.

use super::*;
use proptest::prelude::*;

/// Builds an automaton from (source, event, target) triples over state
/// names; events whose name is an odd number, or that start with 'c', are
/// controllable (the textbook convention).
pub(crate) fn aut(
    name: &str,
    trans: &[(&str, &str, &str)],
    initial: &[&str],
    marked: &[&str],
) -> Automaton {
    let mut b = AutomatonBuilder::new(name);
    for (x, e, y) in trans {
        let c = e.parse::<u32>().map_or(e.starts_with('c'), |n| n % 2 == 1);
        let ev = b.add_event(e, c);
        let (x, y) = (b.state(x), b.state(y));
        b.add_transition(x, ev, y);
    }
    for x in initial {
        let x = b.state(x);
        b.set_initial(x);
    }
    for x in marked {
        let x = b.state(x);
        b.set_marked(x);
    }
    b.build()
}

fn small_factory() -> (Automaton, Automaton) {
    let mach = |k: u32| {
        let e = |d: u32| (10 * k + d).to_string();
        let (e0, e1, e2, e3) = (e(0), e(1), e(2), e(3));
        aut(
            &format!("MACH{k}"),
            &[
                ("0", &e1, "1"),
                ("1", &e0, "0"),
                ("1", &e2, "2"),
                ("2", &e3, "0"),
            ],
            &["0"],
            &["0"],
        )
    };
    let buf = aut("BUF", &[("0", "10", "1"), ("1", "21", "0")], &["0"], &["0"]);
    let br = aut(
        "BR",
        &[("0", "22", "1"), ("1", "23", "0"), ("0", "13", "0")],
        &["0"],
        &["0"],
    );
    (parallel(&mach(1), &mach(2)), parallel(&buf, &br))
}

fn transfer_line() -> (Automaton, Automaton) {
    let m1 = aut("M1", &[("0", "1", "1"), ("1", "2", "0")], &["0"], &["0"]);
    let m2 = aut("M2", &[("0", "3", "1"), ("1", "4", "0")], &["0"], &["0"]);
    let tu = aut(
        "TU",
        &[("0", "5", "1"), ("1", "6", "0"), ("1", "8", "0")],
        &["0"],
        &["0"],
    );
    let mut b1 = Vec::new();
    for k in 0..3 {
        let (x, y) = (k.to_string(), (k + 1).to_string());
        b1.push((x.clone(), "2", y.clone()));
        b1.push((x.clone(), "8", y.clone()));
        b1.push((y, "3", x));
    }
    let b1t: Vec<(&str, &str, &str)> = b1
        .iter()
        .map(|(x, e, y)| (x.as_str(), *e, y.as_str()))
        .collect();
    let b1 = aut("B1", &b1t, &["0"], &["0"]);
    let b2 = aut("B2", &[("0", "4", "1"), ("1", "5", "0")], &["0"], &["0"]);
    (parallel_all(&[&m1, &m2, &tu]), parallel(&b1, &b2))
}

#[test]
fn small_factory_known_answer() {
    let (plant, spec) = small_factory();
    assert_eq!((plant.num_states(), plant.num_transitions()), (9, 24));
    let sup = supcon(&plant, &spec).unwrap();
    let s = &sup.supervisor;
    assert_eq!((s.num_states(), s.num_transitions()), (12, 24));
    assert!(sup.empty_reason.is_none());
    assert!(is_controllable(&plant, s).unwrap().controllable);
    assert!(is_nonblocking(s).nonblocking);
    // The spec itself is not controllable: MACH1 may finish (10) into a full buffer.
    let c = is_controllable(&plant, &spec).unwrap();
    assert!(!c.controllable);
    let cx = c.counterexample.unwrap();
    assert_eq!(cx.names(), ["11", "10", "11"]);
    assert_eq!(cx.uncontrollable_name(), Some("10"));
    // The ids index the alphabet the counterexample carries; text and JSON
    // are rendered from them.
    assert_eq!(cx.to_string(), "11 10 11 then 10");
    assert_eq!(
        serde_json::to_value(&cx).unwrap()["uncontrollable_event"],
        "10"
    );
}

#[test]
fn transfer_line_known_answer() {
    let (plant, spec) = transfer_line();
    assert_eq!((plant.num_states(), plant.num_transitions()), (8, 28));
    let sup = supcon(&plant, &spec).unwrap();
    let s = &sup.supervisor;
    assert_eq!((s.num_states(), s.num_transitions()), (28, 65));
    assert!(is_controllable(&plant, s).unwrap().controllable);
    assert!(is_nonblocking(s).nonblocking);
    // Minimisation cannot grow it and keeps both languages.
    let m = minimize(s);
    assert!(m.num_states() <= 28);
    assert_eq!(compare(&m, s).generated, Relation::Equal);
    assert_eq!(compare(&m, s).marked, Relation::Equal);
}

#[test]
fn supcon_explains_an_empty_result() {
    // The plant can do the uncontrollable `u` right away; the spec forbids it.
    let plant = aut("G", &[("0", "u", "1"), ("0", "c", "1")], &["0"], &["1"]);
    let spec = aut("H", &[("0", "c", "1"), ("1", "u", "1")], &["0"], &["1"]);
    let sup = supcon(&plant, &spec).unwrap();
    assert_eq!(sup.supervisor.num_states(), 0);
    let why = sup.empty_reason.unwrap();
    assert!(
        why.contains("at the initial state") && why.contains("`u`"),
        "{why}"
    );

    let unmarked = aut("H", &[("0", "c", "1"), ("0", "u", "1")], &["0"], &[]);
    let why = supcon(&plant, &unmarked).unwrap().empty_reason.unwrap();
    assert!(why.contains("no marked state"), "{why}");
}

#[test]
fn spec_event_outside_plant_is_an_error() {
    let plant = aut("G", &[("0", "c", "0")], &["0"], &["0"]);
    let spec = aut("H", &[("0", "x", "0")], &["0"], &["0"]);
    assert!(matches!(
        supcon(&plant, &spec),
        Err(DesError::SpecEventNotInPlant { .. })
    ));
}

#[test]
fn several_initial_states_are_language_semantics() {
    // From state a the string `u` leads to a bad state, from b to a good one.
    // A state-based fixpoint without determinisation would keep `u` via b and
    // produce an uncontrollable supervisor.
    let plant = aut(
        "G",
        &[
            ("a", "u", "a1"),
            ("a1", "u", "bad"),
            ("b", "u", "b1"),
            ("a1", "c", "m"),
            ("b1", "c", "m"),
        ],
        &["a", "b"],
        &["m"],
    );
    let spec = aut("H", &[("0", "u", "1"), ("1", "c", "2")], &["0"], &["2"]);
    let sup = supcon(&plant, &spec).unwrap();
    // `u u` is possible in the plant after `u` and forbidden: all of it goes.
    assert_eq!(sup.supervisor.num_states(), 0);
    let c = is_controllable(&plant, &spec).unwrap();
    assert!(!c.controllable);
    assert_eq!(c.counterexample.unwrap().names(), ["u"]);
}

#[test]
fn language_relations_give_shortest_witnesses() {
    let a = aut("A", &[("0", "a", "1"), ("1", "b", "2")], &["0"], &["2"]);
    let b = aut("B", &[("0", "a", "1")], &["0"], &["1"]);
    let names = |r: Result<(), Counterexample>| r.map_err(|w| w.names());
    assert_eq!(
        names(included(&a, &b, Lang::Generated)),
        Err(vec!["a".into(), "b".into()])
    );
    assert_eq!(names(included(&b, &a, Lang::Generated)), Ok(()));
    assert_eq!(names(included(&b, &a, Lang::Marked)), Err(vec!["a".into()]));
    let r = compare(&a, &b);
    assert_eq!(r.generated.symbol(), "⊃");
    assert_eq!(r.marked.symbol(), "incomparable");
}

#[test]
fn nonblocking_reports_a_blocking_state() {
    let g = aut(
        "G",
        &[("0", "a", "1"), ("0", "b", "2"), ("2", "c", "3")],
        &["0"],
        &["1"],
    );
    let nb = is_nonblocking(&g);
    assert!(!nb.nonblocking);
    let cx = nb.counterexample.unwrap();
    assert_eq!(cx.state.as_deref(), Some("2"));
    assert_eq!(cx.names(), ["b"]);
    assert_eq!(
        serde_json::to_string(&cx).unwrap(),
        r#"{"string":["b"],"state":"2"}"#
    );
    assert_eq!(nb.blocking_states, 2);
}

// ---- brute force ----------------------------------------------------------

/// (in L, in Lm) for a string of event names, by simulating the state set.
fn member(a: &Automaton, s: &[String]) -> (bool, bool) {
    let mut cur: Vec<StateId> = a.initial().to_vec();
    for name in s {
        let Some(e) = a.alphabet().get(name) else {
            return (false, false);
        };
        let mut next: Vec<StateId> = cur
            .iter()
            .flat_map(|&x| a.targets(x, e).iter().map(|ed| ed.target))
            .collect();
        next.sort_unstable();
        next.dedup();
        cur = next;
        if cur.is_empty() {
            return (false, false);
        }
    }
    let live = !cur.is_empty();
    (live, cur.iter().any(|&x| a.is_marked(x)))
}

/// Every string over `events` up to length `k`.
fn strings(events: &[String], k: usize) -> Vec<Vec<String>> {
    let mut all = vec![vec![]];
    let mut frontier = vec![vec![]];
    for _ in 0..k {
        let mut next = Vec::new();
        for s in &frontier {
            for e in events {
                let mut t: Vec<String> = s.clone();
                t.push(e.clone());
                next.push(t);
            }
        }
        all.extend(next.iter().cloned());
        frontier = next;
    }
    all
}

fn names(a: &Automaton) -> Vec<String> {
    a.alphabet().iter().map(|(_, e)| e.name.clone()).collect()
}

fn random_automaton(
    name: &str,
    events: &[&str],
    states: usize,
    trans: &[(usize, usize, usize)],
    initial: &[usize],
    marked: &[usize],
) -> Automaton {
    let mut b = AutomatonBuilder::new(name);
    for e in events {
        b.add_event(e, e.starts_with('c'));
    }
    for _ in 0..states {
        b.add_state();
    }
    for &(x, e, y) in trans {
        b.add_transition(
            (x % states) as u32,
            (e % events.len()) as u32,
            (y % states) as u32,
        );
    }
    for &x in initial {
        b.set_initial((x % states) as u32);
    }
    for &x in marked {
        b.set_marked((x % states) as u32);
    }
    b.build()
}

fn arb_automaton(
    name: &'static str,
    events: &'static [&'static str],
) -> impl Strategy<Value = Automaton> {
    (1usize..6)
        .prop_flat_map(move |n| {
            (
                Just(n),
                prop::collection::vec((0..n, 0..events.len(), 0..n), 0..14),
                // Sometimes no initial state at all: the empty language.
                prop::collection::vec(0..n, 0..3),
                prop::collection::vec(0..n, 0..3),
            )
        })
        .prop_map(move |(n, t, i, m)| random_automaton(name, events, n, &t, &i, &m))
}

const EA: &[&str] = &["ca", "ub", "cs", "us"];
const EB: &[&str] = &["cs", "us", "cd"];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn parallel_matches_brute_force(a in arb_automaton("A", EA), b in arb_automaton("B", EB)) {
        let p = parallel(&a, &b);
        let all = names(&p);
        let ea = names(&a);
        let eb = names(&b);
        for s in strings(&all, 4) {
            let pa: Vec<String> = s.iter().filter(|e| ea.contains(e)).cloned().collect();
            let pb: Vec<String> = s.iter().filter(|e| eb.contains(e)).cloned().collect();
            let (la, ma) = member(&a, &pa);
            let (lb, mb) = member(&b, &pb);
            // With nondeterminism, the projection test is necessary but the
            // marked part is exact only per path; check L exactly, Lm one way.
            prop_assert_eq!(member(&p, &s).0, la && lb, "L differs on {:?}", s);
            if member(&p, &s).1 { prop_assert!(ma && mb); }
            if a.is_language_deterministic() && b.is_language_deterministic() {
                prop_assert_eq!(member(&p, &s).1, ma && mb, "Lm differs on {:?}", s);
            }
        }
    }

    #[test]
    fn determinize_and_minimize_keep_both_languages(a in arb_automaton("A", EA)) {
        let d = determinize(&a);
        let m = minimize(&a);
        prop_assert!(d.is_language_deterministic());
        prop_assert!(m.is_language_deterministic());
        prop_assert!(m.num_states() <= accessible(&d).num_states());
        prop_assert_eq!(minimize(&m).num_states(), m.num_states());
        for s in strings(&names(&a), 5) {
            prop_assert_eq!(member(&d, &s), member(&a, &s), "det differs on {:?}", s);
            prop_assert_eq!(member(&m, &s), member(&a, &s), "min differs on {:?}", s);
        }
        prop_assert_eq!(compare(&m, &a).generated, Relation::Equal);
        prop_assert_eq!(compare(&m, &a).marked, Relation::Equal);
    }

    #[test]
    fn inclusion_witnesses_are_genuine(a in arb_automaton("A", EA), b in arb_automaton("B", EA)) {
        for kind in [Lang::Generated, Lang::Marked] {
            let idx = usize::from(kind == Lang::Marked);
            let brute = strings(&names(&a), 4).into_iter().find(|s| {
                let (ma, mb) = (member(&a, s), member(&b, s));
                [ma.0 && !mb.0, ma.1 && !mb.1][idx]
            });
            match included(&a, &b, kind) {
                Ok(()) => prop_assert!(brute.is_none(), "missed witness {:?}", brute),
                Err(w) => {
                    let w = w.names();
                    let (ma, mb) = (member(&a, &w), member(&b, &w));
                    prop_assert!([ma.0 && !mb.0, ma.1 && !mb.1][idx], "bogus witness {:?}", w);
                    if let Some(bw) = brute { prop_assert!(w.len() <= bw.len()); }
                }
            }
        }
    }

    #[test]
    fn supcon_is_controllable_nonblocking_and_within_spec(g in arb_automaton("G", EA), h in arb_automaton("H", &["ca", "ub", "us"])) {
        let sup = supcon(&g, &h).unwrap();
        let s = &sup.supervisor;
        prop_assert!(is_controllable(&g, s).unwrap().controllable);
        prop_assert!(is_nonblocking(s).nonblocking);
        prop_assert_eq!(s.num_states() == 0, sup.empty_reason.is_some());
        // Lm(S) ⊆ Lm(G) ∩ Lm(H ↑ Σ_G).
        let lifted = h.selfloop_missing(g.alphabet());
        prop_assert!(included(s, &g, Lang::Marked).is_ok());
        prop_assert!(included(s, &lifted, Lang::Marked).is_ok());
        // Supremality in one direction we can check cheaply: a controllable,
        // nonblocking spec inside the plant is its own supcon.
        if s.num_states() > 0 {
            let again = supcon(&g, s).unwrap();
            prop_assert_eq!(compare(&again.supervisor, s).marked, Relation::Equal);
        }
    }
}

#[test]
fn determinised_subsets_get_distinct_ascii_names() {
    // {1,2,3,4} and {1,2,3,5} abbreviate alike; the names must still differ.
    let a = aut(
        "nfa",
        &[
            ("1", "x", "1"),
            ("1", "x", "2"),
            ("1", "x", "3"),
            ("1", "x", "4"),
            ("1", "y", "1"),
            ("1", "y", "2"),
            ("1", "y", "3"),
            ("1", "y", "5"),
        ],
        &["1"],
        &["4"],
    );
    let d = determinize(&a);
    let names: Vec<String> = (0..d.num_states() as StateId)
        .map(|x| d.state_name(x))
        .collect();
    let mut unique = names.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "{names:?}");
    assert!(names.iter().all(|n| n.is_ascii()), "{names:?}");
    for (x, n) in names.iter().enumerate() {
        assert_eq!(d.find_state(n), Some(x as StateId));
    }
}

#[test]
fn constructions_stop_at_the_state_limit() {
    // "The 8th letter from the end is a": 9 NFA states, 2^9 DFA states.
    let mut b = AutomatonBuilder::new("nth");
    let a = b.add_event("a", true);
    let c = b.add_event("b", true);
    for _ in 0..9 {
        b.add_state();
    }
    b.add_transition(0, a, 0);
    b.add_transition(0, c, 0);
    b.add_transition(0, a, 1);
    for x in 1..8 {
        b.add_transition(x, a, x + 1);
        b.add_transition(x, c, x + 1);
    }
    b.set_initial(0);
    b.set_marked(8);
    let nfa = b.build();
    let limits = crate::des::Limits::new(100);
    let e = crate::des::determinize_with(&nfa, &limits).unwrap_err();
    assert!(
        matches!(
            e,
            DesError::StateLimit {
                limit: 100,
                transitions: false,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("the determinisation of `nth` has more than 100 states")
    );
    assert_eq!(
        crate::des::determinize_with(&nfa, &crate::des::Limits::new(512))
            .unwrap()
            .num_states(),
        256
    );
    // Products and supcon count their states too.
    let d = determinize(&nfa);
    let e = crate::des::supcon_with(&d, &d, &crate::des::Limits::new(100)).unwrap_err();
    assert!(matches!(e, DesError::StateLimit { .. }), "{e}");
    assert!(crate::des::supcon_with(&d, &d, &crate::des::Limits::new(256)).is_ok());
    let e = crate::des::compare_with(&nfa, &d, &crate::des::Limits::new(100)).unwrap_err();
    assert!(matches!(e, DesError::StateLimit { .. }), "{e}");
}
