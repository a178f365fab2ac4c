//! Two engines, one answer: the symbolic engine (`sctc::symbolic`) and the
//! explicit one (`sctc::des`) on every instance where the explicit one
//! fits — random plant/specification pairs (deterministic or not, several
//! initial states, blocking and unreachable states, partial specification
//! alphabets), random compositions of several plants and requirements, the
//! textbook problems, and formations of two and three followers. Compared:
//! supcon's emptiness, state count and languages (L and Lm, through the
//! symbolic supervisor's export), the verdicts and counterexample lengths
//! of the controllability and nonblocking checks, and every symbolic
//! counterexample replayed in the explicit automata.

use sctc::des::random::{self, InstanceParams, RandomParams, SplitMix64};
use sctc::des::{self, Automaton, EventId, Relation, StateId};
use sctc::diagnostics::SourceFile;
use sctc::symbolic::{Options, Problem, System};

fn compose(parts: &[&Automaton]) -> Automaton {
    let dets: Vec<Automaton> = parts.iter().map(|a| des::determinize(a)).collect();
    let refs: Vec<&Automaton> = dets.iter().collect();
    des::parallel_all(&refs)
}

/// Replays `string` (ids of `alphabet`) in `a` (deterministic); the state
/// reached, if the string is in L(a). Events `a` lacks are self-loops.
fn replay(a: &Automaton, alphabet: &des::Alphabet, string: &[EventId]) -> Option<StateId> {
    let mut x = *a.initial().first()?;
    for &e in string {
        match a.alphabet().get(alphabet.name(e)) {
            Some(le) => x = a.successor(x, le)?,
            None => continue,
        }
    }
    Some(x)
}

/// Both engines on plants ‖ requirements; returns a one-line summary.
fn agree(name: &str, plants: &[&Automaton], specs: &[&Automaton]) -> String {
    let g = compose(plants);
    let h = compose(specs);
    let sys = System::new(&Problem::new(plants, specs), Options::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));

    // supcon
    let ex = des::supcon(&g, &h).unwrap();
    let sup = sys.supcon().unwrap();
    assert_eq!(
        sup.is_empty(),
        ex.empty_reason.is_some(),
        "{name}: emptiness ({:?} / {:?})",
        sup.empty_reason,
        ex.empty_reason
    );
    assert_eq!(
        sup.states(),
        ex.supervisor.num_states() as f64,
        "{name}: supervisor states"
    );
    let exported = sup.to_automaton(1 << 20).unwrap();
    assert_eq!(exported.num_states(), ex.supervisor.num_states(), "{name}");
    assert_eq!(
        exported.num_transitions(),
        ex.supervisor.num_transitions(),
        "{name}: transitions"
    );
    if !sup.is_empty() {
        let rel = des::compare(&exported, &ex.supervisor);
        assert_eq!(rel.generated, Relation::Equal, "{name}: L");
        assert_eq!(rel.marked, Relation::Equal, "{name}: Lm");
        let v = sup.verify().unwrap();
        assert!(v.controllable && v.nonblocking && v.safe, "{name}: {v:?}");
    }

    // supcon on the full domain (CIF's way, `--domain full`): the same
    // supervisor, without the product's reachable states; its predicate
    // holds the reachable domain's and perhaps unreachable states.
    let full_sys = System::new(
        &Problem::new(plants, specs),
        Options {
            full_domain: true,
            ..Options::default()
        },
    )
    .unwrap();
    let full = full_sys.supcon().unwrap();
    assert_eq!(full.empty_reason, sup.empty_reason, "{name}: full domain");
    assert_eq!(full.states(), sup.states(), "{name}: full domain states");
    let (fs, rs) = (full.stats(), sup.stats());
    assert_eq!(fs.product_reachable, None, "{name}: not computed");
    assert!(rs.product_reachable.is_some(), "{name}");
    assert!(fs.predicate_states >= rs.predicate_states, "{name}");
    if !full.is_empty() {
        let a = full.to_automaton(1 << 20).unwrap();
        let rel = des::compare(&a, &ex.supervisor);
        assert_eq!(rel.generated, Relation::Equal, "{name}: full domain L");
        assert_eq!(rel.marked, Relation::Equal, "{name}: full domain Lm");
        assert_eq!(a.num_transitions(), ex.supervisor.num_transitions());
    }

    // controllability of the requirements
    let ce = des::is_controllable(&g, &h).unwrap();
    let cs = sys.is_controllable().unwrap();
    assert_eq!(cs.controllable, ce.controllable, "{name}: controllable");
    if let (Some(a), Some(b)) = (&cs.counterexample, &ce.counterexample) {
        assert_eq!(a.string.len(), b.string.len(), "{name}: shortest string");
        // The symbolic witness is real: after it the plant can take the
        // uncontrollable event and the specification cannot.
        let u = a.uncontrollable_event.expect("an uncontrollable event");
        let gx = replay(&g, &a.alphabet, &a.string).expect("in L(G)");
        let hx = replay(&h, &a.alphabet, &a.string).expect("in L(H)");
        let un = a.alphabet.name(u);
        assert!(
            g.successor(gx, g.alphabet().get(un).unwrap()).is_some(),
            "{name}"
        );
        let hu = h.alphabet().get(un).expect("the spec has the event");
        assert!(h.successor(hx, hu).is_none(), "{name}");
    }
    if ce.controllable && g.is_language_deterministic() {
        assert_eq!(cs.offending_pairs, 0.0);
    }

    // nonblocking of the product
    let prod = des::determinize(&des::parallel(&g, &h));
    let ne = des::is_nonblocking(&prod);
    let ns = sys.is_nonblocking().unwrap();
    assert_eq!(ns.nonblocking, ne.nonblocking, "{name}: nonblocking");
    if let (Some(a), Some(b)) = (&ns.counterexample, &ne.counterexample) {
        assert_eq!(
            a.string.len(),
            b.string.len(),
            "{name}: shortest blocking string"
        );
        let x = replay(&prod, &a.alphabet, &a.string).expect("in L");
        assert!(
            !des::reach::coaccessible_set(&prod).contains(x as usize),
            "{name}: the witness blocks"
        );
    }
    if plants
        .iter()
        .chain(specs)
        .all(|a| a.is_language_deterministic())
    {
        assert_eq!(ns.blocking_states, ne.blocking_states as f64, "{name}");
        assert_eq!(ns.reachable_states, prod.num_states() as f64, "{name}");
    }
    format!(
        "{name}: {} states, controllable {}, nonblocking {}",
        ex.supervisor.num_states(),
        ce.controllable,
        ne.nonblocking
    )
}

