//! The pipeline behind `sctc check` and `sctc build`: parse, elaborate,
//! report, and (for build) emit every output file in memory so the caller
//! can write them all or none.

use crate::diagnostics::{Diagnostic, SourceFile};
use crate::emit::{dot, report, svg};
use crate::model::{self, Model};
use std::collections::BTreeMap;
use std::sync::Arc;

pub use crate::emit::report::{AutomatonSummary, CheckReport};

/// Stack for parsing and elaboration: both recurse over the input's
/// nesting (bounded by the syntax layer), and a debug build's frames are
/// large, so the default 2–8 MB of a thread is not enough for the deepest
/// input the grammar accepts. The memory is reserved, not committed.
const STACK_BYTES: usize = 256 << 20;

/// Parses and elaborates a `.sct` file.
pub fn elaborate(file: &Arc<SourceFile>) -> Result<Model, Vec<Diagnostic>> {
    let run = || {
        let ast = crate::syntax::parse(file)?;
        model::elaborate(file, &ast)
    };
    std::thread::scope(|scope| {
        match std::thread::Builder::new()
            .name("sctc-elaborate".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(scope, run)
        {
            Ok(handle) => handle
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread to be had: run here and rely on the depth bound.
            Err(_) => run(),
        }
    })
}

/// Checks a specification: its automata and the verdict of every `check`.
pub fn check(file: &Arc<SourceFile>) -> Result<CheckReport, Vec<Diagnostic>> {
    Ok(CheckReport::of(&elaborate(file)?))
}

/// What `build` should produce besides the DOT files and the report.
#[derive(Clone, Debug)]
pub struct BuildOptions {
    /// Render an SVG per automaton (Graphviz when installed, else layout-rs).
    pub svg: bool,
}

impl Default for BuildOptions {
    fn default() -> Self {
        BuildOptions { svg: true }
    }
}

/// Every output of a build, by path relative to the output folder.
#[derive(Clone, Debug)]
pub struct BuildOutput {
    pub files: BTreeMap<String, Vec<u8>>,
    pub report: CheckReport,
}

/// Builds a specification: per automaton `NAME.dot`, `NAME.svg` and
/// `NAME.gen` (libFAUDES); per
/// scenario `NAME_trajectory.svg`, `NAME_velocity.svg` and
/// `NAME_distance.svg` (a scenario whose run has problems counts as a
/// failed check); and `report.json`.
pub fn build(
    file: &Arc<SourceFile>,
    options: &BuildOptions,
) -> Result<BuildOutput, Vec<Diagnostic>> {
    let model = elaborate(file)?;
    let mut report = CheckReport::of(&model);
    let mut files = BTreeMap::new();
    let mut errors = Vec::new();
    for sc in &model.scenarios {
        let (Some(certified), Some(sup)) = (&model.certified, model.automaton(&sc.supervisor))
        else {
            errors.push(Diagnostic::error(format!(
                "scenario `{}` cannot be simulated: its design or supervisor is missing",
                sc.name
            )));
            continue;
        };
        match model::hybrid_bridge::simulate(certified, &sup.automaton, sc) {
            Ok(run) => {
                for (suffix, svg) in run.plots {
                    files.insert(format!("{}_{suffix}.svg", sc.name), svg.into_bytes());
                }
                report.simulations.push(run.report);
                report.checks.push(model::CheckOutcome {
                    name: format!("simulate {}", sc.name),
                    passed: run.problems.is_empty(),
                    counterexample: None,
                    detail: if run.problems.is_empty() {
                        format!("the run under `{}` has no problems", sc.supervisor)
                    } else {
                        run.problems.join("; ")
                    },
                    line: sc.line,
                });
            }
            Err(d) => errors.push(d),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    for m in &model.automata {
        let d = dot::to_dot(&m.automaton);
        if options.svg {
            let (s, _) = svg::render(&d);
            files.insert(format!("{}.svg", m.name), s.into_bytes());
        }
        files.insert(format!("{}.dot", m.name), d.into_bytes());
        files.insert(
            format!("{}.gen", m.name),
            crate::faudes::write_gen(&m.automaton).into_bytes(),
        );
    }
    files.insert("report.json".to_string(), report.to_json().into_bytes());
    Ok(BuildOutput { files, report })
}

/// The stable text form of every automaton of a model, for snapshots.
pub fn model_text(model: &Model) -> String {
    let mut out = String::new();
    for m in &model.automata {
        out.push_str(&format!(
            "// {} {} = {}\n",
            m.kind.as_str(),
            m.name,
            m.origin
        ));
        out.push_str(&report::automaton_text(&m.automaton));
        out.push('\n');
    }
    out
}
