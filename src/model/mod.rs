//! AST → checked model: names resolved, families expanded, index and real
//! expressions evaluated, explicit automata built with
//! [`AutomatonBuilder`], compositions and `supcon` evaluated with the DES
//! API, and every `check` decided.
//!
//! Elaboration runs the statements in source order (a name must be declared
//! before it is used) and keeps going after an error where it can, so one
//! run reports every independent mistake. A declaration that fails still
//! declares its name, marked *poisoned* (rustc's `ty::Error`): later uses of
//! a poisoned name fail silently instead of cascading into follow-on errors,
//! so one mistake gives one error. A `derive` that fails still declares the
//! events the plant would have had (`C0`, ..., `O[i,j]`, `Ob`).
//!
//! The partition, velocity bound, vertex controllers, derived plant and
//! leader checks go through [`hybrid_bridge`], the one place that talks to
//! the hybrid layer.

mod automata;
mod checks;
pub use checks::not_controllable_because;
mod design;
pub mod formation;
mod imports;
mod memo;
pub use imports::{Loader, MAX_IMPORTS};
pub mod scenario;
pub mod symbolic;
mod symbolic_modular;
pub use symbolic::SymbolicSupervisor;

/// The longest simulation a scenario may ask for, in seconds.
pub const MAX_DURATION_S: f64 = 1e5;
pub mod expr;
pub mod hybrid_bridge;

use crate::des::Automaton;
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use crate::syntax::ast::{self, AutomatonKind, Statement};
use expr::ConstValue;
use serde::Serialize;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::Arc;

/// An automaton of the model, with its declared role.
#[derive(Clone, Debug)]
pub struct ModelAutomaton {
    pub name: String,
    pub kind: AutomatonKind,
    pub automaton: Automaton,
    /// How it was obtained, e.g. `explicit`, `supcon(FACT, SPEC)`.
    pub origin: String,
    pub span: Span,
    /// The partition its states are places of when that is not the
    /// file's: a formation follower's module lies on the follower's own
    /// partition. Its drawing is made on this one (else on the file's, when
    /// its states fit there).
    pub partition: Option<crate::hybrid::Partition>,
}

/// The outcome of one `check` statement.
#[derive(Clone, Debug, Serialize)]
pub struct CheckOutcome {
    /// The check as written, e.g. `controllable(H, G)`.
    pub name: String,
    pub passed: bool,
    /// When it failed: the offending string as event ids (with the alphabet
    /// they index), the uncontrollable event after it for a controllability
    /// failure, and the state where relevant. Rendered only by the emitters.
    pub counterexample: Option<crate::des::Counterexample>,
    /// One sentence explaining the verdict.
    pub detail: String,
    pub line: usize,
    /// For a passing `controllable(H, G)` whose H is a name: H's index in
    /// [`Model::automata`]. What lets a scenario run H as its supervisor.
    #[serde(skip)]
    pub shown_controllable: Option<usize>,
}

impl CheckOutcome {
    /// The outcome of `simulate NAME` (written at `line`): passed when the
    /// run had no problems, which the detail then lists; `clean` says what
    /// a run without problems shows.
    pub fn simulation(name: &str, line: usize, problems: &[String], clean: String) -> Self {
        CheckOutcome {
            name: format!("simulate {name}"),
            passed: problems.is_empty(),
            counterexample: None,
            detail: if problems.is_empty() {
                clean
            } else {
                problems.join("; ")
            },
            line,
            shown_controllable: None,
        }
    }
}

/// A simulation scenario with every value evaluated: a run of the file's
/// single follower, or of a formation's followers. One type (and one JSON
/// shape) for both.
#[derive(Clone, Debug, Serialize)]
pub struct ScenarioSpec {
    pub name: String,
    /// The supervisor that drives the simulation.
    pub supervisor: String,
    pub duration: f64,
    /// The formation whose followers fly it; `None` for the file's single
    /// follower.
    pub formation: Option<String>,
    /// Each follower's start in its own frame, Cartesian (m), in follower
    /// order (one for a single follower).
    pub starts: Vec<[f64; 2]>,
    /// A single follower's leader: its region (1-based ring, sector) and
    /// position, if any. A formation's leader is the origin of the leader's
    /// frame.
    pub leader: Option<((usize, usize), [f64; 2])>,
    /// Where the scenario is declared (0 for an ad-hoc run).
    pub line: usize,
    /// The scenario's name where it is declared (`None` for an ad-hoc run).
    #[serde(skip)]
    pub span: Option<Span>,
}

/// A declared leader and the region it sits in.
#[derive(Clone, Debug, Serialize)]
pub struct LeaderSpec {
    pub name: String,
    pub region: (usize, usize),
    /// The leader's position (m): the given point, or the centre of the
    /// given region in polar coordinates.
    pub point: [f64; 2],
}

