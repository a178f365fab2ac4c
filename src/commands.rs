//! The `.gen` command set (`supcon`, `compose`, `controllable`,
//! `nonblocking`, `langeq`, `info`): each takes parsed automata and returns
//! an [`Outcome`] — whether the property holds, a human-readable text, the
//! same as JSON, and the automaton to write if the command makes one. The
//! binary prints, writes and picks the exit code; nothing here does I/O.

use crate::des::{self, Automaton, DesError, Limits, Relation};
use crate::diagnostics::{Diagnostic, SourceFile};
use serde::Serialize;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::sync::Arc;

/// What a command found.
pub struct Outcome {
    /// False when the checked property fails (exit code 1).
    pub holds: bool,
    pub text: String,
    pub json: Value,
    /// The automaton the command produced, for `-o`.
    pub automaton: Option<Automaton>,
}

/// The diagnostic of a failed command; an error about one of the
/// specification's events points at its declaration in `spec_file` (the
/// `.gen` file the specification was read from), when given.
pub fn diagnostic(e: DesError, spec_file: Option<&Arc<SourceFile>>) -> Diagnostic {
    let event = match &e {
        DesError::SpecEventNotInPlant { event, .. }
        | DesError::ControllabilityMismatch { event, .. } => Some(event.clone()),
        DesError::StateLimit { .. }
        | DesError::TooLarge { .. }
        | DesError::MemoryLimit { .. }
        | DesError::OutOfMemory { .. } => None,
    };
    let span = event
        .zip(spec_file)
        .and_then(|(ev, f)| crate::faudes::event_span(f, &ev));
    let d = Diagnostic::from(e);
    match span {
        Some(s) => d.at(s).with_label("declared here, in the specification"),
        None => d,
    }
}

impl From<DesError> for Diagnostic {
    fn from(e: DesError) -> Self {
        let hint = match &e {
            DesError::SpecEventNotInPlant { .. } => {
                "a specification may use a subset of the plant's events, not others".to_string()
            }
            DesError::ControllabilityMismatch { .. } => {
                "controllability is the plant's attribute; drop the flag in the specification"
                    .to_string()
            }
            DesError::StateLimit {
                transitions: false,
                limit,
                ..
            } => format!(
                "the limit is {limit} states; raise it with `--max-states N` if the machine has the memory (a composition or synthesis takes up to {} bytes a state at its peak, {} at this limit)",
                des::BYTES_PER_STATE,
                des::fmt_bytes(limit.saturating_mul(des::BYTES_PER_STATE))
            ),
            DesError::StateLimit { .. } => {
                "sctc numbers transitions with 32 bits; this product cannot be built".to_string()
            }
            DesError::TooLarge { states, limit, .. } => format!(
                "the limit is {limit} states; raise it with `--max-states N` (N at least {states}) if the machine has the memory: a composition or synthesis takes up to {} bytes a state at its peak, {} here",
                des::BYTES_PER_STATE,
                des::fmt_bytes(
                    ((*states).min(usize::MAX as u128) as usize)
                        .saturating_mul(des::BYTES_PER_STATE)
                )
            ),
            DesError::MemoryLimit { .. } => format!(
                "sctc uses at most the memory that was available when it started (or `ulimit -v` allows), less a margin; free memory or use a larger machine, or stop it earlier with `--max-states N` (a composition or synthesis takes up to {} bytes a state)",
                des::BYTES_PER_STATE
            ),
            DesError::OutOfMemory { .. } => format!(
                "the system refused the memory (another program took it, or `ulimit -v` is lower than sctc was told); free memory or raise the limit, or stop earlier with `--max-states N` (a composition or synthesis takes up to {} bytes a state)",
                des::BYTES_PER_STATE
            ),
        };
        Diagnostic::error(e.to_string()).with_hint(hint)
    }
}

/// The summary figures of one automaton.
#[derive(Serialize)]
pub struct Info {
    pub name: String,
    pub states: usize,
    pub transitions: usize,
    pub events: usize,
    pub controllable_events: usize,
    pub initial: usize,
    pub marked: usize,
    pub deterministic: bool,
    pub trim: bool,
}

