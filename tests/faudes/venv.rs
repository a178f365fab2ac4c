//! The Python interpreter of the libFAUDES oracle: a virtual environment
//! under Cargo's `target/` folder (`target/faudes-venv`), created and
//! given the pinned `faudes` on first use. Tests and benchmarks never
//! install anything into the user's own Python; the environment sees the
//! system's site-packages, so a machine that already has `faudes` needs no
//! download. Included with `#[path]` by `tests/it/oracle.rs` and the
//! benchmarks, so that they share one set-up.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The libFAUDES version the oracle is checked against.
pub const FAUDES_PIN: &str = "faudes==2.34.*";

/// `target/faudes-venv`, from the folder Cargo gives tests and benchmarks
/// for scratch files (`target/tmp`).
pub fn venv_dir() -> PathBuf {
    let tmp = Path::new(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(tmp).join("faudes-venv")
}

/// The environment's interpreter, set up if needed: creates the venv with
/// `python3 -m venv --system-site-packages` and pip-installs [`FAUDES_PIN`]
/// into it when `import faudes` fails there. A file lock keeps concurrent
/// test and benchmark processes from setting it up twice. Errors say what
/// failed; the caller reports them.
pub fn python() -> Result<PathBuf, String> {
    let dir = venv_dir();
    let py = dir.join("bin/python");
    let parent = dir.parent().unwrap_or(&dir);
    std::fs::create_dir_all(parent)
        .map_err(|e| format!("cannot create {}: {e}", parent.display()))?;
    let lock_path = parent.join("faudes-venv.lock");
    let lock = std::fs::File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&lock_path)
        .map_err(|e| format!("cannot open {}: {e}", lock_path.display()))?;
    lock.lock()
        .map_err(|e| format!("cannot lock {}: {e}", lock_path.display()))?;
    let has_faudes = |py: &Path| {
        Command::new(py)
            .args(["-c", "import faudes"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !py.exists() {
        let out = Command::new("python3")
            .args(["-m", "venv", "--system-site-packages"])
            .arg(&dir)
            .output()
            .map_err(|e| format!("cannot run python3 ({e}) to create {}", dir.display()))?;
        if !out.status.success() {
            return Err(format!(
                "python3 -m venv {} failed: {}",
                dir.display(),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    if !has_faudes(&py) {
        let out = Command::new(&py)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                FAUDES_PIN,
            ])
            .output()
            .map_err(|e| format!("cannot run {} -m pip ({e})", py.display()))?;
        if !out.status.success() {
            return Err(format!(
                "installing {FAUDES_PIN} into {} failed: {}",
                dir.display(),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    Ok(py)
}