/// The checked model of a `.sct` file.
#[derive(Clone, Debug)]
pub struct Model {
    /// From `system NAME;`, or the file stem.
    pub name: String,
    pub automata: Vec<ModelAutomaton>,
    pub checks: Vec<CheckOutcome>,
    pub scenarios: Vec<ScenarioSpec>,
    pub leaders: Vec<LeaderSpec>,
    /// The certified design, when a statement needed it (derive, leader checks).
    pub certified: Option<Arc<hybrid_bridge::Certified>>,
    /// Remarks worth showing the user that are not errors (an empty supcon).
    pub notes: Vec<String>,
    /// The formations (`formation V { ... }`), in declaration order.
    pub formations: Vec<Arc<formation::FormationSpec>>,
    /// Automata declared as a formation's `modular(V)`: name → formation.
    pub modular: BTreeMap<String, String>,
    /// Formations' supervisors synthesised on the symbolic engine
    /// (`supervisor S = supcon(V, engine = symbolic);`), by name.
    pub symbolic: BTreeMap<String, SymbolicSupervisor>,
}

impl Model {
    pub fn automaton(&self, name: &str) -> Option<&ModelAutomaton> {
        self.automata.iter().find(|a| a.name == name)
    }

    pub fn formation(&self, name: &str) -> Option<&formation::FormationSpec> {
        self.formations
            .iter()
            .find(|f| f.name == name)
            .map(|f| &**f)
    }

    /// Whether a passing `check controllable(...)` shows the automaton at
    /// `index` (of [`Model::automata`]) controllable.
    pub fn shown_controllable(&self, index: usize) -> bool {
        self.checks
            .iter()
            .any(|c| c.passed && c.shown_controllable == Some(index))
    }

    /// Whether the automaton `name` may drive a simulation ([`may_drive`]),
    /// and if not, what it is.
    pub fn drives(&self, name: &str) -> Result<&ModelAutomaton, DriveRefusal> {
        let Some(index) = self.automata.iter().position(|a| a.name == name) else {
            return Err(DriveRefusal::Unknown);
        };
        let a = &self.automata[index];
        may_drive(a.kind, self.shown_controllable(index)).map_err(DriveRefusal::Not)?;
        Ok(a)
    }

    /// The names of the supervisors, for hints.
    pub fn supervisors(&self) -> Vec<&str> {
        self.automata
            .iter()
            .filter(|a| a.kind == AutomatonKind::Supervisor)
            .map(|a| a.name.as_str())
            .chain(self.symbolic.keys().map(String::as_str))
            .collect()
    }
}

/// Why an automaton cannot drive a simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveRefusal {
    /// No automaton has that name.
    Unknown,
    /// It is this kind of automaton (e.g. "a plant").
    Not(&'static str),
}

/// The one rule for what may drive a simulation, in `check` (a scenario's
/// supervisor) and in `simulate --supervisor`: a supervisor, or a
/// specification that a passing `check controllable(SPEC, ...)` shows
/// controllable (`shown`); anything else — a plant, a closed loop — would be
/// run as if it were a controller. `Err` says what it is instead.
pub fn may_drive(kind: AutomatonKind, shown: bool) -> Result<(), &'static str> {
    match kind {
        AutomatonKind::Supervisor => Ok(()),
        AutomatonKind::Spec if shown => Ok(()),
        AutomatonKind::Plant => Err("a plant"),
        AutomatonKind::Spec => {
            Err("a specification no passing `check controllable` shows controllable")
        }
        AutomatonKind::Automaton => Err("an automaton that is not a supervisor"),
    }
}

/// Elaborates a parsed file within the default limits. All errors found
/// are returned together.
pub fn elaborate(file: &Arc<SourceFile>, ast: &ast::File) -> Result<Model, Vec<Diagnostic>> {
    elaborate_with(file, ast, crate::des::Budget::default(), &Loader::default())
}

/// [`elaborate`] within `budget`: every composition, synthesis,
/// determinisation, joint plant and check the file builds stops at the
/// state limit (or the memory limit) with an error at the statement, as
/// the `.gen` commands do (`--max-states`); `loader` reads the model
/// files of `import`s.
pub fn elaborate_with(
    file: &Arc<SourceFile>,
    ast: &ast::File,
    budget: crate::des::Budget,
    loader: &Loader,
) -> Result<Model, Vec<Diagnostic>> {
    elaborate_observed(file, ast, budget, loader, &mut |_| {})
}

/// [`elaborate_with`], calling `after` with each statement's index in
/// `ast.statements` once that statement is elaborated (its checks run):
/// what lets a benchmark time each statement (`benches/check.rs`). The
/// model is the one [`elaborate_with`] gives.
pub fn elaborate_observed(
    file: &Arc<SourceFile>,
    ast: &ast::File,
    budget: crate::des::Budget,
    loader: &Loader,
    after: &mut dyn FnMut(usize),
) -> Result<Model, Vec<Diagnostic>> {
    let mut el = Elaborator::new(file);
    el.budget = budget;
    el.loader = loader.clone();
    el.finish(ast, after)
}

