//! Which engine answers a synthesis or a check (`--engine
//! explicit|symbolic|auto`), and the `.gen` commands `supcon`,
//! `controllable`, `nonblocking`, `nonconflicting` and `langeq` on the
//! symbolic engine, returning the same [`Outcome`] as their explicit twins
//! in `commands.rs` (whether the property holds, text, JSON, the automaton
//! to write).
//!
//! `auto` runs the explicit engine within [`AUTO_LIMIT`] states and
//! switches to the symbolic engine when the explicit construction passes
//! that size. It does not decide by the product of the inputs' state
//! counts: that bound says nothing of the reachable part (two automata of
//! 10 000 states with 20 000 events have a bound of 10^8 and a product of
//! 10 000 states, which the explicit engine answers in milliseconds and
//! the symbolic one in minutes).

use crate::commands::{self, Outcome, info_of};
use crate::des::{Automaton, DesError, Limits};
use crate::symbolic::{Options, Problem, SymbolicError, System};
use serde_json::json;
use std::fmt::Write as _;

/// The engines.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum Engine {
    Explicit,
    Symbolic,
    /// Explicit within [`AUTO_LIMIT`] states, symbolic when that is passed.
    #[default]
    Auto,
}

/// Where the symbolic engine's supcon looks for the supervisor (`supcon
/// --domain`). Both give the same supervisor (its reachable states); they
/// differ in the work and in the controlled predicate's count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum Domain {
    /// The product's reachable states, computed first (as the explicit
    /// engine works; the predicate counts reachable states only).
    #[default]
    Reachable,
    /// Every valid state, without the product's reachable states (CIF's
    /// default; the predicate counts unreachable states too).
    Full,
}

impl Domain {
    fn options(self) -> Options {
        Options {
            full_domain: self == Domain::Full,
            ..Options::default()
        }
    }
}

/// The most states `auto` lets the explicit engine build before it
/// switches to the symbolic one: ten million, which the explicit engine
/// composes in about a second and 1 GB on this project's machine.
pub const AUTO_LIMIT: usize = 10_000_000;

/// Runs `explicit` when the engine is explicit, or for `auto` within
/// [`AUTO_LIMIT`] states; `None` when the symbolic engine is to answer
/// (chosen, or `auto` past that cut: `at_cut` says whether an error is the
/// explicit construction stopping at its state limit). A stop at the
/// user's own `--max-states` (at or below the cut) or at the memory limit
/// is the command's error, as with the explicit engine.
pub(crate) fn explicit_or_cut<T, E>(
    engine: Engine,
    limits: &Limits,
    explicit: impl FnOnce(&Limits) -> Result<T, E>,
    at_cut: impl FnOnce(&E) -> bool,
) -> Option<Result<T, E>> {
    match engine {
        Engine::Explicit => Some(explicit(limits)),
        Engine::Symbolic => None,
        Engine::Auto => {
            let within = Limits {
                max_states: limits.max_states.min(AUTO_LIMIT),
                ..*limits
            };
            match explicit(&within) {
                Err(e) if limits.max_states > AUTO_LIMIT && at_cut(&e) => None,
                other => Some(other),
            }
        }
    }
}

/// [`explicit_or_cut`] for the `.gen` commands, whose errors are the
/// explicit engine's.
fn explicit_first<T>(
    engine: Engine,
    limits: &Limits,
    explicit: impl FnOnce(&Limits) -> Result<T, DesError>,
) -> Option<Result<T, EngineError>> {
    explicit_or_cut(engine, limits, explicit, |e| {
        matches!(e, DesError::StateLimit { .. })
    })
    .map(|r| r.map_err(EngineError::from))
}

/// [`explicit_or_cut`] for the model commands, whose errors are
/// `SystemError`s.
fn explicit_model_first(
    engine: Engine,
    limits: &Limits,
    explicit: impl FnOnce(&Limits) -> Result<Outcome, crate::system::SystemError>,
) -> Option<Result<Outcome, crate::system::SystemError>> {
    explicit_or_cut(engine, limits, explicit, |e| {
        matches!(
            e,
            crate::system::SystemError::Des(DesError::StateLimit { .. })
        )
    })
}

