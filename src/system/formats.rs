//! Model files by their extension: `.cif`, `.wmod` and `.gen` read into a
//! [`System`], and a system or one automaton written as any of them. Pure
//! functions on text; the binary reads and writes the files.

use super::{Kind, System, SystemError};
use crate::cif::Loader;
use crate::des::{Automaton, Limits};
use crate::diagnostics::{Diagnostic, SourceFile};
use std::sync::Arc;

/// A model format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Cif,
    Wmod,
    Gen,
}

impl Format {
    /// The format of a file name, by its extension.
    pub fn of(name: &str) -> Option<Format> {
        let ext = name.rsplit_once('.').map(|(_, e)| e.to_ascii_lowercase())?;
        match ext.as_str() {
            "cif" => Some(Format::Cif),
            "wmod" => Some(Format::Wmod),
            "gen" => Some(Format::Gen),
            _ => None,
        }
    }

    /// The format of a file name, or the error for a name whose format
    /// sctc cannot read or write (asked before a command's work, so that
    /// a long synthesis does not end in a refused `-o`).
    pub fn require(name: &str) -> Result<Format, Diagnostic> {
        Format::of(name).ok_or_else(|| unknown_format(name))
    }
}

fn unknown_format(name: &str) -> Diagnostic {
    Diagnostic::error(format!("`{name}` is not a model file sctc knows"))
        .with_hint("model files end in .cif (CIF), .wmod (Waters/Supremica) or .gen (libFAUDES)")
}

/// Reads a model file by its extension (`.gen` for any other name);
/// `load` reads CIF imports.
pub fn parse_model(
    file: &Arc<SourceFile>,
    load: &mut Loader<'_>,
    max_states: usize,
) -> Result<System, Diagnostic> {
    match Format::of(&file.name) {
        Some(Format::Cif) => crate::cif::parse_cif(file, load),
        Some(Format::Wmod) => crate::wmod::parse_wmod(file, max_states),
        // A file of another name is read as libFAUDES, as sctc always has.
        Some(Format::Gen) | None => {
            let options = crate::faudes::ReadOptions {
                max_states,
                ..crate::faudes::ReadOptions::default()
            };
            crate::faudes::parse_gen_with(file, &options).map(System::single)
        }
    }
}

/// A system as the text of `name`'s format. A `.gen` file holds one
/// automaton: a system of several is composed first.
pub fn write_model(name: &str, system: &System, limits: &Limits) -> Result<String, SystemError> {
    match Format::of(name) {
        Some(Format::Cif) => Ok(crate::cif::write_system(system)?),
        Some(Format::Wmod) => Ok(crate::wmod::write_wmod(system)?),
        Some(Format::Gen) => Ok(crate::faudes::write_gen(&system.automaton(limits)?)),
        None => Err(unknown_format(name).into()),
    }
}

/// One automaton as the text of `name`'s format; in CIF and Waters it is
/// an automaton of `kind`.
pub fn write_automaton(name: &str, a: &Automaton, kind: Kind) -> Result<String, Diagnostic> {
    match Format::of(name) {
        Some(Format::Cif) => crate::cif::write_automaton(a, kind),
        Some(Format::Wmod) => {
            let mut s = System::single(a.clone());
            s.components[0].kind = kind;
            crate::wmod::write_wmod(&s)
        }
        Some(Format::Gen) => Ok(crate::faudes::write_gen(a)),
        None => Err(unknown_format(name)),
    }
}

impl System {
    /// The one automaton a system stands for in a command on automata:
    /// its only component, or the composition of all of them (with their
    /// guards and marker predicates; state requirements are requirements,
    /// not behaviour, and play no part).
    pub fn automaton(&self, limits: &Limits) -> Result<Automaton, SystemError> {
        match self.components.as_slice() {
            [] => Err(
                Diagnostic::error(format!("`{}` holds no automaton", self.name))
                    .with_hint("declare one, e.g. `plant P: location: initial; marked; end`")
                    .into(),
            ),
            [c] if c.guards.is_empty() && self.marked.is_empty() && self.initial.is_empty() => {
                Ok(c.automaton.clone())
            }
            _ => {
                let all: Vec<usize> = (0..self.components.len()).collect();
                Ok(self.compose(&all, &self.name, limits)?.automaton)
            }
        }
    }
}

impl System {
    /// [`System::automaton`] without a copy of a lone automaton (a `.gen`
    /// file of millions of states is not cloned).
    pub fn into_automaton(mut self, limits: &Limits) -> Result<Automaton, SystemError> {
        if self.components.len() == 1
            && self.components[0].guards.is_empty()
            && self.marked.is_empty()
            && self.initial.is_empty()
        {
            return Ok(self.components.swap_remove(0).automaton);
        }
        self.automaton(limits)
    }
}
