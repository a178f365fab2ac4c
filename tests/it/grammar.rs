//! Per-rule grammar tests: each input must be consumed whole by its rule.

use sctc::diagnostics::SourceFile;
use sctc::syntax::{Fragment, parse, parse_fragment};

#[test]
fn spec_files_parse() {
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/specs")).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let file = SourceFile::new(path.display().to_string(), text);
        if let Err(ds) = parse(&file) {
            panic!("{}", ds.iter().map(|d| d.render()).collect::<String>());
        }
    }
}
