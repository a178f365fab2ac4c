//! Every `.sct` snippet of the documentation parses: each fenced block of
//! README.md and docs/*.md that is `.sct` text (tagged `sct`, or untagged
//! and starting with a statement of the language) goes through the parser.
//! Blocks tagged `sct` are whole files and are also elaborated, in
//! tests/it/imports.rs; the others are fragments (a formation without its
//! partitions), so they are parsed, not elaborated.

use sctc::diagnostics::SourceFile;
use std::path::Path;

/// The first words of the language's statements.
const STATEMENTS: &[&str] = &[
    "controllable",
    "uncontrollable",
    "plant",
    "spec",
    "supervisor",
    "automaton",
    "partition",
    "bound",
    "controller",
    "formation",
    "follower",
    "check",
    "simulate",
    "const",
    "import",
    "leader",
    "for",
];

/// The fenced blocks of `text` that are `.sct`: (line of the fence, text).
fn sct_blocks(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut lines = text.lines().enumerate();
    while let Some((n, line)) = lines.next() {
        let Some(tag) = line.trim_start().strip_prefix("```") else {
            continue;
        };
        let tag = tag.trim().to_string();
        let mut body = String::new();
        for (_, l) in lines.by_ref() {
            if l.trim_start().starts_with("```") {
                break;
            }
            body.push_str(l);
            body.push('\n');
        }
        let first = body
            .lines()
            .map(str::trim)
            .find(|l| !l.is_empty() && !l.starts_with("//"))
            .unwrap_or("");
        let word = first
            .split(|c: char| !c.is_ascii_alphanumeric() && c != '_')
            .next()
            .unwrap_or("");
        if tag == "sct" || (tag.is_empty() && STATEMENTS.contains(&word)) {
            out.push((n + 1, body));
        }
    }
    out
}

#[test]
fn every_sct_snippet_of_the_docs_parses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    let mut checked = 0;
    let mut failures = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        for (line, body) in sct_blocks(&text) {
            let name = format!("{}:{line}", path.strip_prefix(root).unwrap().display());
            let f = SourceFile::new(&name, body.clone());
            if let Err(ds) = sctc::syntax::parse(&f) {
                failures.push(format!(
                    "{name}:\n{}",
                    ds.iter().map(|d| d.render()).collect::<String>()
                ));
            }
            checked += 1;
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // language.md, formation.md and README hold a dozen or more.
    assert!(checked >= 8, "only {checked} snippets found");
}

#[test]
fn the_language_table_examples_parse() {
    // docs/language.md's tables show declarations inline: each `partition`,
    // `bound` and `controller` example in backquotes is a statement.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("docs/language.md")).unwrap();
    let mut checked = 0;
    for (n, line) in text.lines().enumerate() {
        if !line.starts_with('|') {
            continue;
        }
        for span in line.split('`').skip(1).step_by(2) {
            let word = span.split_whitespace().next().unwrap_or("");
            if !["partition", "bound"].contains(&word) || !span.trim_end().ends_with(['}', ';']) {
                continue;
            }
            // A table cell escapes `|` as `\|`, also inside code.
            let f = SourceFile::new(
                format!("docs/language.md:{}", n + 1),
                span.replace("\\|", "|"),
            );
            if let Err(ds) = sctc::syntax::parse(&f) {
                panic!("{}", ds.iter().map(|d| d.render()).collect::<String>());
            }
            checked += 1;
        }
    }
    assert!(checked >= 2, "only {checked} table examples found");
}
