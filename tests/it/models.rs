//! CIF and Waters model files: the readers and writers on sctc's own
//! hand-written models (`tests/models/`), their answers checked against
//! independent ones (the `.gen` route of the same model and libFAUDES, or
//! a supervisor worked out by hand), the located errors of the subset's
//! boundary (one error per mistake), round trips of random automata, and
//! mutated files that must end in a model or an error, never a panic.

use proptest::prelude::*;
use sctc::des::{self, Automaton, AutomatonBuilder, Limits, Relation};
use sctc::diagnostics::SourceFile;
use sctc::system::{Kind, System};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn model(name: &str) -> PathBuf {
    root().join("tests/models").join(name)
}

fn read_file(p: &Path) -> Result<Arc<SourceFile>, String> {
    std::fs::read_to_string(p)
        .map(|t| SourceFile::new(p.display().to_string(), t))
        .map_err(|e| e.to_string())
}

fn load(path: &Path) -> System {
    let file = read_file(path).unwrap();
    let mut loader = |from: &SourceFile, import: &str| {
        read_file(&Path::new(&from.name).parent().unwrap().join(import))
    };
    sctc::system::parse_model(&file, &mut loader, des::DEFAULT_MAX_STATES)
        .unwrap_or_else(|d| panic!("{}", d.render()))
}

fn cif(text: &str) -> Result<System, String> {
    sctc::cif::parse_cif(&SourceFile::new("m.cif", text), &mut sctc::cif::no_imports)
        .map_err(|d| format!("{}: {}", d.location().unwrap_or_default(), d.message))
}

fn supervisor(s: &System) -> Automaton {
    let out = sctc::commands::supcon_system(s, &Limits::NONE).unwrap_or_else(|e| panic!("{e:?}"));
    out.automaton.unwrap()
}

fn assert_same_language(a: &Automaton, b: &Automaton) {
    let r = des::compare(a, b);
    assert_eq!(
        (r.generated, r.marked),
        (Relation::Equal, Relation::Equal),
        "{} vs {}",
        a.name,
        b.name
    );
}

/// The `.gen` fixture's events under the CIF model's names.
fn renamed(a: &Automaton, map: &[(&str, &str)]) -> Automaton {
    let mut b = AutomatonBuilder::new(a.name.clone());
    for x in 0..a.num_states() {
        let _ = x;
        b.add_state();
    }
    let ids: Vec<u32> = a
        .alphabet()
        .iter()
        .map(|(_, e)| {
            let n = map
                .iter()
                .find(|(g, _)| *g == e.name)
                .map_or(e.name.as_str(), |(_, c)| c);
            b.add_event(n, e.controllable)
        })
        .collect();
    for (x, e, y) in a.transitions() {
        b.add_transition(x, ids[e as usize], y);
    }
    for &x in a.initial() {
        b.set_initial(x);
    }
    for x in a.marked_states() {
        b.set_marked(x);
    }
    b.build()
}

const FACTORY_NAMES: [(&str, &str); 8] = [
    ("11", "s1"),
    ("10", "f1"),
    ("12", "b1"),
    ("13", "r1"),
    ("21", "s2"),
    ("20", "f2"),
    ("22", "b2"),
    ("23", "r2"),
];

fn gen_fixture(name: &str) -> Automaton {
    let p = root().join("tests/fixtures/small_factory").join(name);
    sctc::faudes::parse_gen(&read_file(&p).unwrap()).unwrap()
}

#[test]
fn small_factory_in_cif_and_wmod_gives_the_supervisor_of_the_gen_files() {
    let plant = des::parallel(&gen_fixture("mach1.gen"), &gen_fixture("mach2.gen"));
    let spec = des::parallel(&gen_fixture("buf.gen"), &gen_fixture("br.gen"));
    let by_gen = renamed(
        &des::supcon(&plant, &spec).unwrap().supervisor,
        &FACTORY_NAMES,
    );
    assert_eq!(by_gen.num_states(), 12);
    for file in ["small_factory.cif", "small_factory.wmod"] {
        let s = load(&model(file));
        assert_eq!(s.of_kind(Kind::Plant).len(), 2, "{file}");
        assert_eq!(s.of_kind(Kind::Requirement).len(), 2, "{file}");
        let sup = supervisor(&s);
        assert_eq!(
            (sup.num_states(), sup.num_transitions()),
            (12, 24),
            "{file}"
        );
        assert_same_language(&sup, &by_gen);
    }
}

