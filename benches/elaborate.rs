//! Benchmark: elaboration at fine partitions and large families
//! (`cargo bench --bench elaborate`; `-- --quick` stops at 3 000 regions,
//! `-- --alphabet` runs the alphabet table alone).
//!
//! *formation*: `specs/formation.sct` (the paper's Sec. 8 design, every
//! check, including `collision_free(S)` over every leader region) with its
//! 4 × 12 partition replaced by rings × sectors (the loops and quotient
//! classes follow; the simulations are left out, they are not elaboration).
//! Each size is run through `driver::check` in memory (parse, elaborate,
//! every check); then, on the model it produced, the two parts that grow
//! with the partition are timed on their own: certifying every controller
//! in every region (`hybrid::certify`, run on every core) and the check of
//! every leader region (`hybrid::plant::all_leaders_ok`).
//!
//! *family*: one event family of N members and an explicit plant with one
//! transition per member (`for i in 1..N: s[i-1] -e[i]-> s[i];`), through
//! `driver::check`.
//!
//! *alphabet*: `specs/tutorial.sct` with `const n = N` (2N + 2 events, a
//! plant state with N controllable edges, a spec with one state per
//! station), through `driver::check` in memory (wall and CPU time of the
//! process, the load of a shared machine shows in the first only); then
//! `des::is_controllable` and `des::supcon` on its ROBOT and ORDER in
//! memory, and `sctc controllable` / `sctc supcon` (the release binary,
//! whole process) on the `.gen` files sctc writes for them.
//!
//! Each figure is the median of 3 runs (1 above 5 000 regions). The growth
//! column is log(t₂/t₁)/log(n₂/n₁) against the previous row: 1 is linear,
//! 2 quadratic. Results go to stdout as Markdown; `docs/benchmarks.md`
//! records a measured table.

#[path = "cpu.rs"]
mod cpu;
use cpu::cpu_seconds;

use sctc::diagnostics::SourceFile;
use sctc::driver;
use sctc::emit::report::CheckReport;
use std::time::Instant;

fn formation(rings: usize, sectors: usize) -> String {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/specs/formation.sct"))
        .expect("specs/formation.sct");
    let text = text
        .split("\nsimulate ")
        .next()
        .unwrap_or(&text)
        .to_string();
    text.replace("rings = 4;", &format!("rings = {rings};"))
        .replace("sectors = 12;", &format!("sectors = {sectors};"))
        .replace("1..12", &format!("1..{sectors}"))
        .replace("2..4", &format!("2..{rings}"))
        .replace("R[2..3,*]", &format!("R[2..{},*]", rings - 1))
        .replace("R[4,*]", &format!("R[{rings},*]"))
}

/// `specs/tutorial.sct` with `n` stations.
fn tutorial(n: usize) -> String {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/specs/tutorial.sct"))
        .expect("specs/tutorial.sct");
    assert!(text.contains("\nconst n = 3;"));
    text.replace("\nconst n = 3;", &format!("\nconst n = {n};"))
}

fn family(n: usize) -> String {
    format!(
        "for i in 1..{n}: uncontrollable e[i];
controllable a;
plant G {{
    initial s[0];
    marked s[0];
    for i in 1..{n}: s[i-1] -e[i]-> s[i];
    s[{n}] -a-> s[0];
}}
check nonblocking(G);
"
    )
}

/// The median wall time of `runs` calls of `f`, in seconds.
fn median(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[runs / 2]
}

