//! Data-driven tests of the checks a specification states: each case is a
//! small `.sct` text and the verdicts (and counterexamples) it must give.
//! They pin the semantics that the snapshot corpus only records.

use sctc::diagnostics::SourceFile;
use sctc::driver;

/// The Sec. 8 design, shared by the hybrid cases below.
const DESIGN: &str = "
partition P { horizon = 20; rings = 4; sectors = 12; }
bound |u| < 1.5;
controller C0 = {
    v0 = 1 @ pi/2 + theta_j - 0.1*dtheta;
    v1 = 1 @ pi/2 + theta_j1 + 0.1*dtheta;
    v2 = 1 @ 3*pi/2 + theta_j1 + 0.1*dtheta;
    v3 = 1 @ 3*pi/2 + theta_j - 0.1*dtheta;
}
controller Cr_plus, Cr_minus, Ctheta_plus, Ctheta_minus = auto(speed = 1, margin = 0.05);
plant G = derive(P);
";

/// Elaborates `src` and compares each check's (name, passed, counterexample).
fn check(src: &str, expected: &[(&str, bool, Option<&str>)]) {
    let file = SourceFile::new("case.sct", src);
    let report = driver::check(&file)
        .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
    let texts: Vec<Option<String>> = report
        .checks
        .iter()
        .map(|c| c.counterexample.as_ref().map(|x| x.to_string()))
        .collect();
    let got: Vec<(&str, bool, Option<&str>)> = report
        .checks
        .iter()
        .zip(&texts)
        .map(|(c, t)| (c.name.as_str(), c.passed, t.as_deref()))
        .collect();
    assert_eq!(got, expected, "{}", report.to_text());
}

#[test]
fn checks_on_the_symbolic_engine_agree_with_the_explicit_ones() {
    // `engine = symbolic` composes the operands on decision diagrams; the
    // verdicts and shortest counterexamples are the explicit engine's.
    check(
        "controllable a, b; uncontrollable u;
         plant G { initial 0; marked 0; 0 -a-> 1; 1 -u-> 2; 2 -a-> 0; }
         plant G2 { initial 0; marked 0; 0 -b-> 0; }
         spec H { alphabet u; initial 0; marked 0; 0 -a-> 1; }
         plant B { initial 0; marked 2; 0 -a-> 1; 0 -u-> 2; }
         plant C { initial 0; marked 1; 0 -a-> 1; 1 -a-> 1; }
         check controllable(H, G, engine = symbolic);
         check controllable(H, G || G2, engine = symbolic);
         check controllable(G, G, engine = symbolic);
         check nonblocking(B, engine = symbolic);
         check nonblocking(G || G2, engine = symbolic);
         check nonconflicting(B, C, engine = symbolic);
         check nonconflicting(B, C);
         check nonconflicting(G, G2, engine = explicit);",
        &[
            (
                "controllable(H, G, engine = symbolic)",
                false,
                Some("a then u"),
            ),
            (
                "controllable(H, G || G2, engine = symbolic)",
                false,
                Some("a then u"),
            ),
            ("controllable(G, G, engine = symbolic)", true, None),
            ("nonblocking(B, engine = symbolic)", false, Some("a")),
            ("nonblocking(G || G2, engine = symbolic)", true, None),
            ("nonconflicting(B, C, engine = symbolic)", false, Some("ε")),
            ("nonconflicting(B, C)", false, Some("ε")),
            ("nonconflicting(G, G2, engine = explicit)", true, None),
        ],
    );
}

