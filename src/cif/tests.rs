//! Unit tests of the CIF reader and writer on small hand-written models.

use super::*;
use crate::des::{self, Relation};
use crate::system::Kind;

fn read(src: &str) -> System {
    parse_cif(&SourceFile::new("m.cif", src), &mut no_imports)
        .unwrap_or_else(|d| panic!("{}", d.render()))
}

fn error(src: &str) -> String {
    let d = parse_cif(&SourceFile::new("m.cif", src), &mut no_imports).unwrap_err();
    format!("{}: {}", d.location().unwrap_or_default(), d.message)
}

#[test]
fn events_locations_and_self_loops() {
    let s = read(
        "uncontrollable u; controllable c;\n\
         plant p:\n  location a: initial; marked; edge c goto b; edge u;\n  location b: edge u goto a;\nend",
    );
    let p = &s.components[0];
    assert_eq!(p.kind, Kind::Plant);
    assert_eq!(p.automaton.num_states(), 2);
    assert_eq!(p.automaton.num_transitions(), 3);
    assert!(
        p.automaton
            .alphabet()
            .is_controllable(p.automaton.alphabet().get("c").unwrap())
    );
    assert!(
        !p.automaton
            .alphabet()
            .is_controllable(p.automaton.alphabet().get("u").unwrap())
    );
    assert_eq!(p.automaton.initial(), &[0]);
    assert!(p.automaton.is_marked(0) && !p.automaton.is_marked(1));
}

#[test]
fn definitions_instances_and_dotted_names() {
    let s = read(
        "plant def M(event go):\n  controllable start;\n  location idle: initial; marked; edge start goto busy;\n  location busy: edge go goto idle;\nend\n\
         uncontrollable done1, done2;\nM1: M(done1);\nM2: M(done2);\n\
         requirement r:\n  location: initial; marked; edge M1.start, M2.start;\nend",
    );
    assert_eq!(s.components.len(), 3);
    assert_eq!(s.components[0].automaton.name, "M1");
    assert!(s.components[0].automaton.alphabet().contains("M1.start"));
    assert!(s.components[1].automaton.alphabet().contains("done2"));
    assert!(s.components[2].automaton.alphabet().contains("M2.start"));
}

#[test]
fn declared_alphabet_disables_events_without_edges() {
    let s = read(
        "controllable a, b;\nautomaton x:\n  alphabet a, b;\n  location: initial; edge a;\nend",
    );
    let a = &s.components[0].automaton;
    assert_eq!(a.alphabet().len(), 2);
    assert_eq!(a.num_transitions(), 1);
}

#[test]
fn monitors_and_constant_guards() {
    let s = read(
        "controllable e, f;\nplant y:\n  monitor e;\n  location l1: initial; edge e, f when true goto l2;\n  location l2: edge e, f goto l3;\n  location l3: edge e, f when false goto l1;\nend",
    );
    let a = &s.components[0].automaton;
    // l3: the guarded-off edges are gone, e is monitored (a self-loop).
    let e = a.alphabet().get("e").unwrap();
    assert_eq!(a.edges(2).len(), 1);
    assert_eq!(a.successor(2, e), Some(2));
    assert!(s.components[0].guards.is_empty());
}

#[test]
fn predicates_resolve_to_locations() {
    let s = read(
        "plant def R(): controllable go; location l0: initial; marked; edge go goto l1; location l1: marked; edge go goto l0; end\n\
         A: R(); B: R();\nalg bool both = A.l1 and B.l1;\nrequirement invariant not both;\nrequirement A.go needs B.l0;\nmarked A.l0 or B.l0;",
    );
    assert_eq!(s.requirements.len(), 2);
    assert_eq!(s.marked.len(), 1);
    let input = s.synthesis_input(&des::Limits::NONE).unwrap();
    assert_eq!(input.plant.num_states(), 4);
    assert_eq!(input.forbidden, 1);
    let sup = des::supcon(&input.plant, &input.spec).unwrap();
    // (l1, l1) is forbidden and A.go waits for B in l0.
    assert!(sup.empty_reason.is_none());
    assert_eq!(sup.supervisor.num_states(), 3);
}

#[test]
fn outside_the_subset_is_refused_with_the_construct() {
    assert_eq!(
        error("plant p:\n  location: initial; urgent;\nend"),
        "m.cif:2:22: urgent locations are outside sctc's CIF subset"
    );
    assert_eq!(
        error("plant p:\n  location: initial; edge when true;\nend"),
        "m.cif:2:22: an edge without an event (an implicit `tau`) is outside sctc's CIF subset"
    );
    assert_eq!(
        error("plant p:\n  plant invariant true;\nend"),
        "m.cif:2:3: plant invariants are outside sctc's CIF subset"
    );
    assert_eq!(
        error("automaton a:\n  location: edge e;\nend"),
        "m.cif:2:18: `e` is not declared"
    );
    assert_eq!(
        error("controllable a;\ncontrollable a;"),
        "m.cif:2:14: `a` is declared twice"
    );
    assert_eq!(
        error("plant def D(event x): location: initial; edge x; end\nI: D();"),
        "m.cif:2:4: `D` takes 1 arguments, 0 given"
    );
    assert_eq!(
        error("group def G(): I: G(); end\nJ: G();"),
        "m.cif:1:16: definitions instantiate each other more than 64 levels deep"
    );
}

#[test]
fn the_writer_round_trips_languages() {
    let src = "group g: uncontrollable u; end controllable c, $plant;\n\
               plant p:\n  location a: initial; marked; edge c goto b; edge g.u;\n  location b: edge g.u, $plant goto a;\nend\n\
               requirement automaton r:\n  alphabet c;\n  location: initial; marked;\nend";
    let s = read(src);
    let text = write_system(&s).unwrap();
    let back = read(&text);
    assert_eq!(back.components.len(), 2);
    for (x, y) in s.components.iter().zip(&back.components) {
        assert_eq!(x.kind, y.kind);
        let rel = des::compare(&x.automaton, &y.automaton);
        assert_eq!(rel.generated, Relation::Equal);
        assert_eq!(rel.marked, Relation::Equal);
    }
    assert_eq!(
        write_system(&back).unwrap(),
        text,
        "the writer is a fixpoint"
    );
}
