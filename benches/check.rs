//! Benchmark: `sctc check` of the three-follower formation as a user runs
//! it (docs/benchmarks.md, "formation3 check"): the release binary, whole
//! process, CPU time (user + system) and peak resident memory as
//! `/usr/bin/time` reports them, and wall time.
//!
//! Instances: `specs/formation3.sct` itself (every follower 4 × 12) and the
//! same file with the partition replaced by 3 × 8 and 5 × 16 (written to a
//! scratch folder), so that the growth of the cost with the joint plant is
//! visible; "growth" is log(t₂/t₁) / log(n₂/n₁) in the joint plant's states
//! against the row above (1 linear, 2 quadratic). Every run must exit 0 or
//! 1 (a check fails: at 3 × 8 the modular supervisor conflicts, which the
//! check reports), and the table gives the checks that hold; the joint
//! plant's size is read from the check's own table.
//!
//! Then, in memory, each statement's CPU time (`-- --statements` alone
//! skips the binary): formation3.sct elaborated in this process, the
//! process's CPU clock read after each statement. Results a later
//! statement shares with an earlier one (a product, a closed loop, the
//! inclusions of `L(A) == L(B)` and `Lm(A) == Lm(B)`) count where first
//! computed.
//!
//! `-- --sctc PATH` measures another binary (an older build, for the
//! before/after table; the statements are then not timed); `-- --runs N` (default 3) runs each instance N times
//! and reports the median CPU and wall time and the largest peak;
//! `-- --quick` runs formation3 only; `-- --timeout S` gives up on an
//! instance whose first run takes longer than S seconds (default 600).

#[path = "cpu.rs"]
mod cpu;
use cpu::cpu_seconds;

use sctc::diagnostics::SourceFile;
use sctc::syntax::ast::Statement;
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
        // 1: a check fails, which the table says (3 × 8 has failing ones).
        Some(0 | 1) => {}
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

/// The check's summary: "10 checks, 10 passed, 0 failed" → "10 / 10".
fn passed(stdout: &str) -> String {
    stdout
        .lines()
        .rev()
        .find_map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w.len() >= 4 && w[1] == "checks,").then(|| format!("{} / {}", w[2], w[0]))
        })
        .unwrap_or_else(|| "?".into())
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

/// Each statement's CPU time in memory (module header): formation3.sct
/// parsed and elaborated in this process (`model::elaborate_observed`),
/// the CPU clock read after each statement; `runs` times, the median of
/// each statement.
fn per_statement(spec: &str, runs: usize) {
    let file = SourceFile::new("formation3.sct", spec.to_string());
    let ast = sctc::syntax::parse(&file).expect("specs/formation3.sct parses");
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); ast.statements.len()];
    let mut totals = Vec::new();
    for _ in 0..runs {
        let c0 = cpu_seconds();
        let mut last = c0;
        let model = sctc::model::elaborate_observed(
            &file,
            &ast,
            sctc::des::Budget::default(),
            &sctc::model::Loader::default(),
            &mut |i| {
                let now = cpu_seconds();
                times[i].push(now - last);
                last = now;
            },
        )
        .unwrap_or_else(|d| panic!("formation3.sct: {d:?}"));
        totals.push(cpu_seconds() - c0);
        assert!(model.checks.iter().all(|c| c.passed), "every check holds");
    }
    let t: Vec<f64> = times.into_iter().map(median).collect();
    println!("\n## formation3 in memory: each statement's CPU time\n");
    println!("| statement | CPU (s) |");
    println!("| --- | ---: |");
    let mut rest = 0.0;
    for (st, t) in ast.statements.iter().zip(&t) {
        match st {
            Statement::Automaton(d) => {
                let text = spec[d.span.start..d.span.end].split_whitespace();
                println!("| `{}` | {t:.2} |", text.collect::<Vec<_>>().join(" "));
            }
            Statement::Check(c) => println!("| `check {}` | {t:.2} |", c.text),
            _ => rest += t,
        }
    }
    println!("| the other statements (design, controllers, formation, scenario) | {rest:.2} |");
    println!("| elaboration, all | {:.2} |", median(totals));
    println!(
        "\n{runs} run(s), median of each; CPU of this process (user + system) \
         from /proc/self/stat, 10 ms ticks, read after each statement."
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
        "| partition | joint plant states | supervisor states | checks passed | CPU (s) | wall (s) | peak RSS (MB) | growth (CPU) |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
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
            println!("| {label} | | | | {e} | | | |");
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
            "| {label} | {joint} | {sup} | {} | {cpu:.2} | {wall:.2} | {:.0} | {growth} |",
            passed(out),
            rss as f64 / 1e6
        );
        prev = Some((joint as f64, cpu));
    }
    println!("\n{runs} run(s) each: median CPU (user + system) and wall time, largest peak RSS.");
    // The statements are timed in this process, on this build's library:
    // not a measure of another binary.
    if value("--sctc").is_none() {
        per_statement(&spec, runs);
    }
}
