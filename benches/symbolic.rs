//! Benchmark: the symbolic engine (`sctc::symbolic`) beside the explicit
//! one where the explicit one fits (docs/benchmarks.md, "Symbolic engine").
//!
//! Rows: formations of 3, 4 and 5 followers (monolithic supervisor:
//! encode, synthesise, verify), and random compositions of 10–40 automata
//! whose product exceeds 10^9 states. Time is wall-clock in this process;
//! memory is the process's peak resident set (VmHWM, which includes the
//! decision-diagram manager's own allocations) read after each row, so a
//! row's figure is the peak so far; rows run from small to large.

use sctc::des::random::{self, RandomEvent, RandomParams, SplitMix64};
use sctc::des::{self, Automaton};
use sctc::formation::{self, FormationModel};
use sctc::symbolic::{Options, Problem, System};
use std::time::Instant;

/// The formation of a spec file, elaborated by the library.
/// The formation of a spec file, elaborated without its supervisors,
/// checks and scenarios: formation4.sct and formation5.sct declare theirs
/// on the symbolic engine, whose elaboration (synthesis, ranks, every
/// check) would run before the measurement and take minutes.
fn spec_model(file: &str) -> std::sync::Arc<FormationModel> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let mut text = std::fs::read_to_string(&path).expect("spec file");
    if let Some(at) = text.find("\nsupervisor ") {
        text.truncate(at + 1);
    }
    let src = sctc::diagnostics::SourceFile::new(file, text);
    let model = sctc::driver::elaborate(&src).unwrap_or_else(|d| panic!("{file}: {d:?}"));
    model.formations[0].model.clone()
}

fn peak_rss_mb() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<f64>().ok())
        .map_or(f64::NAN, |k| k / 1024.0)
}

/// A random production line: `n` machines and `n - 1` buffers, the
/// transfer line's shape with random parts. Machine k is a random automaton
/// (`des::random`, 3 states) over its own events: start `a{k}` and repair
/// `c{k}` (controllable), finish `b{k}` (uncontrollable), with a repair
/// `c{k}` back to its (marked) initial state from every state that lacks one. Buffer k is a
/// random 3-state requirement over `b{k}` (machine k puts a part in) and
/// `a{k+1}` (machine k + 1 takes one), so requirements couple neighbours
/// only and plants share no event.
fn chain(n: usize, seed: u64) -> (Vec<Automaton>, Vec<Automaton>) {
    let mut rng = SplitMix64::new(seed);
    let ev = |name: String, controllable: bool| RandomEvent { name, controllable };
    let events: Vec<Vec<RandomEvent>> = (0..n)
        .map(|k| {
            vec![
                ev(format!("a{k}"), true),
                ev(format!("b{k}"), false),
                ev(format!("c{k}"), true),
            ]
        })
        .collect();
    let pp = RandomParams {
        states: 3,
        density: 0.5,
        marked: 0.5,
        ..RandomParams::default()
    };
    let rp = RandomParams {
        states: 3,
        density: 0.6,
        marked: 0.5,
        ..RandomParams::default()
    };
    let plants = (0..n)
        .map(|k| {
            with_reset(
                &random::random_automaton(&mut rng, &format!("M{k}"), &events[k], &pp),
                &format!("c{k}"),
            )
        })
        .collect();
    let reqs = (0..n.saturating_sub(1))
        .map(|k| {
            let alpha = vec![events[k][0].clone(), events[k + 1][0].clone()];
            let b = random::random_automaton(&mut rng, &format!("B{k}"), &alpha, &rp);
            marked_initial(&b)
        })
        .collect();
    (plants, reqs)
}

/// `a` with its initial state marked and a transition on `reset` from every
/// state without one back to it: every state can reach a marked state under
/// control, as a machine that can always be repaired.
fn with_reset(a: &Automaton, reset: &str) -> Automaton {
    let init = a.initial()[0];
    let r = a
        .alphabet()
        .get(reset)
        .expect("the machine has its reset event");
    let mut b = des::AutomatonBuilder::from_parts(
        a.name.clone(),
        a.alphabet().clone(),
        Vec::new(),
        a.num_states(),
    );
    for (x, e, y) in a.transitions() {
        b.add_transition(x, e, y);
    }
    for x in 0..a.num_states() as u32 {
        if a.successor(x, r).is_none() {
            b.add_transition(x, r, init);
        }
        if a.is_marked(x) || x == init {
            b.set_marked(x);
        }
    }
    b.set_initial(init);
    b.build()
}

fn marked_initial(a: &Automaton) -> Automaton {
    let mut b = des::AutomatonBuilder::from_parts(
        a.name.clone(),
        a.alphabet().clone(),
        Vec::new(),
        a.num_states(),
    );
    for (x, e, y) in a.transitions() {
        b.add_transition(x, e, y);
    }
    for x in a.marked_states().chain(a.initial().iter().copied()) {
        b.set_marked(x);
    }
    b.set_initial(a.initial()[0]);
    b.build()
}

/// Seeds per size; the table shows the median time and each seed's
/// supervisor states.
const SEEDS: u64 = 3;