#[test]
fn small_factory_agrees_with_libfaudes() {
    let dir = crate::oracle::scratch("models_factory");
    let s = load(&model("small_factory.cif"));
    let input = s.synthesis_input(&Limits::NONE).unwrap();
    let (g, k, out) = (dir.join("g.gen"), dir.join("k.gen"), dir.join("sup.gen"));
    std::fs::write(&g, sctc::faudes::write_gen(&input.plant)).unwrap();
    std::fs::write(&k, sctc::faudes::write_gen(&input.spec)).unwrap();
    let v = crate::oracle::run(&[
        "supcon",
        &crate::oracle::arg(&g),
        &crate::oracle::arg(&k),
        &crate::oracle::arg(&out),
    ]);
    let theirs = crate::oracle::read_gen(&out);
    let ours = supervisor(&s);
    assert_eq!(v["states"], ours.num_states());
    assert_same_language(&ours, &theirs);
}

#[test]
fn every_predicate_of_the_subset_gives_the_supervisor_worked_out_by_hand() {
    let s = load(&model("routes.cif"));
    assert_eq!(s.requirements.len(), 3);
    let sup = supervisor(&s);
    let hand = load(&model("routes_sup.cif"));
    assert_eq!(hand.components[0].kind, Kind::Supervisor);
    assert_eq!(sup.num_states(), 3);
    assert_same_language(&sup, &hand.components[0].automaton);
}

#[test]
fn imports_bring_in_definitions() {
    let s = load(&model("uses_import.cif"));
    assert_eq!(s.components.len(), 2);
    assert_eq!(s.components[0].automaton.name, "L1");
    assert_eq!(supervisor(&s).num_states(), 2);
}

#[test]
fn the_boundary_of_the_subset_one_located_error_each() {
    let cases: &[(&str, &str)] = &[
        (
            "plant p:\n  disc int x;\nend",
            "m.cif:2:3: discrete variables are outside sctc's CIF subset",
        ),
        (
            "cont t;",
            "m.cif:1:1: continuous variables are outside sctc's CIF subset",
        ),
        (
            "input bool i;",
            "m.cif:1:1: input variables are outside sctc's CIF subset",
        ),
        (
            "const int n = 3;",
            "m.cif:1:1: constants are outside sctc's CIF subset",
        ),
        (
            "func bool f(): return true; end",
            "m.cif:1:1: functions are outside sctc's CIF subset",
        ),
        (
            "controllable e;\nplant p:\n  location: initial;\n    edge e do x := 1;\nend",
            "m.cif:4:12: updates are outside sctc's CIF subset",
        ),
        (
            "controllable e;\nplant p:\n  location: initial;\n    edge e now;\nend",
            "m.cif:4:12: urgent edges are outside sctc's CIF subset",
        ),
        (
            "controllable e;\nplant p:\n  location: initial;\n    edge e when 1 = 1;\nend",
            "m.cif:4:17: data expressions (numbers and strings) are outside sctc's CIF subset",
        ),
        (
            "controllable e;\nplant p:\n  location l: initial;\n    edge e when l = l;\nend",
            "m.cif:4:19: comparisons (data expressions) are outside sctc's CIF subset",
        ),
        (
            "plant p:\n  location: initial; edge tau;\nend",
            "m.cif:2:27: `tau` edges are outside sctc's CIF subset",
        ),
        (
            "event int c;",
            "m.cif:1:7: channels (events that carry data) are outside sctc's CIF subset",
        ),
        (
            "plant p:\n  location: initial; plant invariant true;\nend",
            "m.cif:2:22: location invariants are outside sctc's CIF subset",
        ),
        (
            "supervisor invariant true;",
            "m.cif:1:1: supervisor invariants are outside sctc's CIF subset",
        ),
        (
            "plant p: location: initial; edge e; end",
            "m.cif:1:34: `e` is not declared",
        ),
        (
            "controllable a; controllable a;",
            "m.cif:1:30: `a` is declared twice",
        ),
        (
            "controllable a;\nplant p:\n  alphabet;\n  location: initial; edge a;\nend",
            "m.cif:4:27: event `a` is not in the alphabet of `p`",
        ),
        (
            "controllable a;\nplant p:\n  location x: initial; edge a goto y;\nend",
            "m.cif:3:36: `p` has no location `y`",
        ),
        (
            "alg bool x = y; alg bool y = x; requirement invariant x;",
            "m.cif:1:30: `x` is defined through itself",
        ),
        (
            "controllable a; requirement invariant a;",
            "m.cif:1:39: `a` is an event, not a predicate",
        ),
        (
            "plant p:\n  location: initial;\n",
            "m.cif:3:1: expected `end`, found the end of the file",
        ),
        ("/* never closed", "m.cif:1:1: this comment is never closed"),
        (
            "import \"missing.cif\";",
            "m.cif:1:8: cannot import `missing.cif`: imports are not available here (`missing.cif`)",
        ),
    ];
    for (src, want) in cases {
        assert_eq!(&cif(src).unwrap_err(), want, "{src}");
    }
}