#[test]
fn random_pairs_agree() {
    let variants = [
        InstanceParams::default(),
        InstanceParams {
            events: 6,
            spec_alphabet: 0.6,
            plant: RandomParams {
                states: 7,
                blocking: 2,
                unreachable: 1,
                ..RandomParams::default()
            },
            spec: RandomParams {
                states: 5,
                density: 0.5,
                ..RandomParams::default()
            },
            ..InstanceParams::default()
        },
        InstanceParams {
            events: 5,
            plant: RandomParams {
                states: 6,
                nondeterminism: 0.3,
                initial_states: 2,
                ..RandomParams::default()
            },
            spec: RandomParams {
                states: 4,
                nondeterminism: 0.2,
                initial_states: 0,
                ..RandomParams::default()
            },
            ..InstanceParams::default()
        },
        InstanceParams {
            events: 5,
            controllable: 0.3,
            spec: RandomParams {
                states: 6,
                initial_states: 3,
                nondeterminism: 0.2,
                marked: 0.6,
                ..RandomParams::default()
            },
            ..InstanceParams::default()
        },
    ];
    let mut outcomes = std::collections::BTreeSet::new();
    for (v, params) in variants.iter().enumerate() {
        for seed in 0..60 {
            let (plant, spec) = random::random_instance(seed, params);
            let line = agree(&format!("variant {v} seed {seed}"), &[&plant], &[&spec]);
            let empty = line.contains(": 0 states");
            outcomes.insert((empty, line.contains("controllable true")));
        }
    }
    // The instances exercise both answers of each question.
    assert_eq!(outcomes.len(), 4, "{outcomes:?}");
}

