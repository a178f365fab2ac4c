//! Robustness: random mutations of the spec files (byte deletions,
//! insertions, swaps, truncations) go through the parser and the elaborator.
//! Each must end in a diagnostic or a model, never a panic or a hang.

use proptest::prelude::*;
use sctc::diagnostics::SourceFile;

/// The spec files and the bad inputs of the error corpus, in a stable order.
/// The corpus, read once for all proptest cases.
fn cached_corpus() -> &'static [String] {
    static CORPUS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    CORPUS.get_or_init(corpus)
}

fn corpus() -> Vec<String> {
    let mut v = Vec::new();
    for dir in ["specs", "tests/it/errors", "tests/it/formations"] {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "sct"))
            .filter(|p| !crate::common::is_large_spec(p))
            .collect();
        files.sort();
        v.extend(
            files
                .into_iter()
                .map(|p| std::fs::read_to_string(p).unwrap()),
        );
    }
    v
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, u8),
    Swap(usize, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    // Bytes that matter to the grammar, plus a few arbitrary ones.
    let interesting = prop::sample::select(b"[]{}();,.-*>|@%/0123456789 \nabijRdO_=".to_vec());
    prop_oneof![
        (any::<usize>(), 1usize..8).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), interesting).prop_map(|(a, b)| Mutation::Insert(a, b)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut b = text.as_bytes().to_vec();
    for m in muts {
        let n = b.len().max(1);
        match *m {
            Mutation::Delete(a, k) => {
                let a = a % n;
                let e = (a + k).min(b.len());
                if a < e {
                    b.drain(a..e);
                }
            }
            Mutation::Insert(a, c) => b.insert(a % (b.len() + 1), c),
            Mutation::Swap(x, y) => {
                if !b.is_empty() {
                    let (x, y) = (x % b.len(), y % b.len());
                    b.swap(x, y);
                }
            }
            Mutation::Truncate(a) => b.truncate(a % n),
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn mutated_specs_never_panic(which in 0usize..64, muts in prop::collection::vec(mutation(), 1..6)) {
        let corpus = cached_corpus();
        let text = apply(&corpus[which % corpus.len()], &muts);
        let file = SourceFile::new("mutated.sct", text);
        match sctc::driver::check(&file) {
            Ok(_) => {}
            Err(ds) => {
                prop_assert!(!ds.is_empty());
                for d in &ds {
                    // Rendering must not panic either, and must name the file.
                    let r = d.render();
                    prop_assert!(r.contains("mutated.sct") || d.span.is_none(), "{}", r);
                }
            }
        }
    }
}

/// Deeply nested inputs (expressions, loops, automaton expressions) end in a
/// model or a diagnostic, not a stack overflow.
#[test]
fn deep_nesting_is_bounded() {
    let cases = |n: usize| {
        vec![
            format!("const n = 1{};", "+1".repeat(n)),
            format!("const n = {}1{};", "(".repeat(n), ")".repeat(n)),
            format!("const n = {}1;", "-".repeat(n)),
            format!(
                "controllable a; plant M {{ initial x; {}x -a-> x; }}",
                "for i in 1..1: ".repeat(n)
            ),
            format!(
                "controllable a; plant M {{ initial x; x -a-> x; }} automaton B = {}M{};",
                "trim(".repeat(n),
                ")".repeat(n)
            ),
        ]
    };
    for (n, ok) in [(900, true), (5000, false)] {
        for text in cases(n) {
            let file = SourceFile::new("deep.sct", text.clone());
            let r = sctc::driver::check(&file);
            assert_eq!(
                r.is_ok(),
                ok,
                "{}…: {:?}",
                &text[..40],
                r.err().map(|d| d[0].message.clone())
            );
        }
    }
}
