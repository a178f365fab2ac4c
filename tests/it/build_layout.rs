//! The build folder's file names: two declarations may never write the
//! same file, also where the file system ignores case; the spec is
//! rejected at the later declaration (exit 2, file:line:col).

use std::path::PathBuf;

fn build(name: &str, spec: &str) -> (i32, String, PathBuf) {
    let d = std::env::temp_dir().join(format!("sctc-layout-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let file = d.join("spec.sct");
    std::fs::write(&file, spec).unwrap();
    let o = crate::common::sctc_command()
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

/// A default build writes the `.dot` and `.gen` files of the automata up to
/// the file limit only, says which it held back and how to get them, and
/// every `.dot` it writes is the whole graph; with no limit every automaton
/// has both.
#[test]
fn a_build_holds_back_the_files_of_large_automata_and_says_how_to_get_them() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/formations/pair.sct");
    let file =
        sctc::diagnostics::SourceFile::new("pair.sct", std::fs::read_to_string(path).unwrap());
    let options = |file_limit| sctc::driver::BuildOptions {
        svg: false,
        file_limit,
        ..Default::default()
    };
    // pair.sct: G_V 1 021 states, H_V, S_mono and S_mod 764, the modules 43 and 888.
    let small = sctc::driver::build(&file, &options(800)).unwrap();
    let model = sctc::driver::elaborate(&file).unwrap();
    let mut held = Vec::new();
    for m in &model.automata {
        let n = m.automaton.num_states();
        let has = |ext: &str| small.files.contains_key(&format!("{}.{ext}", m.name));
        assert_eq!(has("dot"), n <= 800, "{}", m.name);
        assert_eq!(has("gen"), n <= 800, "{}", m.name);
        if n > 800 {
            held.push(m.name.clone());
        } else {
            // The whole graph: a node statement per state.
            let dot = String::from_utf8(small.files[&format!("{}.dot", m.name)].clone()).unwrap();
            let nodes = (0..n)
                .filter(|k| dot.contains(&format!("s{k}[label=")))
                .count();
            assert_eq!(nodes, n, "{}.dot", m.name);
        }
    }
    assert_eq!(held, ["G_V", "S_mod_AB"]);
    let note = small
        .report
        .notes
        .iter()
        .find(|n| n.starts_with("no .dot or .gen written for"))
        .expect("a note on the files held back");
    assert!(
        note.contains("G_V (1021 states)")
            && note.contains("--all-automata")
            && note.contains("sctc show"),
        "{note}"
    );
    let all = sctc::driver::build(&file, &options(usize::MAX)).unwrap();
    for m in &model.automata {
        assert!(
            all.files.contains_key(&format!("{}.gen", m.name)),
            "{}",
            m.name
        );
        assert!(
            all.files.contains_key(&format!("{}.dot", m.name)),
            "{}",
            m.name
        );
    }
    assert!(
        !all.report
            .notes
            .iter()
            .any(|n| n.starts_with("no .dot or .gen"))
    );
}
