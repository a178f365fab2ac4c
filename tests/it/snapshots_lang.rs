//! Snapshot tests of the language pipeline. Every spec file in `specs/`
//! goes through parse, model, DOT and report, and every bad input in
//! `tests/it/errors/` is rendered as the user would see it (no colour).
//! Each snapshot records its input file in the description, so it reads on
//! its own.

use sctc::diagnostics::SourceFile;
use sctc::driver;
use sctc::emit::dot;
use std::path::Path;
use std::sync::Arc;

/// Elaborates a corpus file, its imports read from disk.
fn elaborate(
    file: &Arc<SourceFile>,
) -> Result<sctc::model::Model, Vec<sctc::diagnostics::Diagnostic>> {
    driver::elaborate_with(file, &Default::default(), &crate::common::disk_loader())
}

/// Checks a corpus file, its imports read from disk.
fn check(
    file: &Arc<SourceFile>,
) -> Result<driver::CheckReport, Vec<sctc::diagnostics::Diagnostic>> {
    driver::check_with(file, &Default::default(), &crate::common::disk_loader())
}

/// Reads a corpus file under a stable, machine-independent name.
fn load(path: &Path) -> Arc<SourceFile> {
    let text = std::fs::read_to_string(path).unwrap();
    let name = path
        .strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(path)
        .display()
        .to_string();
    SourceFile::new(name, text)
}

#[test]
fn spec_models() {
    insta::glob!("../../specs", "*.sct", |path| {
        if crate::common::is_large_spec(path) {
            return;
        }
        let file = load(path);
        let model = elaborate(&file)
            .unwrap_or_else(|ds| panic!("{}", ds.iter().map(|d| d.render()).collect::<String>()));
        insta::with_settings!({ description => file.text.clone(), omit_expression => true }, {
            insta::assert_snapshot!("model", driver::model_text(&model));
        });
    });
}

#[test]
fn spec_dot() {
    insta::glob!("../../specs", "*.sct", |path| {
        if crate::common::is_large_spec(path) {
            return;
        }
        let file = load(path);
        let model = elaborate(&file).unwrap();
        // The build's DOT: one palette for the whole model.
        let palette = sctc::emit::palette::Palette::new(
            model.automata.iter().map(|m| m.automaton.alphabet()),
        );
        let mut out = String::new();
        for m in &model.automata {
            out.push_str(&dot::to_dot_with(&m.automaton, &palette));
        }
        insta::with_settings!({ description => file.text.clone(), omit_expression => true }, {
            insta::assert_snapshot!("dot", out);
        });
    });
}

#[test]
fn spec_reports() {
    insta::glob!("../../specs", "*.sct", |path| {
        if crate::common::is_large_spec(path) {
            return;
        }
        let file = load(path);
        let report = check(&file).unwrap();
        let (summary, certificates, tables) = split_report(report);
        insta::with_settings!({ description => file.text.clone(), omit_expression => true }, {
            insta::assert_snapshot!("report", summary);
            if let Some(c) = certificates {
                insta::assert_snapshot!("certificates", c);
            }
            insta::assert_snapshot!("tables", tables);
        });
    });
}

/// A report in three snapshots, so that a change shows where it is and no
/// snapshot is a half-megabyte file: the report without its bulk (as
/// `report.json` writes it), the design's certificates (one compact JSON
/// line each) and the automata's transition tables (a compact JSON line per
/// automaton).
fn split_report(mut report: driver::CheckReport) -> (String, Option<String>, String) {
    let certificates = report.design.as_mut().map(|d| {
        std::mem::take(&mut d.certificates)
            .iter()
            .map(|c| format!("{}\n", serde_json::to_string(c).unwrap()))
            .collect()
    });
    let mut tables = String::new();
    for a in &mut report.automata {
        let t = std::mem::take(&mut a.transition_table);
        tables.push_str(&format!(
            "{}: {}\n",
            a.name,
            serde_json::to_string(&t).unwrap()
        ));
    }
    (report.to_json(), certificates, tables)
}

#[test]
fn error_messages() {
    insta::glob!("errors/*.sct", |path| {
        let file = load(path);
        let rendered = match check(&file) {
            Ok(_) => panic!("{} should be rejected", file.name),
            Err(ds) => ds.iter().map(|d| d.render()).collect::<Vec<_>>().join("\n"),
        };
        insta::with_settings!({ description => file.text.clone(), omit_expression => true }, {
            insta::assert_snapshot!(rendered);
        });
    });
}

#[test]
fn build_outputs_every_file_in_memory() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/small_factory.sct");
    let out = driver::build(&load(&path), &driver::BuildOptions::default()).unwrap();
    let names: Vec<&str> = out.files.keys().map(String::as_str).collect();
    for a in ["MACH1", "MACH2", "BUF", "BR", "FACT", "SPEC", "SUPER"] {
        assert!(names.contains(&format!("{a}.dot").as_str()), "{names:?}");
        let svg = String::from_utf8(out.files[&format!("{a}.svg")].clone()).unwrap();
        assert!(svg.contains("<svg"), "{a}.svg is not an SVG");
    }
    let report: serde_json::Value = serde_json::from_slice(&out.files["report.json"]).unwrap();
    let sup = report["automata"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["name"] == "SUPER")
        .unwrap();
    assert_eq!(
        (sup["states"].as_u64(), sup["transitions"].as_u64()),
        (Some(12), Some(24))
    );
}
