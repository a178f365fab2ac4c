//! `--engine explicit|symbolic|auto` on the `.gen` commands: both engines
//! give the same verdicts and exit codes, the same supervisor (languages,
//! through `langeq`), and the symbolic engine says it ran.

use crate::common::sctc;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("engine-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fixture(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(rel)
        .display()
        .to_string()
}

/// Writes the small factory's plant (plant.gen) and specification
/// (spec.gen) into `d`.
fn small_factory(d: &Path) {
    let f = |n: &str| fixture(&format!("small_factory/{n}.gen"));
    for (parts, out) in [
        (["mach1", "mach2"], "plant.gen"),
        (["buf", "br"], "spec.gen"),
    ] {
        let (a, b) = (f(parts[0]), f(parts[1]));
        assert_eq!(sctc(&["compose", &a, &b, "-o", out], d).0, 0, "{out}");
    }
}

#[test]
fn both_engines_answer_alike_on_the_small_factory() {
    let d = dir("small_factory");
    small_factory(&d);
    for engine in ["explicit", "symbolic", "auto"] {
        let out = format!("sup_{engine}.gen");
        let (code, text, err) = sctc(
            &[
                "supcon",
                "plant.gen",
                "spec.gen",
                "--engine",
                engine,
                "-o",
                &out,
            ],
            &d,
        );
        assert_eq!(code, 0, "{engine}: {err}");
        assert_eq!(text.contains("[symbolic]"), engine == "symbolic", "{text}");
        assert!(text.contains("12 states"), "{engine}: {text}");
        let (code, text, _) = sctc(
            &["controllable", "plant.gen", "spec.gen", "--engine", engine],
            &d,
        );
        assert_eq!(code, 1, "{engine}: {text}");
        assert!(text.contains("after `11 10 11`"), "{engine}: {text}");
        let (code, _, _) = sctc(&["nonblocking", &out, "--engine", engine], &d);
        assert_eq!(code, 0, "{engine}");
        let (code, _, _) = sctc(&["controllable", "plant.gen", &out, "--engine", engine], &d);
        assert_eq!(code, 0, "{engine}: the supervisor is controllable");
    }
    let (code, text, _) = sctc(&["langeq", "sup_explicit.gen", "sup_symbolic.gen"], &d);
    assert_eq!(code, 0, "{text}");
    // A blocking automaton: the plant with nothing marked but its start
    // is still nonblocking; the buffer's spec alone with an extra dead end is not.
    std::fs::write(
        d.join("dead.gen"),
        "<Generator> \"dead\" <Alphabet> a b </Alphabet> <States> 1 2 3 </States>\n<TransRel> 1 a 2 1 b 3 2 a 1 </TransRel> <InitStates> 1 </InitStates> <MarkedStates> 1 </MarkedStates> </Generator>\n",
    )
    .unwrap();
    for engine in ["explicit", "symbolic"] {
        let (code, text, err) = sctc(&["nonblocking", "dead.gen", "--engine", engine], &d);
        assert_eq!(code, 1, "{engine}: {text}{err}");
        assert!(
            text.contains("1 reachable states cannot reach a marked state, e.g. 3 after `b`"),
            "{engine}: {text}"
        );
    }
}

#[test]
fn a_bad_engine_name_is_one_clear_error() {
    let d = dir("bad_engine");
    let (code, _, err) = sctc(&["nonblocking", "x.gen", "--engine", "bdd"], &d);
    assert_eq!(code, 2);
    assert!(err.contains("invalid value 'bdd'"), "{err}");
    assert!(err.contains("explicit, symbolic, auto"), "{err}");
}

