//! The textbook examples of Wonham & Cai (Small Factory, Transfer Line),
//! hand-written as `.gen` fixtures under `tests/fixtures/`: libFAUDES and
//! sctc must both give the known state and transition counts, and the same
//! languages.

use crate::oracle;
use sctc::des::{self, Automaton, Relation};
use sctc::diagnostics::SourceFile;
use sctc::faudes::{parse_gen, write_gen};
use std::path::{Path, PathBuf};

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(rel)
}

fn load(rel: &str) -> Automaton {
    let p = fixture(rel);
    let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let f = SourceFile::new(rel, text);
    parse_gen(&f).unwrap_or_else(|d| panic!("{}", d.render()))
}

fn counts(v: &serde_json::Value) -> (u64, u64) {
    (
        v["states"].as_u64().unwrap(),
        v["transitions"].as_u64().unwrap(),
    )
}

struct Example {
    name: &'static str,
    plant: &'static [&'static str],
    spec: &'static [&'static str],
    plant_counts: (u64, u64),
    supcon_counts: (u64, u64),
}

const EXAMPLES: &[Example] = &[
    Example {
        name: "small_factory",
        plant: &["small_factory/mach1.gen", "small_factory/mach2.gen"],
        spec: &["small_factory/buf.gen", "small_factory/br.gen"],
        plant_counts: (9, 24),
        supcon_counts: (12, 24),
    },
    Example {
        name: "transfer_line",
        plant: &[
            "transfer_line/m1.gen",
            "transfer_line/m2.gen",
            "transfer_line/tu.gen",
        ],
        spec: &["transfer_line/b1.gen", "transfer_line/b2.gen"],
        plant_counts: (8, 28),
        supcon_counts: (28, 65),
    },
];

/// Composes the fixtures with libFAUDES, one `parallel` after another.
fn faudes_compose(dir: &Path, parts: &[&str], out: &str, cmds: &mut Vec<Vec<String>>) -> PathBuf {
    let mut acc = fixture(parts[0]);
    for (i, p) in parts[1..].iter().enumerate() {
        let next = dir.join(format!("{out}{i}.gen"));
        cmds.push(vec![
            "parallel".into(),
            oracle::arg(&acc),
            oracle::arg(&fixture(p)),
            oracle::arg(&next),
        ]);
        acc = next;
    }
    acc
}

#[test]
fn textbook_examples_in_libfaudes_and_sctc() {
    for ex in EXAMPLES {
        let dir = oracle::scratch(&format!("textbook_{}", ex.name));
        let mut cmds = Vec::new();
        let plant_path = faudes_compose(&dir, ex.plant, "plant", &mut cmds);
        let spec_path = faudes_compose(&dir, ex.spec, "spec", &mut cmds);
        let sup_path = dir.join("supcon.faudes.gen");
        let n_compose = cmds.len();
        cmds.push(vec![
            "supcon".into(),
            oracle::arg(&plant_path),
            oracle::arg(&spec_path),
            oracle::arg(&sup_path),
        ]);
        cmds.push(vec!["info".into(), oracle::arg(&plant_path)]);
        let answers = oracle::batch(&dir, &cmds);
        for a in &answers {
            a.as_ref().expect("libFAUDES command");
        }
        let faudes_plant = counts(answers[n_compose + 1].as_ref().unwrap());
        let faudes_sup = counts(answers[n_compose].as_ref().unwrap());
        assert_eq!(
            faudes_plant, ex.plant_counts,
            "{}: libFAUDES plant",
            ex.name
        );
        assert_eq!(
            faudes_sup, ex.supcon_counts,
            "{}: libFAUDES supcon",
            ex.name
        );

        // sctc on the same fixtures.
        let plants: Vec<Automaton> = ex.plant.iter().map(|p| load(p)).collect();
        let specs: Vec<Automaton> = ex.spec.iter().map(|p| load(p)).collect();
        let plant = des::parallel_all(&plants.iter().collect::<Vec<_>>());
        let spec = des::parallel_all(&specs.iter().collect::<Vec<_>>());
        let ours_plant = (plant.num_states() as u64, plant.num_transitions() as u64);
        assert_eq!(ours_plant, ex.plant_counts, "{}: sctc plant", ex.name);
        let sup = des::supcon(&plant, &spec).expect("supcon").supervisor;
        let ours_sup = (sup.num_states() as u64, sup.num_transitions() as u64);
        assert_eq!(ours_sup, ex.supcon_counts, "{}: sctc supcon", ex.name);

        // Same languages, decided by both libFAUDES and sctc.
        let ours_path = dir.join("supcon.sctc.gen");
        std::fs::write(&ours_path, write_gen(&sup)).unwrap();
        let eq = oracle::run(&["langeq", &oracle::arg(&sup_path), &oracle::arg(&ours_path)]);
        assert_eq!(eq["generated"], true, "{}: L differs (libFAUDES)", ex.name);
        assert_eq!(eq["marked"], true, "{}: Lm differs (libFAUDES)", ex.name);
        let text = std::fs::read_to_string(&sup_path).unwrap();
        let theirs = parse_gen(&SourceFile::new("supcon.faudes.gen", text)).expect("parse");
        let rel = des::compare(&sup, &theirs);
        assert_eq!(
            rel.generated,
            Relation::Equal,
            "{}: L differs (sctc)",
            ex.name
        );
        assert_eq!(
            rel.marked,
            Relation::Equal,
            "{}: Lm differs (sctc)",
            ex.name
        );
    }
}
