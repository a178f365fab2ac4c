//! Formations in `.sct` (docs/formation.md): the statements of
//! specs/formation3.sct on a small formation (two followers on 2 × 6
//! partitions of radius 6, tests/it/formations/pair.sct), whose checks run
//! in a debug build in well under a second; every claim passes there, and
//! each kind of check is also shown failing, with its counterexample.

use crate::common::{check_lines, rejected};
use sctc::diagnostics::SourceFile;
use sctc::driver;

const PAIR: &str = include_str!("formations/pair.sct");

/// The pair's design and formation, followed by `rest`.
fn with_pair(rest: &str) -> String {
    let head: String = PAIR
        .lines()
        .take_while(|l| !l.starts_with("plant G_V"))
        .map(|l| format!("{l}\n"))
        .collect();
    format!("{head}{rest}")
}

#[test]
fn every_claim_of_the_small_formation_is_computed_and_holds() {
    let report = driver::check(&SourceFile::new("pair.sct", PAIR.to_string())).unwrap();
    let lines = check_lines(&report);
    insta::assert_snapshot!(lines.join("\n"));
    assert!(report.checks.iter().all(|c| c.passed));
    // The modules are declared, so build writes them.
    let model = driver::elaborate(&SourceFile::new("pair.sct", PAIR.to_string())).unwrap();
    let names: Vec<&str> = model.automata.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "G_V", "H_V", "S_mono", "S_mod_A", "S_mod_B", "S_mod_AB", "S_mod"
        ]
    );
    assert_eq!(model.scenarios.len(), 1);
    assert_eq!(model.scenarios[0].formation.as_deref(), Some("V"));
    assert_eq!(model.scenarios[0].starts, vec![[5.0, 1.0], [5.0, -1.0]]);
}

#[test]
fn the_plant_is_not_safe_and_the_check_says_where() {
    let text = with_pair("plant G_V = derive(V);\ncheck safe(G_V, V);\n");
    let report = driver::check(&SourceFile::new("t.sct", text)).unwrap();
    let c = &report.checks[0];
    assert!(!c.passed);
    // A shortest string to an unsafe joint state: two placements.
    assert_eq!(
        c.counterexample.as_ref().map(|x| x.to_string()).as_deref(),
        Some("A.P[1,4] B.P[2,2]")
    );
    assert!(c.detail.contains("A:R[1,4] B:R[2,2]"), "{}", c.detail);
}

#[test]
fn conflicting_automata_fail_nonconflicting_with_a_string() {
    let text = "controllable a, b;\n\
        automaton X { initial p; marked q; p -a-> q; p -b-> r; }\n\
        automaton Y { initial s; marked t; s -b-> t; s -a-> u; }\n\
        check nonconflicting(X, Y);\n";
    let report = driver::check(&SourceFile::new("t.sct", text.to_string())).unwrap();
    let c = &report.checks[0];
    assert!(!c.passed, "{}", c.detail);
    assert!(c.detail.contains("conflict"), "{}", c.detail);
    assert!(c.counterexample.is_some());
}

#[test]
fn a_design_whose_ring_one_regions_conflict_is_rejected_once() {
    let text = with_pair("")
        .replace("(-8, 4)", "(-8, 1)")
        .replace("(-8, -4)", "(-8, -1)")
        + &PAIR[PAIR.find("plant G_V").unwrap()..];
    let es = rejected(&text);
    assert_eq!(es.len(), 1, "{}", es.join("\n"));
    assert!(
        es[0].contains("followers `A` and `B` conflict in their ring 1"),
        "{}",
        es[0]
    );
}

#[test]
fn an_unsafe_start_is_refused_naming_the_pair() {
    let text = with_pair(
        "plant G_V = derive(V);\nspec H_V = safe(V);\nsupervisor S = supcon(G_V, H_V);\n\
         simulate bad { supervisor = S; start A = (0.5, -5); start B = (0.5, 5); duration = 5; }\n",
    );
    let es = rejected(&text);
    assert_eq!(es.len(), 1, "{}", es.join("\n"));
    assert!(
        es[0].contains("unsafe start: A in R[2,5] and B in R[2,2]"),
        "{}",
        es[0]
    );
}