/// Why a command failed on either engine.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Des(#[from] DesError),
    #[error(transparent)]
    Symbolic(SymbolicError),
}

impl From<SymbolicError> for EngineError {
    fn from(e: SymbolicError) -> Self {
        match e {
            // Alphabet problems and state limits are the explicit engine's
            // errors, with their located diagnostics.
            SymbolicError::Des(d) => EngineError::Des(d),
            other => EngineError::Symbolic(other),
        }
    }
}

/// The diagnostic of a failed command (`commands::diagnostic` for the
/// explicit engine's errors, which can point into the specification file).
pub fn diagnostic(
    e: EngineError,
    spec_file: Option<&std::sync::Arc<crate::diagnostics::SourceFile>>,
) -> crate::diagnostics::Diagnostic {
    match e {
        EngineError::Des(d) => commands::diagnostic(d, spec_file),
        EngineError::Symbolic(s) => crate::diagnostics::Diagnostic::error(s.to_string()).with_hint(
            "the symbolic engine's node capacity is fixed per run; `--engine explicit` builds the product instead",
        ),
    }
}

fn system(
    plant: &Automaton,
    spec: Option<&Automaton>,
    options: Options,
) -> Result<System, EngineError> {
    let specs: Vec<&Automaton> = spec.into_iter().collect();
    Ok(System::new(&Problem::new(&[plant], &specs), options)?)
}

/// A count as text: exact below 2^53, else in scientific notation.
fn count(n: f64) -> String {
    if n < 9.007_199_254_740_992e15 {
        format!("{n:.0}")
    } else {
        format!("{n:.3e}")
    }
}

/// `supcon` on the chosen engine (on the symbolic one, over `domain`).
/// `export`: build the explicit supervisor (for `-o`), within
/// `limits.max_states`.
pub fn supcon(
    plant: &Automaton,
    spec: &Automaton,
    limits: &Limits,
    engine: Engine,
    domain: Domain,
    export: bool,
) -> Result<Outcome, EngineError> {
    if let Some(done) = explicit_first(engine, limits, |l| commands::supcon(plant, spec, l)) {
        return done;
    }
    let sys = system(plant, Some(spec), domain.options())?;
    let sup = sys.supcon()?;
    let subject = format!("{}, {}", plant.name, spec.name);
    let name = format!("supcon({},{})", plant.name, spec.name);
    Ok(symbolic_supcon_outcome(
        &sup,
        String::new(),
        &subject,
        &name,
        export.then_some(limits.max_states),
    )?)
}

/// The outcome of a symbolic supcon: `header`, then the supervisor's
/// counts as `supcon(SUBJECT) [symbolic]: …`, why it is empty if it is;
/// with `export` (a state limit), the explicit supervisor named `name`.
fn symbolic_supcon_outcome(
    sup: &crate::symbolic::Supervisor,
    mut text: String,
    subject: &str,
    name: &str,
    export: Option<usize>,
) -> Result<Outcome, SymbolicError> {
    let stats = sup.stats();
    let product = match stats.product_reachable {
        Some(n) => format!("product {} reachable states", count(n)),
        None => "full domain".to_string(),
    };
    let _ = writeln!(
        text,
        "supcon({subject}) [symbolic]: {} states (predicate {} states, {product}, {} fixpoint rounds, peak {} nodes, {:.3} s)",
        count(stats.supervisor_states),
        count(stats.predicate_states),
        stats.rounds,
        stats.peak_nodes,
        stats.phases.iter().map(|p| p.1).sum::<f64>()
    );
    if let Some(why) = &sup.empty_reason {
        let _ = writeln!(text, "the supervisor is empty: {why}");
    }
    let automaton = match export {
        Some(max_states) => Some(sup.to_automaton(max_states)?.named(name)),
        None => None,
    };
    Ok(Outcome {
        holds: sup.empty_reason.is_none(),
        json: json!({
            "engine": "symbolic",
            "supervisor": automaton.as_ref().map(info_of),
            "states": stats.supervisor_states,
            "empty": sup.empty_reason.is_some(),
            "empty_reason": sup.empty_reason,
            "statistics": stats,
        }),
        text,
        automaton,
    })
}

