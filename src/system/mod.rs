//! A model file's system: several automata, each a plant, a requirement or
//! a supervisor, with what CIF adds over plain automata — edges guarded by
//! predicates over locations, marker and initial predicates, state
//! requirements (forbidden states) and state-event requirements
//! (disablements). CIF and Waters files read into a [`System`]; a `.gen`
//! file is a system of one automaton without a kind.
//!
//! [`System::plant`] and [`System::specification`] lower a system to the
//! two automata of monolithic synthesis: G, the composition of the plants,
//! and K, the composition of plants and requirement automata with the
//! forbidden states removed and the disabled edges cut. `supcon(G, K)` is
//! then the supervisor CIF's event-based synthesis computes, extended with
//! the state and state-event requirements of its data-based one (which
//! are over locations here, so they are exact on the composed states).

mod formats;

pub use formats::{Format, parse_model, write_automaton, write_model};

use crate::des::guarded::{Guards, compose_guarded};
use crate::des::multi::Joint;
use crate::des::{Alphabet, Automaton, AutomatonBuilder, DesError, EventId, Limits, StateId};
use crate::diagnostics::{Diagnostic, Span};
use rustc_hash::FxHashMap;

pub use crate::cif::ast::Kind;

/// A predicate over the locations of a system's components.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Pred {
    Const(bool),
    /// Component `comp` is in state `state`.
    At {
        comp: usize,
        state: StateId,
    },
    Not(Box<Pred>),
    And(Vec<Pred>),
    Or(Vec<Pred>),
}

impl Pred {
    pub fn eval(&self, tuple: &[StateId], slot: &[usize]) -> bool {
        match self {
            Pred::Const(b) => *b,
            Pred::At { comp, state } => tuple[slot[*comp]] == *state,
            Pred::Not(p) => !p.eval(tuple, slot),
            Pred::And(ps) => ps.iter().all(|p| p.eval(tuple, slot)),
            Pred::Or(ps) => ps.iter().any(|p| p.eval(tuple, slot)),
        }
    }

    /// Adds the components the predicate looks at to `out`.
    pub fn support(&self, out: &mut Vec<usize>) {
        match self {
            Pred::Const(_) => {}
            Pred::At { comp, .. } => {
                if !out.contains(comp) {
                    out.push(*comp);
                }
            }
            Pred::Not(p) => p.support(out),
            Pred::And(ps) | Pred::Or(ps) => ps.iter().for_each(|p| p.support(out)),
        }
    }

    fn within(&self, comps: &[usize]) -> bool {
        let mut s = Vec::new();
        self.support(&mut s);
        s.iter().all(|c| comps.contains(c))
    }

    /// The constant value, when there is one without looking at a state.
    pub fn constant(&self) -> Option<bool> {
        match self {
            Pred::Const(b) => Some(*b),
            _ => None,
        }
    }
}

/// One automaton of a system.
#[derive(Clone, Debug)]
pub struct Component {
    pub kind: Kind,
    pub automaton: Automaton,
    /// Edges that are enabled only where the predicate holds, as
    /// `(source, local event, target) → guard`; the edge itself is in
    /// `automaton`.
    pub guards: FxHashMap<(StateId, EventId, StateId), Pred>,
    /// Where it is declared, for errors.
    pub span: Option<Span>,
}

impl Component {
    pub fn plain(kind: Kind, automaton: Automaton) -> Self {
        Component {
            kind,
            automaton,
            guards: FxHashMap::default(),
            span: None,
        }
    }
}

/// A requirement over states: a state invariant, or a condition on an event.
#[derive(Clone, Debug)]
pub enum Requirement {
    /// States where the predicate is false are forbidden.
    Invariant(Pred, Option<Span>),
    /// The event (by name) may occur only where the predicate holds.
    Needs(String, Pred, Option<Span>),
}

