//! Benchmark: synthesis and verification of formations of N followers
//! (`sctc::formation`, docs/formation.md), monolithic and modular.
//!
//! Teams: N = 2 (A, B), 3 (the V: A, B, C) and 4 (V plus D at
//! (−30, 20)), each follower with the same design (R_m = 20, |u| < 1.5,
//! every label `auto` at speed 1) on 4 × 12 and 8 × 24 partitions, d_min = 1.
//! For each it measures, in one process and one after the other:
//! - monolithic: joint plant G ‖ Seq, spec H, supcon, and the checks of the
//!   closed loop (controllable, nonblocking, safe, admitted placements);
//! - modular, components: S_k per follower and S_kl per conflicting pair
//!   (no joint product);
//! - modular, implicit verification (`formation::implicit`): nonconflict,
//!   controllability and safety on the implicit state space, no product;
//! - modular, verification: the composed closed loop (nonconflicting,
//!   controllable, safe) and the language relation to the monolithic one.
//!
//! Time is wall-clock; memory is the peak of live heap bytes during the phase
//! above what was live before it (a counting global allocator). A phase whose
//! joint state count, computed from the plant sizes before anything is
//! built, exceeds `--max-states` (default 30 000 000) is not run, and the
//! table says so with that count. `-- --quick` runs N = 2, 3 on 4 × 12 only.

use sctc::formation::{self, Follower, Formation, FormationModel, Moves, Occupancy};
use sctc::hybrid::PlantState;
use sctc::hybrid::{
    CertificateTable, ControllerDesign, HybridDesign, Label, Partition, VelocityBound, certify,
};
use std::collections::BTreeMap;
use std::time::Instant;

#[path = "alloc.rs"]
mod alloc;

/// Runs `f`, returning its value, seconds and peak extra heap bytes.
fn measure<T>(f: impl FnOnce() -> T) -> (T, f64, usize) {
    let t = Instant::now();
    let (v, peak) = alloc::peak_of(f);
    (v, t.elapsed().as_secs_f64(), peak)
}

fn design(rings: usize, sectors: usize) -> HybridDesign {
    let controllers: BTreeMap<Label, ControllerDesign> = Label::ALL[1..]
        .iter()
        .map(|&l| {
            (
                l,
                ControllerDesign::Auto {
                    speed: 1.0,
                    margin: 1e-3,
                },
            )
        })
        .chain([(Label::C0, ControllerDesign::paper_c0(1.0))])
        .collect();
    HybridDesign {
        partition: Partition::uniform(20.0, rings, sectors).expect("partition"),
        bound: VelocityBound::Disk { radius: 1.5 },
        controllers,
    }
}

const OFFSETS: [(&str, [f64; 2]); 4] = [
    ("A", [-15.0, 10.0]),
    ("B", [-15.0, -10.0]),
    ("C", [-30.0, 0.0]),
    ("D", [-30.0, 20.0]),
];

fn model(n: usize, rings: usize, sectors: usize) -> FormationModel {
    let d = design(rings, sectors);
    let c: CertificateTable = certify(&d);
    let followers = OFFSETS[..n]
        .iter()
        .map(|&(name, offset)| Follower {
            name: name.into(),
            offset,
            design: d.clone(),
        })
        .collect();
    let f = Formation {
        followers,
        d_min: 1.0,
        moves: Moves::OneAtATime,
        occupancy: Occupancy::SourceAndTarget,
    };
    FormationModel::new(f, &vec![c; n]).expect("the benchmark teams are valid")
}

/// Joint states of G ‖ Seq with one move at a time, counted from the local
/// plants before anything is built: all at rest, or exactly one in transit
/// (plus the placement prefix).
fn joint_estimate(m: &FormationModel) -> f64 {
    let rest: Vec<f64> = m.plants.iter().map(|p| p.rest.len() as f64).collect();
    let transit: Vec<f64> = m
        .plants
        .iter()
        .map(|p| {
            p.plant
                .states
                .iter()
                .filter(|s| matches!(s, PlantState::Transit { .. }))
                .count() as f64
        })
        .collect();
    let all_rest: f64 = rest.iter().product();
    let one_moving: f64 = (0..rest.len())
        .map(|k| transit[k] * all_rest / rest[k])
        .sum();
    all_rest + one_moving
}

