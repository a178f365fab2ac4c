//! Per-rule grammar tests: each input must be consumed whole by its rule
//! (a rule that stops early is a failure, not a success), and inputs that
//! must be rejected are rejected.

use sctc::diagnostics::SourceFile;
use sctc::syntax::{Fragment, parse, parse_fragment};

/// Asserts that every input parses as `fragment`, consuming all of it.
fn accepts(fragment: Fragment, inputs: &[&str]) {
    for input in inputs {
        if let Err(d) = parse_fragment(fragment, input) {
            panic!("{fragment:?} should accept {input:?}:\n{}", d.render());
        }
    }
}

/// Asserts that no input parses whole as `fragment`.
fn rejects(fragment: Fragment, inputs: &[&str]) {
    for input in inputs {
        assert!(
            parse_fragment(fragment, input).is_err(),
            "{fragment:?} should reject {input:?}"
        );
    }
}

#[test]
fn expressions() {
    accepts(
        Fragment::Expr,
        &[
            "1",
            "1.5",
            "2e-3",
            "30deg",
            "0.5rad",
            "pi/6",
            "-x",
            "j % 12 + 1",
            "wrap(j + 1, 12)",
            "pi/2 + theta_j - 0.1*(theta_j1 - theta_j)",
            "3*pi/2 + theta_j1 + 0.1 * dtheta",
            "((1))",
            "sqrt(2) * - 3",
        ],
    );
    rejects(Fragment::Expr, &["", "1 +", "(1", "1 2", "30 deg", "f(,)"]);
}

#[test]
fn ranges_and_loops() {
    accepts(Fragment::Range, &["1..4", "n - 1 .. n", "0..wrap(13, 12)"]);
    rejects(Fragment::Range, &["1..", "..4", "1...4"]);
    accepts(
        Fragment::ForHead,
        &["for i in 1..4", "for i in 1..4, j in 1..12"],
    );
    rejects(
        Fragment::ForHead,
        &["for in 1..4", "for i 1..4", "for for in 1..2"],
    );
}

#[test]
fn names_and_patterns() {
    accepts(
        Fragment::Name,
        &[
            "R",
            "R[1,2]",
            "d[i - 1, j]",
            "O[i,wrap(j+1,12)]",
            "11",
            "Cr_plus",
        ],
    );
    rejects(Fragment::Name, &["R[]", "R[1,", "states", "1a"]);
    accepts(
        Fragment::Pattern,
        &["R[1,*]", "R[2..3, *]", "d[*,*]", "final"],
    );
    rejects(Fragment::Pattern, &["R[*", "R[1..]"]);
}

#[test]
fn points() {
    accepts(
        Fragment::Point,
        &["(1, 2)", "1 @ pi/2", "17 @ 15deg", "(2) @ (theta_j + pi)"],
    );
    rejects(Fragment::Point, &["(1)", "1 @", "@ 2"]);
}

#[test]
fn transitions() {
    accepts(
        Fragment::Transition,
        &[
            "0 -11-> 1;",
            "R[i,j] -Cr_minus-> d[i-1,j];",
            "b[k] -{2, 8}-> b[k + 1];",
            "x - e -> y;",
        ],
    );
    rejects(
        Fragment::Transition,
        &["0 -11-> 1", "0 -> 1;", "0 -{}-> 1;", "0 11-> 1;"],
    );
}

#[test]
fn declarations() {
    accepts(
        Fragment::Partition,
        &[
            "partition P { horizon = 20; rings = 4; sectors = 12; }",
            "partition P { radii = [0, 2, 8, 14, 20]; angles = [0, 90deg, 180deg, 270deg, 360deg]; }",
            "partition P { }",
        ],
    );
    rejects(
        Fragment::Partition,
        &["partition { rings = 4; }", "partition P { rings 4; }"],
    );
    accepts(
        Fragment::Bound,
        &[
            "bound |u| < 1.5;",
            "bound polygon (1, 0), (0, 1), (-1, 0), (0, -1);",
        ],
    );
    rejects(Fragment::Bound, &["bound |u| <= 1.5;", "bound |v| < 1;"]);
    accepts(
        Fragment::Controller,
        &[
            "controller C0 = { v0 = 1 @ theta_j; v1 = (0, 1); v2 = 1 @ 0; v3 = 1 @ pi; }",
            "controller Cr_plus, Cr_minus = auto(speed = 1, margin = 0.05);",
            "controller Ctheta_plus = auto();",
        ],
    );
    rejects(
        Fragment::Controller,
        &["controller C0 = auto(1);", "controller = auto();"],
    );
    accepts(
        Fragment::Events,
        &[
            "controllable a, b;",
            "uncontrollable O[i,j];",
            "controllable 11;",
        ],
    );
    rejects(
        Fragment::Events,
        &["controllable;", "observable a;", "uncontrollable O[i] for;"],
    );
}

