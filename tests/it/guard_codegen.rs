//! The generated guard-form controller (`emit::rust::guard`, lowered by
//! `symbolic::controller`): generated for the paper's formation supervisor
//! supcon(G, S_f) and the two textbook problems, checked in under
//! `examples/generated/` (a test fails when they are stale; `SCTC_BLESS=1`
//! rewrites them), compiled with rustc with and without `std` (warnings
//! denied), and the checked-in files compiled into this binary and driven
//! over every reachable state: for each event, the guard controller allows
//! it exactly when the explicit supervisor has the transition — the
//! explicit engine's automaton for the textbook problems, and the explicit
//! generated controller (`examples/generated/formation.rs`) for the paper's.

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{paper, s_f};
use sctc::des::{self, Automaton};
use sctc::diagnostics::SourceFile;
use sctc::emit::rust::guard::guard_controller_rs;
use sctc::hybrid::derive_plant;
use sctc::symbolic::{Options, Problem, System};

// The tests use part of each module's API.
#[allow(dead_code)]
#[rustfmt::skip]
#[path = "../../examples/generated/guard_formation.rs"]
mod guard_formation;

// The tests use part of each module's API.
#[allow(dead_code)]
#[rustfmt::skip]
#[path = "../../examples/generated/guard_small_factory.rs"]
mod guard_small_factory;

// The tests use part of each module's API.
#[allow(dead_code)]
#[rustfmt::skip]
#[path = "../../examples/generated/guard_transfer_line.rs"]
mod guard_transfer_line;

// Also compiled by codegen.rs as its own private module; here it is the
// reference this file's tests compare with.
#[allow(clippy::duplicate_mod, dead_code)]
#[path = "../../examples/generated/formation.rs"]
mod explicit_formation;

fn fixture(rel: &str) -> Automaton {
    let p = repo().join("tests/fixtures").join(rel);
    let text = std::fs::read_to_string(&p).unwrap();
    sctc::faudes::parse_gen(&SourceFile::new(rel, text)).unwrap()
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The three problems: name, plants, requirements, source text.
fn problems() -> Vec<(&'static str, Vec<Automaton>, Vec<Automaton>, &'static str)> {
    let (d, c) = paper();
    let sf = ["mach1", "mach2", "buf", "br"].map(|f| fixture(&format!("small_factory/{f}.gen")));
    let tl = ["m1", "m2", "tu", "b1", "b2"].map(|f| fixture(&format!("transfer_line/{f}.gen")));
    let [m1, m2, buf, br] = sf;
    let [t1, t2, tu, b1, b2] = tl;
    vec![
        (
            "guard_formation",
            vec![derive_plant(&d, &c).automaton],
            vec![s_f(&d.partition, false)],
            "specs/formation.sct (supcon(G, S_f))",
        ),
        (
            "guard_small_factory",
            vec![m1, m2],
            vec![buf, br],
            "tests/fixtures/small_factory",
        ),
        (
            "guard_transfer_line",
            vec![t1, t2, tu],
            vec![b1, b2],
            "tests/fixtures/transfer_line",
        ),
    ]
}

fn generated() -> Vec<(&'static str, String)> {
    problems()
        .into_iter()
        .map(|(name, plants, reqs, source)| {
            let p: Vec<&Automaton> = plants.iter().collect();
            let r: Vec<&Automaton> = reqs.iter().collect();
            let sys = System::new(&Problem::new(&p, &r), Options::default()).unwrap();
            let sup = sys.supcon().unwrap();
            let lowered = sup.lower(name).unwrap();
            (name, guard_controller_rs(&lowered, source, "0.1.0"))
        })
        .collect()
}

#[test]
fn the_guard_controllers_are_deterministic_and_checked_in() {
    let files = generated();
    assert_eq!(files, generated(), "generation must be byte-identical");
    let bless = std::env::var_os("SCTC_BLESS").is_some();
    for (name, text) in &files {
        assert!(!text.contains("std::"), "{name}: core only");
        let path = repo().join(format!("examples/generated/{name}.rs"));
        let current = std::fs::read_to_string(&path).unwrap_or_default();
        if &current != text {
            if bless {
                std::fs::write(&path, text).unwrap();
            } else {
                panic!(
                    "{} is stale: regenerate it with `SCTC_BLESS=1 cargo test --test it guard_codegen`",
                    path.display()
                );
            }
        }
    }
}

fn rustc(dir: &Path, edition: &str, no_std: bool) {
    let lib = dir.join(if no_std {
        "lib_no_std.rs"
    } else {
        "lib_std.rs"
    });
    let prelude = if no_std { "#![no_std]\n" } else { "" };
    std::fs::write(
        &lib,
        format!("{prelude}#[path = \"guards.rs\"]\npub mod guards;\n"),
    )
    .unwrap();
    let out = Command::new("rustc")
        .args([
            "--edition",
            edition,
            "--crate-type",
            "lib",
            "-D",
            "warnings",
        ])
        .args(["-C", "panic=abort", "--out-dir"])
        .arg(dir)
        .arg(&lib)
        .output()
        .expect("rustc runs");
    assert!(
        out.status.success(),
        "{} (edition {edition}, no_std {no_std}):\n{}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_guard_controllers_compile_with_and_without_std() {
    for (name, text) in generated() {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("guards-{name}"));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("guards.rs"), &text).unwrap();
        rustc(&dir, "2021", false);
        rustc(&dir, "2024", true);
    }
}