#[test]
fn formation_mistakes_give_one_error_each() {
    for (bad, message) in [
        (
            "formation W { follower A = (0, 0); speed = 2; }",
            "unknown formation setting `speed`",
        ),
        (
            "formation W { follower A = (0, 0); }",
            "formation `W` declares no separation",
        ),
        (
            "formation W { separation = 1; }",
            "formation `W` has no follower",
        ),
        (
            "formation W { separation = 1; follower A = (0, 0); follower A = (9, 9); }",
            "two followers are both called `A`",
        ),
        (
            "formation W { separation = -1; follower A = (0, 0); }",
            "the separation must be",
        ),
        (
            "formation W { separation = 1; moves = sometimes; follower A = (0, 0); }",
            "unknown kind of moves",
        ),
    ] {
        // Uses of the failed formation stay silent.
        let text = with_pair(&format!(
            "{bad}\nplant G_W = derive(W);\nspec H_W = safe(W);\nsupervisor S_W = modular(W);\n"
        ));
        let es = rejected(&text);
        assert_eq!(es.len(), 1, "{bad}: {}", es.join("\n"));
        assert!(es[0].contains(message), "{bad}: {}", es[0]);
    }
    let es = rejected(&with_pair("plant G = derive(V, leader = L);\n"));
    assert!(
        es[0].contains("a formation's plant takes no leader"),
        "{}",
        es[0]
    );
    let es = rejected(&with_pair("spec H = safe(Q);\n"));
    assert!(es[0].contains("undeclared formation `Q`"), "{}", es[0]);
}

#[test]
fn placements_that_cannot_reach_the_formation_are_reported_with_the_reason() {
    // Without C_r^- no follower can move inwards: only the placements
    // with both followers already in ring 1 are admitted, and the
    // supervisor is not emptied by the others.
    let text = with_pair("plant G_V = derive(V);\nspec H_V = safe(V);\nsupervisor S = supcon(G_V, H_V);\ncheck safe(S, V);\n")
        .replace("controller C0, Cr_plus, Cr_minus,", "controller C0, Cr_plus,");
    let report = driver::check(&SourceFile::new("t.sct", text)).unwrap();
    let c = &report.checks[0];
    assert!(c.passed, "{}", c.detail);
    assert!(
        c.detail.contains("it admits 36 of the 131 safe placements (of 144); it refuses 95 safe placements, e.g. A in R[1,1], B in R[2,1]: no safe sequence of moves reaches the formation from here"),
        "{}",
        c.detail
    );
}

/// A formation scenario's plot and a formation's generated controller are
/// build outputs too: a declaration whose files would be theirs is rejected
/// at the declaration instead of one file silently replacing the other.
#[test]
fn a_declaration_named_like_a_team_output_is_rejected_at_it() {
    let cases = [
        (
            format!("{PAIR}plant v_trajectory = derive(V);\n"),
            "automaton `v_trajectory` would write `v_trajectory.svg`, which scenario `v` also writes",
        ),
        (
            with_pair(
                "formation v {\n    separation = 1;\n    follower A = (-8, 4);\n    follower B = (-8, -4);\n}\n",
            ),
            "formation `v` would write `v_team_controller.rs`, which formation `V` also writes",
        ),
    ];
    for (text, message) in cases {
        let file = SourceFile::new("pair.sct", text);
        let Err(es) = driver::build(&file, &driver::BuildOptions::default()) else {
            panic!("accepted; expected: {message}");
        };
        let e: Vec<String> = es.iter().map(|d| d.render()).collect();
        assert_eq!(e.len(), 1, "{e:#?}");
        assert!(e[0].contains(message), "{}", e[0]);
    }
}

/// A formation's scenario refuses a field given twice, as a single
/// follower's does (it used to keep the last value without a word).
#[test]
fn a_team_scenario_field_given_twice_is_one_error() {
    let text = PAIR.replace(
        "    supervisor = S_mono;\n",
        "    supervisor = S_mono;\n    supervisor = S_mod;\n",
    );
    assert_ne!(text, PAIR);
    let es = rejected(&text);
    assert_eq!(es.len(), 1, "{es:#?}");
    assert!(
        es[0].contains("field `supervisor` is given twice"),
        "{}",
        es[0]
    );
    assert!(
        es[0].contains("second value") && es[0].contains("first value"),
        "{}",
        es[0]
    );
}