/// [`elaborate_with`] with `engine` for every synthesis `supcon(G, H)` and
/// every check with two engines (`controllable`, `nonblocking`,
/// `nonconflicting`) that names none: `sctc check --engine`. A formation's
/// `supcon(V)` and `modular(V)` keep `auto`: there the engine decides
/// whether the declared name is an automaton.
pub fn elaborate_on(
    file: &Arc<SourceFile>,
    ast: &ast::File,
    budget: crate::des::Budget,
    loader: &Loader,
    engine: crate::engine::Engine,
) -> Result<Model, Vec<Diagnostic>> {
    let mut el = Elaborator::new(file);
    el.budget = budget;
    el.loader = loader.clone();
    el.default_engine = engine;
    el.finish(ast, &mut |_| {})
}

/// An automaton a light elaboration is given instead of computing it
/// (see [`elaborate_light`]).
#[derive(Clone, Debug)]
pub struct Provided {
    pub automaton: Automaton,
    /// How it was obtained (its [`ModelAutomaton::origin`]).
    pub origin: String,
}

/// A light elaboration, for runs whose supervisors come from a cache: the
/// file is elaborated as [`elaborate_with`] does, except that automaton
/// declarations are not computed — those named in `provided` take the
/// given automaton, the others are left out of the model — and no `check`
/// runs. The model is only good for flying scenarios under the provided
/// supervisors: its caller (the run cache of `driver::kit`) gives
/// automata computed by a full elaboration of the same text with the same
/// imports and limits, which checked everything this one skips.
pub fn elaborate_light(
    file: &Arc<SourceFile>,
    ast: &ast::File,
    budget: crate::des::Budget,
    loader: &Loader,
    provided: BTreeMap<String, Provided>,
) -> Result<Model, Vec<Diagnostic>> {
    let mut el = Elaborator::new(file);
    el.budget = budget;
    el.loader = loader.clone();
    el.light = Some(Light {
        provided,
        skipped: HashSet::new(),
    });
    el.finish(ast, &mut |_| {})
}

/// What a light elaboration is given, and what it left out.
pub(crate) struct Light {
    provided: BTreeMap<String, Provided>,
    /// Automata declared but not computed: a scenario may name them.
    skipped: HashSet<String>,
}

impl Elaborator {
    /// Elaborates every statement, then what needs the whole file.
    /// `after(i)` once statement `i` is elaborated.
    fn finish(
        self,
        ast: &ast::File,
        after: &mut dyn FnMut(usize),
    ) -> Result<Model, Vec<Diagnostic>> {
        let mut el = self;
        el.scan_uses(&ast.statements);
        for (i, st) in ast.statements.iter().enumerate() {
            // An error inside one statement has already been recorded; carry on
            // with the next one so independent mistakes are reported together.
            let _ = el.statement(st);
            after(i);
        }
        for id in std::mem::take(&mut el.scenario_supervisors) {
            if el.light.is_none() {
                el.check_drives_simulation(&id);
            }
        }
        if !el.diags.is_empty() {
            return Err(el.diags);
        }
        // An empty supervisor controls nothing, and checks on it hold vacuously:
        // it is a failed result with its reason, unless a check expects it.
        for r in std::mem::take(&mut el.empty_results) {
            if el.expected_empty.contains(&r.name) {
                continue;
            }
            let at = el.checks.partition_point(|c| c.line <= r.line);
            el.checks.insert(
            at,
            CheckOutcome {
                name: format!("{} is not empty", r.synthesis),
                passed: false,
                counterexample: None,
                shown_controllable: None,
                detail: format!(
                    "the supervisor `{}` is empty: {}; every check on it holds vacuously (write `check empty({});` if this is intended)",
                    r.name, r.reason, r.name
                ),
                line: r.line,
            },
        );
        }
        let name = el
            .system_name
            .clone()
            .unwrap_or_else(|| file_stem(&el.file.name));
        Ok(Model {
            name,
            automata: el.automata,
            checks: el.checks,
            scenarios: el.scenarios,
            leaders: el.leaders.into_values().collect(),
            certified: el.design.certified.clone(),
            notes: el.notes,
            modular: el.formations.modular,
            formations: el.formations.specs,
            symbolic: std::mem::take(&mut el.symbolic.public),
        })
    }
}

fn file_stem(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    base.strip_suffix(".sct").unwrap_or(base).to_string()
}

/// Marks a failure whose diagnostic was already recorded.
pub(crate) struct Reported;
pub(crate) type Res<T> = Result<T, Reported>;

/// What a top-level name refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SymbolKind {
    System,
    Const,
    Partition,
    Automaton,
    Leader,
    Scenario,
    Formation,
}