/// `controllable` on the chosen engine.
pub fn controllable(
    plant: &Automaton,
    spec: &Automaton,
    limits: &Limits,
    engine: Engine,
) -> Result<Outcome, EngineError> {
    if let Some(done) = explicit_first(engine, limits, |l| commands::controllable(plant, spec, l)) {
        return done;
    }
    let c = system(plant, Some(spec), Options::default())?.is_controllable()?;
    Ok(controllable_outcome(&c, &plant.name, &spec.name))
}

/// The symbolic controllability check's outcome: the explicit command's
/// sentences, tagged, and the engine's counts.
fn controllable_outcome(c: &crate::symbolic::Controllability, plant: &str, spec: &str) -> Outcome {
    let mut text = String::new();
    if c.controllable {
        let _ = writeln!(
            text,
            "{spec} is controllable with respect to {plant} [symbolic]"
        );
    } else {
        let _ = writeln!(
            text,
            "{spec} is not controllable with respect to {plant} [symbolic]"
        );
        if let Some(cx) = &c.counterexample {
            let _ = writeln!(
                text,
                "{}",
                crate::model::not_controllable_because(cx, plant, spec)
            );
        }
        let _ = writeln!(
            text,
            "{} offending (state, event) pairs",
            count(c.offending_pairs)
        );
    }
    Outcome {
        holds: c.controllable,
        json: json!({"engine": "symbolic", "controllable": c.controllable, "counterexample": c.counterexample, "offending_pairs": c.offending_pairs, "disabled_events": c.disabled_events}),
        text,
        automaton: None,
    }
}

/// `nonblocking` on the chosen engine.
pub fn nonblocking(g: &Automaton, limits: &Limits, engine: Engine) -> Result<Outcome, EngineError> {
    if let Some(done) = explicit_first(engine, limits, |l| commands::nonblocking(g, l)) {
        return done;
    }
    let nb = system(g, None, Options::default())?.is_nonblocking()?;
    Ok(nonblocking_outcome(&nb, &g.name))
}

/// The symbolic nonblocking check's outcome for the automaton `name`: the
/// explicit command's sentence, tagged.
fn nonblocking_outcome(nb: &crate::symbolic::Nonblocking, name: &str) -> Outcome {
    let text = match &nb.counterexample {
        Some(cx) => format!(
            "{name} is blocking [symbolic]: {} reachable states cannot reach a marked state, e.g. {} after `{cx}`\n",
            count(nb.blocking_states),
            cx.state.as_deref().unwrap_or_default(),
        ),
        None => format!("{name} is nonblocking [symbolic]\n"),
    };
    Outcome {
        holds: nb.nonblocking,
        json: json!({"engine": "symbolic", "nonblocking": nb.nonblocking, "counterexample": nb.counterexample, "blocking_states": nb.blocking_states}),
        text,
        automaton: None,
    }
}

/// `nonconflicting A B ...` on the chosen engine: is the composition of
/// the automata nonblocking? On the symbolic engine each is one component
/// and the composition is never built.
pub fn nonconflicting(
    components: &[Automaton],
    limits: &Limits,
    engine: Engine,
) -> Result<Outcome, EngineError> {
    if let Some(done) = explicit_first(engine, limits, |l| commands::nonconflicting(components, l))
    {
        return done;
    }
    let refs: Vec<&Automaton> = components.iter().collect();
    let names: Vec<&str> = components.iter().map(|a| a.name.as_str()).collect();
    let nb = System::new(&Problem::new(&refs, &[]), Options::default())?.is_nonblocking()?;
    // The explicit command's sentences, tagged.
    let text = match &nb.counterexample {
        Some(cx) => format!(
            "{} are conflicting [symbolic]: {} is blocking: {} reachable states cannot reach a marked state, e.g. {} after `{cx}`\n",
            names.join(", "),
            names.join(" || "),
            count(nb.blocking_states),
            cx.state.as_deref().unwrap_or_default(),
        ),
        None => format!("{} are nonconflicting [symbolic]\n", names.join(", ")),
    };
    Ok(Outcome {
        holds: nb.nonblocking,
        json: json!({"engine": "symbolic", "nonblocking": nb.nonblocking, "counterexample": nb.counterexample, "blocking_states": nb.blocking_states, "reachable_states": nb.reachable_states}),
        text,
        automaton: None,
    })
}

