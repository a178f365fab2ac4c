//! Benchmark: size and speed of the generated controller code
//! (`emit::rust::controller_rs`).
//!
//! For the paper's partition (4 rings × 12 sectors, Sec. 8 controllers) and
//! a fine one (50 rings × 360 sectors, every label `auto`), it synthesises
//! supcon(G, S_f), generates `controller.rs`, compiles it with `rustc -O`
//! into a small timing binary and runs that. The binary times one control
//! step — the Detector `locate`, a supervisor step (`observe` of the located
//! region from the initial state, whose row holds every O[i,j], so the
//! transition lookup is the longest one) and the Actuator `velocity` — over
//! a fixed set of positions spread over the disk, and reports the median
//! over many repetitions, and the median of each part on its own (the
//! supervisor step and the velocity with the region and label looked up
//! beforehand).
//!
//! Run with `cargo bench --bench controller` (add `-- --quick` for the
//! paper's partition only). Results go to stdout as a Markdown table;
//! `docs/controller.md` records a measured one.

use sctc::des::{self, Automaton};
use sctc::emit::rust::GenSource;

/// `controller.rs` as `sctc build` makes it: lowered, then written.
fn controller_rs(
    d: &HybridDesign,
    c: &sctc::hybrid::CertificateTable,
    sup: &Automaton,
    src: &GenSource,
) -> Result<String, sctc::lower::CodegenError> {
    sctc::lower::ControllerTables::of(d, c, sup, &src.supervisor_name)
        .and_then(|t| sctc::emit::rust::controller_rs(&t, src))
}
use sctc::hybrid::{
    CertificateTable, ControllerDesign, HybridDesign, Label, Partition, VelocityBound, certify,
    derive_plant,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[allow(dead_code)]
#[path = "../tests/it/common.rs"]
mod common;

/// The timing program compiled next to the generated module.
const DRIVER: &str = r#"
mod controller;
use controller::*;
use std::hint::black_box;
use std::time::Instant;

/// The median, minimum and maximum over `runs` repetitions of `f` on every
/// point index 0..n, in ns per call.
fn time(n: usize, runs: usize, f: impl Fn(usize) -> f64) -> [f64; 3] {
    let mut per_call = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        let mut acc = 0.0;
        for k in 0..n {
            acc += f(black_box(k));
        }
        black_box(acc);
        per_call.push(start.elapsed().as_secs_f64() * 1e9 / n as f64);
    }
    per_call.sort_by(f64::total_cmp);
    [per_call[runs / 2], per_call[0], per_call[runs - 1]]
}

fn main() {
    // Positions on a golden-angle spiral over the whole disk (fixed, so runs compare).
    let n = 4096;
    let r_max = RADII[RINGS];
    let points: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let r = r_max * ((k as f64 + 0.5) / n as f64).sqrt() * 0.999;
            let a = k as f64 * 2.399963229728653;
            (r * a.cos(), r * a.sin())
        })
        .collect();
    let command = |region: Region| {
        let mut s = Supervisor::new();
        match s.observe(Observation::Region(region)) {
            Ok(Command::Run(label)) => label,
            other => panic!("{other:?}"),
        }
    };
    let runs = 201;
    let step = time(n, runs, |k| {
        let (x, y) = points[k];
        let region = locate(x, y).unwrap();
        velocity(region, command(region), x, y).unwrap()[0]
    });
    // The parts on their own, with regions and labels looked up beforehand.
    let detector = time(n, runs, |k| locate(points[k].0, points[k].1).unwrap().i as f64);
    let located: Vec<(Region, Label)> = points
        .iter()
        .map(|&(x, y)| {
            let r = locate(x, y).unwrap();
            (r, command(r))
        })
        .collect();
    let supervisor = time(n, runs, |k| command(located[k].0).index() as f64);
    let actuator = time(n, runs, |k| {
        let ((x, y), (r, l)) = (points[k], located[k]);
        velocity(r, l, x, y).unwrap()[0]
    });
    println!(
        "{} {} {} {} {} {} {}",
        step[0], step[1], step[2], detector[0], supervisor[0], actuator[0], TABLE_BYTES
    );
}
"#;