#[test]
fn random_compositions_agree() {
    for seed in 0..40 {
        let mut rng = SplitMix64::new(1000 + seed);
        let alphabet = random::random_alphabet(&mut rng, 7, 0.5);
        let p = RandomParams {
            states: 3,
            density: 0.4,
            marked: 0.5,
            ..RandomParams::default()
        };
        let plants: Vec<Automaton> = (0..3)
            .map(|k| {
                let sub = random::random_subalphabet(&mut rng, &alphabet, 0.5);
                random::random_automaton(&mut rng, &format!("G{k}"), &sub, &p)
            })
            .collect();
        // Requirements over events the plants have, with the plants'
        // controllability.
        let used: Vec<random::RandomEvent> = alphabet
            .iter()
            .filter(|e| plants.iter().any(|g| g.alphabet().contains(&e.name)))
            .cloned()
            .collect();
        let specs: Vec<Automaton> = (0..2)
            .map(|k| {
                let sub = random::random_subalphabet(&mut rng, &used, 0.5);
                random::random_automaton(&mut rng, &format!("H{k}"), &sub, &p)
            })
            .collect();
        let pr: Vec<&Automaton> = plants.iter().collect();
        let sr: Vec<&Automaton> = specs.iter().collect();
        agree(&format!("composition {seed}"), &pr, &sr);
    }
}

fn fixture(rel: &str) -> Automaton {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(rel);
    let text = std::fs::read_to_string(&p).unwrap();
    sctc::faudes::parse_gen(&SourceFile::new(rel, text)).unwrap()
}

#[test]
fn textbook_problems_agree() {
    let sf = ["mach1", "mach2", "buf", "br"].map(|f| fixture(&format!("small_factory/{f}.gen")));
    let line = agree("small factory", &[&sf[0], &sf[1]], &[&sf[2], &sf[3]]);
    assert!(line.contains(": 12 states"), "{line}");
    let tl = ["m1", "m2", "tu", "b1", "b2"].map(|f| fixture(&format!("transfer_line/{f}.gen")));
    let line = agree(
        "transfer line",
        &[&tl[0], &tl[1], &tl[2]],
        &[&tl[3], &tl[4]],
    );
    assert!(line.contains(": 28 states"), "{line}");
}

mod formations {
    use sctc::des::{self, Relation};
    use sctc::formation::{self, FormationModel};
    use sctc::symbolic::{Options, System};

    /// The symbolic monolithic supervisor against `synth::monolithic`:
    /// states, transitions, L and Lm, admitted placements, checks.
    fn agree(model: &FormationModel) {
        let mono = formation::monolithic(model).unwrap();
        let sys = System::new(&formation::symbolic::problem(model), Options::default()).unwrap();
        let sup = sys.supcon().unwrap();
        assert_eq!(sup.states(), mono.supervisor.num_states() as f64);
        let a = sup.to_automaton(2_000_000).unwrap();
        assert_eq!(a.num_transitions(), mono.supervisor.num_transitions());
        let rel = des::compare(&a, &mono.supervisor);
        assert_eq!(rel.generated, Relation::Equal);
        assert_eq!(rel.marked, Relation::Equal);
        let v = sup.verify().unwrap();
        assert!(v.controllable && v.nonblocking && v.safe, "{v:?}");
        let admitted = formation::symbolic::admitted(&sup, model.len()).unwrap();
        assert_eq!(admitted, mono.checks.admitted as f64);
    }

    #[test]
    fn a_pair_and_the_v_agree() {
        let (f, certs) = crate::followers::v_formation();
        let mut pair = f.clone();
        pair.followers.truncate(2);
        agree(&FormationModel::new(pair, &certs[..2]).unwrap());
        agree(&FormationModel::new(f, &certs).unwrap());
    }
}

mod team_specs {
    use super::{compose, replay};
    use sctc::diagnostics::SourceFile;
    use sctc::formation::FormationModel;
    use std::sync::Arc;

    /// The formation of a spec file, elaborated without its supervisors,
    /// checks and scenarios (formation5.sct's symbolic synthesis and checks
    /// take minutes; they are measured in docs/benchmarks.md).
    pub fn spec_model(file: &str) -> Arc<FormationModel> {
        spec_model_edited(file, str::to_string)
    }