/// `check MODEL` (a model's supervisors against its plants: each
/// controllable and its closed loop nonblocking) on the chosen engine. On
/// the symbolic one the plants and each supervisor are encoded apart, so
/// neither the plant nor a closed loop is built; a model with guards or
/// marker and initial predicates is refused there, as by `supcon_model`.
pub fn check_model(
    model: &crate::system::System,
    limits: &Limits,
    engine: Engine,
) -> Result<Outcome, crate::system::SystemError> {
    if let Some(done) = explicit_model_first(engine, limits, |l| commands::check_system(model, l)) {
        return done;
    }
    let (plants, sups) = commands::check_operands(model)?;
    refuse_unencodable(model, plants.iter().chain(&sups).copied())?;
    let plant_automata: Vec<&Automaton> = plants
        .iter()
        .map(|&c| &model.components[c].automaton)
        .collect();
    let plant_name = format!("{}_plant", model.name);
    let closed_name = format!("{}_closed_loop", model.name);
    let symbolic = |e: SymbolicError| system_error(e.into());
    let mut holds = true;
    let mut text = String::new();
    let mut results = Vec::new();
    for &s in &sups {
        let sup = &model.components[s].automaton;
        let sys = System::new(&Problem::new(&plant_automata, &[sup]), Options::default())
            .map_err(symbolic)?;
        let c = controllable_outcome(
            &sys.is_controllable().map_err(symbolic)?,
            &plant_name,
            &sup.name,
        );
        let nb = nonblocking_outcome(&sys.is_nonblocking().map_err(symbolic)?, &closed_name);
        holds &= c.holds && nb.holds;
        text.push_str(&c.text);
        text.push_str(&nb.text);
        results.push(json!({
            "supervisor": sup.name,
            "controllable": c.json,
            "nonblocking": nb.json,
        }));
    }
    Ok(Outcome {
        holds,
        text,
        json: json!({ "engine": "symbolic", "holds": holds, "supervisors": results }),
        automaton: None,
    })
}

/// What the symbolic engine cannot encode of a model's `members` yet:
/// guarded edges, marker and initial predicates (the explicit engine takes
/// them).
fn refuse_unencodable(
    model: &crate::system::System,
    mut members: impl Iterator<Item = usize>,
) -> Result<(), crate::system::SystemError> {
    let refuse = |what: &str| -> crate::system::SystemError {
        crate::diagnostics::Diagnostic::error(format!(
            "the symbolic engine does not take {what} yet (`{}`)",
            model.name
        ))
        .with_hint("`--engine explicit` takes this model")
        .into()
    };
    if members.any(|c| !model.components[c].guards.is_empty()) {
        return Err(refuse("guarded edges"));
    }
    if !model.marked.is_empty() || !model.initial.is_empty() {
        return Err(refuse("marker or initial predicates"));
    }
    Ok(())
}

/// `langeq A B` on the chosen engine: L and Lm of A and B compared, with a
/// shortest witness each way (`symbolic::language` on the symbolic one).
pub fn langeq(
    a: &Automaton,
    b: &Automaton,
    limits: &Limits,
    engine: Engine,
) -> Result<Outcome, EngineError> {
    if let Some(done) = explicit_first(engine, limits, |l| commands::langeq(a, b, l)) {
        return done;
    }
    let c = crate::symbolic::language::compare(&[a], &[b], Options::default(), limits)?;
    let json = json!({
        "engine": "symbolic",
        "generated": c.relation.generated,
        "marked": c.relation.marked,
        "searched_states": c.searched_states,
        "peak_nodes": c.peak_nodes,
        "phases": c.phases,
    });
    Ok(commands::langeq_outcome(
        &a.name,
        &b.name,
        &c.relation,
        " [symbolic]",
        json,
    ))
}

/// `langeq MODEL` (a model of exactly two automata) on the chosen engine,
/// with [`commands::langeq_operands`]' warnings first.
pub fn langeq_model(
    model: &crate::system::System,
    limits: &Limits,
    engine: Engine,
) -> Result<Outcome, crate::system::SystemError> {
    let (a, b, warnings) = commands::langeq_operands(model, limits)?;
    let mut out = langeq(&a, &b, limits, engine).map_err(system_error)?;
    out.text = warnings + &out.text;
    Ok(out)
}