impl SymbolKind {
    fn describe(self) -> &'static str {
        match self {
            SymbolKind::System => "the system",
            SymbolKind::Const => "a constant",
            SymbolKind::Partition => "a partition",
            SymbolKind::Automaton => "an automaton",
            SymbolKind::Leader => "a leader",
            SymbolKind::Scenario => "a scenario",
            SymbolKind::Formation => "a formation",
        }
    }
}

/// A declared event.
#[derive(Clone, Debug)]
pub(crate) struct EventInfo {
    pub controllable: bool,
    pub span: Span,
}

pub(crate) struct Elaborator {
    pub file: Arc<SourceFile>,
    pub diags: Vec<Diagnostic>,
    pub system_name: Option<String>,
    pub symbols: HashMap<String, (SymbolKind, Span)>,
    pub consts: HashMap<String, ConstValue>,
    /// Declared events by name, and the index tuples of each indexed family.
    pub events: BTreeMap<String, EventInfo>,
    pub families: HashMap<String, Vec<Vec<i64>>>,
    pub automata: Vec<ModelAutomaton>,
    /// Names whose declaration failed (automata, partitions, leaders,
    /// constants, scenarios); uses of them stay silent.
    pub poisoned: HashSet<String>,
    /// A `derive` failed before its events were known (its partition is
    /// poisoned): uses of names it would have declared stay silent.
    pub derive_events_unknown: bool,
    /// Where each automaton first used each event, for "spec event not in plant".
    pub event_uses: HashMap<String, HashMap<String, Span>>,
    pub checks: Vec<CheckOutcome>,
    pub scenarios: Vec<ScenarioSpec>,
    pub leaders: BTreeMap<String, LeaderSpec>,
    pub design: hybrid_bridge::DesignBuilder,
    pub notes: Vec<String>,
    /// Syntheses whose supervisor came out empty.
    pub empty_results: Vec<EmptyResult>,
    /// Automata that a `check empty(A)` expects to be empty.
    pub expected_empty: HashSet<String>,
    /// Each scenario's supervisor as written, checked once every check is
    /// known (a specification may drive a run once shown controllable).
    pub scenario_supervisors: Vec<ast::Ident>,
    /// Formations, their joint plants and their scenarios.
    pub formations: formation::Formations,
    /// The state and memory limits of every construction.
    pub budget: crate::des::Budget,
    /// The engine of a synthesis `supcon(G, H)` and of the checks with two
    /// engines when they name none: `auto`, or `sctc check --engine`.
    pub(crate) default_engine: crate::engine::Engine,
    /// Reads the files of `import`s.
    pub loader: Loader,
    /// The model files read so far (resolved paths), each imported once.
    pub imported: Vec<String>,
    /// An import failed: the names it would have brought in are unknown,
    /// so uses of undeclared names stay silent (one mistake, one error).
    pub import_failed: bool,
    /// What the `forbid`s of the declaration being elaborated removed, for
    /// its origin (`forbids R[2,5] of G (1 state)`).
    pub forbidden: Vec<String>,
    /// Set for a light elaboration ([`elaborate_light`]).
    pub light: Option<Light>,
    /// Formations' supervisors on the symbolic engine.
    pub symbolic: symbolic::Symbolic,
    /// Results several statements use, computed once.
    pub memo: memo::Memo,
}

/// A `supcon` whose result is empty: a failed result unless a check asks
/// for the emptiness (`check empty(S);`).
#[derive(Clone, Debug)]
pub(crate) struct EmptyResult {
    /// The automaton's name (or the expression, for an unnamed synthesis).
    pub name: String,
    /// The synthesis as written, e.g. `supcon(G, H2)`.
    pub synthesis: String,
    pub reason: String,
    pub line: usize,
}

impl Elaborator {
    fn new(file: &Arc<SourceFile>) -> Self {
        Elaborator {
            file: file.clone(),
            diags: Vec::new(),
            system_name: None,
            symbols: HashMap::new(),
            consts: HashMap::new(),
            events: BTreeMap::new(),
            families: HashMap::new(),
            automata: Vec::new(),
            poisoned: HashSet::new(),
            derive_events_unknown: false,
            event_uses: HashMap::new(),
            checks: Vec::new(),
            scenarios: Vec::new(),
            leaders: BTreeMap::new(),
            design: hybrid_bridge::DesignBuilder::default(),
            notes: Vec::new(),
            empty_results: Vec::new(),
            expected_empty: HashSet::new(),
            scenario_supervisors: Vec::new(),
            formations: formation::Formations::default(),
            budget: crate::des::Budget::default(),
            default_engine: crate::engine::Engine::Auto,
            loader: Loader::default(),
            imported: Vec::new(),
            import_failed: false,
            forbidden: Vec::new(),
            light: None,
            symbolic: symbolic::Symbolic::default(),
            memo: memo::Memo::default(),
        }
    }