/// `supcon --domain full` (CIF's way: every valid state, no product
/// reachability first) gives the same supervisor as the default domain,
/// says so, and is refused with `--engine explicit`; an `-o` sctc cannot
/// write is one error before any work, and nothing is written.
#[test]
fn the_full_domain_gives_the_same_supervisor() {
    let d = dir("domain");
    small_factory(&d);
    let mut texts = Vec::new();
    for domain in ["reachable", "full"] {
        let out = format!("sup_{domain}.gen");
        let (code, text, err) = sctc(
            &[
                "supcon",
                "plant.gen",
                "spec.gen",
                "--engine",
                "symbolic",
                "--domain",
                domain,
                "-o",
                &out,
            ],
            &d,
        );
        assert_eq!(code, 0, "{domain}: {err}");
        assert!(text.contains("12 states"), "{domain}: {text}");
        assert_eq!(text.contains("full domain"), domain == "full", "{text}");
        assert_eq!(
            text.contains("reachable states,"),
            domain == "reachable",
            "{text}"
        );
        texts.push(text);
    }
    let (code, text, err) = sctc(&["langeq", "sup_reachable.gen", "sup_full.gen"], &d);
    assert_eq!(code, 0, "{text}{err}");
    let (code, text, err) = sctc(
        &[
            "supcon",
            "plant.gen",
            "spec.gen",
            "--engine",
            "explicit",
            "--domain",
            "full",
        ],
        &d,
    );
    assert_eq!(code, 2, "{text}");
    assert_eq!(err.matches("error").count(), 1, "{err}");
    assert!(
        err.contains("`--domain full` is the symbolic engine's"),
        "{err}"
    );
    for args in [
        &["supcon", "plant.gen", "spec.gen", "-o", "sup.out"][..],
        &[
            "supcon",
            &fixture("../models/small_factory.cif"),
            "-o",
            "sup.txt",
        ][..],
    ] {
        let (code, text, err) = sctc(args, &d);
        assert_eq!(code, 2, "{text}");
        assert!(text.is_empty(), "no work was done: {text}");
        assert_eq!(err.matches("error").count(), 1, "{err}");
        assert!(err.contains("is not a model file sctc knows"), "{err}");
        assert!(!d.join(args[args.len() - 1]).exists());
    }
}

/// `supcon MODEL` on both engines: the same supervisor (languages, through
/// `langeq`) for a model's plants, requirement automata and state
/// requirements (forbidden states); the symbolic engine refuses what it does
/// not take, naming the construct and the explicit engine.
#[test]
fn both_engines_synthesise_a_model_alike() {
    let d = dir("model");
    let small = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/small_factory.cif");
    let base = std::fs::read_to_string(small).unwrap();
    // The buffer never full while MACH2 is down, and MACH1 never down
    // while MACH2 works: two state requirements, one over two plants and a
    // requirement automaton.
    let forbidding = format!(
        "{base}\nrequirement invariant not (BUF.full and M2.down);\nrequirement invariant not (M1.down and M2.working) or BR.waiting;\n"
    );
    std::fs::write(d.join("forbidding.cif"), &forbidding).unwrap();
    let guarded = format!("{base}\nrequirement s1 needs BUF.free;\n");
    std::fs::write(d.join("guarded.cif"), guarded).unwrap();
    for model in ["forbidding.cif", "guarded.cif"] {
        let (code, text, err) = sctc(
            &[
                "supcon",
                model,
                "--engine",
                "explicit",
                "-o",
                "explicit.gen",
            ],
            &d,
        );
        assert_eq!(code, 0, "{model}: {text}{err}");
        let (code, text, err) = sctc(
            &[
                "supcon",
                model,
                "--engine",
                "symbolic",
                "-o",
                "symbolic.gen",
            ],
            &d,
        );
        if model == "guarded.cif" {
            assert_eq!(code, 2, "{text}");
            assert!(
                err.contains("state-event requirements") && err.contains("--engine explicit"),
                "{err}"
            );
            continue;
        }
        assert_eq!(code, 0, "{model}: {err}");
        assert!(
            text.contains("[symbolic]") && text.contains("2 state requirements"),
            "{text}"
        );
        let (code, text, err) = sctc(&["langeq", "explicit.gen", "symbolic.gen"], &d);
        assert_eq!(code, 0, "{model}: {text}{err}");
        // The requirements forbid something: the supervisor is smaller
        // than the small factory's 12 states.
        let (_, info, _) = sctc(&["info", "symbolic.gen"], &d);
        assert!(!info.contains("12 states"), "{info}");
    }
}