pub fn info_of(a: &Automaton) -> Info {
    let acc = des::reach::accessible_set(a).count();
    let coacc = des::reach::coaccessible_set(a).count();
    Info {
        name: a.name.clone(),
        states: a.num_states(),
        transitions: a.num_transitions(),
        events: a.alphabet().len(),
        controllable_events: a.alphabet().iter().filter(|(_, e)| e.controllable).count(),
        initial: a.initial().len(),
        marked: a.num_marked(),
        deterministic: a.is_language_deterministic(),
        trim: acc == a.num_states() && coacc == a.num_states(),
    }
}

pub fn info(a: &Automaton) -> Outcome {
    let i = info_of(a);
    let mut text = String::new();
    let _ = writeln!(text, "automaton     {}", i.name);
    let _ = writeln!(text, "states        {}", i.states);
    let _ = writeln!(text, "transitions   {}", i.transitions);
    let _ = writeln!(
        text,
        "events        {} ({} controllable)",
        i.events, i.controllable_events
    );
    let _ = writeln!(text, "initial       {}", i.initial);
    let _ = writeln!(text, "marked        {}", i.marked);
    let _ = writeln!(text, "deterministic {}", yes_no(i.deterministic));
    let _ = writeln!(text, "trim          {}", yes_no(i.trim));
    Outcome {
        holds: true,
        text,
        json: json!(i),
        automaton: None,
    }
}

