//! Calls `tests/faudes/oracle.py`, the libFAUDES reference, from Rust tests.
//!
//! When python3 or the `faudes` module is missing, every caller fails with a
//! message that says so: these tests are part of CI, which installs faudes,
//! and must never pass by skipping.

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

fn invoke(args: &[&str]) -> String {
    let out = match Command::new("python3").arg(script()).args(args).output() {
        Ok(o) => o,
        Err(e) => panic!(
            "cannot run python3 ({e}); the libFAUDES differential tests need python3 \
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

/// A path as a command argument.
pub fn arg(p: &Path) -> String {
    p.to_str().expect("UTF-8 path").to_string()
}
