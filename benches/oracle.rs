//! libFAUDES for the benchmarks: `tests/faudes/oracle.py` run by the
//! interpreter of the virtual environment the tests create
//! (`tests/faudes/venv.rs`), shared by `benches/supcon.rs` and
//! `benches/gen_io.rs` (included with `#[path]`).

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../tests/faudes/venv.rs"]
mod venv;

fn python() -> PathBuf {
    venv::python().unwrap_or_else(|e| panic!("libFAUDES oracle: {e}"))
}

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/faudes/oracle.py")
}

/// `python3 oracle.py ARGS`, to run or to time as a whole process.
#[allow(dead_code)]
pub fn command(args: &[&str]) -> Command {
    let mut c = Command::new(python());
    c.arg(script()).args(args);
    c
}

/// Runs one oracle command and returns its JSON answer, the last line of
/// its output (faudes prints warnings on stdout before it).
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = command(args).output().expect("run the oracle");
    assert!(
        out.status.success(),
        "libFAUDES oracle {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.lines().last().unwrap_or("")).expect("oracle JSON")
}