fn yes_no(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

pub fn supcon(plant: &Automaton, spec: &Automaton, limits: &Limits) -> Result<Outcome, DesError> {
    let r = des::supcon_with(plant, spec, limits)?;
    let s = &r.supervisor;
    let mut text = format!(
        "supcon({}, {}): {} states, {} transitions (product {} states, {} fixpoint rounds)\n",
        plant.name,
        spec.name,
        s.num_states(),
        s.num_transitions(),
        r.product_states,
        r.rounds
    );
    if let Some(why) = &r.empty_reason {
        let _ = writeln!(text, "the supervisor is empty: {why}");
    }
    Ok(Outcome {
        holds: r.empty_reason.is_none(),
        json: json!({
            "supervisor": info_of(s),
            "empty": r.empty_reason.is_some(),
            "empty_reason": r.empty_reason,
            "product_states": r.product_states,
            "rounds": r.rounds,
        }),
        text,
        automaton: Some(r.supervisor),
    })
}

pub fn compose(components: &[Automaton], limits: &Limits) -> Result<Outcome, DesError> {
    let refs: Vec<&Automaton> = components.iter().collect();
    let p = des::parallel_all_with(&refs, limits)?;
    let names: Vec<&str> = components.iter().map(|a| a.name.as_str()).collect();
    Ok(Outcome {
        holds: true,
        text: format!(
            "{}: {} states, {} transitions\n",
            names.join(" || "),
            p.num_states(),
            p.num_transitions()
        ),
        json: json!(info_of(&p)),
        automaton: Some(p),
    })
}

pub fn controllable(
    plant: &Automaton,
    spec: &Automaton,
    limits: &Limits,
) -> Result<Outcome, DesError> {
    let c = des::is_controllable_with(plant, spec, limits)?;
    let mut text = String::new();
    if c.controllable {
        let _ = writeln!(
            text,
            "{} is controllable with respect to {}",
            spec.name, plant.name
        );
    } else {
        let _ = writeln!(
            text,
            "{} is not controllable with respect to {}",
            spec.name, plant.name
        );
        if let Some(cx) = &c.counterexample {
            let _ = writeln!(
                text,
                "{}",
                crate::model::not_controllable_because(cx, &plant.name, &spec.name)
            );
        }
        let _ = writeln!(text, "{} offending state pairs:", c.offenders.len());
        for o in c.offenders.iter().take(20) {
            let _ = writeln!(
                text,
                "  ({}, {}) disables {}",
                o.plant_state,
                o.spec_state,
                c.alphabet.name(o.event)
            );
        }
        if c.offenders.len() > 20 {
            let _ = writeln!(
                text,
                "  … and {} more (see --format json)",
                c.offenders.len() - 20
            );
        }
    }
    Ok(Outcome {
        holds: c.controllable,
        text,
        json: json!(c),
        automaton: None,
    })
}

/// Whether every string of L(G) extends to one of Lm(G). On a
/// nondeterministic G the state-based test would be stricter than the
/// language property (one path of a string may block while another does
/// not), so G is determinised first.
pub fn nonblocking(g: &Automaton, limits: &Limits) -> Result<Outcome, DesError> {
    let det;
    let g = if g.is_language_deterministic() {
        g
    } else {
        det = des::determinize_with(g, limits)?;
        &det
    };
    let nb = des::is_nonblocking(g);
    let text = match &nb.counterexample {
        Some(cx) => format!(
            "{} is blocking: {} reachable states cannot reach a marked state, e.g. {} after `{cx}`\n",
            g.name,
            nb.blocking_states,
            cx.state.as_deref().unwrap_or_default(),
        ),
        None => format!("{} is nonblocking\n", g.name),
    };
    Ok(Outcome {
        holds: nb.nonblocking,
        text,
        json: json!(nb),
        automaton: None,
    })
}

pub fn langeq(a: &Automaton, b: &Automaton, limits: &Limits) -> Result<Outcome, DesError> {
    let r = des::compare_with(a, b, limits)?;
    Ok(langeq_outcome(&a.name, &b.name, &r, "", json!(r)))
}

/// `langeq`'s outcome for A, named `an`, and B, named `bn`, on either
/// engine: one line per language, each ending in `tag`.
pub(crate) fn langeq_outcome(
    an: &str,
    bn: &str,
    r: &des::LanguageRelation,
    tag: &str,
    json: serde_json::Value,
) -> Outcome {
    let mut text = String::new();
    for (lang, rel) in [("L", &r.generated), ("Lm", &r.marked)] {
        let line = match rel {
            Relation::Equal => format!("{lang}({an}) = {lang}({bn})"),
            Relation::Subset { witness } => {
                format!("{lang}({an}) ⊂ {lang}({bn}): `{witness}` is only in {bn}")
            }
            Relation::Superset { witness } => {
                format!("{lang}({an}) ⊃ {lang}({bn}): `{witness}` is only in {an}")
            }
            Relation::Incomparable {
                only_in_a,
                only_in_b,
            } => format!(
                "{lang}({an}) and {lang}({bn}) are incomparable: `{only_in_a}` is only in {an}, `{only_in_b}` only in {bn}"
            ),
        };
        let _ = writeln!(text, "{line}{tag}");
    }
    Outcome {
        holds: r.generated == Relation::Equal && r.marked == Relation::Equal,
        text,
        json,
        automaton: None,
    }
}

// ------------------------------------------------------------ model files

/// The supervisor a model file asks for: the monolithic supervisor of all
/// its plants against all its requirements (requirement automata, state
/// requirements as forbidden states, state-event requirements as
/// disablements; see [`crate::system`]).
pub fn supcon_system(
    system: &crate::system::System,
    limits: &Limits,
) -> Result<Outcome, crate::system::SystemError> {
    let input = system.synthesis_input(limits)?;
    let mut out = supcon(&input.plant, &input.spec, limits)?;
    let mut text = String::new();
    let plants = system.of_kind(crate::system::Kind::Plant).len();
    let requirements = system.of_kind(crate::system::Kind::Requirement).len();
    let _ = writeln!(
        text,
        "{}: {} plant{}, {} requirement automat{}, {} state requirement{} ({} forbidden states), {} disabled edges",
        system.name,
        plants,
        if plants == 1 { "" } else { "s" },
        requirements,
        if requirements == 1 { "on" } else { "a" },
        system.requirements.len(),
        if system.requirements.len() == 1 {
            ""
        } else {
            "s"
        },
        input.forbidden,
        input.disabled,
    );
    text.push_str(&out.text);
    out.text = text;
    if let Value::Object(m) = &mut out.json {
        m.insert("forbidden_states".into(), json!(input.forbidden));
        m.insert("disabled_edges".into(), json!(input.disabled));
        m.insert("plant_states".into(), json!(input.plant.num_states()));
    }
    out.automaton = out.automaton.map(|a| a.named("sup"));
    Ok(out)
}

/// `sctc check MODEL`: each supervisor automaton S of the model against
/// the composition G of its plants — is S controllable with respect to G,
/// and is G ‖ S nonblocking?
pub fn check_system(
    system: &crate::system::System,
    limits: &Limits,
) -> Result<Outcome, crate::system::SystemError> {
    let (plants, sups) = check_operands(system)?;
    let g = system
        .compose(&plants, &format!("{}_plant", system.name), limits)?
        .automaton;
    let mut holds = true;
    let mut text = String::new();
    let mut results = Vec::new();
    for &s in &sups {
        let mut with = plants.clone();
        with.push(s);
        let sup = system
            .compose(&[s], &system.components[s].automaton.name, limits)?
            .automaton;
        let c = controllable(&g, &sup, limits)?;
        let closed = system
            .compose(&with, &format!("{}_closed_loop", system.name), limits)?
            .automaton;
        let nb = nonblocking(&closed, limits)?;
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
        json: json!({ "holds": holds, "supervisors": results }),
        automaton: None,
    })
}

