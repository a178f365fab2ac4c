//! What the binary takes from the system for drawing, so that the library
//! does no process or file I/O: Graphviz (`dot -Tsvg` as a subprocess,
//! handed to `build` as [`sctc::emit::svg::Renderer::Dot`]). PNG text uses
//! the fonts bundled in the library ([`sctc::emit::png::Fonts::bundled`]).

use std::io::Write as _;
use std::process::{Command, Stdio};
use std::sync::Arc;

/// Runs `dot -Tsvg` on DOT text.
pub fn dot_to_svg(dot: &str) -> Result<String, String> {
    let mut child = Command::new("dot")
        .arg("-Tsvg")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot run `dot`: {e}"))?;
    child
        .stdin
        .take()
        .ok_or("no pipe to `dot`")?
        .write_all(dot.as_bytes())
        .map_err(|e| format!("cannot write to `dot`: {e}"))?;
    let out = child
        .wait_with_output()
        .map_err(|e| format!("`dot` did not finish: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!("`dot` failed: {}", err.trim()));
    }
    String::from_utf8(out.stdout).map_err(|_| "`dot` wrote invalid UTF-8".to_string())
}

/// True when `dot -V` runs.
pub fn available() -> bool {
    Command::new("dot")
        .arg("-V")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The renderer to pass to the library.
pub fn renderer() -> sctc::emit::svg::Renderer {
    sctc::emit::svg::Renderer::Dot(Arc::new(dot_to_svg))
}
