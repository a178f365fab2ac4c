//! The `.gen` commands of the binary: outputs, JSON, exit codes, and that a
//! failure leaves no output file behind.

use std::path::Path;
use std::process::Output;

/// The common runner, in the crate's folder (the paths here are absolute).
fn sctc(args: &[&str]) -> Output {
    crate::common::run_sctc(args, Path::new(env!("CARGO_MANIFEST_DIR")))
}

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
        .display()
        .to_string()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Builds the Small Factory plant and spec with `sctc compose` in `dir`.
fn small_factory(dir: &Path) -> (String, String) {
    let plant = dir.join("plant.gen").display().to_string();
    let spec = dir.join("spec.gen").display().to_string();
    let o = sctc(&[
        "compose",
        &fixture("small_factory/mach1.gen"),
        &fixture("small_factory/mach2.gen"),
        "-o",
        &plant,
    ]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert!(stdout(&o).contains("9 states, 24 transitions"), "{o:?}");
    let o = sctc(&[
        "compose",
        &fixture("small_factory/buf.gen"),
        &fixture("small_factory/br.gen"),
        "-o",
        &spec,
    ]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    (plant, spec)
}

#[test]
fn supcon_writes_the_textbook_supervisor() {
    let dir = crate::oracle::scratch("cli_gen_supcon");
    let (plant, spec) = small_factory(&dir);
    let sup = dir.join("sup.gen").display().to_string();
    let o = sctc(&["supcon", &plant, &spec, "-o", &sup]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert!(stdout(&o).contains("12 states, 24 transitions"), "{o:?}");
    let o = sctc(&["info", &sup, "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["states"], 12);
    assert_eq!(v["transitions"], 24);
    assert_eq!(v["trim"], true);
    // The supervisor is controllable and nonblocking by construction; check it.
    assert_eq!(sctc(&["controllable", &plant, &sup]).status.code(), Some(0));
    assert_eq!(sctc(&["nonblocking", &sup]).status.code(), Some(0));
}

#[test]
fn failing_properties_exit_1_with_a_counterexample() {
    let dir = crate::oracle::scratch("cli_gen_props");
    let (plant, spec) = small_factory(&dir);
    let o = sctc(&["controllable", &plant, &spec]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("after `11 10 11`"), "{}", stdout(&o));
    let o = sctc(&["controllable", &plant, &spec, "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["controllable"], false);
    assert_eq!(
        v["counterexample"]["string"],
        serde_json::json!(["11", "10", "11"])
    );
    assert_eq!(v["counterexample"]["uncontrollable_event"], "10");
    assert_eq!(v["offenders"].as_array().unwrap().len(), 3);

    let o = sctc(&["langeq", &plant, &spec]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(sctc(&["langeq", &plant, &plant]).status.code(), Some(0));
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = crate::oracle::scratch("cli_gen_bad");
    let bad = dir.join("bad.gen");
    std::fs::write(
        &bad,
        "<Generator>\n\"g\"\n<Alphabet>\na b\n</Alphabet>\n<States>\n",
    )
    .unwrap();
    let out = dir.join("out.gen");
    let o = sctc(&[
        "supcon",
        &bad.display().to_string(),
        &bad.display().to_string(),
        "-o",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.gen:"), "{err}");
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "stray files");
    // Usage errors are exit code 2 as well (clap's convention).
    assert_eq!(sctc(&["supcon"]).status.code(), Some(2));
    assert_eq!(sctc(&["info", "/nonexistent.gen"]).status.code(), Some(2));
}

#[test]
fn langeq_knows_that_no_initial_state_is_the_empty_language() {
    let dir = crate::oracle::scratch("cli_gen_langeq_empty");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.display().to_string()
    };
    let a = write(
        "a.gen",
        "<Generator> \"A\" <Alphabet> a </Alphabet> <States> 1 </States>\n\
         <TransRel> </TransRel> <InitStates> </InitStates> <MarkedStates> </MarkedStates> </Generator>\n",
    );
    let b = write(
        "b.gen",
        "<Generator> \"B\" <Alphabet> a </Alphabet> <States> 1 </States>\n\
         <TransRel> </TransRel> <InitStates> 1 </InitStates> <MarkedStates> </MarkedStates> </Generator>\n",
    );
    let b_a = write(
        "ba.gen",
        "<Generator> \"B\" <Alphabet> a </Alphabet> <States> 1 2 </States>\n\
         <TransRel> 1 a 2 </TransRel> <InitStates> 1 </InitStates> <MarkedStates> </MarkedStates> </Generator>\n",
    );
    // L(A) = ∅ and L(B) = {ε}: they differ, by ε.
    let o = sctc(&["langeq", &a, &b]);
    assert_eq!(o.status.code(), Some(1), "{o:?}");
    assert!(
        stdout(&o).contains("L(A) ⊂ L(B): `ε` is only in B"),
        "{}",
        stdout(&o)
    );
    // With an `a` edge in B, ε is still the shortest difference.
    let o = sctc(&["langeq", &b_a, &a, "--format", "json"]);
    assert_eq!(o.status.code(), Some(1), "{o:?}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["generated"]["relation"], "superset");
    assert_eq!(v["generated"]["witness"]["string"], serde_json::json!([]));
    assert_eq!(v["marked"]["relation"], "equal");
    assert_eq!(sctc(&["langeq", &a, &a]).status.code(), Some(0));
}

/// `n` automata with `states` states each in a cycle on a private event:
/// their composition has states^n states.
fn private_cycles(dir: &Path, n: usize, states: usize) -> Vec<String> {
    (1..=n)
        .map(|i| {
            let mut t = format!(
                "<Generator> \"g{i}\" <Alphabet> e{i} </Alphabet> <States> <Consecutive> 1 {states} </Consecutive> </States> <TransRel>\n"
            );
            for s in 1..=states {
                t += &format!("{s} e{i} {}\n", s % states + 1);
            }
            t += "</TransRel> <InitStates> 1 </InitStates> <MarkedStates> 1 </MarkedStates> </Generator>\n";
            let p = dir.join(format!("g{i}.gen"));
            std::fs::write(&p, t).unwrap();
            p.display().to_string()
        })
        .collect()
}

#[test]
fn products_past_max_states_stop_with_exit_2_and_say_how_to_raise_it() {
    let dir = crate::oracle::scratch("cli_gen_max_states");
    // 10^20 product states; the limit stops it, never an abort.
    let g = private_cycles(&dir, 20, 10);
    let mut args: Vec<&str> = vec!["compose"];
    args.extend(g.iter().map(String::as_str));
    args.extend(["--max-states", "100000", "-o", "p.gen"]);
    let o = sctc(&args);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("has more than 100000 states"), "{err}");
    assert!(err.contains("--max-states N"), "{err}");
    assert!(!dir.join("p.gen").exists());
    // Every command that builds a product takes the limit: a 10-cycle and
    // a 3-cycle on the same event make a product of 30 states.
    let (a, b) = (&g[0], &g[1]);
    let c3 = dir.join("c3.gen");
    std::fs::write(
        &c3,
        "<Generator> \"c3\" <Alphabet> e1 </Alphabet> <States> 1 2 3 </States>\n\
         <TransRel> 1 e1 2 2 e1 3 3 e1 1 </TransRel> <InitStates> 1 </InitStates> <MarkedStates> 1 </MarkedStates> </Generator>\n",
    )
    .unwrap();
    let c3 = c3.display().to_string();
    for cmd in ["supcon", "controllable", "langeq"] {
        let o = sctc(&[cmd, a, &c3, "--max-states", "20"]);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {o:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("more than 20 states"), "{cmd}: {err}");
        let o = sctc(&[cmd, a, &c3, "--max-states", "40"]);
        assert_ne!(o.status.code(), Some(2), "{cmd}: {o:?}");
    }
    // ... and within the limit they run (g1 ‖ g2 has 100 states).
    let o = sctc(&["compose", a, b, "--max-states", "100"]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    // The files read count too.
    let o = sctc(&["info", a, "--max-states", "9"]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("g1.gen:1:"));
}

#[test]
fn a_tiny_file_declaring_billions_of_states_exits_2_at_its_place() {
    let dir = crate::oracle::scratch("cli_gen_huge_range");
    let p = dir.join("huge.gen");
    std::fs::write(
        &p,
        "<Generator> \"g\" <Alphabet> a </Alphabet>\n<States> <Consecutive> 1 4294967295 </Consecutive> </States>\n<TransRel> </TransRel> </Generator>\n",
    )
    .unwrap();
    let o = sctc(&["info", &p.display().to_string()]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("huge.gen:2:10"));
}

#[test]
fn non_utf8_input_is_an_error_with_its_position() {
    let dir = crate::oracle::scratch("cli_gen_utf8");
    let p = dir.join("latin1.gen");
    std::fs::write(
        &p,
        b"<Generator>\n\"caf\xe9\" <Alphabet> a </Alphabet>\n</Generator>\n",
    )
    .unwrap();
    let o = sctc(&["info", &p.display().to_string()]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("latin1.gen:2:5"), "{err}");
    assert!(err.contains("byte 0xe9 is not UTF-8"), "{err}");
}

#[test]
fn an_event_the_plant_lacks_is_shown_in_the_specification_file() {
    let o = sctc(&[
        "supcon",
        &fixture("small_factory/mach1.gen"),
        &fixture("small_factory/br.gen"),
    ]);
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("uses event `22`, which the plant `MACH1` does not have"),
        "{err}"
    );
    assert!(err.contains("br.gen:6:1"), "{err}");
}

#[test]
fn nondeterministic_generators_are_read_and_given_language_meaning() {
    let dir = crate::oracle::scratch("cli_gen_nfa");
    // x -a-> x and x -a-> y: L = a*, y blocks on one path of every string
    // but x never does, so the language is nonblocking.
    let p = dir.join("nfa.gen");
    std::fs::write(
        &p,
        "<Generator> \"N\" <Alphabet> a </Alphabet> <States> x y </States>\n\
         <TransRel> x a x x a y </TransRel> <InitStates> x </InitStates> <MarkedStates> x </MarkedStates> </Generator>\n",
    )
    .unwrap();
    let p = p.display().to_string();
    let o = sctc(&["info", &p]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    assert!(stdout(&o).contains("deterministic no"), "{}", stdout(&o));
    assert!(stdout(&o).contains("transitions   2"), "{}", stdout(&o));
    let o = sctc(&["nonblocking", &p]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    // Writing a composition keeps the relation as it is.
    let out = dir.join("self.gen").display().to_string();
    let o = sctc(&["compose", &p, &p, "-o", &out]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let o = sctc(&["langeq", &out, &p]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
}
