//! Benchmark: the `.gen` file boundary and the commands people run, each
//! against libFAUDES in the same run.
//!
//! Run with `cargo bench --bench gen_io` (`-- --quick` for small instances
//! only, `-- --in-memory` to skip the whole-process runs, `-- --read-only` for
//! sctc's in-memory read alone). libFAUDES runs from the virtual environment under `target/` that
//! the tests use (`tests/faudes/venv.rs`).
//!
//! Two kinds of figures, kept apart in the output:
//! - **in-memory** read and write: `faudes::parse_gen` on the file's text
//!   already in memory, `faudes::write_gen` of the automaton (the String
//!   only, no disk), against libFAUDES' `System.Read(file)` and
//!   `Write(file)` timed inside Python (which include the disk; the file is
//!   in the page cache). Peak heap of sctc's reader is measured by a
//!   counting allocator.
//! - **whole process**: wall time and peak resident memory (`ru_maxrss`
//!   as `/usr/bin/time -f %M` reports it) of `sctc supcon|compose|info` as a user runs them,
//!   against `python3 oracle.py supcon|parallel|info` (interpreter start-up
//!   and `import faudes` included: that is what running libFAUDES costs).
//!
//! Every ratio is printed as measured; the goals are printed beside them.

use sctc::diagnostics::SourceFile;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[path = "instances.rs"]
mod instances;
#[path = "oracle.rs"]
mod oracle;

use instances::{Instance, Naming, formation, random, unpatterned};