/// A model: automata with kinds, predicates and requirements.
#[derive(Clone, Debug, Default)]
pub struct System {
    pub name: String,
    /// Every declared event (also the unused ones), in declaration order.
    pub events: Alphabet,
    /// Events declared with `event` only: neither controllable nor
    /// uncontrollable (synthesis refuses them).
    pub plain_events: Vec<String>,
    /// Where each event is declared, by name, for errors.
    pub event_spans: FxHashMap<String, Span>,
    pub components: Vec<Component>,
    /// A state is marked when every component is and all of these hold.
    pub marked: Vec<Pred>,
    /// A tuple of initial component states is initial when all of these hold.
    pub initial: Vec<Pred>,
    pub requirements: Vec<Requirement>,
    /// Warnings about the model as read: facts other tools refuse and sctc
    /// gives a meaning (a nondeterministic automaton, several initial
    /// locations), located.
    pub warnings: Vec<Diagnostic>,
}

/// The guards of a composition of some components of a system.
struct SystemGuards<'s> {
    system: &'s System,
    /// The system's component indices composed, in order.
    comps: &'s [usize],
    /// slot[c] = position of system component c in the tuple.
    slot: Vec<usize>,
    marked: Vec<&'s Pred>,
}

impl Guards for SystemGuards<'_> {
    fn enabled(
        &self,
        c: usize,
        source: StateId,
        event: EventId,
        target: StateId,
        tuple: &[StateId],
    ) -> bool {
        let comp = &self.system.components[self.comps[c]];
        if comp.guards.is_empty() {
            return true;
        }
        comp.guards
            .get(&(source, event, target))
            .is_none_or(|g| g.eval(tuple, &self.slot))
    }

    fn marked(&self, tuple: &[StateId]) -> bool {
        self.comps
            .iter()
            .zip(tuple)
            .all(|(&c, &x)| self.system.components[c].automaton.is_marked(x))
            && self.marked.iter().all(|p| p.eval(tuple, &self.slot))
    }
}

impl System {
    /// A system of one automaton without a kind (a `.gen` file).
    pub fn single(automaton: Automaton) -> Self {
        let mut events = Alphabet::new();
        for (_, e) in automaton.alphabet().iter() {
            events.insert(&e.name, e.controllable);
        }
        System {
            name: automaton.name.clone(),
            events,
            components: vec![Component::plain(Kind::None, automaton)],
            ..System::default()
        }
    }

    /// True when the system is plain automata: no guards, predicates or
    /// state requirements, so each component is exactly its automaton.
    pub fn is_plain(&self) -> bool {
        self.components.iter().all(|c| c.guards.is_empty())
            && self.marked.is_empty()
            && self.initial.is_empty()
            && self.requirements.is_empty()
    }

    pub fn of_kind(&self, kind: Kind) -> Vec<usize> {
        (0..self.components.len())
            .filter(|&c| self.components[c].kind == kind)
            .collect()
    }

    /// The composition of components `comps` (system indices) with their
    /// guards, marker and initial predicates; predicates that look at
    /// components outside `comps` are left out (the caller checks that
    /// no guard does). Also returns the tuples.
    pub fn compose(
        &self,
        comps: &[usize],
        name: &str,
        limits: &Limits,
    ) -> Result<Joint, SystemError> {
        if let Some((c, o)) = self.guards_outside(comps) {
            return Err(SystemError::Model(located(
                format!(
                    "a guard of `{}` looks at `{}`, which is not composed with it here",
                    self.components[c].automaton.name, self.components[o].automaton.name
                ),
                &self.components[c].span,
                "this automaton",
            )));
        }
        let mut slot = vec![usize::MAX; self.components.len()];
        for (i, &c) in comps.iter().enumerate() {
            slot[c] = i;
        }
        let automata: Vec<&Automaton> = comps
            .iter()
            .map(|&c| &self.components[c].automaton)
            .collect();
        let initial_preds: Vec<&Pred> = self.initial.iter().filter(|p| p.within(comps)).collect();
        let guards = SystemGuards {
            system: self,
            comps,
            slot,
            marked: self.marked.iter().filter(|p| p.within(comps)).collect(),
        };
        // The initial tuples: every combination of the components' initial
        // states that the initial predicates allow, in lexicographic order.
        let mut initial = Vec::new();
        if automata.iter().all(|a| !a.initial().is_empty()) {
            let mut pick = vec![0usize; automata.len()];
            'all: loop {
                let t: Vec<StateId> = automata
                    .iter()
                    .zip(&pick)
                    .map(|(a, &p)| a.initial()[p])
                    .collect();
                if initial_preds.iter().all(|p| p.eval(&t, &guards.slot)) {
                    initial.push(t);
                    limits.check(
                        || format!("the initial states of `{name}`"),
                        1,
                        initial.len(),
                        0,
                        0,
                    )?;
                }
                let mut d = automata.len();
                loop {
                    if d == 0 {
                        break 'all;
                    }
                    d -= 1;
                    pick[d] += 1;
                    if pick[d] < automata[d].initial().len() {
                        break;
                    }
                    pick[d] = 0;
                }
            }
        }
        Ok(compose_guarded(&automata, &initial, &guards, name, limits)?)
    }

    /// The components whose guards look at components outside `comps`.
    pub fn guards_outside(&self, comps: &[usize]) -> Option<(usize, usize)> {
        for &c in comps {
            for g in self.components[c].guards.values() {
                let mut s = Vec::new();
                g.support(&mut s);
                if let Some(&o) = s.iter().find(|o| !comps.contains(o)) {
                    return Some((c, o));
                }
            }
        }
        None
    }
}

