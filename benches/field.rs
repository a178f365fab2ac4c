//! ESCET's benchmark models through sctc's explicit engine (or, with
//! `--symbolic`, the symbolic one).
//!
//! `cargo bench --bench field -- ESCET_DIR [--max-states N] [--only NAME]
//! [--symbolic [--full-domain]]`
//! (or `SCTC_ESCET_DIR=ESCET_DIR`), where ESCET_DIR is a checkout of
//! Eclipse ESCET (or its copy RobertB01/CIFsim) outside this repository.
//! For every model of `cif/org.eclipse.escet.cif.examples/benchmarks/`
//! within sctc's CIF subset it reads the file, synthesises the monolithic
//! supervisor of all plants against all requirements
//! (`commands::supcon_system`, what `sctc supcon MODEL.cif` runs), and
//! prints: automata, the plants' composition, the supervisor's states and
//! transitions, the time of reading and of synthesis, and the peak of live
//! heap bytes during the synthesis (a counting global allocator), beside
//! the figures published for CIF's own synthesis where the issue quotes
//! them (Goorden et al., IEEE T-AC 2018). A model whose construction
//! passes `--max-states` (default 10 000 000) is reported with the size
//! where the engine stopped. All figures are in memory, one run each.
//!
//! With `--symbolic`, each model goes to the symbolic engine instead
//! (`engine::supcon_model` with `Engine::Symbolic`, what `sctc supcon
//! MODEL.cif --engine symbolic` runs): the supervisor's reachable states,
//! the controlled predicate's states (inside the product's reachable
//! states), the wall-clock time of the synthesis and the process's CPU
//! time for it, or the construct the engine refuses. `--full-domain`
//! synthesises on every valid state as CIF does (`sctc supcon --domain
//! full`): the product's reachable states are then not computed ("—") and
//! the predicate counts unreachable states too.

#[path = "cpu.rs"]
mod cpu;
use cpu::cpu_seconds;

#[path = "alloc.rs"]
mod alloc;

use sctc::des::{DesError, Limits};
use sctc::diagnostics::{Diagnostic, SourceFile};
use sctc::system::SystemError;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

const BENCHMARKS: &str = "cif/org.eclipse.escet.cif.examples/benchmarks";

/// The models, and CIF's published controlled-state count and time.
const MODELS: &[(&str, Option<(&str, &str)>)] = &[
    ("agv/agv.cif", None),
    ("adas/adas.cif", None),
    ("cat_mouse_tower/cat_mouse_tower_v1_n3_k2.cif", None),
    ("cat_mouse_tower/cat_mouse_tower_v2_n3_k1.cif", None),
    ("cat_mouse_tower/cat_mouse_tower_v1_n5_k1.cif", None),
    ("cat_mouse_tower/cat_mouse_tower_v1_n5_k3.cif", None),
    ("cat_mouse_tower/cat_mouse_tower_v1_n10_k1.cif", None),
    ("cat_mouse_tower/cat_mouse_tower_v1_n10_k2.cif", None),
    (
        "cluster_tool/cluster_tool.cif",
        Some(("2 699 535", "7.8 s")),
    ),
    ("dining_philosophers/dining_philosophers.cif", None),
    ("lithography_init/lithography_init.cif", None),
    ("mri_event/mri.cif", None),
    (
        "multi_agent_formation/multi_agent_formation.cif",
        Some(("304", "0.25 s")),
    ),
    ("production_cell/production_cell.cif", None),
    ("swarm/swarm_aggregation.cif", None),
    ("swarm/swarm_clustering.cif", None),
    ("swarm/swarm_formation.cif", None),
    ("swarm/swarm_segregation.cif", None),
    ("themepark/themepark.cif", None),
];