#[test]
fn synthesis_refusals_name_the_reason_and_place() {
    let no_plant =
        cif("controllable e; requirement r: location: initial; marked; edge e; end").unwrap();
    let e = no_plant.synthesis_input(&Limits::NONE).err().unwrap();
    assert!(format!("{e:?}").contains("has no plant automaton"), "{e:?}");
    let plain = cif("event e; plant p: location: initial; marked; edge e; end").unwrap();
    let e = plain.check_for_synthesis().unwrap_err();
    assert_eq!(e.location().as_deref(), Some("m.cif:1:7"));
    assert!(
        e.message
            .contains("neither controllable nor uncontrollable")
    );
    let extra = cif("controllable a, b; plant p: location: initial; marked; edge a; end requirement r: location: initial; marked; edge b; end").unwrap();
    let e = extra.check_for_synthesis().unwrap_err();
    assert!(
        e.message.contains("uses event `b`, which no plant has"),
        "{}",
        e.message
    );
}

#[test]
fn nondeterminism_is_kept_and_said() {
    let s = cif("controllable a; plant p: location x: initial; marked; edge a goto x; edge a goto y; location y: marked; end").unwrap();
    assert_eq!(s.warnings.len(), 1);
    assert!(
        s.warnings[0]
            .message
            .contains("is nondeterministic: location `x` has two edges with `a`")
    );
    assert!(!s.components[0].automaton.is_deterministic());
}