/// `auto` decides by what the explicit engine builds, not by the product
/// of the inputs' state counts: two 5 000-state cycles over one event have
/// a bound of 2.5·10^7 and a product of 5 000 states, which the explicit
/// engine answers at once (deciding by the bound sent the tutorial's
/// 10 000 stations to the symbolic engine for a minute).
#[test]
fn auto_runs_the_explicit_engine_where_the_product_is_small() {
    use sctc::des::AutomatonBuilder;
    let d = dir("auto");
    let cycle = |name: &str| {
        let mut b = AutomatonBuilder::new(name);
        let e = b.add_event("e", true);
        let u = b.add_event("u", false);
        let states: Vec<_> = (0..5000).map(|k| b.state(&format!("q{k}"))).collect();
        for k in 0..5000 {
            b.add_transition(states[k], e, states[(k + 1) % 5000]);
            b.add_transition(states[k], u, states[k]);
        }
        b.set_initial(states[0]);
        b.set_marked(states[0]);
        sctc::faudes::write_gen(&b.build())
    };
    std::fs::write(d.join("p.gen"), cycle("P")).unwrap();
    std::fs::write(d.join("s.gen"), cycle("S")).unwrap();
    for cmd in ["supcon", "controllable"] {
        let (code, text, err) = sctc(&[cmd, "p.gen", "s.gen"], &d);
        assert_eq!(code, 0, "{cmd}: {err}");
        assert!(!text.contains("[symbolic]"), "{cmd}: {text}");
    }
    let (code, text, err) = sctc(
        &["controllable", "p.gen", "s.gen", "--engine", "symbolic"],
        &d,
    );
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("[symbolic]"), "{text}");
}

