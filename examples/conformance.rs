//! ESCET's event-based regression tests, run through sctc.
//!
//! `cargo run --release --example conformance -- DIR` (or with
//! `SCTC_ESCET_DIR=DIR`), where DIR is a checkout of Eclipse ESCET (or of
//! its copy RobertB01/CIFsim) made outside this repository: nothing of
//! ESCET is in sctc's tree. Every case `X.cif` of the folders under
//! `cif/org.eclipse.escet.cif.tests/tests/event_based/` is run through the
//! sctc command that does what the ESCET tool of that folder does, and
//! compared with ESCET's recorded answer:
//!
//! - an expected automaton (`X.run.expected.cif`) by its languages L and
//!   Lm and its alphabet, not its state names; for `dfa_minimize` and
//!   `trim` also its number of states (the minimal automaton and the trim
//!   part are unique up to the names of states); for `nfa_to_dfa` and
//!   `projection` also that sctc's result is deterministic;
//! - a verdict (`X.expected.txt`, `X.out`) by holds/fails, and where ESCET
//!   lists them, the disabled uncontrollable events (controllability), the
//!   number of conflicting states (nonconflicting), the verdict of every
//!   automaton (trim check);
//! - an error (`ERROR:` in `X.run.err`, `X.err`) by sctc's own analogue of
//!   one of the causes ESCET gives (the table in [`ANALOGUES`]).
//!
//! `--engine=symbolic` (or `auto`) runs the synthesis, controllability,
//! nonconflicting and language-equivalence cases on that engine instead of the explicit one
//! (the default), against the same recorded answers; a model the symbolic
//! engine does not take (guards, state-event requirements) is then not
//! applicable, with its reason.
//!
//! A case is not applicable when sctc has no such operation, or when ESCET
//! refuses an input that sctc deliberately reads ([`DIVERGENCES`]); the
//! reasons are printed. The last lines are the per-folder table of
//! docs/conformance.md. Exit code 1 when an applicable case fails.

use sctc::commands::{self, Outcome};
use sctc::des::{self, Automaton, Limits, Relation};
use sctc::diagnostics::{Diagnostic, SourceFile};
use sctc::system::{System, SystemError};
use std::path::{Path, PathBuf};
use std::sync::Arc;

const TESTS: &str = "cif/org.eclipse.escet.cif.tests/tests/event_based";

/// The engine of the cases that have two (`--engine=E`).
static ENGINE: std::sync::OnceLock<sctc::engine::Engine> = std::sync::OnceLock::new();

fn engine() -> sctc::engine::Engine {
    *ENGINE.get().unwrap_or(&sctc::engine::Engine::Explicit)
}

/// The folders, and the ESCET tool each one tests.
const FOLDERS: &[(&str, &str)] = &[
    ("supervisor_synthesis", "cifsupsynth"),
    ("controllability_check", "cifctrlchk"),
    ("nonconflicting_check", "cifncchk"),
    ("lang_equiv", "ciflngeqv"),
    ("nfa_to_dfa", "cifnfadfa"),
    ("dfa_minimize", "cifdfamin"),
    ("synchronous_product", "cifprod"),
    ("trim", "ciftrim"),
    ("trim_check", "ciftrimchk"),
    ("projection", "cifproj"),
    ("conversion_tests", "cifprod"),
    ("observer_check", "cifobschk"),
    ("automaton_abstraction", "cifabstr"),
];

