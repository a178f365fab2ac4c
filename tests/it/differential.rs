//! Differential tests: hundreds of random plant/specification pairs from
//! fixed seeds, solved by libFAUDES (through `tests/faudes/oracle.py`) and by
//! sctc. Supervisors and compositions must have the same generated and
//! marked languages (decided by libFAUDES and by `des::language`), and the
//! controllability and nonblocking verdicts must agree.
//!
//! All Python work happens in two processes (one batch of libFAUDES
//! computations, one batch of language comparisons), so the test is not
//! dominated by interpreter start-up.

use crate::oracle;
use sctc::des::random::{InstanceParams, RandomParams, random_instance};
use sctc::des::{self, Automaton, Relation};
use sctc::faudes::write_gen;

/// Small instances (up to 7 plant states), then medium ones (up to 40).
const SMALL: u64 = 300;
const INSTANCES: u64 = SMALL + 60;

/// The shape of instance `seed`: small automata, with the knobs varied
/// across seeds so that every kind of instance occurs.
fn params(seed: u64) -> InstanceParams {
    if seed >= SMALL {
        return medium(seed);
    }
    InstanceParams {
        events: 2 + (seed % 4) as usize,
        controllable: [0.4, 0.6, 0.8][(seed % 3) as usize],
        spec_alphabet: if seed.is_multiple_of(4) { 0.6 } else { 1.0 },
        plant: RandomParams {
            states: 2 + (seed % 6) as usize,
            density: [0.2, 0.35, 0.5][(seed / 3 % 3) as usize],
            marked: [0.3, 0.6][(seed / 2 % 2) as usize],
            unreachable: seed.is_multiple_of(5) as usize,
            blocking: (seed % 3 == 1) as usize,
            named_states: seed.is_multiple_of(7),
            initial_states: if seed % 10 == 3 { 2 } else { 1 },
            nondeterminism: 0.0,
        },
        spec: RandomParams {
            states: 1 + (seed / 5 % 4) as usize,
            density: [0.5, 0.7, 0.9][(seed / 7 % 3) as usize],
            marked: [0.5, 0.8][(seed / 11 % 2) as usize],
            unreachable: 0,
            blocking: (seed % 12 == 2) as usize,
            named_states: seed % 5 == 1,
            initial_states: if seed % 10 == 8 { 2 } else { 1 },
            nondeterminism: 0.0,
        },
    }
}

/// Medium instances: larger plants and specifications with more events, so
/// that the fixpoint of supcon runs several rounds.
fn medium(seed: u64) -> InstanceParams {
    InstanceParams {
        events: 4 + (seed % 3) as usize,
        controllable: [0.5, 0.7][(seed % 2) as usize],
        spec_alphabet: if seed.is_multiple_of(3) { 0.7 } else { 1.0 },
        plant: RandomParams {
            states: 10 + (seed % 31) as usize,
            density: [0.15, 0.25][(seed / 2 % 2) as usize],
            marked: 0.3,
            unreachable: (seed % 4 == 1) as usize * 3,
            blocking: (seed % 4 == 2) as usize * 2,
            named_states: seed.is_multiple_of(5),
            initial_states: 1,
            nondeterminism: 0.0,
        },
        spec: RandomParams {
            states: 3 + (seed % 6) as usize,
            density: [0.6, 0.8][(seed / 3 % 2) as usize],
            marked: 0.6,
            unreachable: 0,
            blocking: 0,
            named_states: false,
            initial_states: 1,
            nondeterminism: 0.0,
        },
    }
}

