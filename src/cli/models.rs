//! Model files for the binary: reading `.cif`, `.wmod` and `.gen` by
//! their extension (CIF imports relative to the importing file), and
//! writing `-o FILE` in the format its extension names, through the
//! output contract of `output.rs`. The formats themselves are the
//! library's (`sctc::system::formats`).

use super::output;
use sctc::des::{Automaton, Limits};
use sctc::diagnostics::{Diagnostic, SourceFile};
use sctc::system::{Kind, System, SystemError};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The most files one model may import (directly or not).
const MAX_IMPORTS: usize = 10_000;

/// Reads a model file; `read_file` reads one file as the binary does
/// (UTF-8 checked, located errors).
pub fn read_model(
    path: &Path,
    max_states: usize,
    read_file: impl Fn(&Path) -> Result<Arc<SourceFile>, Diagnostic>,
) -> Result<(System, Arc<SourceFile>), Diagnostic> {
    let file = read_file(path)?;
    let mut count = 0usize;
    let mut load = |from: &SourceFile, import: &str| -> Result<Arc<SourceFile>, String> {
        count += 1;
        if count > MAX_IMPORTS {
            return Err(format!("more than {MAX_IMPORTS} imports"));
        }
        let base = Path::new(&from.name).parent().unwrap_or(Path::new(""));
        let target: PathBuf = base.join(import);
        read_file(&target).map_err(|d| d.message)
    };
    let system = sctc::system::parse_model(&file, &mut load, max_states)?;
    Ok((system, file))
}

/// The diagnostic of a failed model command.
pub fn diagnostic(e: SystemError) -> Diagnostic {
    match e {
        SystemError::Model(d) => d,
        SystemError::Des(e) => sctc::commands::diagnostic(e, None),
    }
}

/// Writes `a` to `path` in the format of its extension (all or nothing).
pub fn write_automaton(path: &Path, a: &Automaton, kind: Kind) -> Result<(), Diagnostic> {
    // A .gen's text goes to the file as it is made: a product's text can
    // be larger than the product.
    if path.extension().is_some_and(|e| e == "gen") {
        return output::write_file_with(path, |w| sctc::faudes::write_gen_to(a, w))
            .map_err(|e| super::run::output_error(&e));
    }
    let text = sctc::system::write_automaton(&path.display().to_string(), a, kind)?;
    output::write_file(path, text.as_bytes()).map_err(|e| super::run::output_error(&e))
}

/// Writes a whole model to `path` in the format of its extension.
pub fn write_system(path: &Path, s: &System, limits: &Limits) -> Result<(), Diagnostic> {
    let text =
        sctc::system::write_model(&path.display().to_string(), s, limits).map_err(diagnostic)?;
    output::write_file(path, text.as_bytes()).map_err(|e| super::run::output_error(&e))
}