/// The detail sentence of the check `name` of `report`.
fn check_detail(report: &sctc::emit::report::CheckReport, name: &str) -> String {
    report
        .checks
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no check {name}"))
        .detail
        .clone()
}

#[test]
fn a_formation_supervisor_on_each_engine_is_the_same_and_checked() {
    // supcon(V) on the explicit engine is supcon(derive(V), safe(V)); on
    // the symbolic one it is never made explicit, and its checks are
    // computed on decision diagrams, with the explicit checks' sentences.
    let text = format!(
        "{PAIR}\
supervisor S_e = supcon(V, engine = explicit);
supervisor S_a = supcon(V);
supervisor S_s = supcon(V, engine = symbolic);
supervisor S_gh = supcon(G_V, H_V, engine = symbolic);
check L(S_e) == L(S_mono);
check Lm(S_a) == Lm(S_mono);
check Lm(S_gh) == Lm(S_mono);
check L(S_gh) == L(S_mono);
check controllable(S_s, derive(V));
check nonblocking(S_s || derive(V));
check safe(S_s, V);
check reaches(S_s, V);
simulate w {{
    supervisor = S_s;
    start A = (5, 1);
    start B = (5, -1);
    duration = 30;
}}
"
    );
    let report = crate::common::holds(&text);
    let detail = |name: &str| check_detail(&report, name);
    let admits = |d: String| {
        d[d.find("it admits").unwrap()..]
            .split(';')
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        admits(detail("safe(S_s, V)")),
        admits(detail("safe(S_mono, V)"))
    );
    let head = |d: String| d[..d.find(" events").unwrap()].replace("S_mono", "S_s");
    assert_eq!(
        head(detail("reaches(S_s, V)")),
        head(detail("reaches(S_mono, V)"))
    );
}

