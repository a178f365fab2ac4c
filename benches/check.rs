//! Benchmark: `sctc check` of the three-follower formation as a user runs
//! it (docs/benchmarks.md, "formation3 check"): the release binary, whole
//! process, CPU time (user + system) and peak resident memory as
//! `/usr/bin/time` reports them, and wall time.
//!
//! Instances: `specs/formation3.sct` itself (every follower 4 × 12) and the
//! same file with the partition replaced by 3 × 8 and 5 × 16 (written to a
//! scratch folder), so that the growth of the cost with the joint plant is
//! visible; "growth" is log(t₂/t₁) / log(n₂/n₁) in the joint plant's states
//! against the row above (1 linear, 2 quadratic). Every run must exit 0
//! (every check of the file holds); the joint plant's size is read from the
//! check's own table.
//!
//! Then, in memory, each statement's share (`-- --statements` alone skips
//! the binary): formation3.sct cut after its k-th declaration or check
//! (scenarios left out) is checked through `driver::check` in this
//! process, and a statement's CPU time is the prefix's minus the one
//! before it: what adding that statement costs. Results a later statement
//! shares with an earlier one (a product, a closed loop, the inclusions of
//! `L(A) == L(B)` and `Lm(A) == Lm(B)`) count where first computed.
//!
//! `-- --sctc PATH` measures another binary (an older build, for the
//! before/after table); `-- --runs N` (default 3) runs each instance N times
//! and reports the median CPU and wall time and the largest peak;
//! `-- --quick` runs formation3 only; `-- --timeout S` gives up on an
//! instance whose first run takes longer than S seconds (default 600).

use sctc::diagnostics::SourceFile;
use sctc::driver;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One run: CPU seconds (user + system), wall seconds, peak RSS in bytes,
/// and the check's output.
struct Run {
    cpu: f64,
    wall: f64,
    rss: u64,
    stdout: String,
}