#[test]
fn supcon_parallel_and_verdicts_agree_with_libfaudes() {
    let dir = oracle::scratch("differential");
    let mut instances = Vec::new();
    let mut cmds = Vec::new();
    for seed in 0..INSTANCES {
        let (plant, spec) = random_instance(seed, &params(seed));
        let pp = dir.join(format!("{seed}.plant.gen"));
        let sp = dir.join(format!("{seed}.spec.gen"));
        std::fs::write(&pp, write_gen(&plant)).unwrap();
        std::fs::write(&sp, write_gen(&spec)).unwrap();
        let sup = dir.join(format!("{seed}.supcon.faudes.gen"));
        let par = dir.join(format!("{seed}.parallel.faudes.gen"));
        cmds.extend(verdict_commands(&pp, &sp, &sup, &par));
        instances.push((seed, plant, spec, sup, par, pp, sp));
    }
    let answers = oracle::batch(&dir, &cmds);

    let mut failures = Vec::new();
    let mut compare = Vec::new();
    let mut empty_supervisors = 0;
    let mut controllable = 0;
    let mut nonblocking = 0;
    for (k, (seed, plant, spec, sup_path, par_path, pp, sp)) in instances.iter().enumerate() {
        let get = |i: usize| {
            answers[4 * k + i]
                .clone()
                .unwrap_or_else(|e| panic!("seed {seed}: libFAUDES failed: {e}"))
        };
        let (_, _, ctrl, nb) = (get(0), get(1), get(2), get(3));

        let ours = des::supcon(plant, spec).expect("supcon").supervisor;
        let theirs = oracle::read_gen(sup_path);
        if theirs.num_states() == 0 {
            empty_supervisors += 1;
        }
        let ours_par = des::parallel(plant, spec);
        let theirs_par = oracle::read_gen(par_path);

        let rel = des::compare(&ours, &theirs);
        if rel.generated != Relation::Equal || rel.marked != Relation::Equal {
            failures.push(format!(
                "seed {seed}: supcon differs (sctc vs libFAUDES): L {:?}, Lm {:?}\nplant {}\nspec {}",
                rel.generated,
                rel.marked,
                pp.display(),
                sp.display()
            ));
        }
        let rel = des::compare(&ours_par, &theirs_par);
        if rel.generated != Relation::Equal || rel.marked != Relation::Equal {
            failures.push(format!(
                "seed {seed}: parallel differs: L {:?}, Lm {:?}",
                rel.generated, rel.marked
            ));
        }
        if (ours_par.num_states(), ours_par.num_transitions())
            != (theirs_par.num_states(), theirs_par.num_transitions())
        {
            failures.push(format!(
                "seed {seed}: parallel sizes differ: sctc {}/{}, libFAUDES {}/{}",
                ours_par.num_states(),
                ours_par.num_transitions(),
                theirs_par.num_states(),
                theirs_par.num_transitions()
            ));
        }
        let our_ctrl = des::is_controllable(plant, spec)
            .expect("controllable")
            .controllable;
        controllable += our_ctrl as usize;
        if serde_json::Value::Bool(our_ctrl) != ctrl {
            failures.push(format!(
                "seed {seed}: controllability: sctc {our_ctrl}, libFAUDES {ctrl}"
            ));
        }
        let our_nb = des::is_nonblocking(plant).nonblocking;
        nonblocking += our_nb as usize;
        if serde_json::Value::Bool(our_nb) != nb {
            failures.push(format!(
                "seed {seed}: nonblocking: sctc {our_nb}, libFAUDES {nb}"
            ));
        }

        // Have libFAUDES compare languages too, on sctc's results.
        let ours_sup_path = dir.join(format!("{seed}.supcon.sctc.gen"));
        let ours_par_path = dir.join(format!("{seed}.parallel.sctc.gen"));
        std::fs::write(&ours_sup_path, write_gen(&ours)).unwrap();
        std::fs::write(&ours_par_path, write_gen(&ours_par)).unwrap();
        compare.push(vec![
            "langeq".into(),
            oracle::arg(sup_path),
            oracle::arg(&ours_sup_path),
        ]);
        compare.push(vec![
            "langeq".into(),
            oracle::arg(par_path),
            oracle::arg(&ours_par_path),
        ]);
    }
    for (k, answer) in oracle::batch(&dir, &compare).into_iter().enumerate() {
        let v = answer.unwrap_or_else(|e| panic!("libFAUDES langeq failed: {e}"));
        if v["generated"] != true || v["marked"] != true {
            let what = if k % 2 == 0 { "supcon" } else { "parallel" };
            failures.push(format!(
                "seed {}: {what} languages differ according to libFAUDES: {v}",
                k / 2
            ));
        }
    }
    // The instances must exercise both outcomes of every question.
    let n = INSTANCES as usize;
    for (what, count) in [
        ("supervisors are empty", empty_supervisors),
        ("specifications are controllable", controllable),
        ("plants are nonblocking", nonblocking),
    ] {
        assert!(
            count > n / 10 && count < n - n / 10,
            "{count} of {n} {what}; tune the generator so both outcomes occur"
        );
    }
    assert_agrees(&failures);
}