/// `L(..) <= / == L(..), engine = symbolic`: the operands of each side
/// composed on decision diagrams, both directions in one search. The
/// verdicts and sentences are the explicit engine's (with the engine named);
/// the shortest witnesses have the explicit ones' length and are in the
/// language they are said to be in (`symbolic::language`'s unit test
/// replays them).
#[test]
fn language_checks_on_the_symbolic_engine_agree_with_the_explicit_ones() {
    let automata = "controllable a, b; uncontrollable u;
         plant G { initial 0; marked 0; 0 -a-> 1; 1 -u-> 2; 2 -a-> 0; }
         plant G2 { initial 0; marked 0; 0 -b-> 0; }
         spec H { alphabet u; initial 0; marked 0; 0 -a-> 1; }
         plant B { initial 0; marked 2; 0 -a-> 1; 0 -u-> 2; }
         plant N { initial 0; marked 1; 0 -a-> 1; 1 -u-> 0; 1 -b-> 1; }
         ";
    // Each relation with its verdict.
    let relations = [
        ("L(H) <= L(G)", true),
        ("L(G) <= L(H)", false),
        ("Lm(G) == Lm(G)", true),
        ("L(G || G2) == L(G2 || G)", true),
        ("Lm(G || B) <= Lm(G)", true),
        ("Lm(G) <= Lm(G || B)", false),
        ("L(B) == L(G || G2)", false),
        ("Lm(B) == Lm(G || G2)", false),
        ("L(N) == L(G || G2)", false),
        ("Lm(N || G) == Lm(N)", false),
        // G2's `b` is always enabled: adding it changes nothing.
        ("L(N || B) <= L(B || N || G2)", true),
        // `a` marks N but not G.
        ("Lm(N || G2) <= Lm(G || N)", false),
    ];
    let run = |engine: &str| {
        let checks: String = relations
            .iter()
            .map(|(r, _)| format!("check {r}{engine};\n"))
            .collect();
        let file = SourceFile::new("case.sct", format!("{automata}{checks}"));
        driver::check(&file)
            .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()))
    };
    let explicit = run("");
    let symbolic = run(", engine = symbolic");
    for ((e, s), (_, verdict)) in explicit.checks.iter().zip(&symbolic.checks).zip(relations) {
        assert_eq!((e.passed, s.passed), (verdict, verdict), "{}", s.name);
        assert_eq!(
            format!("{} (on decision diagrams:", e.detail),
            s.detail[..e.detail.len() + " (on decision diagrams:".len()],
            "{}",
            s.name
        );
        let len = |c: &sctc::model::CheckOutcome| c.counterexample.as_ref().map(|w| w.string.len());
        assert_eq!(len(e), len(s), "{}", s.name);
    }
    assert_eq!(symbolic.checks.len(), relations.len());
}

/// The refined plant against the plant on the symbolic engine: G starts in
/// every detection state (48 initial states), so each side is
/// determinised before it is encoded; the answers are the explicit ones.
#[test]
fn the_refined_plant_relates_alike_on_both_engines() {
    let run = |engine: &str| {
        let src = format!(
            "{DESIGN}
             plant G_ref = quotient G {{ final = R[1,*]; middle = R[2..3,*]; last = R[4,*]; detect = d[*,*]; }}
             check L(G) <= L(G_ref){engine};
             check L(G) == L(G_ref){engine};
             check Lm(G_ref) <= Lm(G){engine};"
        );
        driver::check(&SourceFile::new("case.sct", src))
            .unwrap()
            .checks
    };
    let (e, s) = (run(""), run(", engine = symbolic"));
    let verdicts = |c: &[sctc::model::CheckOutcome]| -> Vec<(bool, Option<usize>)> {
        c.iter()
            .map(|c| (c.passed, c.counterexample.as_ref().map(|w| w.string.len())))
            .collect()
    };
    assert_eq!(verdicts(&s), verdicts(&e));
    assert!(e[0].passed && !e[1].passed && e[1].counterexample.is_some());
    assert!(
        s[1].detail.contains("in L(G_ref) but not in L(G)"),
        "{}",
        s[1].detail
    );
}

#[test]
fn failing_checks_give_shortest_counterexamples() {
    check(
        "controllable a; uncontrollable u;
         plant G { initial 0; marked 0; 0 -a-> 1; 1 -u-> 2; 2 -a-> 0; }
         spec H { alphabet u; initial 0; marked 0; 0 -a-> 1; }
         plant B { initial 0; marked 2; 0 -a-> 1; 0 -u-> 2; }
         check controllable(H, G);
         check nonblocking(B);
         check deterministic(G);
         check L(H) <= L(G);
         check L(G) <= L(H);
         check Lm(G) == Lm(G);",
        &[
            ("controllable(H, G)", false, Some("a then u")),
            ("nonblocking(B)", false, Some("a")),
            ("deterministic(G)", true, None),
            ("L(H) <= L(G)", true, None),
            ("L(G) <= L(H)", false, Some("a u")),
            ("Lm(G) == Lm(G)", true, None),
        ],
    );
}

