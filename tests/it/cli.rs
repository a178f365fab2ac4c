//! The `sctc` binary: exit codes (0 all checks hold, 1 a check fails, 2 bad
//! input), JSON output, and all-or-nothing writes of `build`.

use std::path::PathBuf;

use crate::common::sctc;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    crate::common::scratch(&format!("cli-{name}"))
}

#[test]
fn check_passes_with_exit_0() {
    let (code, out, _) = sctc(&["check", "specs/small_factory.sct"], &root());
    assert_eq!(code, 0, "{out}");
    assert!(
        out.contains("SUPER") && out.contains("4 checks, 4 passed, 0 failed"),
        "{out}"
    );
}

#[test]
fn failing_check_exits_1_with_counterexample() {
    let d = scratch("fail");
    let spec = d.join("fail.sct");
    std::fs::write(&spec, crate::common::FAIL_SCT).unwrap();
    let (code, out, _) = sctc(&["check", spec.to_str().unwrap()], &d);
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("FAIL") && out.contains("counterexample: a then u"),
        "{out}"
    );
    let (code, json, _) = sctc(&["check", spec.to_str().unwrap(), "--format", "json"], &d);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["checks"][0]["passed"], false);
    // Event names as data, the uncontrollable event apart from the string.
    assert_eq!(
        v["checks"][0]["counterexample"],
        serde_json::json!({"string": ["a"], "uncontrollable_event": "u", "state": "(1, 1)"})
    );
}

#[test]
fn bad_input_exits_2_with_rendered_diagnostic() {
    let (code, out, err) = sctc(&["check", "tests/it/errors/nondeterministic.sct"], &root());
    assert_eq!(code, 2, "{out}");
    assert!(
        err.contains("tests/it/errors/nondeterministic.sct:6:5"),
        "{err}"
    );
    assert!(err.contains("first `a` transition from `0`"), "{err}");
    let (code, json, _) = sctc(
        &[
            "check",
            "tests/it/errors/nondeterministic.sct",
            "--format",
            "json",
        ],
        &root(),
    );
    assert_eq!(code, 2);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["diagnostics"][0]["line"], 6);
    let (code, _, err) = sctc(&["check", "no/such/file.sct"], &root());
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}

#[test]
fn build_writes_every_output_to_the_default_folder() {
    let d = scratch("build");
    let spec = root().join("specs/transfer_line.sct");
    let (code, out, err) = sctc(&["build", spec.to_str().unwrap()], &d);
    assert_eq!(code, 0, "{out}{err}");
    let dir = d.join("out/transfer_line");
    for f in [
        "TLSUP.dot",
        "TLSUP.svg",
        "TLSUP.gen",
        "TL.dot",
        "report.json",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    // No temporary folders are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(d.join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
}

#[test]
fn failed_build_writes_nothing() {
    let d = scratch("nothing");
    let target = d.join("target-dir");
    let (code, _, _) = sctc(
        &[
            "build",
            root()
                .join("tests/it/errors/undeclared_event.sct")
                .to_str()
                .unwrap(),
            "-o",
            target.to_str().unwrap(),
        ],
        &d,
    );
    assert_eq!(code, 2);
    assert!(!target.exists());
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}

#[test]
fn rebuild_replaces_previous_output() {
    let d = scratch("rebuild");
    let target = d.join("o");
    std::fs::create_dir_all(&target).unwrap();
    // A file sctc did not write stays (tests/it/outputs.rs has the rest).
    std::fs::write(target.join("stale.dot"), "old").unwrap();
    let spec = root().join("specs/small_factory.sct");
    let (code, _, _) = sctc(
        &[
            "build",
            spec.to_str().unwrap(),
            "-o",
            target.to_str().unwrap(),
        ],
        &d,
    );
    assert_eq!(code, 0);
    assert!(target.join("stale.dot").exists());
    assert!(target.join("SUPER.dot").exists());
}

#[test]
fn completions_for_bash_zsh_and_fish() {
    for (shell, marker) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef sctc"),
        ("fish", "complete -c sctc"),
    ] {
        let (code, out, err) = sctc(&["completions", shell], &root());
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(marker), "{shell}: {out}");
        // Every subcommand is offered.
        for sub in ["check", "build", "simulate", "supcon", "compose", "langeq"] {
            assert!(out.contains(sub), "{shell} lacks {sub}");
        }
    }
    let (code, _, err) = sctc(&["completions", "tcsh"], &root());
    assert_eq!(code, 2, "{err}");
}