/// The inputs of monolithic synthesis from a system (see the module header).
pub struct SynthesisInput {
    /// G: the plants composed.
    pub plant: Automaton,
    /// K: plants and requirement automata composed, forbidden states
    /// removed and disabled edges cut (the accessible part).
    pub spec: Automaton,
    /// States of G ‖ R that a state requirement forbids.
    pub forbidden: usize,
    /// Edges that a state-event requirement cuts.
    pub disabled: usize,
}

/// Why a system cannot be synthesised: a located diagnostic or a limit.
#[derive(Debug)]
pub enum SystemError {
    Model(Diagnostic),
    Des(DesError),
}

impl From<DesError> for SystemError {
    fn from(e: DesError) -> Self {
        SystemError::Des(e)
    }
}

impl From<Diagnostic> for SystemError {
    fn from(d: Diagnostic) -> Self {
        SystemError::Model(d)
    }
}

fn located(message: String, span: &Option<Span>, label: &str) -> Diagnostic {
    let d = Diagnostic::error(message);
    match span {
        Some(s) => d.at(s.clone()).with_label(label.to_string()),
        None => d,
    }
}

impl System {
    /// Errors of a system as an input of synthesis: a plant, events with a
    /// controllability, requirement events the plants have, no supervisor
    /// automata, no kind-less automata, guards of plants on plants only.
    pub fn check_for_synthesis(&self) -> Result<(), Diagnostic> {
        let plants = self.of_kind(Kind::Plant);
        if plants.is_empty() {
            return Err(Diagnostic::error(format!(
                "`{}` has no plant automaton to synthesise a supervisor for",
                self.name
            ))
            .with_hint("declare the uncontrolled behaviour as `plant NAME: … end`"));
        }
        for c in &self.components {
            match c.kind {
                Kind::Supervisor => {
                    return Err(located(
                        format!("`{}` is a supervisor; synthesis takes plants and requirements", c.automaton.name),
                        &c.span,
                        "a supervisor automaton",
                    )
                    .with_hint("`sctc check` verifies a model's supervisors; drop it, or declare it a requirement"));
                }
                Kind::None => {
                    return Err(located(
                        format!(
                            "automaton `{}` is neither a plant nor a requirement",
                            c.automaton.name
                        ),
                        &c.span,
                        "declared without a kind",
                    )
                    .with_hint("write `plant automaton` or `requirement automaton`"));
                }
                _ => {}
            }
        }
        self.check_controllability_declared()?;
        let in_plant = |name: &str| {
            plants
                .iter()
                .any(|&p| self.components[p].automaton.alphabet().contains(name))
        };
        for c in &self.components {
            if c.kind != Kind::Requirement {
                continue;
            }
            for (_, e) in c.automaton.alphabet().iter() {
                if !in_plant(&e.name) {
                    return Err(located(
                        format!(
                            "requirement `{}` uses event `{}`, which no plant has",
                            c.automaton.name, e.name
                        ),
                        &self.event_spans.get(&e.name).cloned().or(c.span.clone()),
                        "declared here",
                    )
                    .with_hint(
                        "a requirement restricts the plants' events; add the event to a plant",
                    ));
                }
            }
        }
        for r in &self.requirements {
            if let Requirement::Needs(e, _, span) = r
                && !in_plant(e)
            {
                return Err(located(
                    format!("a state-event requirement restricts event `{e}`, which no plant has"),
                    span,
                    "this requirement",
                ));
            }
        }
        if let Some((c, o)) = self.guards_outside(&plants) {
            return Err(located(
                format!(
                    "a guard of plant `{}` looks at `{}`, which is not a plant",
                    self.components[c].automaton.name, self.components[o].automaton.name
                ),
                &self.components[c].span,
                "in this plant",
            ));
        }
        Ok(())
    }