fn run(sctc: &Path, file: &Path, timeout: u64) -> Result<Run, String> {
    let report = Path::new(env!("CARGO_TARGET_TMPDIR")).join("check-bench-time.txt");
    let out = Command::new("timeout")
        .arg(timeout.to_string())
        .arg("/usr/bin/time")
        .args(["-f", "%U %S %e %M", "-o"])
        .arg(&report)
        .arg(sctc)
        .arg("check")
        .arg(file)
        .output()
        .map_err(|e| format!("cannot run /usr/bin/time: {e}"))?;
    match out.status.code() {
        Some(0) => {}
        Some(124) => return Err(format!("did not finish in {timeout} s")),
        code => {
            return Err(format!(
                "exit {code:?}: {}{}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    let text = std::fs::read_to_string(&report).map_err(|e| format!("time's report: {e}"))?;
    let fields: Vec<f64> = text
        .lines()
        .last()
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|f| f.parse().ok())
        .collect();
    let [user, sys, wall, kb] = fields[..] else {
        return Err(format!("unexpected report of /usr/bin/time: {text}"));
    };
    Ok(Run {
        cpu: user + sys,
        wall,
        rss: kb as u64 * 1024,
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
    })
}

/// The states of the automaton `name` in the check's table.
fn states_of(stdout: &str, name: &str) -> Option<u64> {
    stdout.lines().find_map(|l| {
        let mut w = l.split_whitespace();
        (w.next() == Some(name)).then(|| w.nth(1)?.parse().ok())?
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// formation3.sct with its partition replaced by `rings` × `sectors`.
fn variant(spec: &str, rings: usize, sectors: usize) -> String {
    let from = "    rings = 4;\n    sectors = 12;\n";
    assert!(spec.contains(from), "specs/formation3.sct declares 4 × 12");
    spec.replace(
        from,
        &format!("    rings = {rings};\n    sectors = {sectors};\n"),
    )
}

/// The CPU time (user + system, all threads) this process has used, in
/// seconds, from `/proc/self/stat` (clock ticks of 1/100 s).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command name (which is in parentheses).
    let rest = stat.rsplit(')').next().unwrap_or_default();
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|v| v.parse().unwrap_or(0.0))
        .collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 here.
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}

/// The one-line declarations and checks of `spec` (the statements after
/// the formation), and the text before the first of them.
fn statements(spec: &str) -> (String, Vec<String>) {
    let starts = ["plant ", "spec ", "supervisor ", "check "];
    let mut head = String::new();
    let mut stmts = Vec::new();
    for line in spec.lines() {
        if starts.iter().any(|s| line.starts_with(s)) {
            stmts.push(line.to_string());
        } else if stmts.is_empty() {
            head.push_str(line);
            head.push('\n');
        }
    }
    (head, stmts)
}

/// Each statement's CPU time in memory (module header), `runs` times, the
/// median of each.
fn per_statement(spec: &str, runs: usize) {
    let (head, stmts) = statements(spec);
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); stmts.len() + 1];
    for _ in 0..runs {
        for k in 0..=stmts.len() {
            let mut text = head.clone();
            for s in &stmts[..k] {
                text.push_str(s);
                text.push('\n');
            }
            let file = SourceFile::new("formation3.sct", text);
            let c0 = cpu_seconds();
            let report = driver::check(&file).unwrap_or_else(|d| panic!("prefix {k}: {d:?}"));
            times[k].push(cpu_seconds() - c0);
            assert!(
                report.checks.iter().all(|c| c.passed),
                "prefix {k}: a check fails"
            );
        }
    }
    let t: Vec<f64> = times.into_iter().map(median).collect();
    println!("\n## formation3 in memory: each statement's CPU time\n");
    println!("| statement | CPU (s) |");
    println!("| --- | ---: |");
    println!(
        "| the head (design, controllers, formation) | {:.2} |",
        t[0]
    );
    for (k, s) in stmts.iter().enumerate() {
        println!("| `{}` | {:.2} |", s.trim_end_matches(';'), t[k + 1] - t[k]);
    }
    println!(
        "| all ({} statements) | {:.2} |",
        stmts.len(),
        t[stmts.len()]
    );
    println!(
        "\n{runs} run(s) of each prefix, median; CPU of this process (user + system) \
         from /proc/self/stat, 10 ms ticks."
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let quick = args.iter().any(|a| a == "--quick");
    let only_statements = args.iter().any(|a| a == "--statements");
    let runs: usize = value("--runs").map_or(3, |v| v.parse().expect("--runs N"));
    let timeout: u64 = value("--timeout").map_or(600, |v| v.parse().expect("--timeout S"));
    let sctc =
        value("--sctc").map_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_sctc")), PathBuf::from);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let spec =
        std::fs::read_to_string(root.join("specs/formation3.sct")).expect("specs/formation3.sct");
    if only_statements {
        per_statement(&spec, runs);
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("check-bench");
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let mut instances: Vec<(String, PathBuf)> = Vec::new();
    for (r, s) in [(3, 8), (4, 12), (5, 16)] {
        if quick && (r, s) != (4, 12) {
            continue;
        }
        let path = if (r, s) == (4, 12) {
            root.join("specs/formation3.sct")
        } else {
            let p = dir.join(format!("formation3_{r}x{s}.sct"));
            std::fs::write(&p, variant(&spec, r, s)).expect("write the variant");
            p
        };
        instances.push((format!("{r} × {s}"), path));
    }
    println!("## `sctc check` of formation3 ({})\n", sctc.display());
    println!(
        "| partition | joint plant states | supervisor states | CPU (s) | wall (s) | peak RSS (MB) | growth (CPU) |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    let mut prev: Option<(f64, f64)> = None;
    for (label, path) in instances {
        let mut measured = Vec::new();
        let mut failure = None;
        for i in 0..runs {
            match run(&sctc, &path, timeout) {
                Ok(r) => measured.push(r),
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            }
            // A run far above the noise needs no repeat.
            if i == 0 && measured[0].cpu > 60.0 {
                break;
            }
        }
        if let Some(e) = failure.filter(|_| measured.is_empty()) {
            println!("| {label} | | | {e} | | | |");
            continue;
        }
        let out = &measured[0].stdout;
        let joint = states_of(out, "G_V").expect("the check's table lists G_V");
        let sup = states_of(out, "S_mono").expect("the check's table lists S_mono");
        let cpu = median(measured.iter().map(|r| r.cpu).collect());
        let wall = median(measured.iter().map(|r| r.wall).collect());
        let rss = measured.iter().map(|r| r.rss).max().unwrap_or(0);
        let growth = match prev {
            Some((n0, t0)) => format!("{:.2}", (cpu / t0).ln() / (joint as f64 / n0).ln()),
            None => "-".to_string(),
        };
        println!(
            "| {label} | {joint} | {sup} | {cpu:.2} | {wall:.2} | {:.0} | {growth} |",
            rss as f64 / 1e6
        );
        prev = Some((joint as f64, cpu));
    }
    println!("\n{runs} run(s) each: median CPU (user + system) and wall time, largest peak RSS.");
    per_statement(&spec, runs);
}