/// What a generated guard supervisor answers, whichever module it is.
trait Guards: Clone {
    fn allows(&self, e: usize) -> bool;
    fn step(&mut self, e: usize);
    fn event(&self, name: &str) -> usize;
}

macro_rules! guards {
    ($m:ident) => {
        impl Guards for $m::Supervisor<{ $m::COMPONENTS }> {
            fn allows(&self, e: usize) -> bool {
                $m::Supervisor::allows(self, e)
            }
            fn step(&mut self, e: usize) {
                $m::Supervisor::step(self, e).unwrap()
            }
            fn event(&self, name: &str) -> usize {
                $m::Supervisor::event(self, name).unwrap()
            }
        }
    };
}
guards!(guard_formation);
guards!(guard_small_factory);
guards!(guard_transfer_line);

/// Every reachable state of `sup` (deterministic): the generated supervisor
/// allows exactly the events `sup` has transitions on. Returns the states
/// visited.
fn drive<G: Guards>(sup: &Automaton, start: G) -> usize {
    let mut seen = vec![false; sup.num_states()];
    let x0 = sup.initial()[0];
    seen[x0 as usize] = true;
    let mut queue = VecDeque::from([(x0, start)]);
    let mut visited = 0;
    while let Some((x, g)) = queue.pop_front() {
        visited += 1;
        for (e, ev) in sup.alphabet().iter() {
            let ge = g.event(&ev.name);
            let target = sup.successor(x, e);
            assert_eq!(
                g.allows(ge),
                target.is_some(),
                "event {} at state {}",
                ev.name,
                sup.state_name(x)
            );
            if let Some(y) = target
                && !seen[y as usize]
            {
                seen[y as usize] = true;
                let mut h = g.clone();
                h.step(ge);
                queue.push_back((y, h));
            }
        }
    }
    visited
}

#[test]
fn the_textbook_guard_controllers_behave_as_the_explicit_supervisors() {
    let ps = problems();
    for (name, plants, reqs, _) in &ps[1..] {
        let p: Vec<&Automaton> = plants.iter().collect();
        let r: Vec<&Automaton> = reqs.iter().collect();
        let g = des::parallel_all(&p);
        let h = des::parallel_all(&r);
        let explicit = des::supcon(&g, &h).unwrap().supervisor;
        let visited = if *name == "guard_small_factory" {
            drive(&explicit, guard_small_factory::supervisor())
        } else {
            drive(&explicit, guard_transfer_line::supervisor())
        };
        assert_eq!(visited, explicit.num_states(), "{name}");
    }
}

#[test]
fn the_paper_guard_controller_behaves_as_the_explicit_generated_controller() {
    use explicit_formation as ex;
    // Pairs (explicit generated state, guard supervisor), breadth-first.
    let mut seen: HashMap<(ex::State, [u32; guard_formation::COMPONENTS]), ()> = HashMap::new();
    let g0 = guard_formation::supervisor();
    let mut queue = VecDeque::from([(ex::INITIAL_STATE, g0)]);
    seen.insert((ex::INITIAL_STATE, *g0.state()), ());
    let mut checked = 0;
    while let Some((x, g)) = queue.pop_front() {
        for e in 0..ex::NUM_EVENTS {
            let name = ex::event_name(e as ex::Event).unwrap();
            let ge = g.event(name).unwrap();
            let next = ex::successor(x, e as ex::Event);
            assert_eq!(g.allows(ge), next.is_some(), "{name} at explicit state {x}");
            checked += 1;
            if let Some(y) = next {
                let mut h = g;
                h.step(ge).unwrap();
                if seen.insert((y, *h.state()), ()).is_none() {
                    queue.push_back((y, h));
                }
            }
        }
    }
    assert!(seen.len() >= ex::NUM_STATES, "{} pairs", seen.len());
    assert!(checked > 0);
}
