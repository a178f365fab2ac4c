//! `import "model.cif";` in a `.sct` file: a model file's automata (CIF,
//! Waters `.wmod`, libFAUDES `.gen`) brought in by name, each with its
//! events.
//!
//! The library reads no files: the caller gives a [`Loader`] (the binary
//! reads from disk; tests give a map of texts). Paths are resolved here,
//! relative to the importing file and normalised lexically, so that one
//! file reached by two spellings (`m.cif`, `./m.cif`) is one file, and the
//! same resolution applies to CIF's own `import`s inside the model. Every
//! failure is one error with the caret on the import's path in the `.sct`
//! file and, where the model file has one, its own location as a second
//! label (a parse error in `m.cif` shows both places).
//!
//! A model keeps its kinds (plant → plant, requirement → spec, supervisor →
//! supervisor, none → automaton). Guards, marker and initial predicates and
//! state requirements have no `.sct` counterpart on an automaton, so a
//! model with them is refused at the import (synthesise it with `sctc
//! supcon MODEL`, or state the requirement with `forbid`). A file imported
//! twice, directly or through another model's imports, brings its automata
//! in once; CIF's own import cycles are CIF's resolver's business.

use super::{Elaborator, EventInfo, ModelAutomaton, Res, SymbolKind};
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use crate::syntax::ast::{self, AutomatonKind};
use crate::system::Kind;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

/// Reads one file by its resolved path; an error is a diagnostic (located
/// in that file when it is, e.g. a byte that is not UTF-8).
pub type ReadFn = dyn Fn(&str) -> Result<Arc<SourceFile>, Diagnostic> + Send + Sync;

/// The most files one `.sct` file may import, directly or through CIF's
/// imports.
pub const MAX_IMPORTS: usize = 10_000;

/// How `import` reads files. The default refuses every import (a file
/// given as text alone has no folder to import from).
#[derive(Clone, Default)]
pub struct Loader {
    read: Option<Arc<ReadFn>>,
}

