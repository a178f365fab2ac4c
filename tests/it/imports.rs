//! `import`, `forbid` and `except` in `.sct` files: model files brought in
//! through an in-memory loader (the library reads no files), the errors of
//! each (one per mistake), forbidden states against a hand-worked
//! supervisor and against libFAUDES, and loops that leave values out.

use crate::oracle;
use sctc::des::{self, Relation};
use sctc::diagnostics::SourceFile;
use sctc::driver::{self, Loader};
use std::path::Path;

const MACHINES: &str = "controllable start1, start2;\nuncontrollable finish1, finish2;\n\
group cell:\n  uncontrollable jam;\n  plant M1:\n    location idle: initial; marked; edge start1 goto busy;\n    location busy: edge finish1 goto idle; edge jam;\n  end\nend\n\
plant M2:\n  location idle: initial; marked; edge start2 goto busy;\n  location busy: edge finish2 goto idle;\nend\n\
requirement BUF:\n  location free: initial; marked; edge finish1 goto full;\n  location full: edge start2 goto free;\nend\n";

fn elaborate(
    text: &str,
    loader: &Loader,
) -> Result<sctc::model::Model, Vec<sctc::diagnostics::Diagnostic>> {
    let f = SourceFile::new("dir/main.sct", text.to_string());
    driver::elaborate_with(&f, &Default::default(), loader)
}

fn errors(text: &str, loader: &Loader) -> Vec<String> {
    match elaborate(text, loader) {
        Ok(_) => panic!("should be rejected:\n{text}"),
        Err(ds) => ds.iter().map(|d| d.render()).collect(),
    }
}

#[test]
fn a_cif_model_brings_its_automata_in_by_name_and_kind() {
    let loader = Loader::in_memory([("dir/models/m.cif", MACHINES)]);
    // The small factory without breakdowns, worked out by hand: M1 may
    // not start while the buffer is full (its uncontrollable finish1
    // would overflow it); 6 of the 8 states of M1 ‖ M2 ‖ BUF.
    let m = elaborate(
        "import \"models/m.cif\";\nplant CELL = cell.M1 || M2;\nsupervisor S = supcon(CELL, BUF);\n\
         supervisor HAND { initial 1; marked 1;\n\
           1 -start1-> 2; 2 -finish1-> 3; 3 -start2-> 4; 4 -finish2-> 1; 4 -start1-> 5;\n\
           5 -finish2-> 2; 5 -finish1-> 6; 6 -finish2-> 3; 2 -cell.jam-> 2; 5 -cell.jam-> 5; }\n\
         check controllable(S, CELL);\ncheck nonblocking(S);\n\
         check L(S) == L(HAND);\ncheck Lm(S) == Lm(HAND);\n",
        &loader,
    )
    .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
    let kind = |n: &str| m.automaton(n).unwrap().kind.as_str();
    assert_eq!(
        (kind("cell.M1"), kind("M2"), kind("BUF")),
        ("plant", "plant", "spec")
    );
    assert_eq!(
        m.automaton("BUF").unwrap().origin,
        "import \"models/m.cif\""
    );
    for c in &m.checks {
        assert!(c.passed, "{}: {}", c.name, c.detail);
    }
    assert_eq!(m.checks.len(), 4);
}

#[test]
fn wmod_and_gen_models_import_too() {
    let cif = sctc::cif::parse_cif(
        &SourceFile::new("m.cif", MACHINES),
        &mut sctc::cif::no_imports,
    )
    .unwrap();
    let wmod = sctc::wmod::write_wmod(&cif).unwrap();
    let gen_text = sctc::faudes::write_gen(&cif.components[2].automaton.clone().named("BUF2"));
    let loader = Loader::in_memory([
        ("dir/m.wmod", wmod.as_str()),
        ("dir/b.gen", gen_text.as_str()),
    ]);
    let m = elaborate(
        "import \"m.wmod\";\nimport \"./b.gen\";\ncheck Lm(BUF) == Lm(BUF2);\n",
        &loader,
    )
    .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
    let names: Vec<(&str, &str)> = m
        .automata
        .iter()
        .map(|a| (a.name.as_str(), a.kind.as_str()))
        .collect();
    assert_eq!(
        names,
        [
            ("cell.M1", "plant"),
            ("M2", "plant"),
            ("BUF", "spec"),
            ("BUF2", "automaton")
        ]
    );
    assert!(m.checks[0].passed);
}