/// An engine's error as a model command's.
pub fn system_error(e: EngineError) -> crate::system::SystemError {
    match e {
        EngineError::Des(d) => crate::system::SystemError::Des(d),
        EngineError::Symbolic(s) => crate::diagnostics::Diagnostic::error(s.to_string()).into(),
    }
}

/// `supcon MODEL` (a CIF, Waters or `.gen` model: its plants against its
/// requirements) on the chosen engine. The symbolic engine takes plants,
/// requirement automata and state requirements (`requirement invariant`);
/// a model with guarded edges, state-event requirements or marker and
/// initial predicates is refused there with a message naming the
/// construct, as the explicit engine synthesises those.
pub fn supcon_model(
    model: &crate::system::System,
    limits: &Limits,
    engine: Engine,
    domain: Domain,
    export: bool,
) -> Result<Outcome, crate::system::SystemError> {
    use crate::diagnostics::Diagnostic;
    use crate::symbolic::{Predicate, Role};
    use crate::system::{Kind, Pred, Requirement, SystemError};
    let plants = model.of_kind(Kind::Plant);
    let requirements = model.of_kind(Kind::Requirement);
    let members: Vec<usize> = plants.iter().chain(&requirements).copied().collect();
    if let Some(done) = explicit_model_first(engine, limits, |l| commands::supcon_system(model, l))
    {
        return done;
    }
    model.check_for_synthesis()?;
    refuse_unencodable(model, members.iter().copied())?;
    let refuse = |what: &str| -> SystemError {
        Diagnostic::error(format!(
            "the symbolic engine does not take {what} yet (`{}`)",
            model.name
        ))
        .with_hint("`--engine explicit` synthesises this model")
        .into()
    };
    // The problem's component of each model component, plants first.
    let mut slot = vec![usize::MAX; model.components.len()];
    for (k, &c) in members.iter().enumerate() {
        slot[c] = k;
    }
    fn convert(p: &Pred, slot: &[usize]) -> Option<Predicate> {
        Some(match p {
            Pred::Const(b) => Predicate::Const(*b),
            Pred::At { comp, state } if slot[*comp] != usize::MAX => Predicate::In {
                component: slot[*comp],
                states: vec![*state],
            },
            Pred::At { .. } => return None,
            Pred::Not(q) => Predicate::Not(Box::new(convert(q, slot)?)),
            Pred::And(v) => {
                Predicate::And(v.iter().map(|q| convert(q, slot)).collect::<Option<_>>()?)
            }
            Pred::Or(v) => {
                Predicate::Or(v.iter().map(|q| convert(q, slot)).collect::<Option<_>>()?)
            }
        })
    }
    let mut invariants = Vec::new();
    for r in &model.requirements {
        match r {
            Requirement::Invariant(p, _) => match convert(p, &slot) {
                Some(q) => invariants.push(q),
                None => return Err(refuse("state requirements over supervisor automata")),
            },
            Requirement::Needs(..) => return Err(refuse("state-event requirements")),
        }
    }
    let components = members
        .iter()
        .map(|&c| {
            let role = if model.components[c].kind == Kind::Plant {
                Role::Plant
            } else {
                Role::Requirement
            };
            (role, model.components[c].automaton.clone())
        })
        .collect();
    let problem = Problem {
        components,
        invariants,
        feedback: Vec::new(),
    };
    let symbolic = |e: SymbolicError| system_error(e.into());
    let sys = System::new(&problem, domain.options()).map_err(symbolic)?;
    let sup = sys.supcon().map_err(symbolic)?;
    let header = format!(
        "{}: {} plant{}, {} requirement automat{}, {} state requirement{}\n",
        model.name,
        plants.len(),
        if plants.len() == 1 { "" } else { "s" },
        requirements.len(),
        if requirements.len() == 1 { "on" } else { "a" },
        model.requirements.len(),
        if model.requirements.len() == 1 {
            ""
        } else {
            "s"
        },
    );
    symbolic_supcon_outcome(
        &sup,
        header,
        &model.name,
        "sup",
        export.then_some(limits.max_states),
    )
    .map_err(symbolic)
}