/// ESCET's cause of an error (a part of its message) and how sctc's own
/// answer to the same input shows the same fact.
const ANALOGUES: &[(&str, Analogue)] = &[
    (
        "Supervisor is empty",
        Analogue::Text("the supervisor is empty"),
    ),
    ("no plant automaton found", Analogue::Error("plant")),
    (
        "not declared as controllable or uncontrollable",
        Analogue::Error("neither controllable nor uncontrollable"),
    ),
    (
        "is non-deterministic",
        Analogue::Warning("is nondeterministic"),
    ),
    (
        "in the requirement alphabet, but not in the plant alphabet",
        Analogue::Error("which no plant has"),
    ),
    (
        "is a supervisor automaton rather than",
        Analogue::Error("is a supervisor"),
    ),
    (
        "is a requirement automaton rather than",
        Analogue::Error("is a requirement"),
    ),
    (
        "(no supervisor automaton found)",
        Analogue::Error("0 supervisor automata"),
    ),
    ("(no automaton found)", Analogue::Error("holds 0 automat")),
    (
        "(no automaton found)",
        Analogue::Error("holds no automaton"),
    ),
    ("(1 automaton found)", Analogue::Error("holds 1 automaton")),
    (
        "has no initial location",
        Analogue::Text("no initial state"),
    ),
    (
        "has a different alphabet than",
        Analogue::Text("have different alphabets"),
    ),
    ("not found in the alphabet", Analogue::Error("has no event")),
    (
        "trimming results in an empty automaton",
        Analogue::Text("empty"),
    ),
    (
        "has multiple initial locations",
        Analogue::Warning("initial locations"),
    ),
    // Constructs outside the subset: sctc's reader refuses the file, at
    // the construct.
    (
        "guard that cannot be evaluated statically",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "cannot be statically evaluated",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "cannot be evaluated statically",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "An invariant is used",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "Edge is urgent",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "Location is urgent",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "Event is a channel",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "Edge has an update",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "implicit 'tau' event",
        Analogue::Error("outside sctc's CIF subset"),
    ),
    (
        "explicit 'tau' event",
        Analogue::Error("outside sctc's CIF subset"),
    ),
];

/// ESCET refuses these inputs; sctc reads them on purpose.
const DIVERGENCES: &[(&str, &str)] = &[
    (
        "Component has an initialization predicate",
        "ESCET's event-based tools refuse initial predicates; sctc reads them (the predicates of its CIF subset)",
    ),
    (
        "Component has a marker predicate",
        "ESCET's event-based tools refuse marker predicates; sctc reads them (the predicates of its CIF subset)",
    ),
    (
        "the automaton is not trim",
        "ESCET's nonconflicting check needs trim automata; sctc's takes any",
    ),
    (
        "(2 supervisor automata found)",
        "ESCET checks exactly one supervisor; `sctc check` checks each supervisor of a model",
    ),
];