/// What `sctc check MODEL` checks, on either engine: the model's plants
/// and its supervisors (component indices), after its preconditions (both
/// kinds present, nothing else, controllability declared, plants' guards
/// over plants only).
pub(crate) fn check_operands(
    system: &crate::system::System,
) -> Result<(Vec<usize>, Vec<usize>), crate::system::SystemError> {
    use crate::system::Kind;
    let plants = system.of_kind(Kind::Plant);
    let sups = system.of_kind(Kind::Supervisor);
    if plants.is_empty() || sups.is_empty() {
        return Err(crate::system::SystemError::Model(
            Diagnostic::error(format!(
                "`{}` has {} plant automata and {} supervisor automata; `check` needs both",
                system.name,
                plants.len(),
                sups.len()
            ))
            .with_hint("declare the plants `plant NAME:` and the supervisors `supervisor NAME:`"),
        ));
    }
    system.check_controllability_declared()?;
    for c in &system.components {
        if matches!(c.kind, Kind::Requirement | Kind::None) {
            let d = Diagnostic::error(format!(
                "`{}` is {}; `check` verifies supervisors against plants",
                c.automaton.name,
                if c.kind == Kind::None {
                    "neither a plant nor a supervisor"
                } else {
                    "a requirement"
                }
            ))
            .with_hint("drop it, or declare it `plant` or `supervisor`");
            return Err(crate::system::SystemError::Model(match &c.span {
                Some(s) => d.at(s.clone()).with_label("declared here"),
                None => d,
            }));
        }
    }
    if let Some((c, o)) = system.guards_outside(&plants) {
        return Err(crate::system::SystemError::Model(Diagnostic::error(
            format!(
                "a guard of plant `{}` looks at `{}`, which is not a plant",
                system.components[c].automaton.name, system.components[o].automaton.name
            ),
        )));
    }
    Ok((plants, sups))
}

/// The trim part of G: accessible and coaccessible.
pub fn trim(a: &Automaton) -> Outcome {
    let t = des::trim(a);
    let text = format!(
        "trim({}): {} of {} states, {} transitions{}\n",
        a.name,
        t.num_states(),
        a.num_states(),
        t.num_transitions(),
        if t.num_states() == 0 {
            " (empty: no marked state is reachable)"
        } else {
            ""
        }
    );
    Outcome {
        holds: true,
        text,
        json: json!(info_of(&t)),
        automaton: Some(t),
    }
}

/// The minimal deterministic automaton with the same L and Lm.
pub fn minimize(a: &Automaton, limits: &Limits) -> Result<Outcome, DesError> {
    let d = des::determinize_with(a, limits)?;
    let m = des::minimize(&d);
    let text = format!(
        "minimize({}): {} states, {} transitions{}\n",
        a.name,
        m.num_states(),
        m.num_transitions(),
        if a.initial().is_empty() {
            " (no initial state: the languages are empty)"
        } else {
            ""
        }
    );
    Ok(Outcome {
        holds: true,
        text,
        json: json!(info_of(&m)),
        automaton: Some(m),
    })
}