#[test]
fn repeated_imports_and_shared_cif_imports_bring_each_automaton_in_once() {
    let a = "controllable a;\nplant A: location: initial; marked; edge a; end\n";
    let b = "import \"a.cif\";\nplant B: location: initial; marked; edge a; end\n";
    // A CIF import cycle: c imports d, d imports c.
    let c = "controllable e;\nimport \"d.cif\";\nplant C: location: initial; marked; edge e; end\n";
    let d = "import \"c.cif\";\nplant D: location: initial; marked; edge e; end\n";
    let loader = Loader::in_memory([
        ("dir/a.cif", a),
        ("dir/b.cif", b),
        ("dir/c.cif", c),
        ("dir/d.cif", d),
    ]);
    let m = elaborate(
        "import \"a.cif\";\nimport \"./a.cif\";\nimport \"b.cif\";\nimport \"c.cif\";\nplant ALL = A || B || C || D;\n",
        &loader,
    )
    .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
    let names: Vec<&str> = m.automata.iter().map(|a| a.name.as_str()).collect();
    // CIF declares what a file imports before the file's own automata.
    assert_eq!(names, ["A", "B", "D", "C", "ALL"]);
}

#[test]
fn without_a_loader_an_import_is_one_error() {
    let e = errors(
        "import \"m.cif\";\nplant P = M1 || M2;\n",
        &Loader::default(),
    );
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].contains("imports are not available here"), "{}", e[0]);
}

#[test]
fn the_state_limit_applies_to_imported_models() {
    let mut text = String::from("<Generator> \"BIG\"\n<Alphabet> a </Alphabet>\n<States>\n");
    for i in 1..=50 {
        text.push_str(&format!("{i} "));
    }
    text.push_str("</States>\n<TransRel>\n</TransRel>\n<InitStates> 1 </InitStates>\n<MarkedStates> </MarkedStates>\n");
    let loader = Loader::in_memory([("dir/big.gen", text.as_str())]);
    let f = SourceFile::new("dir/main.sct", "import \"big.gen\";\n");
    let budget = sctc::des::Budget {
        max_states: 10,
        ..Default::default()
    };
    let ds = driver::elaborate_with(&f, &budget, &loader).unwrap_err();
    assert_eq!(ds.len(), 1);
    let r = ds[0].render();
    assert!(
        r.contains("cannot import `big.gen`") && r.contains("10"),
        "{r}"
    );
    assert!(r.contains("main.sct:1:8"), "{r}");
}

/// Each file of the error corpus about these constructs is one mistake and
/// gives exactly one error (their renderings are snapshots of
/// `snapshots_lang::error_messages`).
#[test]
fn each_mistake_gives_one_error() {
    let cases = [
        ("import_missing.sct", "cannot import `models/absent.cif`"),
        (
            "import_parse_error.sct",
            "cannot import `models/broken.cif`",
        ),
        (
            "import_name_clash.sct",
            "imports `M1`, which is already declared",
        ),
        (
            "import_controllability.sct",
            "event `start1` is controllable in",
        ),
        ("import_not_a_model.sct", "is not a model file"),
        ("import_guards.sct", "has edge guards"),
        (
            "except_outside_range.sct",
            "leaves out 7, which `k` never takes",
        ),
        ("except_wrong_arity.sct", "the loop binds 2 variables"),
        ("except_first_outside.sct", "leaves out 4 for `i`"),
        ("forbid_no_match.sct", "the pattern matches no state of `P`"),
    ];
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, message) in cases {
        let rel = format!("tests/it/errors/{name}");
        let text = std::fs::read_to_string(root.join(&rel)).unwrap();
        let f = SourceFile::new(rel, text);
        let ds = match driver::check_with(&f, &Default::default(), &crate::common::disk_loader()) {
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

#[test]
fn a_parse_error_in_the_model_shows_both_places() {
    let loader = Loader::in_memory([("dir/m.cif", "plant P:\n  location: initial marked;\nend\n")]);
    let e = errors("import \"m.cif\";\n", &loader);
    assert_eq!(e.len(), 1);
    assert!(e[0].contains("dir/main.sct:1:8"), "{}", e[0]);
    assert!(e[0].contains("dir/m.cif:2:"), "{}", e[0]);
}

/// forbid on a plant worked out by hand: from `b` the uncontrollable `u`
/// reaches the forbidden `x`, so the supervisor must avoid `b` (disable the
/// controllable `c` into it) and keep the rest.
#[test]
fn forbidden_states_are_removed_with_what_reaches_them_uncontrollably() {
    let text = "controllable c, d, r;\nuncontrollable u;\n\
        plant P { initial a; marked a; a -c-> b; b -u-> x; x -r-> a; a -d-> y; y -r-> a; b -r-> a; }\n\
        spec K = forbid(P, x);\nsupervisor S = supcon(P, K);\n";
    let m = elaborate(text, &Loader::default()).unwrap();
    let s = &m.automaton("S").unwrap().automaton;
    assert_eq!(
        sctc::emit::report::automaton_text(s),
        "automaton S (2 states, 2 transitions)\n  events  c !u r d\n  initial a|a\n  marked  a|a\n  a|a -d-> y|y\n  y|y -r-> a|a\n"
    );
    let k = m.automaton("K").unwrap();
    assert_eq!(k.kind.as_str(), "spec");
    assert!(
        k.origin.contains("forbids 1 state of P (x)"),
        "{}",
        k.origin
    );
}

/// specs/keep_out.sct's supervisor (from `forbid`) against libFAUDES' supcon
/// of the same plant and the hand-edited specification NO_O25.
#[test]
fn keep_out_agrees_with_libfaudes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("specs/keep_out.sct")).unwrap();
    let m = driver::elaborate(&SourceFile::new("specs/keep_out.sct", text)).unwrap();
    assert!(m.checks.iter().all(|c| c.passed));
    let get = |n: &str| m.automaton(n).unwrap().automaton.clone();
    let (g0, k, old, s) = (get("G0"), get("K"), get("NO_O25"), get("S"));
    // No state of S is in R[2,5], and S is not empty.
    assert!(s.num_states() > 0);
    assert!((0..s.num_states() as u32).all(|x| !s.state_name(x).contains("R[2,5]")));
    let dir = oracle::scratch("keep_out");
    let (gp, kp, op) = (dir.join("G0.gen"), dir.join("K.gen"), dir.join("OLD.gen"));
    std::fs::write(&gp, sctc::faudes::write_gen(&g0)).unwrap();
    std::fs::write(&kp, sctc::faudes::write_gen(&k)).unwrap();
    std::fs::write(&op, sctc::faudes::write_gen(&old)).unwrap();
    let (s1, s2) = (dir.join("S1.gen"), dir.join("S2.gen"));
    let a = oracle::arg;
    let answers = oracle::batch(
        &dir,
        &[
            vec!["supcon".into(), a(&gp), a(&kp), a(&s1)],
            vec!["supcon".into(), a(&gp), a(&op), a(&s2)],
        ],
    );
    for r in answers {
        r.unwrap_or_else(|e| panic!("libFAUDES: {e}"));
    }
    for p in [&s1, &s2] {
        let theirs = oracle::read_gen(p);
        let rel = des::compare(&s, &theirs);
        assert_eq!(
            (rel.generated, rel.marked),
            (Relation::Equal, Relation::Equal),
            "{}",
            p.display()
        );
    }
}