fn mb(b: usize) -> String {
    format!("{:.1}", b as f64 / 1e6)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let max_states: f64 = args
        .iter()
        .position(|a| a == "--max-states")
        .and_then(|k| args.get(k + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(3e7);
    let cases: Vec<(usize, usize, usize)> = if quick {
        vec![(2, 4, 12), (3, 4, 12)]
    } else {
        vec![(2, 4, 12), (3, 4, 12), (4, 4, 12), (2, 8, 24), (3, 8, 24)]
    };
    println!(
        "| N | partition | conflicting pairs | joint states (estimate) | monolithic: supervisor states | monolithic: synthesise + verify (s) | monolithic: peak MB | modular: component states | modular: components (s) | modular: peak MB | implicit modular verification: states | implicit (s) | implicit: peak MB | modular closed loop states | modular: verify + relation (s) | modular verify: peak MB | checks |"
    );
    println!(
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"
    );
    for (n, rings, sectors) in cases {
        let m = model(n, rings, sectors);
        let pairs: usize = m.conflicts.iter().map(|c| c.pairs.len()).sum();
        let est = joint_estimate(&m);
        let mut row = vec![
            n.to_string(),
            format!("{rings}x{sectors}"),
            pairs.to_string(),
            format!("{est:.0}"),
        ];
        let mut checks = Vec::new();
        let mono = if est <= max_states {
            let (mono, s, peak) = measure(|| formation::monolithic(&m).expect("alphabets agree"));
            row.extend([
                mono.supervisor.num_states().to_string(),
                format!("{s:.2}"),
                mb(peak),
            ]);
            let c = &mono.checks;
            checks.push(format!(
                "mono: ctrl {} nb {} safe {} admitted {}/{} refused {}",
                c.controllable.controllable,
                c.nonblocking.nonblocking,
                c.safety.safe,
                c.admitted,
                m.count_safe_placements().0,
                mono.refused.len()
            ));
            Some(mono)
        } else {
            row.extend([
                format!("not run: {est:.0} joint states > {max_states:.0}"),
                "-".into(),
                "-".into(),
            ]);
            None
        };
        let (mods, s, peak) = measure(|| formation::modules(&m).expect("alphabets agree"));
        let comp: usize = mods.modules.iter().map(|x| x.supervisor.num_states()).sum();
        row.extend([comp.to_string(), format!("{s:.2}"), mb(peak)]);
        checks.push(format!(
            "modules: {} all ctrl {} all nb {}",
            mods.modules.len(),
            mods.modules.iter().all(|x| x.controllable.controllable),
            mods.modules.iter().all(|x| x.nonblocking.nonblocking)
        ));
        let (imp, s, peak) = measure(|| formation::implicit::verify_modular(&m, &mods));
        match imp {
            Ok(c) => {
                row.extend([c.states.to_string(), format!("{s:.2}"), mb(peak)]);
                checks.push(format!(
                    "implicit: ctrl {} nonconflicting {} safe {} admitted {}/{} safe placements",
                    c.controllable,
                    c.nonconflicting,
                    c.safe,
                    c.admitted,
                    m.count_safe_placements().0
                ));
            }
            Err(e) => row.extend([format!("not run: {e}"), "-".into(), "-".into()]),
        }
        if est <= max_states {
            let ((ml, rel), s, peak) = measure(|| {
                let ml = formation::modular_product(&m, &mods).expect("alphabets agree");
                let rel = mono
                    .as_ref()
                    .map(|mono| formation::synth::relation(&ml, mono));
                (ml, rel)
            });
            row.extend([ml.checks.states.to_string(), format!("{s:.2}"), mb(peak)]);
            let c = &ml.checks;
            checks.push(format!(
                "modular: nonconflicting {} ctrl {} safe {} admitted {}",
                c.nonblocking.nonblocking, c.controllable.controllable, c.safety.safe, c.admitted
            ));
            if let Some(rel) = rel {
                checks.push(format!(
                    "L(modular) {} L(mono), Lm(modular) {} Lm(mono)",
                    rel.generated.symbol(),
                    rel.marked.symbol()
                ));
            }
        } else {
            row.extend([
                format!("not run: {est:.0} joint states > {max_states:.0}"),
                "-".into(),
                "-".into(),
            ]);
        }
        row.push(checks.join("; "));
        println!("| {} |", row.join(" | "));
    }
}