    /// The limits of a construction of this elaboration.
    pub fn limits(&self) -> crate::des::Limits<'static> {
        self.budget.limits()
    }

    /// Reports a construction that failed (a limit was met) at `span`.
    pub fn des_failed<T>(&mut self, e: crate::des::DesError, span: &Span, label: &str) -> Res<T> {
        let hint = Diagnostic::from(e.clone()).hint;
        let mut d = Diagnostic::error(e.to_string())
            .at(span.clone())
            .with_label(label.to_string());
        if let Some(h) = hint {
            d = d.with_hint(h);
        }
        self.error(d)
    }

    /// Records `d` and returns the marker for "already reported".
    pub fn error<T>(&mut self, d: Diagnostic) -> Res<T> {
        self.diags.push(d);
        Err(Reported)
    }

    /// Wraps a diagnostic-returning computation. An error located exactly
    /// at a use of a poisoned name (an unknown constant in an expression)
    /// is a follow-on of the error that poisoned it and is dropped.
    pub fn lift<T>(&mut self, r: Result<T, Diagnostic>) -> Res<T> {
        r.or_else(|d| {
            let at_poisoned = d.span.as_ref().is_some_and(|s| {
                self.file
                    .text
                    .get(s.start..s.end)
                    .is_some_and(|t| self.poisoned.contains(t.trim()))
            });
            if at_poisoned {
                Err(Reported)
            } else {
                self.error(d)
            }
        })
    }

    /// A scenario's supervisor must be a supervisor, or a specification a
    /// passing `check controllable(SPEC, ...)` shows controllable: a plant
    /// or a closed loop would be run as if it were a controller.
    fn check_drives_simulation(&mut self, id: &ast::Ident) {
        let Some(index) = self.automaton_index(&id.name) else {
            return;
        };
        let a = &self.automata[index];
        let shown = self
            .checks
            .iter()
            .any(|c| c.passed && c.shown_controllable == Some(index));
        let Err(what) = may_drive(a.kind, shown) else {
            return;
        };
        let d = Diagnostic::error(format!(
            "`{}` is {what}, so it cannot drive a simulation",
            id.name
        ))
        .at(id.span.clone())
        .with_label("expected a supervisor")
        .with_secondary(a.span.clone(), "declared here")
        .with_hint(
            "give a supervisor (`supervisor S = supcon(G, H);`), or check a specification with `check controllable(H, G);`",
        );
        self.diags.push(d);
    }

    /// The index in `automata` of the automaton declared as `name`.
    fn automaton_index(&self, name: &str) -> Option<usize> {
        self.automata.iter().position(|a| a.name == name)
    }

    /// True when `name` was declared by a statement that failed.
    pub fn is_poisoned(&self, name: &str) -> bool {
        self.poisoned.contains(name)
    }

    /// Declares a top-level name; a second declaration is an error that
    /// points back at the first.
    pub fn declare(&mut self, name: &ast::Ident, kind: SymbolKind) -> Res<()> {
        if let Some((k, first)) = self.symbols.get(&name.name) {
            let d = Diagnostic::error(format!("`{}` is declared twice", name.name))
                .at(name.span.clone())
                .with_label(format!(
                    "`{}` was already declared as {}",
                    name.name,
                    k.describe()
                ))
                .with_secondary(first.clone(), "first declared here")
                .with_hint("give each declaration its own name");
            return self.error(d);
        }
        self.symbols
            .insert(name.name.clone(), (kind, name.span.clone()));
        Ok(())
    }

    /// Looks up an automaton declared earlier.
    pub fn lookup_automaton(&mut self, name: &ast::Ident) -> Res<Automaton> {
        if let Some(a) = self.automata.iter().find(|a| a.name == name.name) {
            return Ok(a.automaton.clone());
        }
        if self.poisoned.contains(&name.name) {
            return Err(Reported);
        }
        if self.symbolic.public.contains_key(&name.name) {
            return self.symbolic_used_as_automaton(name);
        }
        if self.symbolic.modular.contains_key(&name.name) {
            return self.symbolic_modular_used_as_automaton(name);
        }
        let d = match self.symbols.get(&name.name) {
            // Statements are elaborated in order, so an automaton that is
            // declared but not yet built is the one being defined.
            Some((SymbolKind::Automaton, first)) => Diagnostic::error(format!(
                "`{}` is used in its own definition",
                name.name
            ))
            .at(name.span.clone())
            .with_label("this is the automaton being defined")
            .with_secondary(first.clone(), "defined here")
            .with_hint(format!(
                "an automaton cannot be defined in terms of itself; give the result a new name, e.g. `{0}2 = {0} || ...;` with `{0}` declared before",
                name.name
            )),
            Some((k, first)) => Diagnostic::error(format!(
                "`{}` is {}, not an automaton",
                name.name,
                k.describe()
            ))
            .at(name.span.clone())
            .with_label("expected an automaton")
            .with_secondary(first.clone(), "declared here"),
            // A model file that could not be imported might have declared it.
            None if self.import_failed => return Err(Reported),
            None => {
                let mut d = Diagnostic::error(format!("undeclared automaton `{}`", name.name))
                    .at(name.span.clone())
                    .with_label("no automaton of this name is declared before this point");
                let known: Vec<&str> = self.automata.iter().map(|a| a.name.as_str()).collect();
                if let Some(s) = closest(&name.name, &known) {
                    d = d.with_hint(format!("did you mean `{s}`?"));
                } else if !known.is_empty() {
                    d = d.with_hint(format!("automata declared so far: {}", known.join(", ")));
                } else {
                    d = d.with_hint("declare automata before the statements that use them");
                }
                d
            }
        };
        self.error(d)
    }

    fn statement(&mut self, st: &Statement) -> Res<()> {
        match st {
            Statement::System(name) => {
                let earlier = self
                    .symbols
                    .values()
                    .find(|(k, _)| *k == SymbolKind::System)
                    .map(|(_, s)| s.clone());
                if let Some(first) = earlier {
                    let d = Diagnostic::error("the system is named twice")
                        .at(name.span.clone())
                        .with_label("second `system` statement")
                        .with_secondary(first, "first named here");
                    return self.error(d);
                }
                self.declare(name, SymbolKind::System)?;
                self.system_name = Some(name.name.clone());
                Ok(())
            }
            Statement::Const { name, value } => {
                self.declare(name, SymbolKind::Const)?;
                self.poison_on_error(&name.name, |el| el.const_decl(name, value))
            }
            Statement::Events(decl) => self.events_decl(decl),
            Statement::Automaton(decl) => {
                self.declare(&decl.name, SymbolKind::Automaton)?;
                if let Some(light) = &mut self.light {
                    let name = &decl.name.name;
                    match light.provided.remove(name) {
                        Some(p) => self.automata.push(ModelAutomaton {
                            name: name.clone(),
                            kind: decl.kind.unwrap_or_else(|| infer_kind(&decl.def)),
                            automaton: p.automaton.named(name.clone()),
                            origin: p.origin,
                            span: decl.name.span.clone(),
                            partition: None,
                        }),
                        None => {
                            light.skipped.insert(name.clone());
                        }
                    }
                    return Ok(());
                }
                if let Some(r) = self
                    .symbolic_decl(decl)
                    .or_else(|| self.symbolic_modular_decl(decl))
                {
                    if r.is_err() {
                        self.poisoned.insert(decl.name.name.clone());
                    }
                    return r;
                }
                match self.automaton_decl(decl) {
                    Ok((a, origin)) => {
                        self.automata.push(ModelAutomaton {
                            name: decl.name.name.clone(),
                            kind: decl.kind.unwrap_or_else(|| infer_kind(&decl.def)),
                            automaton: a.named(decl.name.name.clone()),
                            origin,
                            span: decl.name.span.clone(),
                            partition: None,
                        });
                        Ok(())
                    }
                    Err(r) => {
                        self.poisoned.insert(decl.name.name.clone());
                        Err(r)
                    }
                }
            }
            // A light elaboration's model only flies scenarios.
            Statement::Check(_) if self.light.is_some() => Ok(()),
            Statement::Check(c) => self.check(c),
            Statement::Partition(p) => {
                self.declare(&p.name, SymbolKind::Partition)?;
                self.poison_on_error(&p.name.name, |el| el.partition(p))
            }
            Statement::Bound(b) => self.poison_on_error(design::BOUND, |el| el.bound(b)),
            Statement::Controller(c) => self.controller(c),
            Statement::Leader(l) => {
                self.declare(&l.name, SymbolKind::Leader)?;
                self.poison_on_error(&l.name.name, |el| el.leader(l))
            }
            Statement::Simulate(s) => {
                self.declare(&s.name, SymbolKind::Scenario)?;
                self.poison_on_error(&s.name.name, |el| el.scenario(s))
            }
            Statement::Formation(f) => {
                self.declare(&f.name, SymbolKind::Formation)?;
                self.poison_on_error(&f.name.name, |el| el.formation_decl(f))
            }
            Statement::Import(d) => {
                let r = self.import(d);
                self.import_failed |= r.is_err();
                r
            }
        }
    }

    /// Runs the elaboration of the declaration of `name`; when it fails the
    /// name stays declared but poisoned.
    fn poison_on_error(&mut self, name: &str, f: impl FnOnce(&mut Self) -> Res<()>) -> Res<()> {
        let r = f(self);
        if r.is_err() {
            self.poisoned.insert(name.to_string());
        }
        r
    }

    fn const_decl(&mut self, name: &ast::Ident, value: &ast::Expr) -> Res<()> {
        // A constant is an integer (usable as an index) when it
        // evaluates as one and integer division did not truncate it
        // (`const half = 1 / 2;` is 0.5, not 0).
        let env = expr::Env::new(&self.consts);
        let exact = |v: i64| {
            !has_division(value)
                || expr::eval_real(value, &self.consts).is_ok_and(|r| r == v as f64)
        };
        let angle = expr::angle_in(value, &self.consts).is_some();
        let c = if let Ok(v) = expr::eval_int(value, &env)
            && exact(v)
        {
            ConstValue {
                value: v as f64,
                integer: true,
                angle,
            }
        } else {
            let v = expr::eval_real(value, &self.consts);
            let v = self.lift(v)?;
            ConstValue {
                value: v,
                integer: false,
                angle,
            }
        };
        self.consts.insert(name.name.clone(), c);
        Ok(())
    }

    /// `controllable a, b;` with optional enclosing `for` loops.
    fn events_decl(&mut self, decl: &ast::EventDecl) -> Res<()> {
        let mut expanded: Vec<(String, Vec<i64>, Span)> = Vec::new();
        let consts = self.consts.clone();
        let mut env = expr::Env::new(&consts);
        let loops: Vec<ast::Binding> = decl.loops.iter().flatten().cloned().collect();
        let mut budget = automata::Expansion::new("one event declaration".to_string());
        let r = automata::for_each_binding(&loops, &mut env, &mut budget, &mut |env| {
            for n in &decl.names {
                let (name, idx) = automata::resolve_name(n, env)?;
                expanded.push((name, idx, n.span.clone()));
            }
            Ok(())
        });
        self.lift(r)?;
        for (name, idx, span) in expanded {
            if let Some(first) = self.events.get(&name) {
                if first.controllable != decl.controllable {
                    let d = Diagnostic::error(format!(
                        "event `{name}` is declared both controllable and uncontrollable"
                    ))
                    .at(span)
                    .with_label(format!(
                        "declared {} here",
                        if decl.controllable {
                            "controllable"
                        } else {
                            "uncontrollable"
                        }
                    ))
                    .with_secondary(first.span.clone(), "first declared here");
                    self.diags.push(d);
                    continue;
                }
                let d = Diagnostic::error(format!("event `{name}` is declared twice"))
                    .at(span)
                    .with_label("second declaration")
                    .with_secondary(first.span.clone(), "first declared here");
                self.diags.push(d);
                continue;
            }
            if !idx.is_empty() {
                let base = name.split('[').next().unwrap_or(&name).to_string();
                self.families.entry(base).or_default().push(idx);
            }
            self.events.insert(
                name,
                EventInfo {
                    controllable: decl.controllable,
                    span,
                },
            );
        }
        Ok(())
    }

    /// Declares the events of a derived plant that the user has not declared
    /// (the plant fixes their names and controllability).
    pub fn adopt_events(&mut self, alphabet: &crate::des::Alphabet, span: &Span) -> Res<()> {
        for (_, e) in alphabet.iter() {
            match self.events.get(&e.name) {
                Some(info) if info.controllable != e.controllable => {
                    let kind = |c: bool| if c { "controllable" } else { "uncontrollable" };
                    let d = Diagnostic::error(format!(
                        "event `{}` is {} in the derived plant but declared {}",
                        e.name,
                        kind(e.controllable),
                        kind(info.controllable)
                    ))
                    .at(info.span.clone())
                    .with_label("declared here")
                    .with_secondary(span.clone(), "the derived plant")
                    .with_hint("the derived plant's controller events are controllable; O[i,j] and Ob are not");
                    return self.error(d);
                }
                Some(_) => {}
                None => {
                    let mut name = e.name.clone();
                    if let Some(open) = name.find('[') {
                        let idx: Option<Vec<i64>> = name[open + 1..name.len() - 1]
                            .split(',')
                            .map(|s| s.trim().parse().ok())
                            .collect();
                        if let Some(idx) = idx {
                            self.families
                                .entry(name[..open].to_string())
                                .or_default()
                                .push(idx);
                        }
                    }
                    self.events.insert(
                        std::mem::take(&mut name),
                        EventInfo {
                            controllable: e.controllable,
                            span: span.clone(),
                        },
                    );
                }
            }
        }
        Ok(())
    }

    /// Fails on a use of the undeclared event `name`: an error, unless a
    /// failed `derive` would have declared it (then it is a follow-on).
    pub fn unknown_event<T>(&mut self, name: &str, span: &Span) -> Res<T> {
        if self.derive_events_unknown && hybrid_bridge::is_plant_event_name(name) {
            return Err(Reported);
        }
        // A model file that could not be imported might have declared it.
        if self.import_failed {
            return Err(Reported);
        }
        let d = self.undeclared_event(name, span);
        self.error(d)
    }

    /// A diagnostic for an undeclared event, with the family's range when the
    /// name belongs to a declared family.
    pub fn undeclared_event(&self, name: &str, span: &Span) -> Diagnostic {
        let base = name.split('[').next().unwrap_or(name);
        if let Some(members) = self.families.get(base).filter(|_| name.contains('[')) {
            let dims = members.iter().map(|m| m.len()).max().unwrap_or(0);
            let given = name.matches(',').count() + 1;
            if given != dims {
                let plural = |n: usize| if n == 1 { "index" } else { "indices" };
                let example = members.first().map(|m| automata::format_name(base, m));
                let mut d = Diagnostic::error(format!(
                    "the family `{base}` takes {dims} {}, but `{name}` has {given} {}",
                    plural(dims),
                    plural(given)
                ))
                .at(span.clone())
                .with_label(format!("expected {dims} {}", plural(dims)));
                if let Some(ex) = example {
                    d = d.with_hint(format!("write all indices, e.g. `{ex}`"));
                }
                return d;
            }
            let ranges: Vec<String> = (0..dims)
                .map(|k| {
                    let vals = members.iter().filter_map(|m| m.get(k).copied());
                    let lo = vals.clone().min().unwrap_or(0);
                    let hi = vals.max().unwrap_or(0);
                    format!("{lo}..{hi}")
                })
                .collect();
            return Diagnostic::error(format!("event `{name}` is out of the range of its family"))
                .at(span.clone())
                .with_label(format!(
                    "`{base}` is declared for indices {}",
                    ranges.join(", ")
                ))
                .with_hint("check the loop ranges and index arithmetic (use `wrap(k, n)` for cyclic indices)");
        }
        let mut d = Diagnostic::error(format!("undeclared event `{name}`"))
            .at(span.clone())
            .with_label("this event is not declared");
        if hybrid_bridge::is_plant_event_name(name) {
            // Declaring it by hand would clash with the derived plant.
            return d.with_hint(format!(
                "`{name}` is an event of the derived plant: declare the plant (`plant G = derive(P);`, with `leader = L` for `Ob`) before the automata that use its events"
            ));
        }
        let known: Vec<&str> = self.events.keys().map(|s| s.as_str()).collect();
        d = match closest(name, &known) {
            Some(s) => d.with_hint(format!(
                "did you mean `{s}`? Otherwise declare it with `controllable {name};` or `uncontrollable {name};`"
            )),
            None => d.with_hint(format!(
                "declare it with `controllable {name};` or `uncontrollable {name};`"
            )),
        };
        d
    }
}