#[test]
fn except_leaves_values_and_tuples_out() {
    let m = elaborate(
        "for k in 1..5 except 3: controllable a[k];\n\
         uncontrollable O[i,j] for i in 1..2, j in 1..3 except (1, 2), (2, 3);\n\
         plant P { initial s; marked s; for k in 1..5 except 3, 4: s -a[k]-> s; for i in 1..2, j in 1..3 except (1, 2), (2, 3): s -O[i,j]-> s; }\n",
        &Loader::default(),
    )
    .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
    assert_eq!(
        sctc::emit::report::automaton_text(&m.automaton("P").unwrap().automaton),
        "automaton P (1 states, 7 transitions)\n  events  a[1] a[2] a[5] !O[1,1] !O[1,3] !O[2,1] !O[2,2]\n  initial s\n  marked  s\n  s -a[1]-> s\n  s -a[2]-> s\n  s -a[5]-> s\n  s -O[1,1]-> s\n  s -O[1,3]-> s\n  s -O[2,1]-> s\n  s -O[2,2]-> s\n"
    );
    // a[3] was left out of the declaration: using it is an error.
    let e = errors(
        "for k in 1..5 except 3: controllable a[k];\nplant P { initial s; s -a[3]-> s; }\n",
        &Loader::default(),
    );
    assert_eq!(e.len(), 1, "{e:?}");
}

/// The ```sct blocks of docs/language.md elaborate (imports from the
/// models they name, given in memory here).
#[test]
fn the_sct_snippets_of_the_language_doc_elaborate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/language.md")).unwrap();
    let cell = std::fs::read_to_string(root.join("specs/models/cell.cif")).unwrap();
    let loader = Loader::in_memory([("docs/models/cell.cif", cell)]);
    let mut blocks = 0;
    for block in doc.split("```sct\n").skip(1) {
        let text = block.split("```").next().unwrap();
        let f = SourceFile::new("docs/snippet.sct", text.to_string());
        driver::elaborate_with(&f, &Default::default(), &loader).unwrap_or_else(|ds| {
            panic!(
                "{}\n{text}",
                ds.iter().map(|d| d.render()).collect::<String>()
            )
        });
        blocks += 1;
    }
    assert!(blocks >= 3, "{blocks} sct blocks");
}
