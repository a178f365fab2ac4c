//! Calls `tests/faudes/oracle.py`, the libFAUDES reference, from Rust tests.
//!
//! The interpreter is a virtual environment under `target/` that the first
//! call creates and gives the pinned `faudes` (see `tests/faudes/venv.rs`),
//! so `cargo test` does its own set-up on a fresh machine, as the README
//! promises, and never installs into the user's Python. When that fails,
//! or python3 is missing, every caller fails with a message that says so.
//! These tests must never pass by skipping.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

pub fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/faudes/oracle.py")
}

/// A fresh scratch folder for one test, under Cargo's per-target temp dir.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}

#[path = "../faudes/venv.rs"]
mod venv;

fn invoke(args: &[&str]) -> String {
    static PYTHON: std::sync::OnceLock<Result<PathBuf, String>> = std::sync::OnceLock::new();
    match PYTHON.get_or_init(venv::python) {
        Ok(py) => invoke_with(&py.display().to_string(), &[], args),
        Err(e) => panic!(
            "cannot set up the libFAUDES oracle's Python environment: {e}; the differential \
             tests need python3 with venv and pip, and {}",
            venv::FAUDES_PIN
        ),
    }
}

#[test]
fn the_oracle_runs_in_its_own_environment_under_target() {
    let py = venv::python().expect("venv");
    assert!(py.starts_with(Path::new(env!("CARGO_TARGET_TMPDIR")).parent().unwrap()));
    let out = Command::new(&py)
        .args([
            "-c",
            "import sys, faudes; print(sys.prefix != sys.base_prefix)",
        ])
        .output()
        .expect("run the venv's python");
    // faudes prints warnings about optional modules on stdout; the answer is last.
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().last(), Some("True"), "{text}");
}

/// Runs the oracle with interpreter `python` and interpreter options
/// `python_args` (the tests of the failure messages change both).
fn invoke_with(python: &str, python_args: &[&str], args: &[&str]) -> String {
    let out = match Command::new(python)
        .args(python_args)
        .arg(script())
        .args(args)
        .output()
    {
        Ok(o) => o,
        Err(e) => panic!(
            "cannot run {python} ({e}); the libFAUDES differential tests need python3 \
             with the `faudes` module (pip install faudes)"
        ),
    };
    let stderr = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => String::from_utf8(out.stdout).expect("oracle output is UTF-8"),
        Some(3) => panic!(
            "the Python module `faudes` is not installed; these tests compare sctc \
             with libFAUDES and cannot run without it (pip install faudes): {stderr}"
        ),
        _ => panic!("oracle.py {args:?} failed: {stderr}"),
    }
}

/// Runs one oracle command and returns its JSON answer.
pub fn run(args: &[&str]) -> Value {
    let text = invoke(args);
    serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("bad oracle JSON {text:?}: {e}"))
}

/// Runs many commands in one Python process. Each answer is `Ok(value)` or
/// `Err(libFAUDES's message)`, in the order of `commands`.
pub fn batch(dir: &Path, commands: &[Vec<String>]) -> Vec<Result<Value, String>> {
    let manifest = dir.join("manifest.jsonl");
    let text: String = commands
        .iter()
        .map(|c| serde_json::to_string(c).expect("serialise command") + "\n")
        .collect();
    std::fs::write(&manifest, text).expect("write manifest");
    let out = invoke(&["batch", manifest.to_str().expect("UTF-8 path")]);
    let answers: Vec<Result<Value, String>> = out
        .lines()
        .map(|l| {
            let v: Value = serde_json::from_str(l).expect("oracle batch line is JSON");
            match (v.get("ok"), v.get("error")) {
                (Some(ok), _) => Ok(ok.clone()),
                (_, Some(err)) => Err(err.as_str().unwrap_or_default().to_string()),
                _ => panic!("oracle batch line without ok/error: {l}"),
            }
        })
        .collect();
    assert_eq!(
        answers.len(),
        commands.len(),
        "the oracle answered {} of {} commands",
        answers.len(),
        commands.len()
    );
    answers
}

/// Reads a `.gen` file the oracle wrote. Results of libFAUDES operations on
/// nondeterministic inputs may be nondeterministic themselves, so the
/// reader is told to accept that.
pub fn read_gen(path: &Path) -> sctc::des::Automaton {
    let text = std::fs::read_to_string(path).expect("read oracle output");
    let f = sctc::diagnostics::SourceFile::new(path.display().to_string(), text);
    let options = sctc::faudes::ReadOptions {
        allow_nondeterminism: true,
        ..sctc::faudes::ReadOptions::default()
    };
    sctc::faudes::parse_gen_with(&f, &options).unwrap_or_else(|d| panic!("{}", d.render()))
}

/// A path as a command argument.
pub fn arg(p: &Path) -> String {
    p.to_str().expect("UTF-8 path").to_string()
}

fn panic_message(f: impl FnOnce() -> String + std::panic::UnwindSafe) -> String {
    match std::panic::catch_unwind(f) {
        Ok(out) => panic!("expected a failure, got output {out:?}"),
        Err(p) => p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default(),
    }
}

#[test]
fn missing_python_fails_with_a_clear_message() {
    let m = panic_message(|| invoke_with("python3-not-installed-here", &[], &["info", "x.gen"]));
    assert!(m.contains("cannot run python3-not-installed-here"), "{m}");
    assert!(m.contains("pip install faudes"), "{m}");
}

#[test]
fn missing_faudes_module_fails_with_a_clear_message() {
    // `-I -S` keep site-packages and PYTHONPATH off the module path, as on a machine
    // without faudes.
    let m = panic_message(|| invoke_with("python3", &["-I", "-S"], &["info", "x.gen"]));
    assert!(m.contains("`faudes` is not installed"), "{m}");
}

#[test]
fn oracle_reports_libfaudes_errors_and_timings() {
    let dir = scratch("oracle_basics");
    let bad = dir.join("bad.gen");
    std::fs::write(
        &bad,
        "<Generator> <Alphabet> a </Alphabet> <TransRel> x b y </TransRel> </Generator>",
    )
    .unwrap();
    let good = dir.join("good.gen");
    std::fs::write(
        &good,
        "<Generator> <Alphabet> a +C+ u </Alphabet> <States> x y </States>\n\
         <TransRel> x a y y u x </TransRel> <InitStates> x </InitStates> <MarkedStates> x </MarkedStates> </Generator>",
    )
    .unwrap();
    let answers = batch(
        &dir,
        &[
            vec!["info".into(), arg(&bad)],
            vec!["nonblocking".into(), arg(&good)],
            vec!["controllable".into(), arg(&good), arg(&good)],
            vec!["time-supcon".into(), arg(&good), arg(&good), "3".into()],
            vec!["time-parallel".into(), arg(&good), arg(&good), "3".into()],
            vec!["no-such-command".into()],
        ],
    );
    assert!(
        answers[0].as_ref().unwrap_err().contains("invalid event b"),
        "{:?}",
        answers[0]
    );
    assert_eq!(answers[1], Ok(Value::Bool(true)));
    assert_eq!(answers[2], Ok(Value::Bool(true)));
    for t in &answers[3..5] {
        let t = t.as_ref().expect("timing");
        assert!(t["median"].as_f64().expect("median") >= 0.0);
        assert_eq!(t["repeats"], 3);
    }
    assert!(answers[5].is_err());
    // A single command prints plain JSON.
    assert_eq!(run(&["nonblocking", &arg(&good)]), Value::Bool(true));
}