/// A deterministic automaton with the same L and Lm (subset construction).
pub fn determinize(a: &Automaton, limits: &Limits) -> Result<Outcome, DesError> {
    let d = des::determinize_with(a, limits)?;
    let text = format!(
        "determinize({}): {} states, {} transitions{}\n",
        a.name,
        d.num_states(),
        d.num_transitions(),
        if a.initial().is_empty() {
            " (no initial state: the languages are empty)"
        } else {
            ""
        }
    );
    Ok(Outcome {
        holds: true,
        text,
        json: json!(info_of(&d)),
        automaton: Some(d),
    })
}

/// The natural projection of G onto `keep`; an event of `keep` that G
/// lacks is an error (a typo would otherwise erase nothing silently).
pub fn project(
    a: &Automaton,
    keep: &[&str],
    limits: &Limits,
) -> Result<Result<Outcome, Diagnostic>, DesError> {
    if let Some(missing) = keep.iter().find(|e| !a.alphabet().contains(e)) {
        let names: Vec<&str> = a.alphabet().iter().map(|(_, e)| e.name.as_str()).collect();
        return Ok(Err(Diagnostic::error(format!(
            "`{}` has no event `{missing}` to keep",
            a.name
        ))
        .with_hint(format!("its events: {}", names.join(", ")))));
    }
    let p = des::project::project(a, keep, limits)?;
    let text = format!(
        "P({}) onto {{{}}}: {} states, {} transitions\n",
        a.name,
        keep.join(", "),
        p.num_states(),
        p.num_transitions()
    );
    Ok(Ok(Outcome {
        holds: true,
        text,
        json: json!(info_of(&p)),
        automaton: Some(p),
    }))
}

/// Are G1, …, Gn nonconflicting: is their composition nonblocking? The
/// blocking states of the composition are the conflicts.
pub fn nonconflicting(components: &[Automaton], limits: &Limits) -> Result<Outcome, DesError> {
    let refs: Vec<&Automaton> = components.iter().collect();
    let names: Vec<&str> = components.iter().map(|a| a.name.as_str()).collect();
    let p = des::parallel_all_with(&refs, limits)?.named(names.join(" || "));
    let nb = nonblocking(&p, limits)?;
    let text = if nb.holds {
        format!("{} are nonconflicting\n", names.join(", "))
    } else {
        format!("{} are conflicting: {}", names.join(", "), nb.text)
    };
    Ok(Outcome {
        holds: nb.holds,
        text,
        json: nb.json,
        automaton: None,
    })
}

/// `sctc langeq MODEL`: the two automata of one model file, to be compared
/// as [`langeq`] does (`crate::engine::langeq_model`), with what other
/// tools refuse stated as warnings (an automaton without an initial state
/// has empty languages; different alphabets are compared as languages over
/// their union).
pub fn langeq_operands(
    system: &crate::system::System,
    limits: &Limits,
) -> Result<(Automaton, Automaton, String), crate::system::SystemError> {
    let n = system.components.len();
    if n != 2 {
        return Err(crate::system::SystemError::Model(
            Diagnostic::error(format!(
                "`{}` holds {n} automat{}; `langeq` with one file compares its two",
                system.name,
                if n == 1 { "on" } else { "a" }
            ))
            .with_hint("give two files, `sctc langeq A B`, or a model of exactly two automata"),
        ));
    }
    let a = system
        .compose(&[0], &system.components[0].automaton.name, limits)?
        .automaton;
    let b = system
        .compose(&[1], &system.components[1].automaton.name, limits)?
        .automaton;
    let mut warnings = String::new();
    for x in [&a, &b] {
        if x.initial().is_empty() {
            let _ = writeln!(
                warnings,
                "warning: `{}` has no initial state: its languages are empty",
                x.name
            );
        }
    }
    let names = |x: &Automaton| -> Vec<String> {
        let mut v: Vec<String> = x.alphabet().iter().map(|(_, e)| e.name.clone()).collect();
        v.sort();
        v
    };
    if names(&a) != names(&b) {
        let _ = writeln!(
            warnings,
            "warning: `{}` and `{}` have different alphabets ({{{}}} and {{{}}}); their languages are compared over both",
            a.name,
            b.name,
            names(&a).join(", "),
            names(&b).join(", ")
        );
    }
    Ok((a, b, warnings))
}