/// Two loaders are equal when they are the same loader.
impl PartialEq for Loader {
    fn eq(&self, other: &Self) -> bool {
        match (&self.read, &other.read) {
            (None, None) => true,
            (Some(a), Some(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl std::fmt::Debug for Loader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.read.is_some() {
            "Loader(files)"
        } else {
            "Loader(none)"
        })
    }
}

impl Loader {
    /// A loader that reads a resolved path with `read`.
    pub fn new(
        read: impl Fn(&str) -> Result<Arc<SourceFile>, Diagnostic> + Send + Sync + 'static,
    ) -> Self {
        Loader {
            read: Some(Arc::new(read)),
        }
    }

    /// A loader over texts in memory, keyed by their resolved paths
    /// (`specs/plant.cif` for `import "plant.cif";` in `specs/a.sct`).
    pub fn in_memory<K: Into<String>, V: Into<String>>(
        files: impl IntoIterator<Item = (K, V)>,
    ) -> Self {
        let files: std::collections::BTreeMap<String, Arc<SourceFile>> = files
            .into_iter()
            .map(|(k, v)| {
                let k = normalise(Path::new(&k.into()));
                (k.clone(), SourceFile::new(k, v))
            })
            .collect();
        Loader::new(move |path| {
            files
                .get(path)
                .cloned()
                .ok_or_else(|| Diagnostic::error(format!("cannot read `{path}`: no such file")))
        })
    }

    /// This loader, also recording in `log` every file it reads, in order:
    /// what a cache keyed by the importing file must be keyed by too
    /// (`driver::kit`).
    pub fn logged(&self, log: Arc<std::sync::Mutex<Vec<Arc<SourceFile>>>>) -> Loader {
        match &self.read {
            None => Loader::default(),
            Some(read) => {
                let read = read.clone();
                Loader::new(move |path| {
                    let f = read(path)?;
                    log.lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push(f.clone());
                    Ok(f)
                })
            }
        }
    }

    /// The path `import` names from the file `from`: relative to `from`'s
    /// folder, normalised.
    pub fn resolve(from: &SourceFile, path: &str) -> String {
        let base = Path::new(&from.name).parent().unwrap_or(Path::new(""));
        normalise(&base.join(path))
    }

    /// Reads the file `path` names from `from`.
    pub fn load(&self, from: &SourceFile, path: &str) -> Result<Arc<SourceFile>, Diagnostic> {
        let resolved = Self::resolve(from, path);
        match &self.read {
            Some(read) => read(&resolved),
            None => Err(Diagnostic::error(format!(
                "imports are not available here (`{resolved}`)"
            ))),
        }
    }
}

/// `a/./b/../c` → `a/c`, lexically (a leading `..` stays).
fn normalise(p: &Path) -> String {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out.display().to_string()
}

/// The error of an import: the caret on the path, the model file's own
/// place (when there is one) as a second label.
fn import_error(decl: &ast::ImportDecl, inner: Diagnostic) -> Diagnostic {
    // The model's place is in the message too (`m.cif:3:26: ...`), for
    // `--format json`, which has one location per diagnostic.
    let mut d = Diagnostic::error(format!("cannot import `{}`: {inner}", decl.path))
        .at(decl.path_span.clone())
        .with_label("imported here");
    if let Some(s) = inner.span {
        d = d.with_secondary(s, inner.label.unwrap_or_default());
    }
    if let Some(h) = inner.hint {
        d = d.with_hint(h);
    }
    d
}

impl Elaborator {
    /// `import "model.cif";`
    pub(super) fn import(&mut self, decl: &ast::ImportDecl) -> Res<()> {
        let lower = decl.path.to_ascii_lowercase();
        if !(lower.ends_with(".cif") || lower.ends_with(".wmod") || lower.ends_with(".gen")) {
            let d = Diagnostic::error(format!("`{}` is not a model file", decl.path))
                .at(decl.path_span.clone())
                .with_label("expected a .cif, .wmod or .gen file")
                .with_hint(
                    "`import` brings in the automata of a CIF, Waters or libFAUDES model file",
                );
            return self.error(d);
        }
        let loader = self.loader.clone();
        let file = match loader.load(&self.file, &decl.path) {
            Ok(f) => f,
            Err(inner) => return self.error(import_error(decl, inner)),
        };
        if self.imported.contains(&file.name) {
            // Imported before: its automata are already here.
            return Ok(());
        }
        let before = self.imported.len();
        let mut loaded: Vec<String> = Vec::new();
        let mut cif_load = |from: &SourceFile, path: &str| -> Result<Arc<SourceFile>, String> {
            if before + loaded.len() >= MAX_IMPORTS {
                return Err(format!("more than {MAX_IMPORTS} imports"));
            }
            let f = loader.load(from, path).map_err(|d| d.to_string())?;
            loaded.push(f.name.clone());
            Ok(f)
        };
        let parsed = crate::system::parse_model(&file, &mut cif_load, self.budget.max_states);
        self.imported.push(file.name.clone());
        self.imported.extend(loaded);
        let system = match parsed {
            Ok(s) => s,
            Err(inner) => return self.error(import_error(decl, inner)),
        };
        if let Err(inner) = plain_for_sct(&system) {
            return self.error(import_error(decl, inner));
        }
        if let Err(inner) = system.check_controllability_declared() {
            return self.error(import_error(decl, inner));
        }
        for w in &system.warnings {
            self.notes.push(format!("{}: warning: {}", decl.path, w));
        }
        // Events first: the .sct file may declare them too, with the same
        // controllability.
        let mut failed = false;
        for (_, e) in system.events.iter() {
            if system.plain_events.contains(&e.name) {
                continue;
            }
            match self.events.get(&e.name) {
                Some(info) if info.controllable != e.controllable => {
                    let kind = |c: bool| if c { "controllable" } else { "uncontrollable" };
                    let mut d = Diagnostic::error(format!(
                        "event `{}` is {} in `{}` but declared {} here",
                        e.name,
                        kind(e.controllable),
                        decl.path,
                        kind(info.controllable)
                    ))
                    .at(decl.path_span.clone())
                    .with_label("imported here")
                    .with_secondary(info.span.clone(), "declared here");
                    if let Some(s) = system.event_spans.get(&e.name) {
                        d = d.with_secondary(
                            s.clone(),
                            format!("declared {}", kind(e.controllable)),
                        );
                    }
                    self.diags.push(d);
                    failed = true;
                }
                Some(_) => {}
                None => {
                    self.events.insert(
                        e.name.clone(),
                        EventInfo {
                            controllable: e.controllable,
                            span: decl.path_span.clone(),
                        },
                    );
                    if let Some(open) = e.name.find('[')
                        && e.name.ends_with(']')
                    {
                        let idx: Option<Vec<i64>> = e.name[open + 1..e.name.len() - 1]
                            .split(',')
                            .map(|s| s.trim().parse().ok())
                            .collect();
                        if let Some(idx) = idx {
                            self.families
                                .entry(e.name[..open].to_string())
                                .or_default()
                                .push(idx);
                        }
                    }
                }
            }
        }
        for c in system.components {
            // A component of a file an earlier import brought in (a CIF
            // import shared by two models) is already here.
            if let Some(s) = &c.span
                && s.file.name != file.name
                && self.imported[..before].contains(&s.file.name)
                && self.automata.iter().any(|a| a.name == c.automaton.name)
            {
                continue;
            }
            let name = if c.automaton.name.is_empty() {
                stem(&file.name)
            } else {
                c.automaton.name.clone()
            };
            if let Some((k, first)) = self.symbols.get(&name) {
                let mut d = Diagnostic::error(format!(
                    "`{}` imports `{name}`, which is already declared as {}",
                    decl.path,
                    k.describe()
                ))
                .at(decl.path_span.clone())
                .with_label(format!("brings in `{name}`"))
                .with_secondary(first.clone(), "first declared here");
                if let Some(s) = &c.span {
                    d = d.with_secondary(s.clone(), format!("`{name}` in the model"));
                }
                d = d.with_hint(
                    "rename one of them; a .sct name and an imported automaton's name must differ",
                );
                self.diags.push(d);
                self.poisoned.insert(name);
                failed = true;
                continue;
            }
            let ident = ast::Ident {
                name: name.clone(),
                span: decl.path_span.clone(),
            };
            self.symbols
                .insert(name.clone(), (SymbolKind::Automaton, ident.span.clone()));
            let kind = match c.kind {
                Kind::Plant => AutomatonKind::Plant,
                Kind::Requirement => AutomatonKind::Spec,
                Kind::Supervisor => AutomatonKind::Supervisor,
                Kind::None => AutomatonKind::Automaton,
            };
            self.automata.push(ModelAutomaton {
                name: name.clone(),
                kind,
                automaton: c.automaton.named(name),
                origin: format!("import \"{}\"", decl.path),
                span: ident.span,
                partition: None,
            });
        }
        if failed { Err(super::Reported) } else { Ok(()) }
    }
}

/// A model whose automata are plain automata: guards, marker and initial
/// predicates and state requirements are refused, at the first of them.
fn plain_for_sct(s: &System) -> Result<(), Diagnostic> {
    let refuse = |what: &str, span: Option<Span>| {
        let d = Diagnostic::error(format!(
            "the model has {what}, which a .sct automaton cannot hold"
        ))
        .with_hint("import models of plain automata; synthesise this one with `sctc supcon MODEL`, or state forbidden states with `forbid(A, ...)`");
        match span {
            Some(s) => d.at(s).with_label(what.to_string()),
            None => d,
        }
    };
    if let Some(c) = s.components.iter().find(|c| !c.guards.is_empty()) {
        return Err(refuse("edge guards", c.span.clone()));
    }
    if let Some(r) = s.requirements.first() {
        let span = match r {
            crate::system::Requirement::Invariant(_, s)
            | crate::system::Requirement::Needs(_, _, s) => s.clone(),
        };
        return Err(refuse("state requirements", span));
    }
    if !s.marked.is_empty() || !s.initial.is_empty() {
        return Err(refuse("marker or initial predicates", None));
    }
    Ok(())
}

use crate::system::System;

fn stem(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    base.rsplit_once('.').map_or(base, |(s, _)| s).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_resolve_relative_to_the_importer_and_normalise() {
        let f = SourceFile::new("specs/a.sct", "");
        assert_eq!(Loader::resolve(&f, "m.cif"), "specs/m.cif");
        assert_eq!(Loader::resolve(&f, "./m.cif"), "specs/m.cif");
        assert_eq!(Loader::resolve(&f, "../models/m.cif"), "models/m.cif");
        let top = SourceFile::new("a.sct", "");
        assert_eq!(Loader::resolve(&top, "../m.cif"), "../m.cif");
    }
}
