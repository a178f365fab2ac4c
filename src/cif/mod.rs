//! CIF (Eclipse ESCET's Compositional Interchange Format), the automaton
//! subset that supervisory control uses, read into a [`System`] and
//! written back from one.
//!
//! Read: `controllable`, `uncontrollable` and `event` declarations (several
//! names each, in groups and automata, referred to by dotted names such as
//! `R1.e01`); `plant`, `requirement`, `supervisor` and kind-less automata
//! with `alphabet`, `monitor`, `location [NAME]:` with `initial` and
//! `marked`, `edge e1, e2 [when PRED] [goto L];` (no `goto`: a self-loop);
//! `plant def` / `requirement def` / `group def` with event parameters and
//! their instances `X: D(args);`; groups; `import "file.cif";`; `//` and
//! `/* */` comments; annotations (`@state(…)`, skipped). Predicates are
//! over locations (`A.l`, `true`, `false`, `not`, `and`, `or`, `=>`,
//! `<=>`, `alg bool X = …;`): edge guards, marker and initial predicates
//! (`marked PRED;`), state requirements (`requirement invariant PRED;`,
//! forbidden states) and state-event requirements (`requirement e needs
//! PRED;`, `requirement PRED disables e;`).
//!
//! Refused, each with a located error naming the construct: variables
//! (`disc`, `cont`, `input`), constants, types, functions, data
//! expressions (numbers, comparisons, arithmetic), updates (`do`), urgency
//! (`urgent`, `now`), `tau` and event-less edges, channels, plant and
//! supervisor invariants, location invariants, equations, SVG and print
//! declarations. A model is never read as a different one.

pub mod ast;
mod lex;
mod parse;
mod resolve;
mod write;

pub use parse::is_keyword;
pub use resolve::Loader;
pub use write::{write_automaton, write_system};

use crate::diagnostics::{Diagnostic, SourceFile};
use crate::system::System;
use std::sync::Arc;

/// Reads a CIF file; `load` reads the files it imports (the library does
/// no I/O), relative to the importing file as the caller sees fit.
pub fn parse_cif(file: &Arc<SourceFile>, load: &mut Loader<'_>) -> Result<System, Diagnostic> {
    let items = parse::parse(file)?;
    resolve::resolve(file, items, load)
}

/// A loader for files without imports: every `import` is an error.
pub fn no_imports(_: &SourceFile, path: &str) -> Result<Arc<SourceFile>, String> {
    Err(format!("imports are not available here (`{path}`)"))
}

#[cfg(test)]
mod tests;