#[derive(Clone, Copy)]
enum Analogue {
    /// sctc refuses, with a message containing this.
    Error(&'static str),
    /// sctc answers, with a warning containing this.
    Warning(&'static str),
    /// sctc answers, and its answer's text contains this.
    Text(&'static str),
}

enum Verdict {
    /// Passed, and how: by the automaton, the verdict, or which kind of
    /// analogue of ESCET's error.
    Pass(&'static str),
    Fail(String),
    NotApplicable(String),
}

/// What sctc did with a case.
struct Run {
    result: Result<Outcome, Diagnostic>,
    warnings: Vec<Diagnostic>,
}

fn read_file(path: &Path) -> Result<Arc<SourceFile>, Diagnostic> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Diagnostic::error(format!("cannot read `{}`: {e}", path.display())))?;
    Ok(SourceFile::new(path.display().to_string(), text))
}

fn load(path: &Path) -> Result<System, Diagnostic> {
    let file = read_file(path)?;
    let mut loader = |from: &SourceFile, import: &str| -> Result<Arc<SourceFile>, String> {
        let base = Path::new(&from.name).parent().unwrap_or(Path::new(""));
        read_file(&base.join(import)).map_err(|d| d.message)
    };
    sctc::cif::parse_cif(&file, &mut loader)
}

fn diag(e: SystemError) -> Diagnostic {
    match e {
        SystemError::Model(d) => d,
        SystemError::Des(e) => commands::diagnostic(e, None),
    }
}

/// The sctc command of a folder on a model (the same library functions
/// the `sctc` binary calls).
fn run_tool(folder: &str, sys: &System, options: &[String]) -> Result<Outcome, Diagnostic> {
    let limits = Limits::new(des::DEFAULT_MAX_STATES);
    let l = &limits;
    let one = |s: &System| s.automaton(l).map_err(diag);
    match folder {
        "supervisor_synthesis" if engine() != sctc::engine::Engine::Explicit => {
            sctc::engine::supcon_model(sys, l, engine(), sctc::engine::Domain::Reachable, true)
                .map_err(diag)
        }
        "supervisor_synthesis" => commands::supcon_system(sys, l).map_err(diag),
        "controllability_check" => sctc::engine::check_model(sys, l, engine()).map_err(diag),
        "nonconflicting_check" => {
            let comps = components(sys)?;
            if comps.len() < 2 {
                return Err(Diagnostic::error(format!(
                    "`{}` holds {} automat{}",
                    sys.name,
                    comps.len(),
                    if comps.len() == 1 { "on" } else { "a" }
                )));
            }
            sctc::engine::nonconflicting(&comps, l, engine())
                .map_err(|e| sctc::engine::diagnostic(e, None))
        }
        "lang_equiv" => sctc::engine::langeq_model(sys, l, engine()).map_err(diag),
        "nfa_to_dfa" => {
            commands::determinize(&one(sys)?, l).map_err(|e| commands::diagnostic(e, None))
        }
        "dfa_minimize" => {
            commands::minimize(&one(sys)?, l).map_err(|e| commands::diagnostic(e, None))
        }
        "synchronous_product" | "conversion_tests" => {
            let a = one(sys)?;
            Ok(commands::compose(&[a], l).map_err(|e| commands::diagnostic(e, None))?)
        }
        "trim" => Ok(commands::trim(&one(sys)?)),
        "trim_check" => {
            // Each automaton as written (a composition would hold only its
            // reachable part).
            let comps: Vec<Automaton> =
                sys.components.iter().map(|c| c.automaton.clone()).collect();
            let mut text = String::new();
            let mut holds = true;
            for c in &comps {
                let i = commands::info_of(c);
                holds &= i.trim;
                text.push_str(&format!(
                    "{} trim {}\n",
                    c.name,
                    if i.trim { "yes" } else { "no" }
                ));
            }
            Ok(Outcome {
                holds,
                text,
                json: serde_json::Value::Null,
                automaton: None,
            })
        }
        "projection" => {
            let keep: Vec<&str> = options.iter().map(String::as_str).collect();
            commands::project(&one(sys)?, &keep, l).map_err(|e| commands::diagnostic(e, None))?
        }
        _ => unreachable!("no sctc command for {folder}"),
    }
}

fn components(sys: &System) -> Result<Vec<Automaton>, Diagnostic> {
    let l = Limits::new(des::DEFAULT_MAX_STATES);
    (0..sys.components.len())
        .map(|c| {
            sys.compose(&[c], &sys.components[c].automaton.name, &l)
                .map(|j| j.automaton)
                .map_err(diag)
        })
        .collect()
}

/// The options ESCET's test script gives a case (`-p` of the projection).
fn options(folder: &str, case: &str) -> Vec<String> {
    let p: &[&str] = match (folder, case) {
        ("projection", "determinization1") => &["a", "b"],
        ("projection", "determinization2") => &["a", "b", "e"],
        ("projection", "determinization4") => &["z"],
        _ => &[],
    };
    p.iter().map(|s| s.to_string()).collect()
}

fn read_opt(path: &Path) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

/// ESCET's error causes of a case, when it reports a failure to apply
/// its tool (not a failing verdict).
fn escet_causes(err: &str) -> Option<String> {
    let failed = err.lines().any(|l| l.starts_with("ERROR: Failed to"));
    failed.then(|| {
        err.lines()
            .skip_while(|l| !l.starts_with("ERROR: Failed to"))
            .skip(1)
            .collect::<Vec<_>>()
            .join("\n")
    })
}

fn same_language(got: &Automaton, want: &Automaton) -> Result<(), String> {
    let names = |a: &Automaton| {
        let mut v: Vec<String> = a.alphabet().iter().map(|(_, e)| e.name.clone()).collect();
        v.sort();
        v
    };
    if names(got) != names(want) {
        return Err(format!(
            "alphabets differ: {:?} and {:?}",
            names(got),
            names(want)
        ));
    }
    let r = des::compare(got, want);
    if r.generated != Relation::Equal || r.marked != Relation::Equal {
        return Err(format!(
            "languages differ: L {}, Lm {}",
            r.generated.symbol(),
            r.marked.symbol()
        ));
    }
    Ok(())
}

fn run_case(root: &Path, folder: &str, case: &str) -> Verdict {
    let dir = root.join(TESTS).join(folder);
    let input = dir.join(format!("{case}.cif"));
    if matches!(folder, "observer_check" | "automaton_abstraction") {
        return Verdict::NotApplicable(match folder {
            "observer_check" => "sctc has no observer-property check".into(),
            _ => "sctc has no observer-based (weakly bisimilar) automaton abstraction".into(),
        });
    }
    let run_tool_style = !matches!(
        folder,
        "controllability_check" | "nonconflicting_check" | "lang_equiv" | "trim_check"
    );
    let (err_file, expected_cif, expected_txt) = if run_tool_style {
        (
            dir.join(format!("{case}.run.err")),
            Some(dir.join(format!("{case}.run.expected.cif"))),
            None,
        )
    } else {
        let txt = if folder == "lang_equiv" {
            format!("{case}.out")
        } else {
            format!("{case}.expected.txt")
        };
        (dir.join(format!("{case}.err")), None, Some(dir.join(txt)))
    };
    let causes = read_opt(&err_file).and_then(|e| escet_causes(&e));
    let run = match load(&input) {
        Ok(sys) => Run {
            result: run_tool(folder, &sys, &options(folder, case)),
            warnings: sys.warnings.clone(),
        },
        Err(d) => Run {
            result: Err(d),
            warnings: Vec::new(),
        },
    };
    if let Err(d) = &run.result
        && d.message.contains("the symbolic engine does not take")
    {
        return Verdict::NotApplicable(d.message.clone());
    }
    if let Some(causes) = causes {
        for (cause, analogue) in ANALOGUES {
            if !causes.contains(cause) {
                continue;
            }
            let shown = match (analogue, &run.result) {
                (Analogue::Error(m), Err(d)) => d.message.contains(m),
                (Analogue::Warning(m), Ok(_)) => run.warnings.iter().any(|w| w.message.contains(m)),
                (Analogue::Text(m), Ok(o)) => o.text.contains(m),
                _ => false,
            };
            if shown {
                return Verdict::Pass(match analogue {
                    Analogue::Error(m) if m.contains("outside") => {
                        "error: a construct outside the subset refused"
                    }
                    Analogue::Error(_) => "error: the same precondition",
                    Analogue::Text("the supervisor is empty") => "error: the empty supervisor",
                    Analogue::Warning(_) | Analogue::Text(_) => {
                        "error: a warning or note of the same fact"
                    }
                });
            }
        }
        for (cause, why) in DIVERGENCES {
            if causes.contains(cause) && run.result.is_ok() {
                return Verdict::NotApplicable(why.to_string());
            }
        }
        return Verdict::Fail(format!(
            "ESCET: {}; sctc: {}",
            causes
                .lines()
                .find(|l| l.contains("(1/") || l.starts_with("CAUSE"))
                .unwrap_or("")
                .trim(),
            match &run.result {
                Ok(o) => format!("answered `{}`", o.text.lines().next().unwrap_or("")),
                Err(d) => format!("error `{}`", d.message),
            }
        ));
    }
    let outcome = match run.result {
        Ok(o) => o,
        Err(d) => return Verdict::Fail(format!("sctc refused: {}", d.render())),
    };
    if let Some(path) = expected_cif.filter(|p| p.exists()) {
        let want = match load(&path).and_then(|s| s.automaton(&Limits::NONE).map_err(diag)) {
            Ok(a) => a,
            Err(d) => {
                return Verdict::Fail(format!(
                    "the expected automaton does not read: {}",
                    d.message
                ));
            }
        };
        let Some(got) = outcome.automaton else {
            return Verdict::Fail("sctc made no automaton".into());
        };
        if let Err(why) = same_language(&got, &want) {
            return Verdict::Fail(why);
        }
        // CIF cannot write an automaton without locations: ESCET writes an
        // empty result as one location that is not initial.
        let want_states = if want.initial().is_empty() {
            0
        } else {
            want.num_states()
        };
        if matches!(folder, "dfa_minimize" | "trim") && got.num_states() != want_states {
            return Verdict::Fail(format!("{} states, ESCET {want_states}", got.num_states()));
        }
        if matches!(folder, "nfa_to_dfa" | "projection" | "dfa_minimize")
            && !got.is_language_deterministic()
        {
            return Verdict::Fail("the result is not deterministic".into());
        }
        return Verdict::Pass("the expected automaton");
    }
    if let Some(path) = expected_txt {
        let Some(want) = read_opt(&path) else {
            return Verdict::Fail(format!("no expected answer ({})", path.display()));
        };
        let escet_holds = match folder {
            "lang_equiv" => want.contains("same language"),
            _ => want.lines().next().is_some_and(|l| l.contains("HOLDS")),
        };
        if escet_holds != outcome.holds {
            return Verdict::Fail(format!(
                "ESCET holds: {escet_holds}, sctc: {}",
                outcome.holds
            ));
        }
        match folder {
            "controllability_check" if !escet_holds => {
                // `event "u" at state …` lines: the disabled uncontrollable events.
                let mut escet: Vec<&str> = want
                    .lines()
                    .filter_map(|l| l.trim().strip_prefix("event \""))
                    .filter_map(|l| l.split('"').next())
                    .collect();
                escet.sort();
                escet.dedup();
                let mut ours: Vec<String> = outcome.json["supervisors"]
                    .as_array()
                    .into_iter()
                    .flatten()
                    .flat_map(|s| {
                        let c = &s["controllable"];
                        // The explicit engine lists offending pairs, the
                        // symbolic one the events they disable.
                        let explicit = c["offenders"].as_array().into_iter().flatten();
                        let symbolic = c["disabled_events"].as_array().into_iter().flatten();
                        explicit
                            .filter_map(|o| o["event"].as_str())
                            .chain(symbolic.filter_map(|e| e.as_str()))
                            .map(str::to_string)
                            .collect::<Vec<_>>()
                    })
                    .collect();
                ours.sort();
                ours.dedup();
                if escet != ours {
                    return Verdict::Fail(format!(
                        "disabled uncontrollable events: ESCET {escet:?}, sctc {ours:?}"
                    ));
                }
            }
            "nonconflicting_check" if !escet_holds => {
                let escet = want
                    .lines()
                    .filter(|l| l.trim().starts_with("state "))
                    .count();
                // The symbolic engine counts in f64.
                let ours = outcome.json["blocking_states"].as_f64().unwrap_or(0.0) as usize;
                if escet != ours {
                    return Verdict::Fail(format!(
                        "conflicting states: ESCET {escet}, sctc {ours}"
                    ));
                }
            }
            "trim_check" => {
                for line in want
                    .lines()
                    .filter(|l| l.starts_with("Trim check") && l.contains("for automaton"))
                {
                    let name = line.split('"').nth(1).unwrap_or("");
                    let holds = line.contains("HOLDS");
                    let ours = format!("{name} trim {}", if holds { "yes" } else { "no" });
                    if !outcome.text.lines().any(|l| l == ours) {
                        return Verdict::Fail(format!("automaton {name}: ESCET says trim {holds}"));
                    }
                }
            }
            _ => {}
        }
        return Verdict::Pass("the expected verdict");
    }
    // ESCET wrote nothing to compare (only warnings): sctc must not fail.
    Verdict::Pass("no error (ESCET recorded only warnings)")
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "-v" || a == "--verbose");
    if let Some(e) = args.iter().find_map(|a| a.strip_prefix("--engine=")) {
        let e = match e {
            "explicit" => sctc::engine::Engine::Explicit,
            "symbolic" => sctc::engine::Engine::Symbolic,
            "auto" => sctc::engine::Engine::Auto,
            other => {
                eprintln!("unknown engine `{other}`: explicit, symbolic or auto");
                std::process::exit(2);
            }
        };
        ENGINE.set(e).expect("set once");
    }
    let root: PathBuf = args
        .iter()
        .find(|a| !a.starts_with('-'))
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("SCTC_ESCET_DIR").map(PathBuf::from))
        .unwrap_or_else(|| {
            eprintln!("usage: cargo run --release --example conformance -- ESCET_DIR [-v] [--engine=explicit|symbolic|auto]  (or SCTC_ESCET_DIR=ESCET_DIR)");
            std::process::exit(2);
        });
    if !root.join(TESTS).is_dir() {
        eprintln!("{} has no {TESTS}", root.display());
        std::process::exit(2);
    }
    let mut rows = Vec::new();
    let mut failures = 0;
    let mut ways: std::collections::BTreeMap<&'static str, usize> = Default::default();
    let (mut all_cases, mut all_applicable, mut all_passing) = (0, 0, 0);
    for (folder, tool) in FOLDERS {
        let dir = root.join(TESTS).join(folder);
        let mut cases: Vec<String> = std::fs::read_dir(&dir)
            .map(|r| {
                r.filter_map(Result::ok)
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .filter(|n| {
                        n.ends_with(".cif")
                            && !n.ends_with(".expected.cif")
                            && !n.ends_with(".real.cif")
                    })
                    .map(|n| n.trim_end_matches(".cif").to_string())
                    .collect()
            })
            .unwrap_or_default();
        cases.sort();
        let (mut applicable, mut passing) = (0, 0);
        let mut reasons: Vec<String> = Vec::new();
        for case in &cases {
            let v = run_case(&root, folder, case);
            match &v {
                Verdict::Pass(how) => {
                    applicable += 1;
                    passing += 1;
                    *ways.entry(how).or_default() += 1;
                }
                Verdict::Fail(why) => {
                    applicable += 1;
                    failures += 1;
                    println!("FAIL {folder}/{case}: {why}");
                }
                Verdict::NotApplicable(why) => {
                    let r = format!("{case}: {why}");
                    if !reasons.contains(&r) {
                        reasons.push(r);
                    }
                }
            }
            if verbose {
                let tag = match v {
                    Verdict::Pass(_) => "pass",
                    Verdict::Fail(_) => "FAIL",
                    Verdict::NotApplicable(_) => "n/a",
                };
                println!("{tag:4} {folder}/{case}");
            }
        }
        all_cases += cases.len();
        all_applicable += applicable;
        all_passing += passing;
        rows.push(format!(
            "| {folder} | {tool} | {} | {applicable} | {passing} | {} |",
            cases.len(),
            if reasons.is_empty() {
                "—".to_string()
            } else {
                reasons.join("; ")
            }
        ));
    }
    println!();
    println!("| folder | ESCET tool | cases | applicable | passing | not applicable, and why |");
    println!("| --- | --- | ---: | ---: | ---: | --- |");
    for r in &rows {
        println!("{r}");
    }
    println!(
        "| **all** | | {all_cases} | {all_applicable} ({:.1} %) | {all_passing} | |",
        100.0 * all_applicable as f64 / all_cases.max(1) as f64
    );
    println!();
    println!("passing cases by what was compared:");
    for (how, n) in &ways {
        println!("  {n:4}  {how}");
    }
    std::process::exit(i32::from(failures > 0));
}