fn compositions(sizes: &[usize]) {
    println!(
        "| automata | product bound (median) | product reachable (median) | supervisor states per seed | peak nodes (max) | symbolic s (median) | growth | explicit supcon s (median) | explicit states per seed |"
    );
    println!("|---:|---:|---:|---|---:|---:|---:|---:|---|");
    let mut last: Option<f64> = None;
    for &n in sizes {
        let mut rows = Vec::new();
        for seed in 0..SEEDS {
            let (plants, reqs) = chain(n, 1000 * n as u64 + seed);
            let p: Vec<&Automaton> = plants.iter().collect();
            let r: Vec<&Automaton> = reqs.iter().collect();
            let problem = Problem::new(&p, &r);
            let t = Instant::now();
            let sys = System::new(&problem, Options::default()).expect("encode");
            let sup = sys.supcon().expect("synthesis");
            let secs = t.elapsed().as_secs_f64();
            let s = sup.stats();
            // The explicit engine where its worst case fits in 5 * 10^7 states.
            let explicit = (problem.product_bound() <= 5e7).then(|| {
                let t = Instant::now();
                let g = des::parallel_all(&p);
                let h = des::parallel_all(&r);
                let e = des::supcon(&g, &h).expect("explicit");
                (t.elapsed().as_secs_f64(), e.supervisor.num_states())
            });
            if let Some((_, states)) = explicit {
                assert_eq!(s.supervisor_states, states as f64, "the engines disagree");
            }
            rows.push((s, secs, explicit));
        }
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let secs = median(rows.iter().map(|r| r.1).collect());
        let growth = last.map_or("–".to_string(), |l| format!("×{:.2}", secs / l));
        last = Some(secs);
        let states: Vec<String> = rows
            .iter()
            .map(|r| format!("{:.3e}", r.0.supervisor_states))
            .collect();
        let (ex_secs, ex_states) = if rows.iter().all(|r| r.2.is_some()) {
            (
                format!(
                    "{:.3}",
                    median(rows.iter().map(|r| r.2.unwrap().0).collect())
                ),
                rows.iter()
                    .map(|r| r.2.unwrap().1.to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
            )
        } else {
            ("not run (bound > 5·10^7)".into(), "–".into())
        };
        println!(
            "| {} | {:.3e} | {:.3e} | {} | {} | {:.3} | {} | {} | {} |",
            2 * n - 1,
            median(rows.iter().map(|r| r.0.product_bound).collect()),
            // The default domain: the product's reachable states are computed.
            median(
                rows.iter()
                    .map(|r| r.0.product_reachable.unwrap_or(f64::NAN))
                    .collect()
            ),
            states.join(", "),
            rows.iter().map(|r| r.0.peak_nodes).max().unwrap_or(0),
            secs,
            growth,
            ex_secs,
            ex_states
        );
    }
}

/// Language relations of the production lines' closed loops, on decision
/// diagrams (`symbolic::language::compare`): plants ‖ requirements against
/// the same composed in the reverse order (equal: the whole search, no
/// witness) and against plants ‖ all requirements but the last (L and Lm
/// differ: the search, then its layers for shortest witnesses). The
/// explicit engine (composition and `des::compare`) where the product bound
/// is at most 5·10^7, with the same relations and witness lengths asserted.
fn languages(sizes: &[usize]) {
    use sctc::des::{LanguageRelation, Limits, Relation};
    println!(
        "| automata | product bound (median) | searched states, equal (median) | symbolic equal s (median) | growth | symbolic differ s (median) | explicit equal + differ s (median) |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    let shape = |r: &Relation| -> (String, Vec<usize>) {
        let l = |w: &des::Counterexample| w.string.len();
        match r {
            Relation::Equal => ("=".into(), vec![]),
            Relation::Subset { witness } => ("⊂".into(), vec![l(witness)]),
            Relation::Superset { witness } => ("⊃".into(), vec![l(witness)]),
            Relation::Incomparable {
                only_in_a,
                only_in_b,
            } => ("≠".into(), vec![l(only_in_a), l(only_in_b)]),
        }
    };
    let both = |r: &LanguageRelation| (shape(&r.generated), shape(&r.marked));
    let mut last: Option<f64> = None;
    for &n in sizes {
        let mut rows = Vec::new();
        for seed in 0..SEEDS {
            let (plants, reqs) = chain(n, 1000 * n as u64 + seed);
            let a: Vec<&Automaton> = plants.iter().chain(&reqs).collect();
            let reversed: Vec<&Automaton> = a.iter().rev().copied().collect();
            let fewer: Vec<&Automaton> = a[..a.len() - 1].to_vec();
            let run = |b: &[&Automaton]| {
                let t = Instant::now();
                let c = sctc::symbolic::language::compare(&a, b, Options::default(), &Limits::NONE)
                    .expect("symbolic comparison");
                (c, t.elapsed().as_secs_f64())
            };
            let (eq, eq_secs) = run(&reversed);
            let (df, df_secs) = run(&fewer);
            assert_eq!(both(&eq.relation).0.0, "=", "a composition equals itself");
            let bound: f64 = a.iter().map(|x| x.num_states() as f64).product();
            let explicit = (bound <= 5e7).then(|| {
                let t = Instant::now();
                let whole = des::parallel_all(&a);
                let e_eq = des::compare(&whole, &des::parallel_all(&reversed));
                let e_df = des::compare(&whole, &des::parallel_all(&fewer));
                let secs = t.elapsed().as_secs_f64();
                assert_eq!(both(&e_eq), both(&eq.relation), "the engines disagree");
                assert_eq!(both(&e_df), both(&df.relation), "the engines disagree");
                secs
            });
            rows.push((bound, eq.searched_states, eq_secs, df_secs, explicit));
        }
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let secs = median(rows.iter().map(|r| r.2).collect());
        let growth = last.map_or("–".to_string(), |l| format!("×{:.2}", secs / l));
        last = Some(secs);
        let explicit = if rows.iter().all(|r| r.4.is_some()) {
            format!("{:.3}", median(rows.iter().map(|r| r.4.unwrap()).collect()))
        } else {
            "not run (bound > 5·10^7)".into()
        };
        println!(
            "| {} | {:.3e} | {:.3e} | {:.3} | {} | {:.3} | {} |",
            2 * n - 1,
            median(rows.iter().map(|r| r.0).collect()),
            median(rows.iter().map(|r| r.1).collect()),
            secs,
            growth,
            median(rows.iter().map(|r| r.3).collect()),
            explicit
        );
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let max_n: usize = args
        .iter()
        .position(|a| a == "--followers")
        .and_then(|k| args.get(k + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let quick = args.iter().any(|a| a == "--quick");
    let sizes: Vec<usize> = if quick {
        vec![6, 10]
    } else {
        vec![6, 8, 10, 12, 14, 16, 18, 20]
    };
    println!("Random production lines (machines and requirements between neighbours):");
    let sizes: Vec<usize> = match std::env::var("SIZES") {
        Ok(v) => v.split(',').map(|x| x.parse().unwrap()).collect(),
        Err(_) => sizes,
    };
    if args.iter().any(|a| a == "--languages-only") {
        println!("Language relations of the same closed loops:");
        languages(&sizes);
        return;
    }
    compositions(&sizes);
    println!();
    println!("Language relations of the same closed loops:");
    languages(&sizes);
    if args.iter().any(|a| a == "--compositions-only") {
        return;
    }
    println!();
    println!("Formations (specs/formation3.sct, formation4.sct, formation5.sct), monolithic:");
    println!(
        "| spec | followers | conflicting pairs | supervisor states | admitted placements | rounds | peak nodes | supervisor nodes | symbolic synthesis + verification (s) | peak RSS (MB) | checks | modular closed loop: controllable/nonconflicting/safe/L = L(mono)/Lm = Lm(mono) | explicit monolithic (s) |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---:|");
    for n in 3..=max_n {
        let file = format!("specs/formation{n}.sct");
        let m = spec_model(&file);
        let t = Instant::now();
        let sys =
            sctc::symbolic::System::new(&formation::symbolic::problem(&m), Options::default())
                .expect("encode");
        let sup = sys.supcon().expect("synthesis");
        let v = sup.verify().expect("verification");
        let admitted = formation::symbolic::admitted(&sup, m.len()).expect("admitted");
        let secs = t.elapsed().as_secs_f64();
        let rss = peak_rss_mb();
        let s = sup.stats();
        // The modular closed loop with the modules as requirement automata:
        // measured 173 s for three followers, so only on request.
        let md = args.iter().any(|a| a == "--modular").then(|| {
            let modules = formation::modules(&m).expect("modules");
            formation::symbolic::modular(&m, &modules, &sup, Options::default())
                .expect("modular check")
        });
        let modular = md
            .as_ref()
            .map_or("not run (`-- --modular`)".to_string(), |md| {
                format!(
                    "{}/{}/{}/{}/{} in {:.2} s",
                    md.controllable.controllable,
                    md.nonconflicting.nonblocking,
                    md.safety.safe,
                    md.relation.generated_equal,
                    md.relation.marked_equal,
                    md.seconds
                )
            });
        let explicit = if n == 3 {
            let t = Instant::now();
            let e = formation::monolithic(&m).expect("explicit");
            assert_eq!(e.supervisor.num_states() as f64, s.supervisor_states);
            format!("{:.2}", t.elapsed().as_secs_f64())
        } else {
            "not run (joint plant past 5·10^7 states)".into()
        };
        let pairs = m.conflicts.iter().filter(|c| !c.pairs.is_empty()).count();
        println!(
            "| {file} | {n} | {pairs} | {} | {} | {} | {} | {} | {:.2} | {:.0} | {}/{}/{} | {} | {} |",
            s.supervisor_states,
            admitted,
            s.rounds,
            s.peak_nodes,
            s.supervisor_nodes,
            secs,
            rss,
            v.controllable,
            v.nonblocking,
            v.safe,
            modular,
            explicit
        );
        eprintln!("  formation{n} phases: {:?}", s.phases);
    }
}