#[test]
fn the_refined_plant_over_approximates_the_plant() {
    // PAPER-NOTES: L(G) = L(G_ref) is not true in general; the inclusion is.
    let src = format!(
        "{DESIGN}
         plant G_ref = quotient G {{ final = R[1,*]; middle = R[2..3,*]; last = R[4,*]; detect = d[*,*]; }}
         check L(G) <= L(G_ref);
         check L(G) == L(G_ref);
         check deterministic(G);"
    );
    let file = SourceFile::new("case.sct", src);
    let report = driver::check(&file).unwrap();
    let c = &report.checks;
    assert!(c[0].passed);
    assert!(!c[1].passed, "{:?}", c[1]);
    // The witness is in L(G_ref) but not in L(G): G_ref forgot which ring
    // the follower is in, so it allows a move G does not.
    let w = c[1].counterexample.as_ref().unwrap().to_string();
    let w = w.as_str();
    assert!(
        c[1].detail.contains("in L(G_ref) but not in L(G)"),
        "{}",
        c[1].detail
    );
    assert!(!w.is_empty());
    // G starts in every detection state.
    assert!(
        !c[2].passed && c[2].detail.contains("48 initial states"),
        "{:?}",
        c[2]
    );
}

#[test]
fn the_formation_supervisor_alone_collides_with_a_leader() {
    let src = format!(
        "{DESIGN}
         leader L = R[3,1];
         supervisor S_f {{
             alphabet Cr_plus, Ctheta_plus, Ctheta_minus;
             initial wait;
             marked *;
             for j in 1..12: wait -O[1,j]-> final;
             for i in 2..4, j in 1..12: wait -O[i,j]-> outer;
             final -C0-> final;
             outer -Cr_minus-> wait;
         }}
         check collision_free(S_f, leader = L);
         check collision_free(S_f);"
    );
    let file = SourceFile::new("case.sct", src);
    let report = driver::check(&file).unwrap();
    let c = &report.checks;
    assert!(!c[0].passed, "{:?}", c[0]);
    assert!(
        c[0].detail.contains("enters the leader's region"),
        "{}",
        c[0].detail
    );
    // The shortest collision: observe R[4,1], get the warning Ob (which S_f
    // ignores), move inwards into the leader's region anyway.
    let cx = c[0].counterexample.as_ref().unwrap();
    assert_eq!(cx.names(), ["O[4,1]", "Ob", "Cr_minus"]);
    assert_eq!(
        serde_json::to_string(cx).unwrap(),
        r#"{"string":["O[4,1]","Ob","Cr_minus"]}"#
    );
    // Leaders in the outermost ring are never on an inward path: 36 of 48 fail.
    assert!(
        !c[1].passed && c[1].detail.contains("36 leader regions fail"),
        "{}",
        c[1].detail
    );
}

#[test]
fn explicit_non_uniform_partitions_and_polygon_bounds() {
    let file = SourceFile::new(
        "case.sct",
        "partition P { radii = [0, 2, 8, 14, 20]; angles = [0, 30deg, 60deg, pi/2, 2*pi/3, 5*pi/6, pi, 7*pi/6, 4*pi/3, 3*pi/2, 5*pi/3, 11*pi/6, 360deg]; }
         bound polygon (1.5, 0), (0, 1.5), (-1.5, 0), (0, -1.5);
         controller C0, Cr_plus, Cr_minus, Ctheta_plus, Ctheta_minus = auto(speed = 0.5, margin = 0.05);
         plant G = derive(P);
         leader A = (12, 1);
         leader B = 5 @ 100deg;",
    );
    let model = driver::elaborate(&file)
        .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
    let g = &model.automaton("G").unwrap().automaton;
    assert_eq!(g.num_states(), 2 * 4 * 12);
    assert_eq!(g.initial().len(), 48);
    let regions: Vec<(usize, usize)> = model.leaders.iter().map(|l| l.region).collect();
    assert_eq!(regions, vec![(3, 1), (2, 4)]);
}

#[test]
fn constants_units_and_wrap_evaluate_as_written() {
    let file = SourceFile::new(
        "case.sct",
        "const n = 4;
         for k in 1..n: controllable step[k];
         plant RING { initial s[1]; marked s[1]; for k in 1..n: s[k] -step[k]-> s[wrap(k + 1, n)]; }
         plant MOD { initial s[1]; marked s[1]; for k in 1..n: s[k] -step[k]-> s[k % n + 1]; }
         check L(RING) == L(MOD);
         check Lm(RING) == Lm(MOD);",
    );
    let model = driver::elaborate(&file).unwrap();
    let ring = &model.automaton("RING").unwrap().automaton;
    assert_eq!((ring.num_states(), ring.num_transitions()), (4, 4));
    assert!(model.checks.iter().all(|c| c.passed));
    let names: Vec<String> = (0..4).map(|x| ring.state_name(x)).collect();
    assert_eq!(names, ["s[1]", "s[2]", "s[3]", "s[4]"]);
}

