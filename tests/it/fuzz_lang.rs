//! Robustness: random mutations of the spec files (byte deletions,
//! insertions, swaps, truncations) go through the parser and the elaborator.
//! Each must end in a diagnostic or a model, never a panic or a hang.

use proptest::prelude::*;
use sctc::diagnostics::SourceFile;

fn corpus() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/specs");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "sct"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    v.sort();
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
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
    #[test]
    fn mutated_specs_never_panic(which in 0usize..16, muts in prop::collection::vec(mutation(), 1..6)) {
        let corpus = corpus();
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
