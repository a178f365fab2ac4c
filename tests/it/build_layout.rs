//! The build folder's file names: two declarations may never write the
//! same file, also where the file system ignores case; the spec is
//! rejected at the later declaration (exit 2, file:line:col).

use std::path::PathBuf;
use std::process::Command;

fn build(name: &str, spec: &str) -> (i32, String, PathBuf) {
    let d = std::env::temp_dir().join(format!("sctc-layout-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("spec.sct");
    std::fs::write(&file, spec).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_sctc"))
        .args(["build", file.to_str().unwrap(), "-o"])
        .arg(d.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    (o.status.code().unwrap_or(-1), err, d)
}

#[test]
fn names_differing_only_in_case_are_rejected_at_the_later_one() {
    let (code, err, d) = build(
        "case",
        "controllable a;\nplant G { initial 0; marked 0; 0 -a-> 0; }\nplant g { initial 0; marked 0; 0 -a-> 0; }\n",
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(
            "spec.sct:3:7: automaton `g` would write `g.dot`, which automaton `G` also writes"
        ),
        "{err}"
    );
    assert!(err.contains("same file where case is ignored"), "{err}");
    assert!(!d.join("out").exists(), "nothing may be written");
}

#[test]
fn an_automaton_may_not_take_a_scenario_plot_or_a_fixed_name() {
    let formation = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("specs/formation.sct"),
    )
    .unwrap();
    let spec = format!("{formation}\nplant fig23_trajectory = G;\n");
    let line = spec.lines().count();
    let (code, err, _) = build("plot", &spec);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!(":{line}:7: automaton `fig23_trajectory` would write `fig23_trajectory.svg`, which scenario `fig23` also writes")),
        "{err}"
    );
    let (code, err, _) = build(
        "fixed",
        "controllable a;\nplant Design { initial 0; marked 0; 0 -a-> 0; }\n",
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("spec.sct:2:7: automaton `Design` would write `Design.svg`, which sctc itself also writes"), "{err}");
}