#[test]
fn automata() {
    accepts(
        Fragment::Automaton,
        &[
            "plant M { initial 0; marked 0; 0 -a-> 1; 1 -b-> 0; }",
            "spec H { for i in 1..4, j in 1..12 { initial d[i,j]; d[i,j] -O[i,j]-> R[i,j]; } marked *; }",
            "supervisor S { alphabet of G; states x; initial x; }",
            "plant G = derive(P);",
            "plant G = derive(P, leader = L);",
            "plant G_ref = quotient G { final = R[1,*]; middle = R[2..3,*], R[4,1]; }",
            "supervisor S = S_f || S_Ca;",
            "S = S_f || S_Ca;",
            "G_ref = quotient G { final = R[1,*], middle = R[2..3,*], R[4,1], last = R[4,2..12] }",
            "automaton K = trim(supcon(G, H || (A || B)));",
            "automaton K = minimize(K0);",
        ],
    );
    rejects(
        Fragment::Automaton,
        &[
            "plant M { initial 0 }",
            "plant = derive(P);",
            "plant G = ;",
            "controller G = G;",
        ],
    );
    accepts(
        Fragment::AutExpr,
        &["A", "A || B || C", "supcon(A || B, C)"],
    );
}

#[test]
fn leaders_checks_scenarios() {
    accepts(
        Fragment::Leader,
        &[
            "leader L = R[3,1];",
            "leader L = (8, 2);",
            "leader L = 12 @ 15deg;",
        ],
    );
    rejects(Fragment::Leader, &["leader = R[3,1];", "leader L R[3,1];"]);
    accepts(
        Fragment::Check,
        &[
            "check controllable(H, G);",
            "check nonblocking(G_cl);",
            "check L(G) <= L(G_ref);",
            "check Lm(A || B) == Lm(C);",
            "check collision_free(S, leader = L);",
            "check collision_free(S);",
        ],
    );
    rejects(
        Fragment::Check,
        &["check L(G) < L(H);", "check nonblocking G;", "check;"],
    );
    accepts(
        Fragment::Simulate,
        &[
            "simulate fig23 { start = 17 @ 15deg; leader = none; duration = 60; }",
            "simulate s { }",
        ],
    );
    rejects(
        Fragment::Simulate,
        &[
            "simulate { start = (1, 2); }",
            "simulate s { start (1, 2); }",
        ],
    );
}

#[test]
fn comments_and_whole_files() {
    accepts(
        Fragment::File,
        &[
            "",
            "// only a comment",
            "/* block\n comment */ system x;",
            "const n = 12; for i in 1..n: uncontrollable O[i];",
            "for i in 1..2 { controllable a[i]; uncontrollable b[i]; }",
        ],
    );
    rejects(
        Fragment::File,
        &["system", "/* unclosed", "for i in 1..2: plant M { }"],
    );
}

#[test]
fn spec_files_parse() {
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/specs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "sct") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let file = SourceFile::new(path.display().to_string(), text);
        if let Err(ds) = parse(&file) {
            panic!("{}", ds.iter().map(|d| d.render()).collect::<String>());
        }
    }
}

/// Parse errors that name the mistake: (input, message, line:column of the caret).
#[test]
fn parse_errors_name_the_mistake() {
    let cases = [
        // A missing `;` is pointed at the end of its line, past comments.
        (
            "const n = 12 // twelve\n\n/* the partition */\npartition P { horizon = 20; rings = 2; sectors = n; }\n",
            "missing `;` at the end of line 1",
            (1, 12),
        ),
        (
            "controllable a;\nplant M {\n    initial 0;\n    0 -a-> 1\n}\n",
            "missing `;` at the end of line 4",
            (4, 12),
        ),
        (
            "controllable a;\ncheck nonblocking(M)\n",
            "missing `;` at the end of line 2",
            (2, 20),
        ),
        // The wrong number of arguments of a call.
        // (`supcon(G)` parses: a formation's supervisor is `supcon(V)`; a
        // `G` that is no formation is refused when elaborated.)
        // A third automaton: after the specification only the engine may
        // come.
        (
            "S = supcon(G, H, K);",
            "expected `engine`, found `K`",
            (1, 18),
        ),
        ("S = trim(G, H);", "`trim` takes one argument", (1, 11)),
        // On one line the expected tokens are listed, without repeating
        // the operators that "an operator" already names.
        (
            "const n = 12 partition",
            "expected an operator (`+`, `-`, `*`, `/`, `%`) or `;`, found `partition`",
            (1, 14),
        ),
    ];
    for (text, message, at) in cases {
        let file = SourceFile::new("t.sct", text);
        let ds = parse(&file).expect_err(text);
        assert_eq!(ds.len(), 1, "{text:?}");
        let d = &ds[0];
        assert!(d.message.contains(message), "{text:?}: {}", d.message);
        let span = d.span.as_ref().unwrap();
        assert_eq!(file.line_col(span.start), at, "{text:?}: {}", d.render());
        for op in ["`+`, `-`", "`%`, `*`"] {
            assert!(!d.message.contains(&format!("), {op}")), "{}", d.message);
        }
    }
}
