//! `sctc show`: an automaton of a .sct file or a .gen file as a
//! transition table, in text, JSON and CSV.

use std::path::PathBuf;

fn sctc(args: &[&str]) -> (i32, String, String) {
    crate::common::sctc(args, std::path::Path::new(env!("CARGO_MANIFEST_DIR")))
}

#[test]
fn text_table_of_a_spec_automaton() {
    let (code, out, err) = sctc(&["show", "specs/small_factory.sct", "SUPER"]);
    assert_eq!(code, 0, "{err}");
    insta::assert_snapshot!(out);
}

#[test]
fn json_and_csv_hold_every_transition() {
    let (code, json, _) = sctc(&["show", "specs/formation.sct", "G", "--format", "json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["name"], "G");
    assert_eq!(v["states"].as_array().unwrap().len(), 96);
    assert_eq!(v["transitions"].as_array().unwrap().len(), 264);
    let initial = v["states"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["initial"] == true)
        .count();
    assert_eq!(initial, 48);
    let (code, csv, _) = sctc(&["show", "specs/formation.sct", "G", "--format", "csv"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "source,event,controllable,target");
    assert_eq!(lines.len(), 265);
    // Names with commas are quoted.
    assert!(
        lines.contains(&"\"d[1,1]\",\"O[1,1]\",false,\"R[1,1]\""),
        "{csv}"
    );
}

#[test]
fn a_gen_file_is_shown_and_a_wrong_name_is_one_error() {
    let dir = std::env::temp_dir().join(format!("sctc-show-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (code, _, err) = sctc(&[
        "build",
        "specs/small_factory.sct",
        "-o",
        dir.to_str().unwrap(),
        "--renderer",
        "builtin",
    ]);
    assert_eq!(code, 0, "{err}");
    let gen_path: PathBuf = dir.join("SUPER.gen");
    let (code, from_gen, _) = sctc(&["show", gen_path.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(code, 0);
    let (_, from_spec, _) = sctc(&[
        "show",
        "specs/small_factory.sct",
        "SUPER",
        "--format",
        "csv",
    ]);
    assert_eq!(from_gen, from_spec);
    let (code, out, err) = sctc(&["show", "specs/small_factory.sct", "NOPE"]);
    assert_eq!((code, out.as_str()), (2, ""));
    assert!(
        err.contains("no automaton `NOPE`") && err.contains("SUPER"),
        "{err}"
    );
    let (code, _, err) = sctc(&["show", "specs/small_factory.sct"]);
    assert_eq!(code, 2);
    assert!(err.contains("which automaton?"), "{err}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..Default::default() })]
    /// `show` fuzzed: a spec or `.gen` file, a name that is an automaton's,
    /// a mangled one or none, any format and state limit. Every run ends in
    /// a table (exit 0) or one located error (exit 2), never a panic.
    #[test]
    fn show_never_panics(
        file in proptest::sample::select(vec![
            "specs/small_factory.sct",
            "specs/transfer_line.sct",
            "tests/it/formations/pair.sct",
            "tests/fixtures/small_factory/mach1.gen",
            "tests/models/small_factory.cif",
        ]),
        name in proptest::sample::select(vec![
            "", "SUPER", "G", "G_V", "S_mod_A", "M1", "SUPER[1]", "super", "G||H", "\u{1F600}", "-x",
        ]),
        cut in 0usize..4,
        format in proptest::sample::select(vec!["text", "json", "csv"]),
        limit in proptest::sample::select(vec!["0", "1", "50", "50000000"]),
    ) {
        let name: String = name.chars().take(name.chars().count().saturating_sub(cut).max(1)).collect();
        let mut args = vec!["show", file];
        if !name.is_empty() {
            args.push(&name);
        }
        args.extend(["--format", format, "--max-states", limit]);
        let (code, out, err) = sctc(&args);
        proptest::prop_assert!(code == 0 || code == 2, "{args:?}: exit {code}\n{err}");
        proptest::prop_assert!(!err.contains("panicked"), "{args:?}: {err}");
        if code == 2 {
            // One located error: on stderr, or as JSON on stdout. A usage
            // error (a name like `-x` read as an option) is clap's, on
            // stderr, before `--format` is known.
            let said = if format == "json" && !out.is_empty() { &out } else { &err };
            proptest::prop_assert!(said.to_lowercase().contains("error"), "{args:?}: {said}");
            proptest::prop_assert!(out.is_empty() || format == "json", "{args:?}: {out}");
        }
    }
}