/// Random single automata for the reachability, determinisation and
/// minimisation comparisons: nondeterministic, with several initial states
/// or none, unreachable and blocking parts, depending on the seed.
fn single(seed: u64) -> Automaton {
    use sctc::des::random::{SplitMix64, random_alphabet, random_automaton};
    let mut rng = SplitMix64::new(0x5eed_0000 + seed);
    let alphabet = random_alphabet(&mut rng, 2 + (seed % 3) as usize, 0.5);
    let params = RandomParams {
        states: 2 + (seed % 7) as usize,
        density: [0.3, 0.5, 0.7][(seed % 3) as usize],
        marked: [0.2, 0.5][(seed / 3 % 2) as usize],
        unreachable: (seed % 4 == 1) as usize * 2,
        blocking: (seed % 5 == 2) as usize * 2,
        named_states: seed.is_multiple_of(6),
        // Seeds 4 mod 11 have no initial state (the empty language).
        initial_states: if seed % 11 == 4 {
            0
        } else {
            1 + (seed % 4 == 3) as usize
        },
        nondeterminism: [0.0, 0.3, 0.6][(seed / 2 % 3) as usize],
    };
    random_automaton(&mut rng, &format!("g{seed}"), &alphabet, &params)
}

#[test]
fn trim_determinize_and_minimize_agree_with_libfaudes() {
    let dir = oracle::scratch("differential_single");
    let n = 200u64;
    let ops = ["trim", "accessible", "deterministic", "statemin"];
    let mut cmds = Vec::new();
    let mut automata = Vec::new();
    for seed in 0..n {
        let g = single(seed);
        let p = dir.join(format!("{seed}.gen"));
        std::fs::write(&p, write_gen(&g)).unwrap();
        for op in ops {
            let out = dir.join(format!("{seed}.{op}.faudes.gen"));
            cmds.push(vec![op.to_string(), oracle::arg(&p), oracle::arg(&out)]);
        }
        automata.push(g);
    }
    let answers = oracle::batch(&dir, &cmds);
    let mut failures = Vec::new();
    let mut nondeterministic = 0;
    for (k, g) in automata.iter().enumerate() {
        let seed = k as u64;
        nondeterministic += !g.is_language_deterministic() as usize;
        let ours = [
            des::trim(g),
            des::accessible(g),
            des::accessible(&des::determinize(g)),
            des::minimize(g),
        ];
        for (i, op) in ops.iter().enumerate() {
            answers[ops.len() * k + i]
                .as_ref()
                .unwrap_or_else(|e| panic!("seed {seed}: libFAUDES {op} failed: {e}"));
            let theirs = oracle::read_gen(&dir.join(format!("{seed}.{op}.faudes.gen")));
            let size = |a: &Automaton| (a.num_states(), a.num_transitions());
            if size(&ours[i]) != size(&theirs) {
                failures.push(format!(
                    "seed {seed}: {op}: sctc {:?}, libFAUDES {:?} (states, transitions)",
                    size(&ours[i]),
                    size(&theirs)
                ));
            }
            let rel = des::compare(&ours[i], &theirs);
            if rel.generated != Relation::Equal || rel.marked != Relation::Equal {
                failures.push(format!(
                    "seed {seed}: {op}: languages differ: L {:?}, Lm {:?}",
                    rel.generated, rel.marked
                ));
            }
        }
        // Minimisation must keep both languages of its input.
        let rel = des::compare(&ours[3], g);
        if rel.generated != Relation::Equal || rel.marked != Relation::Equal {
            failures.push(format!("seed {seed}: minimize changed the languages"));
        }
    }
    assert!(
        nondeterministic > 40,
        "only {nondeterministic} nondeterministic inputs"
    );
    assert_agrees(&failures);
}

