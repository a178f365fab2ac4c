//! The system programs some tests drive (Graphviz's `dot`, Chromium), found
//! on the PATH or set up like the libFAUDES venv is: so that `cargo test`
//! on a fresh machine does its own set-up, as the README promises.
//!
//! A missing program is installed from Debian's packages only when the
//! tests run as root with `apt-get` at hand (CI, a fresh container); on a
//! developer's machine nothing is installed behind their back, and the
//! test fails saying which package to install.

use std::path::PathBuf;
use std::process::Command;
use std::sync::Mutex;

/// One installer at a time: tests run on several threads, and apt-get
/// holds its own lock and fails rather than waits.
static INSTALL: Mutex<()> = Mutex::new(());

/// The path of `program`, installing Debian's `package` first when it is
/// missing and this process may (see the module header).
pub fn require(program: &str, package: &str) -> PathBuf {
    let _guard = INSTALL.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = find(program) {
        return p;
    }
    let root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| o.stdout.trim_ascii() == b"0");
    let how = format!("install it with `apt-get install {package}` (.ci/run does)");
    assert!(
        root && find("apt-get").is_some(),
        "`{program}` is not on the PATH: {how}"
    );
    let apt = |args: &[&str]| {
        Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .output()
            .map(|o| {
                (
                    o.status.success(),
                    String::from_utf8_lossy(&o.stderr).into_owned(),
                )
            })
    };
    let _ = apt(&["update", "-qq"]);
    let (ok, err) = apt(&["install", "-y", "-qq", package]).unwrap_or((false, String::new()));
    assert!(
        ok,
        "`{program}` is missing and `apt-get install {package}` failed: {err}"
    );
    find(program).unwrap_or_else(|| panic!("`apt-get install {package}` gave no `{program}`"))
}

/// `program` on the PATH, as the shell would find it.
fn find(program: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(program))
        .find(|p| p.is_file())
}

/// The path of `program` as [`require`] finds or installs it, or `None`
/// where it is truly absent: not on the PATH and this process may not
/// install it (a developer's machine). Under CI (`CI` set) it is required.
pub fn optional(program: &str, package: &str) -> Option<PathBuf> {
    let can_install = find("apt-get").is_some()
        && Command::new("id")
            .arg("-u")
            .output()
            .is_ok_and(|o| o.stdout.trim_ascii() == b"0");
    if find(program).is_some() || can_install || std::env::var_os("CI").is_some() {
        Some(require(program, package))
    } else {
        None
    }
}