fn read_file(path: &Path) -> Result<Arc<SourceFile>, Diagnostic> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Diagnostic::error(format!("cannot read `{}`: {e}", path.display())))?;
    Ok(SourceFile::new(path.display().to_string(), text))
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let mut max_states = 10_000_000usize;
    let mut only: Option<String> = None;
    let mut symbolic = false;
    let mut domain = sctc::engine::Domain::Reachable;
    let mut root: Option<PathBuf> = std::env::var_os("SCTC_ESCET_DIR").map(PathBuf::from);
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--max-states" => {
                max_states = it.next().and_then(|v| v.parse().ok()).unwrap_or(max_states)
            }
            "--only" => only = it.next().cloned(),
            "--symbolic" => symbolic = true,
            "--full-domain" => domain = sctc::engine::Domain::Full,
            _ => root = Some(PathBuf::from(a)),
        }
    }
    let Some(root) = root else {
        eprintln!(
            "usage: cargo bench --bench field -- ESCET_DIR [--max-states N] [--only NAME] [--symbolic [--full-domain]]"
        );
        eprintln!("(or SCTC_ESCET_DIR=ESCET_DIR); ESCET_DIR is a checkout of Eclipse ESCET");
        std::process::exit(2);
    };
    if symbolic {
        println!(
            "| model | automata | supervisor states | predicate states | product reachable | synthesis (wall) | synthesis (CPU) | CIF (2018): states, time |"
        );
        println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |");
    } else {
        println!(
            "| model | automata | plant states | supervisor states | transitions | read | synthesis | peak heap | CIF (2018): states, time |"
        );
        println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |");
    }
    for (path, published) in MODELS {
        if only.as_deref().is_some_and(|o| !path.contains(o)) {
            continue;
        }
        let file = root.join(BENCHMARKS).join(path);
        let name = path
            .rsplit('/')
            .next()
            .unwrap_or(path)
            .trim_end_matches(".cif");
        let cif = published.map_or("—".to_string(), |(s, t)| format!("{s}, {t}"));
        let t0 = Instant::now();
        let system = read_file(&file).and_then(|f| {
            let mut load = |from: &SourceFile, import: &str| -> Result<Arc<SourceFile>, String> {
                let base = Path::new(&from.name).parent().unwrap_or(Path::new(""));
                read_file(&base.join(import)).map_err(|d| d.message)
            };
            sctc::cif::parse_cif(&f, &mut load)
        });
        let read = t0.elapsed();
        let system = match system {
            Ok(s) => s,
            Err(d) => {
                println!(
                    "| {name} | — | — | outside the subset: {} | | | | | {cif} |",
                    d
                );
                continue;
            }
        };
        let limits = Limits::new(max_states);
        if symbolic {
            let (c0, t1) = (cpu_seconds(), Instant::now());
            let out = sctc::engine::supcon_model(
                &system,
                &limits,
                sctc::engine::Engine::Symbolic,
                domain,
                false,
            );
            let (wall, cpu) = (t1.elapsed().as_secs_f64(), cpu_seconds() - c0);
            match out {
                Ok(o) => {
                    let st = &o.json["statistics"];
                    let n = |k: &str| st[k].as_f64().unwrap_or(f64::NAN);
                    let product = st["product_reachable"]
                        .as_f64()
                        .map_or("—".to_string(), |p| format!("{p:.0}"));
                    println!(
                        "| {name} | {} | {:.0} | {:.0} | {product} | {wall:.3} s | {cpu:.3} s | {cif} |",
                        system.components.len(),
                        n("supervisor_states"),
                        n("predicate_states"),
                    );
                }
                Err(SystemError::Model(d)) => println!(
                    "| {name} | {} | not taken: {} | | | | | {cif} |",
                    system.components.len(),
                    d.message
                ),
                Err(e) => println!(
                    "| {name} | {} | error: {e:?} | | | | | {cif} |",
                    system.components.len()
                ),
            }
            continue;
        }
        let t1 = Instant::now();
        let (result, peak) = alloc::peak_of(|| {
            let input = system.synthesis_input(&limits)?;
            let plant_states = input.plant.num_states();
            let out = sctc::des::supcon_with(&input.plant, &input.spec, &limits)?;
            Ok::<_, SystemError>((plant_states, out))
        });
        let synth = t1.elapsed();
        match result {
            Ok((plant_states, out)) => {
                let s = &out.supervisor;
                println!(
                    "| {name} | {} | {plant_states} | {} | {} | {:.3} s | {:.3} s | {:.1} MB | {cif} |",
                    system.components.len(),
                    s.num_states(),
                    s.num_transitions(),
                    read.as_secs_f64(),
                    synth.as_secs_f64(),
                    peak as f64 / 1e6
                );
            }
            Err(SystemError::Des(DesError::StateLimit { what, limit, .. })) => println!(
                "| {name} | {} | stopped: {what} passed {limit} states | — | — | {:.3} s | {:.3} s | {:.1} MB | {cif} |",
                system.components.len(),
                read.as_secs_f64(),
                synth.as_secs_f64(),
                peak as f64 / 1e6
            ),
            Err(e) => println!(
                "| {name} | {} | error: {e:?} | | | | | | {cif} |",
                system.components.len()
            ),
        }
    }
}