#[test]
fn the_cli_synthesises_converts_and_checks_model_files() {
    let dir = crate::oracle::scratch("models_cli");
    let run = |args: &[&str]| crate::common::sctc(args, &root());
    let sup = dir.join("sup.cif").display().to_string();
    let (code, out, err) = run(&["supcon", "tests/models/small_factory.cif", "-o", &sup]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("2 plants, 2 requirement automata"), "{out}");
    let text = std::fs::read_to_string(&sup).unwrap();
    assert!(text.contains("supervisor automaton sup:"), "{text}");
    // The supervisor written as CIF reads back with the same language, and
    // through .wmod and .gen as well.
    let wmod = dir.join("sup.wmod").display().to_string();
    let gen_file = dir.join("sup.gen").display().to_string();
    assert_eq!(run(&["convert", &sup, "-o", &wmod]).0, 0);
    assert_eq!(run(&["convert", &wmod, "-o", &gen_file]).0, 0);
    let (code, out, _) = run(&["langeq", &sup, &gen_file]);
    assert_eq!(code, 0, "{out}");
    let (code, out, _) = run(&["check", "tests/models/guarded_check.cif"]);
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("S is controllable with respect to guarded_check_plant"),
        "{out}"
    );
    for cmd in ["trim", "minimize", "determinize"] {
        let o = dir.join(format!("{cmd}.wmod")).display().to_string();
        let (code, out, err) = run(&[cmd, "tests/models/routes_sup.cif", "-o", &o]);
        assert_eq!(code, 0, "{cmd}: {out}{err}");
    }
    let (code, out, _) = run(&[
        "project",
        "tests/models/routes_sup.cif",
        "--onto",
        "A.go,A.back",
    ]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("2 states"), "{out}");
    let (code, out, _) = run(&["show", "tests/models/small_factory.wmod", "BUF"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("free") && out.contains("full"), "{out}");
    let (code, out, _) = run(&["show", "tests/models/routes_sup.cif"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("hh"), "{out}");
    let (code, out, _) = run(&["nonconflicting", "tests/models/guarded_check.cif"]);
    assert_eq!(code, 0, "{out}");
    let (code, _, err) = run(&["project", "tests/models/routes_sup.cif", "--onto", "nope"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("has no event `nope`"), "{err}");
    // A mistake is one error, located, exit 2, and nothing is written.
    let bad = dir.join("bad.cif");
    std::fs::write(&bad, "plant p:\n  location: initial; urgent;\nend\n").unwrap();
    let out_file = dir.join("never.cif");
    let (code, _, err) = run(&[
        "supcon",
        &bad.display().to_string(),
        "-o",
        &out_file.display().to_string(),
    ]);
    assert_eq!(code, 2);
    assert_eq!(err.matches("Error:").count(), 1, "{err}");
    assert!(
        err.contains("bad.cif:2:22: urgent locations are outside sctc's CIF subset"),
        "{err}"
    );
    assert!(!out_file.exists());
}

#[test]
fn a_plain_wmod_cannot_hold_predicates() {
    let s = load(&model("routes.cif"));
    let e = sctc::wmod::write_wmod(&s).unwrap_err();
    assert!(
        e.message.contains("a plain .wmod cannot hold"),
        "{}",
        e.message
    );
    // CIF keeps them: the model written and read back synthesises the same supervisor.
    let text = sctc::cif::write_system(&s).unwrap();
    let back = cif(&text).unwrap();
    assert_same_language(&supervisor(&back), &supervisor(&s));
}

fn random_system(seed: u64, nondet: bool) -> System {
    let params = des::random::InstanceParams {
        plant: des::random::RandomParams {
            named_states: seed.is_multiple_of(2),
            nondeterminism: if nondet { 0.2 } else { 0.0 },
            initial_states: (seed % 3) as usize,
            ..Default::default()
        },
        ..Default::default()
    };
    let (g, h) = des::random::random_instance(seed, &params);
    let mut s = System::single(g);
    s.components[0].kind = Kind::Plant;
    let mut spec = sctc::system::Component::plain(Kind::Requirement, h.named("H"));
    spec.automaton.name = "H".into();
    s.components.push(spec);
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// CIF and .wmod round trips keep every automaton's languages, kind
    /// and alphabet (random automata, nondeterministic ones too, with no,
    /// one or two initial states).
    #[test]
    fn round_trips_keep_the_languages(seed in 0u64..10_000, nondet in any::<bool>()) {
        let s = random_system(seed, nondet);
        let via_cif = cif(&sctc::cif::write_system(&s).unwrap()).unwrap();
        let w = sctc::wmod::write_wmod(&s).unwrap();
        let via_wmod = sctc::wmod::parse_wmod(&SourceFile::new("m.wmod", w), 1000).unwrap();
        for back in [via_cif, via_wmod] {
            prop_assert_eq!(back.components.len(), s.components.len());
            for (a, b) in s.components.iter().zip(&back.components) {
                prop_assert_eq!(a.kind, b.kind);
                prop_assert_eq!(a.automaton.alphabet().len(), b.automaton.alphabet().len());
                let r = des::compare(&a.automaton, &b.automaton);
                prop_assert_eq!((r.generated, r.marked), (Relation::Equal, Relation::Equal));
            }
        }
    }

    /// Mutated model files end in a model or one error, never a panic.
    #[test]
    fn mutated_models_never_panic(file in 0usize..6, at in any::<usize>(), len in 0usize..12, byte in prop::sample::select(b"{}();:,.@\"/*<>=! \nabe_0".to_vec())) {
        let names = ["small_factory.cif", "routes.cif", "uses_import.cif", "routes_sup.cif", "guarded_check.cif", "small_factory.wmod"];
        let text = std::fs::read_to_string(model(names[file])).unwrap();
        let mut b = text.into_bytes();
        let at = at % b.len().max(1);
        let end = (at + len).min(b.len());
        b.splice(at..end, [byte]);
        let text = String::from_utf8_lossy(&b).into_owned();
        let f = SourceFile::new(names[file], text);
        let r = sctc::system::parse_model(&f, &mut sctc::cif::no_imports, 1000);
        if let Ok(s) = r {
            // What reads must also lower and write without panicking.
            let _ = s.synthesis_input(&Limits::new(10_000));
            let _ = sctc::cif::write_system(&s);
        }
    }
}

#[test]
fn the_cif_snippets_of_the_language_doc_read() {
    let doc = std::fs::read_to_string(root().join("docs/language.md")).unwrap();
    let mut blocks = 0;
    for block in doc.split("```cif\n").skip(1) {
        let text = block.split("```").next().unwrap();
        let s = cif(text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert!(!s.components.is_empty());
        blocks += 1;
    }
    assert!(blocks > 0);
}