#[test]
fn trim_and_minimize_compute_what_they_say() {
    let file = SourceFile::new(
        "case.sct",
        "controllable a, b;
         plant B { initial 0; marked 2; 0 -a-> 1; 0 -b-> 2; 1 -a-> 1; }
         automaton T = trim(B);
         plant TWICE { initial x; marked x, y; x -a-> y; y -a-> x; x -b-> x; y -b-> y; }
         automaton M = minimize(TWICE);
         check Lm(M) == Lm(TWICE);
         check L(T) <= L(B);",
    );
    let model = driver::elaborate(&file).unwrap();
    let t = &model.automaton("T").unwrap().automaton;
    // State 1 cannot reach the marked state 2, so trim drops it.
    assert_eq!((t.num_states(), t.num_transitions()), (2, 1));
    // x and y are equivalent: both marked, both loop on a and b.
    assert_eq!(model.automaton("M").unwrap().automaton.num_states(), 1);
    assert!(model.checks.iter().all(|c| c.passed));
}

#[test]
fn short_forms_mean_the_same_as_long_ones() {
    let long = "for i in 1..3: uncontrollable O[i];
        controllable a;
        plant G { initial x; marked x; for i in 1..3 { x -O[i]-> y[i]; y[i] -a-> x; } }
        plant Q = quotient G { ys = y[*]; xs = x; };
        supervisor K = supcon(G, Q);";
    let short = "uncontrollable O[i] for i in 1..3;
        controllable a;
        plant G { initial x; marked x; for i in 1..3 { x -O[i]-> y[i]; y[i] -a-> x; } }
        Q = quotient G { ys = y[*], xs = x }
        K = supcon(G, Q);";
    let text = |src: &str| {
        let m = driver::elaborate(&SourceFile::new("case.sct", src)).unwrap();
        let kinds: Vec<&str> = m.automata.iter().map(|a| a.kind.as_str()).collect();
        (driver::model_text(&m), kinds)
    };
    let (a, ka) = text(long);
    let (b, kb) = text(short);
    assert_eq!(ka, ["plant", "plant", "supervisor"]);
    assert_eq!(ka, kb);
    // The origins differ only in how the quotient was written.
    let strip = |s: &str| {
        s.lines()
            .filter(|l| !l.starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(strip(&a), strip(&b));
}

/// One mistake in a whole design gives one error (rustc-style recovery:
/// a failed declaration still declares its name, poisoned, and what
/// depends on it stays silent). Each file in `tests/it/errors/one_*.sct` is
/// the same 3-ring × 8-sector design with one mistake; its rendering is
/// snapshotted by `snapshots_lang::error_messages`, and here its count.
#[test]
fn one_mistake_gives_one_error() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/errors");
    let cases = [
        (
            "one_angle_as_distance.sct",
            "is written with the angle unit `deg`",
        ),
        (
            "one_auto_speed_over_bound.sct",
            "`auto(speed = 1.2)` asks for a speed that no direction of the velocity bound allows",
        ),
        ("one_bound_missing.sct", "needs a velocity bound"),
        (
            "one_family_indices.sct",
            "the family `O` takes 2 indices, but `O[1]` has 1 index",
        ),
        ("one_huge_horizon.sct", "the horizon 1e308 is too large"),
        (
            "one_infeasible_vertex.sct",
            "R[1,1] C0 is infeasible at vertex v0",
        ),
        (
            "one_leader_outside.sct",
            "region R[4,1] is outside the partition",
        ),
        (
            "one_missing_semicolon.sct",
            "missing `;` at the end of line 42",
        ),
        ("one_negative_start.sct", "must not be negative, got -12"),
        (
            "one_radius_for_horizon.sct",
            "unknown partition field `radius`",
        ),
        (
            "one_scenario_plant.sct",
            "`G` is a plant, so it cannot drive a simulation",
        ),
        (
            "one_self_reference.sct",
            "`S` is used in its own definition",
        ),
        (
            "one_supcon_arity.sct",
            "`supcon` of one argument takes a formation",
        ),
        ("one_undeclared_event_typo.sct", "undeclared event `Obb`"),
    ];
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("one_"))
        .collect();
    files.sort();
    let listed: Vec<&str> = cases.iter().map(|c| c.0).collect();
    assert_eq!(files, listed, "every one-mistake file has a case here");
    for (name, message) in cases {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        let file = SourceFile::new(name, text);
        let ds = match driver::check(&file) {
            Ok(_) => panic!("{name} should be rejected"),
            Err(ds) => ds,
        };
        assert_eq!(
            ds.len(),
            1,
            "{name}: {}",
            ds.iter().map(|d| d.render()).collect::<String>()
        );
        assert!(ds[0].message.contains(message), "{name}: {}", ds[0].message);
    }
}

