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
    let mut text = String::new();
    for (lang, rel) in [("L", &r.generated), ("Lm", &r.marked)] {
        let line = match rel {
            Relation::Equal => format!("{lang}({}) = {lang}({})", a.name, b.name),
            Relation::Subset { witness } => format!(
                "{lang}({}) ⊂ {lang}({}): `{}` is only in {}",
                a.name, b.name, witness, b.name
            ),
            Relation::Superset { witness } => format!(
                "{lang}({}) ⊃ {lang}({}): `{}` is only in {}",
                a.name, b.name, witness, a.name
            ),
            Relation::Incomparable {
                only_in_a,
                only_in_b,
            } => format!(
                "{lang}({}) and {lang}({}) are incomparable: `{}` is only in {}, `{}` only in {}",
                a.name, b.name, only_in_a, a.name, only_in_b, b.name
            ),
        };
        let _ = writeln!(text, "{line}");
    }
    Ok(Outcome {
        holds: r.generated == Relation::Equal && r.marked == Relation::Equal,
        text,
        json: json!(r),
        automaton: None,
    })
}