fn growth(prev: Option<(f64, f64)>, n: f64, t: f64) -> String {
    match prev {
        Some((n0, t0)) if t0 > 0.0 && n > n0 => format!("{:.2}", (t / t0).ln() / (n / n0).ln()),
        _ => "-".into(),
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    if std::env::args().any(|a| a == "--alphabet") {
        return alphabet(quick);
    }
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("## formation.sct at rings × sectors, every check ({threads} cores)\n");
    println!(
        "| partition | regions | check (s) | certify (s) | all leaders (s) | µs per region | growth |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    let sizes = [
        (4, 12),
        (10, 30),
        (20, 40),
        (30, 50),
        (50, 60),
        (70, 80),
        (100, 100),
        (100, 200),
    ];
    let mut prev = None;
    for (r, s) in sizes {
        let n = r * s;
        if quick && n > 3_000 {
            break;
        }
        let file = SourceFile::new(format!("formation_{r}x{s}.sct"), formation(r, s));
        let runs = if n > 5_000 { 1 } else { 3 };
        let mut model = None;
        let t = median(runs, || {
            let m = driver::elaborate(&file).unwrap_or_else(|ds| {
                panic!("{}", ds.iter().map(|d| d.render()).collect::<String>())
            });
            let report = CheckReport::of(&m);
            assert!(report.all_passed(), "{}", report.to_text());
            model = Some(m);
        });
        let model = model.expect("elaborated");
        let c = model.certified.clone().expect("a certified design");
        let sup = &model.automaton("S").expect("S").automaton;
        let t_cert = median(runs, || {
            std::hint::black_box(sctc::hybrid::certify(&c.design));
        });
        let t_all = median(runs, || {
            let ok = sctc::hybrid::plant::all_leaders_ok(&c.design, &c.certs, sup).unwrap();
            assert!(ok.iter().all(|&b| b));
        });
        println!(
            "| {r} × {s} | {n} | {t:.3} | {t_cert:.3} | {t_all:.3} | {:.0} | {} |",
            t * 1e6 / n as f64,
            growth(prev, n as f64, t)
        );
        prev = Some((n as f64, t));
    }
    println!("\n## a family of N members\n");
    println!("| members | check (s) | growth |");
    println!("| ---: | ---: | ---: |");
    let mut prev = None;
    for n in [10_000, 30_000, 100_000, 300_000] {
        if quick && n > 100_000 {
            break;
        }
        let file = SourceFile::new(format!("family_{n}.sct"), family(n));
        let t = median(3, || {
            let report = driver::check(&file).unwrap();
            assert!(report.all_passed());
        });
        println!("| {n} | {t:.3} | {} |", growth(prev, n as f64, t));
        prev = Some((n as f64, t));
    }
    alphabet(quick);
}

/// The tutorial at N stations: `check`, and controllability and supcon of
/// its ROBOT and ORDER, in memory and whole process on `.gen` files.
fn alphabet(quick: bool) {
    println!("\n## specs/tutorial.sct with const n = N (2N + 2 events)\n");
    println!(
        "| N | check (s) | check CPU (s) | growth (CPU) | controllable in memory (s) | supcon in memory (s) | `sctc controllable` (s) | `sctc supcon` (s) | growth (`sctc controllable`, `sctc supcon`) |"
    );
    println!("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    let dir = std::env::temp_dir().join(format!("sctc-bench-alphabet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let sctc_bin = env!("CARGO_BIN_EXE_sctc");
    let mut prev: Option<(f64, f64, f64, f64)> = None;
    for n in [10_000usize, 40_000, 160_000] {
        if quick && n > 10_000 {
            break;
        }
        let file = SourceFile::new(format!("tutorial_{n}.sct"), tutorial(n));
        let mut model = None;
        let (mut cpu, mut t) = (Vec::new(), Vec::new());
        for _ in 0..3 {
            let (c0, t0) = (cpu_seconds(), Instant::now());
            let m = driver::elaborate(&file).unwrap_or_else(|ds| {
                panic!("{}", ds.iter().map(|d| d.render()).collect::<String>())
            });
            let report = CheckReport::of(&m);
            assert!(report.all_passed(), "{}", report.to_text());
            std::hint::black_box(report.to_text());
            t.push(t0.elapsed().as_secs_f64());
            cpu.push(cpu_seconds() - c0);
            model = Some(m);
        }
        t.sort_by(f64::total_cmp);
        cpu.sort_by(f64::total_cmp);
        let (t, cpu) = (t[1], cpu[1]);
        let model = model.expect("elaborated");
        let plant = &model.automaton("ROBOT").expect("ROBOT").automaton;
        let spec = &model.automaton("ORDER").expect("ORDER").automaton;
        let t_ctrl = median(3, || {
            assert!(
                sctc::des::is_controllable(plant, spec)
                    .unwrap()
                    .controllable
            );
        });
        let t_sup = median(3, || {
            let s = sctc::des::supcon(plant, spec).unwrap();
            assert!(s.empty_reason.is_none());
        });
        let (pg, sg) = (dir.join("robot.gen"), dir.join("order.gen"));
        std::fs::write(&pg, sctc::faudes::write_gen(plant)).expect("write robot.gen");
        std::fs::write(&sg, sctc::faudes::write_gen(spec)).expect("write order.gen");
        let run = |cmd: &str| {
            median(3, || {
                let out = std::process::Command::new(sctc_bin)
                    .args([cmd, pg.to_str().unwrap(), sg.to_str().unwrap()])
                    .output()
                    .expect("run sctc");
                assert_eq!(out.status.code(), Some(0), "sctc {cmd} failed: {out:?}");
            })
        };
        let (t_pc, t_ps) = (run("controllable"), run("supcon"));
        let g =
            |p: Option<f64>, v: f64| growth(p.map(|p| (prev.map_or(0.0, |x| x.0), p)), n as f64, v);
        println!(
            "| {n} | {t:.3} | {cpu:.2} | {} | {t_ctrl:.3} | {t_sup:.3} | {t_pc:.3} | {t_ps:.3} | {}, {} |",
            g(prev.map(|x| x.1), cpu),
            g(prev.map(|x| x.2), t_pc),
            g(prev.map(|x| x.3), t_ps),
        );
        prev = Some((n as f64, cpu, t_pc, t_ps));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