struct Row {
    name: String,
    regions: usize,
    states: usize,
    transitions: usize,
    table_bytes: usize,
    source_bytes: usize,
    generate_s: f64,
    compile_s: f64,
    median_ns: f64,
    min_ns: f64,
    max_ns: f64,
    locate_ns: f64,
    observe_ns: f64,
    velocity_ns: f64,
}

fn fine_design() -> HybridDesign {
    let mut controllers = BTreeMap::new();
    for l in Label::ALL {
        controllers.insert(
            l,
            ControllerDesign::Auto {
                speed: 1.0,
                margin: 0.05,
            },
        );
    }
    HybridDesign {
        partition: Partition::uniform(20.0, 50, 360).expect("a valid partition"),
        bound: VelocityBound::Disk { radius: 1.5 },
        controllers,
    }
}

fn supervisor(d: &HybridDesign, c: &CertificateTable) -> Automaton {
    let g = derive_plant(d, c);
    des::supcon(&g, &common::s_f(&d.partition, false))
        .expect("the alphabets agree")
        .supervisor
}

fn measure(name: &str, design: &HybridDesign, dir: &Path) -> Row {
    let t0 = Instant::now();
    let certs = certify(design);
    assert!(
        certs.all_feasible(),
        "{name}: some controller is infeasible"
    );
    let sup = supervisor(design, &certs);
    let text = controller_rs(
        design,
        &certs,
        &sup,
        &GenSource {
            spec_file: format!("benches/controller.rs ({name})"),
            spec_name: name.into(),
            supervisor_name: "supcon(G, S_f)".into(),
            sctc_version: env!("CARGO_PKG_VERSION").into(),
        },
    )
    .expect("the supervisor is over the plant's events");
    let generate_s = t0.elapsed().as_secs_f64();
    let dir = dir.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("controller.rs"), &text).unwrap();
    std::fs::write(dir.join("main.rs"), DRIVER).unwrap();
    let bin = dir.join("timing");
    let t1 = Instant::now();
    let out = Command::new("rustc")
        .args(["--edition", "2021", "-O", "-o"])
        .arg(&bin)
        .arg(dir.join("main.rs"))
        .output()
        .expect("rustc runs");
    assert!(
        out.status.success(),
        "{name}: rustc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let compile_s = t1.elapsed().as_secs_f64();
    let out = Command::new(&bin).output().expect("the timing binary runs");
    assert!(out.status.success(), "{name}: the timing binary failed");
    let line = String::from_utf8(out.stdout).unwrap();
    let f: Vec<&str> = line.split_whitespace().collect();
    let num = |k: usize| f[k].parse::<f64>().unwrap();
    Row {
        name: name.into(),
        regions: design.partition.regions().count(),
        states: sup.num_states(),
        transitions: sup.num_transitions(),
        table_bytes: f[6].parse().unwrap(),
        source_bytes: text.len(),
        generate_s,
        compile_s,
        median_ns: num(0),
        min_ns: num(1),
        max_ns: num(2),
        locate_ns: num(3),
        observe_ns: num(4),
        velocity_ns: num(5),
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("controller-bench");
    let mut rows = vec![measure("paper", &HybridDesign::paper(), &dir)];
    if !quick {
        rows.push(measure("fine", &fine_design(), &dir));
    }
    println!(
        "| partition | regions | sup. states | transitions | table bytes | controller.rs bytes | generate (s) | rustc -O (s) | step median (ns) | min | max | locate | observe | velocity |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        println!(
            "| {} | {} | {} | {} | {} | {} | {:.2} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
            r.name,
            r.regions,
            r.states,
            r.transitions,
            r.table_bytes,
            r.source_bytes,
            r.generate_s,
            r.compile_s,
            r.median_ns,
            r.min_ns,
            r.max_ns,
            r.locate_ns,
            r.observe_ns,
            r.velocity_ns
        );
    }
}