#[test]
fn a_modular_supervisor_on_the_symbolic_engine_checks_as_the_explicit_one() {
    // modular(V) on the symbolic engine: its modules declared as on the
    // explicit one, its closed loop never built; each check's verdict and
    // counts those of the explicit S_mod's checks.
    let text = format!(
        "{PAIR}\
supervisor S_s = supcon(V, engine = symbolic);
supervisor S_ms = modular(V, engine = symbolic);
check controllable(S_ms, derive(V));
check nonconflicting(S_ms, derive(V));
check nonblocking(S_ms || derive(V));
check safe(S_ms, V);
check L(S_ms || derive(V)) == L(S_s || derive(V));
check Lm(S_s || derive(V)) == Lm(S_ms || derive(V));
"
    );
    let report = crate::common::holds(&text);
    let model = driver::elaborate(&SourceFile::new("t.sct", text)).unwrap();
    for m in ["S_ms_A", "S_ms_B", "S_ms_AB"] {
        let ours = model.automaton(m).unwrap_or_else(|| panic!("{m} declared"));
        let theirs = model.automaton(&m.replace("S_ms", "S_mod")).unwrap();
        assert_eq!(ours.automaton.num_states(), theirs.automaton.num_states());
    }
    assert!(
        model.automaton("S_ms").is_none(),
        "its product is never built"
    );
    let detail = |name: &str| check_detail(&report, name);
    // The explicit closed loop's states, from the explicit check's sentence.
    let states = |d: String| {
        let end = d.find(" states)").unwrap();
        d[d[..end].rfind('(').unwrap() + 1..end].to_string()
    };
    assert_eq!(
        states(detail("nonconflicting(S_ms, derive(V))")),
        states(detail("nonconflicting(S_mod, G_V)"))
    );
    let admits = |d: String| {
        d[d.find("it admits ").unwrap() + 10..]
            .split(' ')
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(
        admits(detail("safe(S_ms, V)")),
        admits(detail("safe(S_mod, V)"))
    );
}

#[test]
fn engine_mistakes_give_one_error_each_with_a_caret() {
    for (bad, message, marked) in [
        (
            "supervisor S = supcon(V, engine = fast);",
            "unknown engine `fast`",
            "fast",
        ),
        (
            "plant G = derive(V);\nsupervisor S = supcon(G);",
            "`supcon` of one argument takes a formation",
            "G",
        ),
        (
            "supervisor S = supcon(V, engine = symbolic);\nsupervisor T = S || derive(V);",
            "`S` is synthesised on the symbolic engine: it has no explicit automaton",
            "S",
        ),
        (
            "supervisor S = supcon(V, engine = symbolic);\ncheck deterministic(S);",
            "`S` is a symbolic supervisor of `V`: this check does not apply to it",
            "deterministic",
        ),
        (
            "supervisor S = supcon(V, engine = symbolic);\ncheck controllable(S, V);",
            "this check does not apply to it",
            "controllable",
        ),
        (
            "supervisor S = trim(supcon(V, engine = symbolic));",
            "a formation's supervisor on the symbolic engine is declared by itself",
            "supcon(V, engine = symbolic)",
        ),
        (
            "plant S = supcon(V, engine = symbolic);",
            "a formation's symbolic supervisor is a supervisor",
            "S",
        ),
        ("supervisor S = supcon(V, engine symbolic);", "expected", ""),
        (
            "supervisor S = modular(V, engine = quick);",
            "unknown engine `quick`",
            "quick",
        ),
        (
            "supervisor S = modular(V, engine = symbolic);\nsupervisor T = S || derive(V);",
            "`S` is checked on the symbolic engine: its modules' product is never built",
            "S",
        ),
        (
            "supervisor S = modular(V, engine = symbolic);\ncheck reaches(S, V);",
            "checked on the symbolic engine: this check does not apply to it",
            "reaches",
        ),
        (
            "supervisor S = modular(V, engine = symbolic);\nsupervisor M = supcon(V, engine = symbolic);\ncheck L(S || derive(V)) <= L(M || derive(V));",
            "compares a formation's modular closed loop with its monolithic one",
            "S || derive(V)) <= L(M || derive(V)",
        ),
        (
            "supervisor S = trim(modular(V, engine = symbolic));",
            "a formation's modular supervisor on the symbolic engine is declared by itself",
            "modular(V, engine = symbolic)",
        ),
        (
            "plant S = modular(V, engine = symbolic);",
            "a formation's modular supervisor is a supervisor",
            "S",
        ),
        (
            "plant G = derive(V);\ncheck safe(G, V, engine = symbolic);",
            "`safe` has one engine",
            "symbolic",
        ),
        (
            "plant G = derive(V);\ncheck nonblocking(G, engine = turbo);",
            "unknown engine `turbo`",
            "turbo",
        ),
        (
            "supervisor S = supcon(V, engine = symbolic);\ncheck controllable(S, derive(V), engine = explicit);",
            "this check is of a supervisor on the symbolic engine",
            "controllable",
        ),
        (
            "plant G = derive(V);\ncheck L(G) <= L(G), engine = warp;",
            "unknown engine `warp`",
            "warp",
        ),
        (
            "supervisor S = modular(V, engine = symbolic);\nsupervisor M = supcon(V, engine = symbolic);\ncheck L(S || derive(V)) == L(M || derive(V)), engine = explicit;",
            "this check is of a supervisor on the symbolic engine",
            "explicit",
        ),
        (
            "plant G = derive(V);\ncheck L(G || Nope) == L(G), engine = symbolic;",
            "Nope",
            "Nope",
        ),
    ] {
        let es = rejected(&with_pair(&format!("{bad}\n")));
        assert_eq!(es.len(), 1, "{bad}: {}", es.join("\n"));
        assert!(es[0].contains(message), "{bad}: {}", es[0]);
        // The mark is under the mistake: the source line, then a line
        // whose `─┬` run is as long as the marked text and starts under it.
        let lines: Vec<Vec<char>> = es[0].lines().map(|l| l.chars().collect()).collect();
        let at = lines
            .iter()
            .position(|l| l.contains(&'┬'))
            .unwrap_or_else(|| panic!("{bad}: no mark in {}", es[0]));
        let col = lines[at]
            .iter()
            .position(|&c| c == '─' || c == '┬')
            .expect("a mark");
        let run = lines[at][col..]
            .iter()
            .take_while(|&&c| c == '─' || c == '┬')
            .count();
        if !marked.is_empty() {
            assert_eq!(run, marked.chars().count(), "{bad}: {}", es[0]);
            let src: String = lines[at - 1][col..].iter().collect();
            assert!(src.starts_with(marked), "{bad}: {}", es[0]);
        } else {
            assert_eq!(run, 1, "{bad}: {}", es[0]);
        }
    }
}
