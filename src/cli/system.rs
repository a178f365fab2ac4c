//! What the binary takes from the system for drawing, so that the library
//! does no process or file I/O: Graphviz (`dot -Tsvg` as a subprocess,
//! handed to `build` as [`sctc::emit::svg::Renderer::Dot`]) and the
//! installed fonts for PNG text ([`sctc::emit::png::Fonts`]).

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

/// The system's fonts for PNG text, with `sans-serif` mapped to a family
/// that is installed (fontdb's default, Arial, often is not). `None` when
/// the system has no fonts at all: a PNG without its text would mislead,
/// so none is written and stderr says why.
pub fn fonts() -> Option<sctc::emit::png::Fonts> {
    let mut db = resvg::usvg::fontdb::Database::new();
    db.load_system_fonts();
    if db.is_empty() {
        eprintln!(
            "warning: no fonts found, so no PNGs are written (install a font package such as fonts-dejavu-core)"
        );
        return None;
    }
    let families: Vec<String> = db
        .faces()
        .flat_map(|f| f.families.iter().map(|(n, _)| n.clone()))
        .collect();
    for want in ["Helvetica", "Arial", "Liberation Sans", "DejaVu Sans"] {
        if families.iter().any(|f| f == want) {
            db.set_sans_serif_family(want);
            break;
        }
    }
    Some(sctc::emit::png::Fonts(Arc::new(db)))
}