/// `sctc check FILE.sct --engine E`: the engine of every `supcon(G, H)`
/// and two-engine check that names none. Both engines give the same
/// verdicts, the same exit code and the same counterexamples; a check that
/// names its engine keeps it; a model file's supervisors are checked on
/// the engine given.
#[test]
fn check_of_a_spec_file_takes_an_engine() {
    let d = dir("check_sct");
    std::fs::write(
        d.join("small.sct"),
        "controllable a, b; uncontrollable u;
plant G { initial 0; marked 0; 0 -a-> 1; 1 -u-> 2; 2 -a-> 0; 0 -b-> 3; }
spec H { alphabet u; initial 0; marked 0; 0 -a-> 1; }
plant B { initial 0; marked 2; 0 -a-> 1; 0 -u-> 2; }
supervisor S = supcon(G, H);
check controllable(H, G);
check nonblocking(B);
check nonblocking(S || G);
check nonconflicting(S, G, engine = explicit);
",
    )
    .unwrap();
    let run = |engine: &str| {
        let (code, text, err) = sctc(
            &["check", "small.sct", "--engine", engine, "--format", "json"],
            &d,
        );
        assert_eq!(code, 1, "{engine}: {err}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let checks: Vec<(String, bool, String)> = v["checks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c["name"].as_str().unwrap().to_string(),
                    c["passed"].as_bool().unwrap(),
                    c["counterexample"].to_string(),
                )
            })
            .collect();
        (checks, v["automata"].to_string())
    };
    let explicit = run("explicit");
    assert_eq!(run("symbolic"), explicit);
    assert_eq!(run("auto"), explicit);
    assert_eq!(
        explicit.0.iter().map(|c| c.1).collect::<Vec<_>>(),
        [false, false, true, true]
    );
    // The symbolic run computed them on decision diagrams: its sentence
    // counts (state, event) pairs.
    let (_, text, _) = sctc(&["check", "small.sct", "--engine", "symbolic"], &d);
    assert!(text.contains("offending (state, event) pair"), "{text}");
    let (_, text, _) = sctc(&["check", "small.sct"], &d);
    assert!(!text.contains("(state, event)"), "{text}");
    // A model file: its supervisors checked against its plants on either
    // engine, one controllable and nonblocking, one neither.
    std::fs::write(
        d.join("sups.cif"),
        "controllable a; uncontrollable u;
plant P:
  location x: initial; marked; edge a goto y;
  location y: edge u goto x;
end
supervisor Good:
  location s: initial; marked; edge a goto t;
  location t: edge u goto s;
end
supervisor Bad:
  alphabet a, u;
  location s: initial; marked; edge a goto t;
  location t;
end
",
    )
    .unwrap();
    let mut answers = Vec::new();
    for engine in ["explicit", "symbolic", "auto"] {
        let (code, text, err) = sctc(&["check", "sups.cif", "--engine", engine], &d);
        assert_eq!(code, 1, "{engine}: {text}{err}");
        assert_eq!(text.contains("[symbolic]"), engine == "symbolic", "{text}");
        assert!(
            text.contains("Good is controllable")
                && text.contains("Bad is not controllable")
                && text.contains("after `a`, the plant `sups_plant` can take the uncontrollable event `u` but `Bad` forbids it"),
            "{engine}: {text}"
        );
        answers.push(text.replace(" [symbolic]", ""));
    }
    // The same verdicts and counterexamples; the engines count offenders
    // differently (state pairs, (state, event) pairs).
    let verdicts = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| !l.contains("offending") && !l.starts_with("  "))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(verdicts(&answers[0]), verdicts(&answers[1]));
    assert_eq!(verdicts(&answers[0]).len(), 5, "{}", answers[0]);
    assert_eq!(answers[0], answers[2]);
    // A guarded model is the explicit engine's.
    std::fs::write(
        d.join("guarded_sup.cif"),
        "controllable a;
plant P:
  location x: initial; marked; edge a when Q.x goto x;
end
plant Q:
  location x: initial; marked;
end
supervisor S:
  location s: initial; marked; edge a goto s;
end
",
    )
    .unwrap();
    let (code, _, err) = sctc(&["check", "guarded_sup.cif", "--engine", "symbolic"], &d);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("the symbolic engine does not take guarded edges"),
        "{err}"
    );
}

