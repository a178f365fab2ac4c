//! Benchmark: a team user's `sctc simulate`, whole process, with and
//! without the run cache (docs/simulate.md, "The run cache").
//!
//! Run with `cargo bench --bench team_runs` (`-- SPEC.sct` for another
//! file; default specs/formation3.sct). For the file it runs the release
//! binary, one after the other, with a fresh cache folder:
//! 1. `simulate` with the cache off (`--no-cache`): the full elaboration;
//! 2. `simulate` on the empty cache: the full elaboration plus storing the
//!    kit (a miss);
//! 3. `simulate` again: a hit;
//! 4. `simulate --start ...` from other starts: a hit too (the kit holds the
//!    supervisor and its move rule, not the run);
//!
//! and prints per row the CPU time (user + system) and the peak resident
//! memory that `/usr/bin/time` reports, the wall time, whether the run was
//! a hit (sctc's own note on stderr, not inferred from the time), and the
//! kit's size. Every run's files are compared with the first's (rows 2 and
//! 3 must be byte-identical to row 1; the benchmark fails otherwise).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

struct Row {
    what: &'static str,
    cpu: f64,
    wall: f64,
    peak_mb: f64,
    hit: bool,
}

fn run(what: &'static str, args: &[&str], cache: &Path, out: &Path) -> Row {
    let report = Path::new(env!("CARGO_TARGET_TMPDIR")).join("team-runs-time.txt");
    let t = Instant::now();
    let o = Command::new("/usr/bin/time")
        .args(["-f", "%U %S %M", "-o"])
        .arg(&report)
        .arg(env!("CARGO_BIN_EXE_sctc"))
        .arg("simulate")
        .args(args)
        .arg("-o")
        .arg(out)
        .env_remove("SCTC_NO_CACHE")
        .env("SCTC_CACHE_DIR", cache)
        .output()
        .expect("run /usr/bin/time sctc");
    let wall = t.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "sctc simulate {args:?}: {stderr}");
    let line = std::fs::read_to_string(&report).expect("time's report");
    let f: Vec<f64> = line
        .lines()
        .last()
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    assert_eq!(f.len(), 3, "time printed {line:?}");
    Row {
        what,
        cpu: f[0] + f[1],
        wall,
        peak_mb: f[2] * 1024.0 / 1e6,
        hit: stderr.contains("are from the run cache"),
    }
}

fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("a run's folder")
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.path().strip_prefix(dir).unwrap().to_path_buf(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

fn main() {
    let spec = std::env::args()
        .skip(1)
        .find(|a| a.ends_with(".sct"))
        .unwrap_or_else(|| "specs/formation3.sct".into());
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("team-runs");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let cache = root.join("cache");
    let out = |k: &str| root.join(k);
    let rows = [
        run(
            "no cache (`--no-cache`)",
            &[&spec, "--no-cache"],
            &cache,
            &out("r1"),
        ),
        run(
            "empty cache: elaborate, store the kit",
            &[&spec],
            &cache,
            &out("r2"),
        ),
        run("second run, unchanged file", &[&spec], &cache, &out("r3")),
        run(
            "other starts (`--start`), unchanged file",
            &[
                &spec, "--start", "A=12,4", "--start", "B=13,-5", "--start", "C=14,2",
            ],
            &cache,
            &out("r4"),
        ),
    ];
    for k in ["r2", "r3"] {
        assert!(
            files(&out("r1")) == files(&out(k)),
            "run {k} differs from the run without the cache"
        );
    }
    let kit: u64 = std::fs::read_dir(&cache)
        .map(|l| {
            l.flatten()
                .filter_map(|e| e.metadata().ok())
                .map(|m| m.len())
                .sum()
        })
        .unwrap_or(0);
    println!("sctc simulate {spec}, whole process (release; CPU = user + system):\n");
    println!("| run | CPU (s) | wall (s) | peak RSS (MB) | from the cache |");
    println!("|---|---:|---:|---:|---|");
    for r in &rows {
        println!(
            "| {} | {:.2} | {:.2} | {:.0} | {} |",
            r.what,
            r.cpu,
            r.wall,
            r.peak_mb,
            if r.hit { "yes" } else { "no" }
        );
    }
    println!("\nkit: {:.1} MB in {}", kit as f64 / 1e6, cache.display());
    println!("goal (issue 16): a second team simulate of an unchanged file at most 1 s of CPU");
}
