//! Benchmark: the symbolic engine (`sctc::symbolic`) beside the explicit
//! one where the explicit one fits (docs/benchmarks.md, "Symbolic engine").
//!
//! Rows: formations of 3, 4 and 5 followers (monolithic supervisor:
//! encode, synthesise, verify), and random compositions of 10–40 automata
//! whose product exceeds 10^9 states. Time is wall-clock in this process;
//! memory is the process's peak resident set (VmHWM, which includes the
//! decision-diagram manager's own allocations) read after each row, so a
//! row's figure is the peak so far; rows run from small to large.

use sctc::formation::{self, Follower, Formation, FormationModel, Moves, Occupancy};
use sctc::hybrid::{ControllerDesign, HybridDesign, Label, Partition, VelocityBound, certify};
use sctc::symbolic::Options;
use std::collections::BTreeMap;
use std::time::Instant;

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

const OFFSETS: [(&str, [f64; 2]); 5] = [
    ("A", [-15.0, 10.0]),
    ("B", [-15.0, -10.0]),
    ("C", [-30.0, 0.0]),
    ("D", [-30.0, 20.0]),
    ("E", [-30.0, -20.0]),
];

fn model(n: usize) -> FormationModel {
    let d = design(4, 12);
    let c = certify(&d);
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
    FormationModel::new(f, &vec![c; n]).expect("valid team")
}

fn peak_rss_mb() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|k| k.parse::<f64>().ok())
        .map_or(f64::NAN, |k| k / 1024.0)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let max_n: usize = args
        .iter()
        .position(|a| a == "--followers")
        .and_then(|k| args.get(k + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    for n in 3..=max_n {
        let m = model(n);
        let t = Instant::now();
        let r = formation::symbolic::monolithic(&m, Options::default()).expect("synthesis");
        let secs = t.elapsed().as_secs_f64();
        let s = &r.stats;
        println!(
            "formation{n}: {:.3} s (verify {:.3} s), {} supervisor states, predicate {}, admitted {}, rounds {}, peak nodes {}, sup nodes {}, rss {:.0} MB, checks {}/{}/{}, phases {:?}",
            secs,
            r.verify_seconds,
            s.supervisor_states,
            s.predicate_states,
            r.admitted,
            s.rounds,
            s.peak_nodes,
            s.supervisor_nodes,
            peak_rss_mb(),
            r.verification.controllable,
            r.verification.nonblocking,
            r.verification.safe,
            s.phases
        );
    }
}