/// `langeq` and `nonconflicting` on both engines: the same relations,
/// witness lengths and exit codes, of two files and of a model of two
/// automata; the symbolic engine says it ran.
#[test]
fn langeq_and_nonconflicting_take_an_engine() {
    let d = dir("langeq");
    let f = |n: &str| fixture(&format!("small_factory/{n}.gen"));
    let pairs = [
        (f("mach1"), f("mach2")),
        (f("mach1"), f("mach1")),
        (f("buf"), f("br")),
    ];
    // The relations and witness lengths of a `langeq --format json`.
    let shape = |v: &serde_json::Value| -> String {
        ["generated", "marked"]
            .iter()
            .map(|l| {
                let r = &v[l];
                let len = |k: &str| r[k]["string"].as_array().map_or(0, Vec::len);
                format!(
                    "{} {} {} {}",
                    r["relation"],
                    len("witness"),
                    len("only_in_a"),
                    len("only_in_b")
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    for (a, b) in &pairs {
        let mut answers = Vec::new();
        for engine in ["explicit", "symbolic", "auto"] {
            let (code, text, err) = sctc(
                &["langeq", a, b, "--engine", engine, "--format", "json"],
                &d,
            );
            assert!(code <= 1, "{engine}: {err}");
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert_eq!(v["engine"] == "symbolic", engine == "symbolic", "{text}");
            answers.push((code, shape(&v)));
        }
        assert!(
            answers.iter().all(|x| *x == answers[0]),
            "{a} {b}: {answers:?}"
        );
    }
    let (code, text, _) = sctc(
        &["langeq", &f("mach1"), &f("mach2"), "--engine", "symbolic"],
        &d,
    );
    assert_eq!(code, 1);
    assert!(
        text.contains("are incomparable: `11` is only in MACH1, `21` only in MACH2 [symbolic]"),
        "{text}"
    );
    // A model of two automata over different alphabets, with its warning;
    // and a conflicting pair.
    std::fs::write(
        d.join("two.cif"),
        "controllable a, b;
plant P:
  location x: initial; marked; edge a goto y;
  location y: edge b goto x;
end
plant Q:
  location x: initial; marked; edge a goto y;
  location y;
end
",
    )
    .unwrap();
    let mut texts = Vec::new();
    for engine in ["explicit", "symbolic"] {
        let (code, text, err) = sctc(&["langeq", "two.cif", "--engine", engine], &d);
        assert_eq!(code, 1, "{engine}: {err}");
        assert!(text.contains("different alphabets"), "{text}");
        texts.push(text.replace(" [symbolic]", ""));
        let (code, text, err) = sctc(&["nonconflicting", "two.cif", "--engine", engine], &d);
        assert_eq!(code, 1, "{engine}: {err}");
        assert!(text.contains("P, Q are conflicting"), "{text}");
        assert_eq!(text.contains("[symbolic]"), engine == "symbolic", "{text}");
    }
    assert_eq!(texts[0], texts[1]);
    for engine in ["explicit", "symbolic"] {
        let args = [f("mach1"), f("mach2"), f("buf")];
        let (code, text, err) = sctc(
            &[
                "nonconflicting",
                &args[0],
                &args[1],
                &args[2],
                "--engine",
                engine,
            ],
            &d,
        );
        assert_eq!(code, 0, "{engine}: {err}");
        assert_eq!(text.contains("[symbolic]"), engine == "symbolic", "{text}");
        assert!(
            text.contains("MACH1, MACH2, BUF are nonconflicting"),
            "{text}"
        );
    }
}

/// `auto` past the cut: 26 two-state automata over their own events have
/// 2^26 ≈ 6.7·10^7 joint states; the explicit construction stops at 10^7
/// and the symbolic engine answers, for `nonconflicting` and for a `.sct`
/// language check of the same composition.
#[test]
fn auto_goes_symbolic_past_the_cut() {
    let d = dir("auto_cut");
    let mut names = Vec::new();
    let mut sct = String::new();
    for i in 0..26 {
        let text = format!(
            "<Generator name=\"T{i}\">\n<Alphabet>\n\"a{i}\" +C+\n\"b{i}\"\n</Alphabet>\n<States>\n\"0\"\n\"1\"\n</States>\n<TransRel>\n\"0\" \"a{i}\" \"1\"\n\"1\" \"b{i}\" \"0\"\n</TransRel>\n<InitStates>\n\"0\"\n</InitStates>\n<MarkedStates>\n\"0\"\n</MarkedStates>\n</Generator>\n"
        );
        std::fs::write(d.join(format!("t{i}.gen")), text).unwrap();
        names.push(format!("t{i}.gen"));
        sct += &format!(
            "controllable a{i}; uncontrollable b{i};\nplant T{i} {{ initial 0; marked 0; 0 -a{i}-> 1; 1 -b{i}-> 0; }}\n"
        );
    }
    let mut args: Vec<&str> = vec!["nonconflicting"];
    args.extend(names.iter().map(String::as_str));
    let (code, text, err) = sctc(&args, &d);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("are nonconflicting [symbolic]"), "{text}");
    let forward: Vec<String> = (0..26).map(|i| format!("T{i}")).collect();
    let backward: Vec<String> = forward.iter().rev().cloned().collect();
    sct += &format!(
        "check L({}) == L({});\n",
        forward.join(" || "),
        backward.join(" || ")
    );
    std::fs::write(d.join("toggles.sct"), sct).unwrap();
    let (code, text, err) = sctc(&["check", "toggles.sct"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("(on decision diagrams: 67108864 states searched)"),
        "{text}"
    );
}