/// Language equality on random pairs where one side or both often have no
/// initial state (the empty language): sctc's verdicts must be libFAUDES'.
#[test]
fn langeq_agrees_with_libfaudes_with_and_without_initial_states() {
    use sctc::des::random::{SplitMix64, random_alphabet, random_automaton};
    let dir = oracle::scratch("differential_langeq");
    let n = 300u64;
    let mut pairs = Vec::new();
    let mut cmds = Vec::new();
    for seed in 0..n {
        let mut rng = SplitMix64::new(0x1a4e_0000 + seed);
        let alphabet = random_alphabet(&mut rng, 1 + (seed % 3) as usize, 0.5);
        let side = |rng: &mut SplitMix64, name: &str, initial: usize| {
            let params = RandomParams {
                states: 1 + (rng.below(3) as usize),
                density: 0.4,
                marked: 0.5,
                initial_states: initial,
                ..RandomParams::default()
            };
            random_automaton(rng, name, &alphabet, &params)
        };
        // Seeds cycle through: A without, B without, both without, neither.
        let a = side(&mut rng, "A", (seed % 4 == 1 || seed % 4 == 3) as usize);
        let b = side(&mut rng, "B", (seed % 4 == 0 || seed % 4 == 3) as usize);
        let (pa, pb) = (
            dir.join(format!("{seed}.a.gen")),
            dir.join(format!("{seed}.b.gen")),
        );
        std::fs::write(&pa, write_gen(&a)).unwrap();
        std::fs::write(&pb, write_gen(&b)).unwrap();
        cmds.push(vec!["langeq".into(), oracle::arg(&pa), oracle::arg(&pb)]);
        pairs.push((seed, a, b));
    }
    let mut failures = Vec::new();
    let mut unequal = 0;
    for ((seed, a, b), answer) in pairs.iter().zip(oracle::batch(&dir, &cmds)) {
        let v = answer.unwrap_or_else(|e| panic!("seed {seed}: libFAUDES langeq failed: {e}"));
        let r = des::compare(a, b);
        let ours = (r.generated == Relation::Equal, r.marked == Relation::Equal);
        unequal += !ours.0 as usize;
        if serde_json::json!({"generated": ours.0, "marked": ours.1}) != v {
            failures.push(format!("seed {seed}: sctc {r:?}, libFAUDES {v}"));
        }
    }
    assert!(unequal > 50, "only {unequal} unequal pairs");
    assert_agrees(&failures);
}