    /// An event of an automaton that is declared with `event` only (no
    /// controllability) is an error of synthesis and of checks.
    pub fn check_controllability_declared(&self) -> Result<(), Diagnostic> {
        for c in &self.components {
            for (_, e) in c.automaton.alphabet().iter() {
                if self.plain_events.contains(&e.name) {
                    return Err(located(
                        format!("event `{}` is neither controllable nor uncontrollable", e.name),
                        &self.event_spans.get(&e.name).cloned(),
                        "declared with `event`",
                    )
                    .with_hint("synthesis and controllability need to know: declare it `controllable` or `uncontrollable`"));
                }
            }
        }
        Ok(())
    }

    /// G and K of the module header, within `limits`.
    pub fn synthesis_input(&self, limits: &Limits) -> Result<SynthesisInput, SystemError> {
        self.check_for_synthesis()?;
        let plants = self.of_kind(Kind::Plant);
        let mut all = plants.clone();
        all.extend(self.of_kind(Kind::Requirement));
        let g = self.compose(&plants, &format!("{}_plant", self.name), limits)?;
        let plant = g.automaton;
        if all.len() == plants.len() && self.requirements.is_empty() {
            return Ok(SynthesisInput {
                spec: plant.clone().named(format!("{}_requirements", self.name)),
                plant,
                forbidden: 0,
                disabled: 0,
            });
        }
        let j = self.compose(&all, &format!("{}_requirements", self.name), limits)?;
        let mut slot = vec![usize::MAX; self.components.len()];
        for (i, &c) in all.iter().enumerate() {
            slot[c] = i;
        }
        let a = &j.automaton;
        let n = a.num_states();
        let mut bad = vec![false; n];
        let mut forbidden = 0;
        for (k, b) in bad.iter_mut().enumerate() {
            let t = j.tuple(k as StateId);
            if self
                .requirements
                .iter()
                .any(|r| matches!(r, Requirement::Invariant(p, _) if !p.eval(t, &slot)))
            {
                *b = true;
                forbidden += 1;
            }
        }
        let needs: Vec<(EventId, &Pred)> = self
            .requirements
            .iter()
            .filter_map(|r| match r {
                Requirement::Needs(e, p, _) => a.alphabet().get(e).map(|id| (id, p)),
                _ => None,
            })
            .collect();
        let mut b =
            AutomatonBuilder::from_parts(a.name.clone(), a.alphabet_arc().clone(), Vec::new(), n);
        let mut disabled = 0;
        for x in 0..n as StateId {
            if bad[x as usize] {
                continue;
            }
            if a.is_marked(x) {
                b.set_marked(x);
            }
            let t = j.tuple(x);
            for e in a.edges(x) {
                if bad[e.target as usize] {
                    continue;
                }
                if needs
                    .iter()
                    .any(|(id, p)| *id == e.event && !p.eval(t, &slot))
                {
                    disabled += 1;
                    continue;
                }
                b.add_transition(x, e.event, e.target);
            }
        }
        for &x in a.initial() {
            if !bad[x as usize] {
                b.set_initial(x);
            }
        }
        let spec = crate::des::accessible(&b.build());
        Ok(SynthesisInput {
            plant,
            spec,
            forbidden,
            disabled,
        })
    }
}
