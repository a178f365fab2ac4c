//! The pipeline behind `sctc check`, `build` and `simulate` for `.sct`
//! files: parse and elaborate ([`elaborate`]), then — for `build` — fly
//! every scenario, draw, generate and report ([`build`]), or — for
//! `simulate` — fly the scenarios asked for and make their files
//! ([`simulate`]). Every output is made in memory; the caller writes them
//! all or none. File names come from [`outputs`].

pub mod build;
pub mod kit;
pub mod outputs;
pub mod simulate;

use crate::des::Budget;
use crate::diagnostics::{Diagnostic, SourceFile};
use crate::emit::report;
pub use crate::model::Loader;
use crate::model::{self, Model};
use std::sync::Arc;

pub use crate::emit::report::{AutomatonSummary, CheckReport};
pub use build::{BuildOptions, BuildOutput, build};
pub use kit::{CacheUse, NoCache, RunCache};
pub use simulate::{
    ADHOC_SCENARIO, SimProgress, SimulateOutput, SimulateRequest, SimulatedRun, simulate,
};

/// Stack for parsing and elaboration: both recurse over the input's
/// nesting (bounded by the syntax layer), and a debug build's frames are
/// large, so the default 2–8 MB of a thread is not enough for the deepest
/// input the grammar accepts. The memory is reserved, not committed.
const STACK_BYTES: usize = 256 << 20;

/// Parses and elaborates a `.sct` file within the default limits, without
/// imports.
pub fn elaborate(file: &Arc<SourceFile>) -> Result<Model, Vec<Diagnostic>> {
    elaborate_with(file, &Budget::default(), &Loader::default())
}

/// [`elaborate`] within `budget`: every product, synthesis and joint plant
/// the file builds stops at its state and memory limits with an error;
/// `loader` reads the model files the file imports (the library reads no
/// files).
pub fn elaborate_with(
    file: &Arc<SourceFile>,
    budget: &Budget,
    loader: &Loader,
) -> Result<Model, Vec<Diagnostic>> {
    on_elaboration_stack(|| {
        let ast = crate::syntax::parse(file)?;
        model::elaborate_with(file, &ast, *budget, loader)
    })
}

/// Runs `run` (a parse and elaboration) on a thread with [`STACK_BYTES`]
/// of stack.
pub(crate) fn on_elaboration_stack<T: Send>(run: impl FnOnce() -> T + Send) -> T {
    // Kept outside the thread's closure: when no thread can be had, the
    // closure is dropped unrun and `run` is still here.
    let cell = std::sync::Mutex::new(Some(run));
    let take = || cell.lock().unwrap_or_else(|e| e.into_inner()).take();
    std::thread::scope(|scope| {
        match std::thread::Builder::new()
            .name("sctc-elaborate".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(scope, || take().map(|run| run()))
        {
            Ok(handle) => handle
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic)),
            // No thread to be had: run here and rely on the depth bound.
            Err(_) => take().map(|run| run()),
        }
    })
    .expect("the elaboration ran once")
}

/// Checks a specification: its automata and the verdict of every `check`.
pub fn check(file: &Arc<SourceFile>) -> Result<CheckReport, Vec<Diagnostic>> {
    check_with(file, &Budget::default(), &Loader::default())
}

/// [`check`] within `budget`, imports read by `loader` (see [`elaborate_with`]).
pub fn check_with(
    file: &Arc<SourceFile>,
    budget: &Budget,
    loader: &Loader,
) -> Result<CheckReport, Vec<Diagnostic>> {
    check_on(file, budget, loader, crate::engine::Engine::Auto)
}

/// [`check_with`] with `engine` where a synthesis or check names none
/// (`sctc check --engine`; `model::elaborate_on`).
pub fn check_on(
    file: &Arc<SourceFile>,
    budget: &Budget,
    loader: &Loader,
    engine: crate::engine::Engine,
) -> Result<CheckReport, Vec<Diagnostic>> {
    let model = on_elaboration_stack(|| {
        let ast = crate::syntax::parse(file)?;
        model::elaborate_on(file, &ast, *budget, loader, engine)
    })?;
    Ok(CheckReport::of(&model))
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