    /// The pairs with conflicting regions, by name, and the followers whose
    /// horizon holds the leader: what the files' comments say.
    fn shape(m: &FormationModel) -> (Vec<String>, Vec<String>) {
        let name = |k: usize| m.formation.followers[k].name.clone();
        let pairs = m
            .conflicts
            .iter()
            .filter(|c| !c.pairs.is_empty())
            .map(|c| format!("{}-{}", name(c.first), name(c.second)))
            .collect();
        let leader = (0..m.len())
            .filter(|&k| !m.leader_regions[k].is_empty())
            .map(name)
            .collect();
        (pairs, leader)
    }

    /// Four followers, monolithic, on the symbolic engine: synthesised,
    /// then checked afresh (controllable, nonblocking, safe), with every
    /// safe placement admitted.
    #[test]
    fn formation4_is_synthesised_and_checked_symbolically() {
        use sctc::formation::symbolic;
        use sctc::symbolic::{Options, System};
        let m = spec_model("specs/formation4.sct");
        let sys = System::new(&symbolic::problem(&m), Options::default()).unwrap();
        let sup = sys.supcon().unwrap();
        let v = sup.verify().unwrap();
        assert!(v.controllable && v.nonblocking && v.safe, "{v:?}");
        let (safe, _) = m.count_safe_placements();
        assert_eq!(symbolic::admitted(&sup, 4).unwrap(), safe as f64);
        assert_eq!(sup.states(), SUPERVISOR4);
    }

    /// The modular closed loop on the symbolic engine (its modules as
    /// feedback, `formation::symbolic::modular`) against the explicit one
    /// (`synth::modular_product`, `synth::relation`): the five answers and
    /// the loop's states, on formation3.sct and on formation3.sct at 3 × 8,
    /// where the modules conflict (so the answers are not all `true`).
    #[test]
    fn the_modular_loop_agrees_with_the_explicit_one() {
        use sctc::des::Relation;
        use sctc::formation::{self, symbolic};
        use sctc::symbolic::{Options, System};
        let v = spec_model("specs/formation3.sct");
        let coarse = spec_model_edited("specs/formation3.sct", |t| {
            t.replace("rings = 4;", "rings = 3;")
                .replace("sectors = 12;", "sectors = 8;")
        });
        let mut answers = Vec::new();
        for m in [v, coarse] {
            let modules = formation::modules(&m).unwrap();
            let sys = System::new(&symbolic::problem(&m), Options::default()).unwrap();
            let sup = sys.supcon().unwrap();
            let md = symbolic::modular(&m, &modules, &sup, Options::default()).unwrap();
            assert_eq!(
                md.guarded,
                modules.modules.len(),
                "every module is feedback"
            );
            let ex = formation::modular_product(&m, &modules).unwrap();
            let mono = formation::monolithic(&m).unwrap();
            let rel = formation::synth::relation(&ex, &mono);
            let explicit = [
                ex.checks.controllable.controllable,
                ex.checks.nonblocking.nonblocking,
                ex.checks.safety.safe,
                rel.generated == Relation::Equal,
                rel.marked == Relation::Equal,
            ];
            let sym = [
                md.controllable.controllable,
                md.nonconflicting.nonblocking,
                md.safety.safe,
                md.relation.generated_equal,
                md.relation.marked_equal,
            ];
            assert_eq!(sym, explicit);
            if !md.relation.generated_equal {
                assert!(md.relation.counterexample.is_some());
            }
            answers.push(explicit);
        }
        assert_eq!(answers[0], [true; 5]);
        assert_ne!(answers[1], [true; 5], "3 × 8 should conflict");
    }