/// An empty synthesised supervisor is a failed result with its reason,
/// unless a check asks for the emptiness; `empty(A)` decides Lm(A) = ∅.
#[test]
fn an_empty_supervisor_fails_unless_expected() {
    let base = "controllable a; uncontrollable u;
         plant G { initial 0; marked 1; 0 -a-> 1; 1 -u-> 2; }
         spec H2 { initial 0; marked 1; 0 -a-> 1; }
         supervisor SUP = supcon(G, H2);
         check nonblocking(SUP || G);";
    check(
        base,
        &[
            ("supcon(G, H2) is not empty", false, None),
            ("nonblocking(SUP || G)", true, None),
        ],
    );
    check(
        &format!("{base} check empty(SUP); check empty(G);"),
        &[
            ("nonblocking(SUP || G)", true, None),
            ("empty(SUP)", true, None),
            ("empty(G)", false, Some("a")),
        ],
    );
    let file = SourceFile::new("case.sct", base);
    let report = driver::check(&file).unwrap();
    assert!(!report.all_passed());
    assert!(
        report.checks[0]
            .detail
            .contains("the supervisor `SUP` is empty: from the initial state"),
        "{}",
        report.checks[0].detail
    );
}

/// A passing `controllable(H, G)` records, as data, which automaton it
/// showed controllable (its index in the model), and only then: a failing
/// check, a composed first argument or another check kind records nothing.
/// The scenario validation asks this instead of matching the check's text.
#[test]
fn a_passing_controllable_check_records_the_automaton_it_shows_controllable() {
    let text = "controllable a; uncontrollable u;\n\
                plant G { initial 0; marked 0; 0 -a-> 1; 1 -u-> 0; }\n\
                spec H { initial 0; marked 0; 0 -a-> 1; 1 -u-> 0; }\n\
                spec K { alphabet u; initial 0; marked 0; 0 -a-> 1; }\n\
                spec HH { initial 0; marked 0; 0 -a-> 1; 1 -u-> 0; }\n\
                check controllable(H, G);\n\
                check controllable(K, G);\n\
                check controllable(HH || H, G);\n\
                check nonblocking(HH);\n";
    let model = driver::elaborate(&SourceFile::new("shown.sct", text.to_string())).unwrap();
    let index = |n: &str| model.automata.iter().position(|a| a.name == n).unwrap();
    let shown: Vec<(bool, Option<usize>)> = model
        .checks
        .iter()
        .map(|c| (c.passed, c.shown_controllable))
        .collect();
    assert_eq!(
        shown,
        [
            (true, Some(index("H"))),
            (false, None),
            (true, None),
            (true, None)
        ]
    );
    assert!(model.shown_controllable(index("H")));
    assert!(!model.shown_controllable(index("K")));
    // HH is controllable, but no check shows it: a composition is not HH.
    assert!(!model.shown_controllable(index("HH")));
}

/// A specification shown controllable may drive a scenario however the
/// check is spelled (the check records H's id; matching the text
/// `controllable(H,` missed `controllable( H , G )`), and one that no
/// passing check shows controllable may not.
#[test]
fn a_scenario_may_run_a_specification_a_check_shows_controllable() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/formation.sct");
    let base = std::fs::read_to_string(path).unwrap();
    let scenario = "simulate by_spec { supervisor = H; start = 17 @ 15deg; duration = 1; }\n";
    let spaced = base.replace("check controllable(H, G);", "check controllable( H ,G );");
    assert_ne!(spaced, base);
    let file = SourceFile::new("spaced.sct", format!("{spaced}{scenario}"));
    let model = driver::elaborate(&file)
        .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
    assert!(model.scenarios.iter().any(|s| s.supervisor == "H"));
    let unchecked = base.replace("check controllable(H, G);", "");
    let file = SourceFile::new("unchecked.sct", format!("{unchecked}{scenario}"));
    let ds = driver::elaborate(&file).unwrap_err();
    assert_eq!(ds.len(), 1);
    assert!(
        ds[0]
            .message
            .contains("`H` is a specification no passing `check controllable` shows controllable"),
        "{}",
        ds[0].message
    );
}