/// Nondeterministic plants and specifications (a second target on some
/// transitions, sometimes several initial states), read back from `.gen`
/// files as the commands read them: every command's answer must be the
/// language answer libFAUDES gives (on Deterministic() where its algorithm
/// demands a deterministic generator).
#[test]
fn nondeterministic_inputs_get_their_language_meaning() {
    use sctc::des::Limits;
    use sctc::diagnostics::SourceFile;
    let dir = oracle::scratch("differential_nondeterministic");
    let n = 80u64;
    let mut cmds = Vec::new();
    let mut cases = Vec::new();
    for seed in 0..n {
        let mut p = params(seed);
        p.plant.nondeterminism = [0.2, 0.4][(seed % 2) as usize];
        p.spec.nondeterminism = if seed % 3 == 0 { 0.0 } else { 0.3 };
        p.plant.initial_states = 1 + (seed % 5 == 2) as usize;
        let (plant, spec) = random_instance(0x0dfa_0000 + seed, &p);
        let pp = dir.join(format!("{seed}.plant.gen"));
        let sp = dir.join(format!("{seed}.spec.gen"));
        std::fs::write(&pp, write_gen(&plant)).unwrap();
        std::fs::write(&sp, write_gen(&spec)).unwrap();
        let read = |path: &std::path::Path| {
            let f = SourceFile::new(
                path.display().to_string(),
                std::fs::read_to_string(path).unwrap(),
            );
            sctc::faudes::parse_gen(&f).unwrap_or_else(|d| panic!("{}", d.render()))
        };
        let (plant, spec) = (read(&pp), read(&sp));
        let sup = dir.join(format!("{seed}.supcon.faudes.gen"));
        let par = dir.join(format!("{seed}.parallel.faudes.gen"));
        cmds.extend(verdict_commands(&pp, &sp, &sup, &par));
        cmds.push(vec!["langeq".into(), oracle::arg(&pp), oracle::arg(&sp)]);
        cases.push((seed, plant, spec, sup, par));
    }
    let answers = oracle::batch(&dir, &cmds);
    let mut failures = Vec::new();
    let mut nondeterministic = 0;
    let l = Limits::NONE;
    for (k, (seed, plant, spec, sup, par)) in cases.iter().enumerate() {
        let get = |i: usize| {
            answers[5 * k + i]
                .clone()
                .unwrap_or_else(|e| panic!("seed {seed}: libFAUDES failed: {e}"))
        };
        nondeterministic += !plant.is_deterministic() as usize;
        let info = sctc::commands::info(plant);
        assert_eq!(
            info.json["deterministic"],
            plant.is_language_deterministic(),
            "seed {seed}"
        );
        let ours_sup = sctc::commands::supcon(plant, spec, &l)
            .unwrap()
            .automaton
            .unwrap();
        let ours_par = sctc::commands::compose(&[plant.clone(), spec.clone()], &l)
            .unwrap()
            .automaton
            .unwrap();
        for (what, ours, theirs) in [("supcon", &ours_sup, sup), ("parallel", &ours_par, par)] {
            let rel = des::compare(ours, &oracle::read_gen(theirs));
            if rel.generated != Relation::Equal || rel.marked != Relation::Equal {
                failures.push(format!(
                    "seed {seed}: {what}: L {:?}, Lm {:?}",
                    rel.generated, rel.marked
                ));
            }
        }
        let verdicts = [
            (
                "controllable",
                sctc::commands::controllable(plant, spec, &l).unwrap().holds,
                get(2),
            ),
            (
                "nonblocking",
                sctc::commands::nonblocking(plant, &l).unwrap().holds,
                get(3),
            ),
        ];
        for (what, ours, theirs) in verdicts {
            if serde_json::Value::Bool(ours) != theirs {
                failures.push(format!(
                    "seed {seed}: {what}: sctc {ours}, libFAUDES {theirs}"
                ));
            }
        }
        let r = des::compare(plant, spec);
        let ours = serde_json::json!({
            "generated": r.generated == Relation::Equal,
            "marked": r.marked == Relation::Equal,
        });
        if ours != get(4) {
            failures.push(format!(
                "seed {seed}: langeq: sctc {ours}, libFAUDES {}",
                get(4)
            ));
        }
    }
    assert!(
        nondeterministic > n as usize / 2,
        "only {nondeterministic} nondeterministic plants"
    );
    assert_agrees(&failures);
}

/// Fails with every disagreement with libFAUDES listed, one a line.
fn assert_agrees(failures: &[String]) {
    assert!(
        failures.is_empty(),
        "{} disagreements:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The oracle's four commands on one plant/spec pair, in the order the
/// answers are read: supcon (written to `sup`), parallel (to `par`),
/// controllable, nonblocking.
fn verdict_commands(
    pp: &std::path::Path,
    sp: &std::path::Path,
    sup: &std::path::Path,
    par: &std::path::Path,
) -> [Vec<String>; 4] {
    [
        vec![
            "supcon".into(),
            oracle::arg(pp),
            oracle::arg(sp),
            oracle::arg(sup),
        ],
        vec![
            "parallel".into(),
            oracle::arg(pp),
            oracle::arg(sp),
            oracle::arg(par),
        ],
        vec!["controllable".into(), oracle::arg(pp), oracle::arg(sp)],
        vec!["nonblocking".into(), oracle::arg(pp)],
    ]
}