#[test]
fn help_describes_every_argument_and_the_exit_codes() {
    for (cmd, wanted) in [
        (
            "supcon",
            &["The plant G, or the model file", "The specification H"][..],
        ),
        (
            "compose",
            &["The automata to compose", "Where to write the composition"][..],
        ),
        (
            "controllable",
            &[
                "The plant G (.gen, .cif or .wmod)",
                "The specification H (.gen, .cif or .wmod)",
            ][..],
        ),
        (
            "langeq",
            &["The first automaton A", "The second automaton B"][..],
        ),
        (
            "check",
            &[
                "Exit codes: 0 every check holds, 1 a check fails",
                "runs no simulation",
            ][..],
        ),
        (
            "build",
            &[
                "Exit codes: 0 every check holds",
                "also every `simulate` scenario",
            ][..],
        ),
    ] {
        let (code, out, _) = sctc(&[cmd, "--help"], &root());
        assert_eq!(code, 0);
        for w in wanted {
            assert!(out.contains(w), "`sctc {cmd} --help` lacks {w:?}:\n{out}");
        }
    }
}

#[test]
fn diagnostics_are_plain_when_not_on_a_terminal() {
    let (code, _, err) = sctc(
        &["check", "tests/it/errors/one_self_reference.sct"],
        &root(),
    );
    assert_eq!(code, 2);
    assert!(err.contains("`S` is used in its own definition"), "{err}");
    assert!(!err.contains('\x1b'), "{err:?}");
}

#[test]
fn an_empty_supervisor_exits_1() {
    let dir = scratch("empty_sup");
    let f = dir.join("e.sct");
    std::fs::write(
        &f,
        "controllable a; uncontrollable u;
         plant G { initial 0; marked 1; 0 -a-> 1; 1 -u-> 2; }
         spec H2 { initial 0; marked 1; 0 -a-> 1; }
         supervisor SUP = supcon(G, H2);
         check nonblocking(SUP || G);",
    )
    .unwrap();
    let (code, out, _) = sctc(&["check", f.to_str().unwrap()], &root());
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("FAIL") && out.contains("supcon(G, H2) is not empty"),
        "{out}"
    );
}

#[test]
fn simulate_arguments_are_checked() {
    let dir = scratch("sim_args");
    let out = dir.join("o");
    let o = out.to_str().unwrap();
    let spec = "specs/formation.sct";
    // An angle without its unit is refused (it used to mean radians).
    let (code, _, err) = sctc(&["simulate", spec, "--start", "17@15", "-o", o], &root());
    assert_eq!(code, 2);
    assert!(err.contains("the angle `15` needs its unit"), "{err}");
    // A plant is not a supervisor; H is a specification shown controllable.
    for (supervisor, why) in [
        ("G", "`G` is a plant, so it cannot drive a simulation"),
        ("G_cl", "`G_cl` is an automaton that is not a supervisor"),
    ] {
        let (code, _, err) = sctc(
            &[
                "simulate",
                spec,
                "--start",
                "17@15deg",
                "--supervisor",
                supervisor,
                "-o",
                o,
            ],
            &root(),
        );
        assert_eq!(code, 2);
        assert!(err.contains(why), "{err}");
    }
    // The run's name is a folder name and must not hide a declared scenario.
    let (code, _, err) = sctc(
        &[
            "simulate", spec, "--start", "17@15deg", "--name", "../up", "-o", o,
        ],
        &root(),
    );
    assert_eq!(code, 2);
    assert!(err.contains("may only use letters, digits"), "{err}");
    let (code, _, err) = sctc(
        &[
            "simulate", spec, "--start", "17@15deg", "--name", "fig23", "-o", o,
        ],
        &root(),
    );
    assert_eq!(code, 2);
    assert!(err.contains("like a declared scenario"), "{err}");
    assert!(!out.exists(), "nothing is written on bad arguments");
    // A good ad-hoc run echoes its start in degrees with its region.
    let (code, text, err) = sctc(
        &[
            "simulate",
            spec,
            "--start",
            "17@15deg",
            "--name",
            "far",
            "--duration",
            "60",
            "--supervisor",
            "H",
            "-o",
            o,
        ],
        &root(),
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("far starts at 17.000 @ 15.00deg = (16.421, 4.400) in R[4,1]"),
        "{text}"
    );
}