#[path = "alloc.rs"]
mod alloc;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Wall seconds and peak resident bytes of one run of `cmd`, which must
/// exit with one of `ok_codes`. The peak comes from `/usr/bin/time`, which
/// is tiny when it forks the command: the `ru_maxrss` of a child of this
/// benchmark would include this process's own resident memory at the
/// spawn (the instances held in memory), as a first run showed.
fn run_measured(cmd: &mut Command, ok_codes: &[i32]) -> (f64, u64) {
    let report = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gen-io-maxrss.txt");
    let mut timed = Command::new("/usr/bin/time");
    timed
        .args(["-f", "%M", "-o"])
        .arg(&report)
        .arg(cmd.get_program())
        .args(cmd.get_args())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    let t = Instant::now();
    let out = timed.output().expect("run /usr/bin/time");
    let secs = t.elapsed().as_secs_f64();
    let code = out.status.code().unwrap_or(-1);
    assert!(
        ok_codes.contains(&code),
        "{cmd:?} exited {code}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let kb: u64 = std::fs::read_to_string(&report)
        .expect("time's report")
        .lines()
        .last()
        .and_then(|l| l.trim().parse().ok())
        .expect("a peak in KB");
    (secs, kb * 1024)
}

/// The median over `repeats` runs of time, and the largest peak memory; a
/// command whose first run takes over 5 s runs once (its time is far above
/// the noise, and libFAUDES' SupCon on the larger instances takes minutes).
fn process(repeats: usize, mut make: impl FnMut() -> Command, ok: &[i32]) -> (f64, u64) {
    let first = run_measured(&mut make(), ok);
    let more = if first.0 > 5.0 {
        0
    } else {
        repeats.saturating_sub(1)
    };
    let runs: Vec<(f64, u64)> = std::iter::once(first)
        .chain((0..more).map(|_| run_measured(&mut make(), ok)))
        .collect();
    (
        median(runs.iter().map(|r| r.0).collect()),
        runs.iter().map(|r| r.1).max().unwrap_or(0),
    )
}

fn sctc(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sctc"));
    c.args(args);
    c
}

fn faudes(args: &[&str]) -> Command {
    oracle::command(args)
}

fn mb(bytes: usize) -> f64 {
    bytes as f64 / 1e6
}

struct Files {
    plant: String,
    spec: String,
    plant_bytes: usize,
}

fn write_files(inst: &Instance, dir: &Path) -> Files {
    let stem = format!("{}-{}", inst.family, inst.name.replace([' ', ','], ""));
    let plant = dir.join(format!("{stem}-plant.gen"));
    let spec = dir.join(format!("{stem}-spec.gen"));
    let text = sctc::faudes::write_gen(&inst.plant);
    std::fs::write(&plant, &text).unwrap();
    std::fs::write(&spec, sctc::faudes::write_gen(&inst.spec)).unwrap();
    Files {
        plant: plant.display().to_string(),
        spec: spec.display().to_string(),
        plant_bytes: text.len(),
    }
}

/// One row of the in-memory table.
fn io_row(
    inst: &Instance,
    files: &Files,
    read_secs: f64,
    theirs_read: f64,
    read_peak: usize,
    write_secs: f64,
    theirs_write: f64,
) -> String {
    let size = mb(files.plant_bytes);
    format!(
        "| {} {} | {:.1} | {:.0} | {:.0} | {:.1}× | {:.2} | {:.0} | {:.0} | {:.1}× |",
        inst.family,
        inst.name,
        size,
        size / read_secs,
        size / theirs_read,
        theirs_read / read_secs,
        read_peak as f64 / files.plant_bytes as f64,
        size / write_secs,
        size / theirs_write,
        theirs_write / write_secs,
    )
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let in_memory_only = std::env::args().any(|a| a == "--in-memory");
    // sctc's in-memory read alone (no libFAUDES, no writes): for profiling.
    let read_only = std::env::args().any(|a| a == "--read-only");
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gen-io-bench");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    type Make = Box<dyn Fn() -> Instance>;
    let instances: Vec<Make> = if quick {
        vec![
            Box::new(|| formation(50, 100)),
            Box::new(|| random(2, 10_000, 20, true)),
        ]
    } else {
        vec![
            Box::new(|| random(2, 10_000, 20, true)),
            Box::new(|| random(4, 50_000, 20, true)),
            Box::new(|| unpatterned(random(4, 50_000, 20, true), Naming::Words)),
            Box::new(|| unpatterned(random(4, 50_000, 20, true), Naming::Shuffled)),
            Box::new(|| formation(201, 721)),
            Box::new(|| formation(401, 1441)),
        ]
    };

    let mut io_rows = Vec::new();
    let mut proc_rows = Vec::new();
    // `--only 1,3`: the instances at those positions alone (profiling).
    let only: Option<Vec<usize>> = std::env::args()
        .skip_while(|a| a != "--only")
        .nth(1)
        .map(|l| l.split(',').filter_map(|i| i.parse().ok()).collect());
    for (k, make) in instances.iter().enumerate() {
        if only.as_ref().is_some_and(|o| !o.contains(&k)) {
            continue;
        }
        let inst = make();
        let files = write_files(&inst, &dir);
        let big = files.plant_bytes > 60_000_000;
        let repeats = if big {
            1
        } else if read_only {
            21
        } else {
            3
        };

        // In memory: read and write the plant.
        let text = std::fs::read_to_string(&files.plant).unwrap();
        let src = SourceFile::new(files.plant.clone(), text);
        let read_secs = median(
            (0..repeats)
                .map(|_| {
                    let t = Instant::now();
                    std::hint::black_box(sctc::faudes::parse_gen(&src).unwrap());
                    t.elapsed().as_secs_f64()
                })
                .collect(),
        );
        let (a, read_peak) = alloc::peak_of(|| sctc::faudes::parse_gen(&src).unwrap());
        drop(src);
        if read_only {
            println!(
                "{} {}: {:.1} MB, sctc read {:.0} MB/s, peak heap / file {:.2}",
                inst.family,
                inst.name,
                mb(files.plant_bytes),
                mb(files.plant_bytes) / read_secs,
                read_peak as f64 / files.plant_bytes as f64
            );
            continue;
        }
        let write_secs = median(
            (0..repeats)
                .map(|_| {
                    let t = Instant::now();
                    std::hint::black_box(sctc::faudes::write_gen(&a));
                    t.elapsed().as_secs_f64()
                })
                .collect(),
        );
        drop(a);
        let n = repeats.to_string();
        let theirs_read = oracle::json(&["time-read", &files.plant, &n])["median"]
            .as_f64()
            .unwrap();
        let out = dir.join("faudes-written.gen").display().to_string();
        let theirs_write = oracle::json(&["time-write", &files.plant, &out, &n])["median"]
            .as_f64()
            .unwrap();
        let row = io_row(
            &inst,
            &files,
            read_secs,
            theirs_read,
            read_peak,
            write_secs,
            theirs_write,
        );
        println!("{row}");
        io_rows.push(row);
        if in_memory_only {
            continue;
        }
        // Whole process: info (reading), supcon, compose.
        let sup = dir.join("sup.gen").display().to_string();
        let par = dir.join("par.gen").display().to_string();
        let info = process(repeats, || sctc(&["info", &files.plant]), &[0]);
        let info_f = process(repeats, || faudes(&["info", &files.plant]), &[0]);
        let sc = process(
            repeats,
            || sctc(&["supcon", &files.plant, &files.spec, "-o", &sup]),
            &[0, 1],
        );
        let sc_f = process(
            repeats,
            || faudes(&["supcon", &files.plant, &files.spec, &sup]),
            &[0],
        );
        // libFAUDES' Parallel of the formation plant with its spec (an
        // alphabet of 145 000 events) had not finished after about three
        // minutes at 201x721 when the first full run was stopped, so
        // compose is compared on the random pairs only.
        let compose = inst.family == "random";
        let co = compose.then(|| {
            process(
                repeats,
                || sctc(&["compose", &files.plant, &files.spec, "-o", &par]),
                &[0],
            )
        });
        let co_f = compose.then(|| {
            process(
                repeats,
                || faudes(&["parallel", &files.plant, &files.spec, &par]),
                &[0],
            )
        });
        let cell = |ours: (f64, u64), theirs: (f64, u64)| {
            format!(
                "{:.2} s / {:.0} MB | {:.2} s / {:.0} MB | {:.1}× | {:.2}",
                ours.0,
                ours.1 as f64 / 1e6,
                theirs.0,
                theirs.1 as f64 / 1e6,
                theirs.0 / ours.0,
                ours.1 as f64 / theirs.1 as f64
            )
        };
        let mut row = format!(
            "| {} {} | info | {} |\n| | supcon | {} |",
            inst.family,
            inst.name,
            cell(info, info_f),
            cell(sc, sc_f),
        );
        if let (Some(co), Some(co_f)) = (co, co_f) {
            row += &format!("\n| | compose | {} |", cell(co, co_f));
        }
        println!("{row}");
        proc_rows.push(row);
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!();
    println!(
        "In memory (sctc: parse_gen on text in memory, write_gen to a String; libFAUDES: System.Read / Write of the file):"
    );
    println!();
    println!(
        "| instance | plant file (MB) | sctc read (MB/s) | libFAUDES read (MB/s) | read speed-up | sctc read peak heap / file size | sctc write (MB/s) | libFAUDES write (MB/s) | write speed-up |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in &io_rows {
        println!("{r}");
    }
    println!();
    println!(
        "Whole process (wall time / peak RSS; sctc's binary against python3 oracle.py with libFAUDES):"
    );
    println!();
    println!(
        "| instance | command | sctc | libFAUDES | speed-up | sctc memory / libFAUDES memory |"
    );
    println!("|---|---|---|---|---:|---:|");
    for r in &proc_rows {
        println!("{r}");
    }
    println!();
    println!(
        "Goals (issue 8): read and write ≥ 300 MB/s, read peak ≤ 2× the file; supcon ≥ 30× and compose ≥ 20× faster than libFAUDES whole process, supcon in less memory."
    );
}
