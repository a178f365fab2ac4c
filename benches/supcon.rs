//! Benchmark: sctc's supcon against libFAUDES' SupCon on the same inputs,
//! measured in the same run, plus sctc's plain reachable parallel
//! composition of the same inputs and the memory supcon allocates.
//!
//! Run with `cargo bench --bench supcon` (add `-- --quick` for the small
//! sizes only, `-- --max-states N` to cap the instance size). It runs
//! libFAUDES from the virtual environment under `target/` that the tests
//! use (`tests/faudes/venv.rs` creates it and installs the pinned `faudes`);
//! it fails rather than report half a table without it.
//!
//! Families:
//! (a) the paper's formation plant G (Sec. 5.2, every label certified by
//!     `hybrid`), determinised to one initial state because libFAUDES
//!     demands it, with the spec "move inwards with Cr_minus, hold in ring 1
//!     with C0";
//! (b) seeded random plant/spec pairs (`des::random`).
//! Each tool gets the same `.gen` files; times are medians of repeated runs
//! of the synthesis alone (reading files excluded on both sides).

use sctc::des;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[path = "alloc.rs"]
mod alloc;

#[path = "instances.rs"]
mod instances;
use instances::{Instance, formation};

fn random(seed: u64, plant_states: usize, spec_states: usize) -> Instance {
    instances::random(seed, plant_states, spec_states, false)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time<T>(repeats: usize, mut f: impl FnMut() -> T) -> f64 {
    median(
        (0..repeats)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(f());
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

#[path = "oracle.rs"]
mod oracle;

struct Row {
    family: &'static str,
    name: String,
    product_states: usize,
    product_transitions: usize,
    sup_states: usize,
    sctc_supcon: f64,
    sctc_parallel: f64,
    faudes_supcon: f64,
    bytes_per_transition: f64,
}

fn measure(inst: &Instance, dir: &Path) -> Row {
    let plant_path = dir.join(format!(
        "{}-{}-plant.gen",
        inst.family,
        inst.name.replace([' ', ','], "")
    ));
    let spec_path = plant_path.with_file_name(
        plant_path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .replace("plant", "spec"),
    );
    std::fs::write(&plant_path, sctc::faudes::write_gen(&inst.plant)).unwrap();
    std::fs::write(&spec_path, sctc::faudes::write_gen(&inst.spec)).unwrap();

    let product = des::parallel(&inst.plant, &inst.spec);
    // Small instances run in microseconds: many repeats steady the median.
    let repeats = match product.num_states() {
        0..1_000 => 201,
        1_000..100_000 => 21,
        _ => 3,
    };
    let sctc_parallel = time(repeats, || des::parallel(&inst.plant, &inst.spec));
    let sctc_supcon = time(repeats, || des::supcon(&inst.plant, &inst.spec).unwrap());

    // Memory: the peak of live heap above what was live before the call.
    let (sup, peak) = alloc::peak_of(|| des::supcon(&inst.plant, &inst.spec).unwrap());

    // One libFAUDES call times SupCon and reports the size of its result,
    // which must be sctc's: a benchmark of a wrong answer means nothing.
    let p = plant_path.display().to_string();
    let s = spec_path.display().to_string();
    let faudes_repeats = match product.num_states() {
        0..1_000 => "201",
        1_000..100_000 => "11",
        _ => "1",
    };
    let faudes = oracle::json(&["time-supcon", &p, &s, faudes_repeats]);
    assert_eq!(
        (faudes["states"].as_u64(), faudes["transitions"].as_u64()),
        (
            Some(sup.supervisor.num_states() as u64),
            Some(sup.supervisor.num_transitions() as u64)
        ),
        "libFAUDES and sctc disagree on {} {}",
        inst.family,
        inst.name
    );
    Row {
        family: inst.family,
        name: inst.name.clone(),
        product_states: product.num_states(),
        product_transitions: product.num_transitions(),
        sup_states: sup.supervisor.num_states(),
        sctc_supcon,
        sctc_parallel,
        faudes_supcon: faudes["median"].as_f64().expect("median"),
        bytes_per_transition: peak as f64 / product.num_transitions().max(1) as f64,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let max_states: usize = args
        .iter()
        .position(|a| a == "--max-states")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(if quick { 20_000 } else { 1_100_000 });

    let mut sizes = vec![
        (4, 12),
        (20, 50),
        (50, 100),
        (100, 250),
        (250, 500),
        (500, 1000),
    ];
    sizes.retain(|&(r, s)| 2 * r * s <= max_states);
    // (seed, plant states, spec states); the products come out at roughly
    // plant × spec states.
    let mut randoms = vec![
        (1, 1_000, 10),
        (2, 10_000, 20),
        (3, 20_000, 50),
        (4, 50_000, 20),
    ];
    randoms.retain(|&(_, p, s)| p * s <= max_states);

    let dir: PathBuf = std::env::temp_dir().join(format!("sctc-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut rows = Vec::new();
    let header = "| family | instance | product states | product transitions | supervisor states | sctc supcon (ms) | sctc parallel (ms) | libFAUDES SupCon (ms) | speed-up vs libFAUDES | supcon / parallel | bytes per product transition |";
    println!("{header}");
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let instances = sizes
        .iter()
        .map(|&(r, s)| Box::new(move || formation(r, s)) as Box<dyn Fn() -> Instance>)
        .chain(randoms.iter().map(|&(seed, p, s)| {
            Box::new(move || random(seed, p, s)) as Box<dyn Fn() -> Instance>
        }));
    for make in instances {
        let inst = make();
        let r = measure(&inst, &dir);
        println!(
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.1}× | {:.2} | {:.1} |",
            r.family,
            r.name,
            r.product_states,
            r.product_transitions,
            r.sup_states,
            r.sctc_supcon * 1e3,
            r.sctc_parallel * 1e3,
            r.faudes_supcon * 1e3,
            r.faudes_supcon / r.sctc_supcon,
            r.sctc_supcon / r.sctc_parallel,
            r.bytes_per_transition
        );
        rows.push(r);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let worst_speedup = rows
        .iter()
        .map(|r| r.faudes_supcon / r.sctc_supcon)
        .fold(f64::INFINITY, f64::min);
    let worst_ratio = rows
        .iter()
        .map(|r| r.sctc_supcon / r.sctc_parallel)
        .fold(0.0, f64::max);
    let worst_bytes = rows
        .iter()
        .map(|r| r.bytes_per_transition)
        .fold(0.0, f64::max);
    println!();
    println!(
        "worst speed-up vs libFAUDES {worst_speedup:.1}× (goal ≥ 20×), worst supcon/parallel {worst_ratio:.2} (goal ≤ 3), worst bytes per product transition {worst_bytes:.1} (goal < 100)"
    );
}