/// The kind of a computed automaton declared without one: a synthesis
/// result is a supervisor, a derived or refined plant a plant, a reference
/// keeps the referenced role only in name (it is an automaton).
fn infer_kind(def: &ast::AutomatonDef) -> AutomatonKind {
    match def {
        ast::AutomatonDef::Explicit(_) => AutomatonKind::Automaton,
        ast::AutomatonDef::Expr(e) => match &e.kind {
            ast::AutExprKind::Supcon { .. } | ast::AutExprKind::Modular { .. } => {
                AutomatonKind::Supervisor
            }
            ast::AutExprKind::FormationSafe(_) | ast::AutExprKind::Forbid(..) => {
                AutomatonKind::Spec
            }
            ast::AutExprKind::Derive { .. } | ast::AutExprKind::Quotient { .. } => {
                AutomatonKind::Plant
            }
            _ => AutomatonKind::Automaton,
        },
    }
}

/// True when `e` divides: `/` on integers truncates, which a constant such
/// as `const half = 1 / 2;` almost certainly does not mean.
fn has_division(e: &ast::Expr) -> bool {
    use ast::ExprKind::*;
    match &e.kind {
        Number { .. } | Var(_) => false,
        Neg(x) => has_division(x),
        Binary(op, a, b) => matches!(op, ast::BinOp::Div) || has_division(a) || has_division(b),
        Call(_, args) => args.iter().any(has_division),
    }
}

/// The known name closest to `name` by edit distance, if it is close enough
/// to be a likely typo.
pub(crate) fn closest<'a>(name: &str, known: &[&'a str]) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    for k in known {
        let d = edit_distance(name, k);
        let limit = if name.len() <= 3 {
            1
        } else {
            2.max(name.len() / 4)
        };
        if d <= limit && d > 0 && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, k));
        }
    }
    best.map(|(_, k)| k)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    if a.len().abs_diff(b.len()) > 3 {
        return 4;
    }
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for i in 1..=a.len() {
        let mut cur = vec![i; b.len() + 1];
        for j in 1..=b.len() {
            let sub = prev[j - 1] + usize::from(a[i - 1] != b[j - 1]);
            cur[j] = sub.min(prev[j] + 1).min(cur[j - 1] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}