    /// The same at 3 × 8 through `.sct`: `modular(V, engine = symbolic)`
    /// checked as the explicit `S_mod` is, verdict by verdict (three fail),
    /// and the string that the symbolic L check gives is in exactly one of
    /// the two closed loops' languages once its event is appended.
    #[test]
    fn a_conflicting_modular_supervisor_fails_alike_on_both_engines() {
        let text = include_str!("../../specs/formation3.sct")
            .replace("rings = 4;", "rings = 3;")
            .replace("sectors = 12;", "sectors = 8;")
            + "
supervisor S_sym = supcon(V, engine = symbolic);
supervisor S_msym = modular(V, engine = symbolic);
check controllable(S_msym, derive(V));
check nonconflicting(S_msym, derive(V));
check safe(S_msym, V);
check L(S_msym || derive(V)) == L(S_sym || derive(V));
check Lm(S_msym || derive(V)) == Lm(S_sym || derive(V));
";
        let model = sctc::driver::elaborate(&SourceFile::new("f3.sct", text))
            .unwrap_or_else(|ds| panic!("{}", ds[0].render()));
        let check = |name: &str| {
            model
                .checks
                .iter()
                .find(|c| c.name == name)
                .unwrap_or_else(|| panic!("no check {name}"))
        };
        let pairs = [
            (
                "controllable(S_mod, G_V)",
                "controllable(S_msym, derive(V))",
            ),
            (
                "nonconflicting(S_mod, G_V)",
                "nonconflicting(S_msym, derive(V))",
            ),
            ("safe(S_mod, V)", "safe(S_msym, V)"),
            (
                "L(S_mod || G_V) == L(S_mono || G_V)",
                "L(S_msym || derive(V)) == L(S_sym || derive(V))",
            ),
            (
                "Lm(S_mod || G_V) == Lm(S_mono || G_V)",
                "Lm(S_msym || derive(V)) == Lm(S_sym || derive(V))",
            ),
        ];
        let mut failed = 0;
        for (explicit, symbolic) in pairs {
            let (e, s) = (check(explicit), check(symbolic));
            assert_eq!(
                e.passed, s.passed,
                "{symbolic}: {} / {}",
                e.detail, s.detail
            );
            if !s.passed {
                failed += 1;
                assert!(s.counterexample.is_some(), "{symbolic}: {}", s.detail);
            }
        }
        assert!(failed >= 2, "3 × 8 should conflict");
        // The L counterexample: its string then its event, in one loop only.
        let l = check(pairs[3].1);
        assert!(!l.passed);
        let ce = l.counterexample.as_ref().unwrap();
        let mut string = ce.string.clone();
        string.push(ce.uncontrollable_event.expect("the differing event"));
        let g = &model.automaton("G_V").unwrap().automaton;
        let modular = compose(&[&model.automaton("S_mod").unwrap().automaton, g]);
        let mono = &model.automaton("S_mono").unwrap().automaton;
        let in_modular = replay(&modular, &ce.alphabet, &string).is_some();
        let in_mono = replay(mono, &ce.alphabet, &string).is_some();
        assert_ne!(in_modular, in_mono, "{}", l.detail);
        assert!(replay(&modular, &ce.alphabet, &ce.string).is_some());
        assert!(replay(mono, &ce.alphabet, &ce.string).is_some());
    }

    /// [`spec_model`] of the file as `edit` changes it.
    pub fn spec_model_edited(file: &str, edit: impl Fn(&str) -> String) -> Arc<FormationModel> {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let mut text = edit(&std::fs::read_to_string(&path).unwrap());
        if let Some(at) = text.find("\nsupervisor ") {
            text.truncate(at + 1);
        }
        let src = SourceFile::new(file, text);
        let model = sctc::driver::elaborate(&src).unwrap_or_else(|d| panic!("{file}: {d:?}"));
        model.formations[0].model.clone()
    }

    /// The states of formation4.sct's monolithic supervisor (as measured by
    /// `cargo bench --bench symbolic`, docs/benchmarks.md).
    const SUPERVISOR4: f64 = 48_463_242.0;

    #[test]
    fn the_team_specs_have_the_conflicts_and_leader_regions_they_claim() {
        let m4 = spec_model("specs/formation4.sct");
        let (pairs, leader) = shape(&m4);
        assert_eq!(pairs, ["A-B", "A-C", "A-D", "B-C", "B-D", "C-D"]);
        assert_eq!(leader, ["A", "B"]);
        let m5 = spec_model("specs/formation5.sct");
        let (pairs, leader) = shape(&m5);
        assert_eq!(
            pairs,
            [
                "A-B", "A-C", "A-D", "A-E", "B-C", "B-D", "B-E", "C-D", "C-E", "D-E"
            ]
        );
        assert_eq!(leader, ["A", "B"]);
    }
}
