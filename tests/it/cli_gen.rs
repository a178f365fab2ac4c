//! The `.gen` commands of the binary: outputs, JSON, exit codes, and that a
//! failure leaves no output file behind.

use std::path::Path;
use std::process::{Command, Output};

fn sctc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sctc"))
        .args(args)
        .output()
        .expect("run sctc")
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
    assert_eq!(v["counterexample"]["event"], "10");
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
    assert_eq!(v["generated"]["witness"], serde_json::json!([]));
    assert_eq!(v["marked"]["relation"], "equal");
    assert_eq!(sctc(&["langeq", &a, &a]).status.code(), Some(0));
}
