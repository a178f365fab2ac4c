//! What the states and events of a derived plant mean, as data.
//!
//! A plant derived from a design — the single follower's G and its leader
//! plants (Sec. 5.2, 6.2), a formation follower's G_k (`formation::team`)
//! — is an [`Automaton`] together with two tables indexed by its ids: what
//! each state is ([`PlantState`]: a region at rest, a detection state, a
//! transit, ...) and what each event is ([`PlantEvent`]: a command, an
//! observation, a placement, the leader's warning). Simulators, checks and
//! emitters read these tables. Names (`R[1,2]`, `d[4,1]`, `A.O[1,2]`) are
//! made from them here, once, for display and files, and never parsed back:
//! a renamed or quotiented automaton has no table, so a check that needs
//! the meaning of a state says so instead of guessing from a name.

use rustc_hash::FxHashMap;
use serde::Serialize;
use std::fmt;

use super::geometry::{Label, Region};
use crate::des::{Automaton, AutomatonBuilder, EventId, StateId};

/// The name of the leader's warning event (Sec. 6.2, Fig. 17).
pub const OB: &str = "Ob";

/// What one state of a derived plant means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum PlantState {
    /// `R[i,j]`: in the region, under the controller last commanded
    /// (G's region state; a formation follower at rest).
    Rest(Region),
    /// `d[i,j]`: commanded towards the region, its crossing not yet
    /// observed (G's detection state; every one is initial).
    Detect(Region),
    /// `b[i,j]`: observed in the region behind the leader, the warning `Ob`
    /// still to come (the leader plant of Sec. 6.2).
    LeaderAhead(Region),
    /// `U`: a formation follower not yet placed.
    Unplaced,
    /// `T[s>t]`: a formation follower in transit from `from` to `to`.
    Transit { from: Region, to: Region },
}

impl PlantState {
    /// The region a follower in this state is known to be in: its region at
    /// rest, the region observed (`b`), the source of a transit. A
    /// detection state knows only where the follower is going.
    pub fn region(self) -> Option<Region> {
        match self {
            PlantState::Rest(r) | PlantState::LeaderAhead(r) => Some(r),
            PlantState::Transit { from, .. } => Some(from),
            PlantState::Detect(_) | PlantState::Unplaced => None,
        }
    }

    /// The tag the plant's automaton carries for this state (see
    /// `des::StateNames`): where a drawing of the partition puts it, kept
    /// through every composition with other automata, so a composed state
    /// is placed by its plant component's id, never by its name. Every
    /// state has one (never 0): its kind in the top bits, then up to two
    /// regions of 15 bits a coordinate (rings and sectors are at most
    /// 20 000 each, the region limit), so [`PlantState::from_tag`] gives
    /// the state back whole.
    pub fn tag(self) -> u64 {
        let r = |r: Region| {
            debug_assert!(r.i < 1 << 15 && r.j < 1 << 15);
            (r.i as u64) << 15 | r.j as u64
        };
        let (kind, first, second) = match self {
            PlantState::Rest(x) => (1, r(x), 0),
            PlantState::Detect(x) => (2, r(x), 0),
            PlantState::LeaderAhead(x) => (3, r(x), 0),
            PlantState::Unplaced => (4, 0, 0),
            PlantState::Transit { from, to } => (5, r(from), r(to)),
        };
        kind << 60 | first << 30 | second
    }

    /// The state of a [`PlantState::tag`].
    pub fn from_tag(tag: u64) -> Option<PlantState> {
        let r = |bits: u64| Region {
            i: ((bits >> 15) & 0x7fff) as usize,
            j: (bits & 0x7fff) as usize,
        };
        let (first, second) = (r(tag >> 30), r(tag));
        match tag >> 60 {
            1 => Some(PlantState::Rest(first)),
            2 => Some(PlantState::Detect(first)),
            3 => Some(PlantState::LeaderAhead(first)),
            4 => Some(PlantState::Unplaced),
            5 => Some(PlantState::Transit {
                from: first,
                to: second,
            }),
            _ => None,
        }
    }

    /// True for the states from which a crossing is still to be observed.
    pub fn is_moving(self) -> bool {
        matches!(self, PlantState::Detect(_) | PlantState::Transit { .. })
    }
}

impl fmt::Display for PlantState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            PlantState::Rest(r) => write!(f, "R[{},{}]", r.i, r.j),
            PlantState::Detect(r) => write!(f, "d[{},{}]", r.i, r.j),
            PlantState::LeaderAhead(r) => write!(f, "b[{},{}]", r.i, r.j),
            PlantState::Unplaced => f.write_str("U"),
            PlantState::Transit { from, to } => {
                write!(f, "T[{},{}>{},{}]", from.i, from.j, to.i, to.j)
            }
        }
    }
}

/// What one event of a derived plant means.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum PlantEvent {
    /// A controller label (controllable).
    Command(Label),
    /// `O[i,j]`: the follower was observed entering the region (uncontrollable).
    Observe(Region),
    /// `P[i,j]`: a formation follower is placed in the region (controllable:
    /// the supervisor admits or refuses a start).
    Place(Region),
    /// `Ob`: the region ahead holds the leader (uncontrollable).
    LeaderWarning,
}

impl PlantEvent {
    pub fn controllable(self) -> bool {
        matches!(self, PlantEvent::Command(_) | PlantEvent::Place(_))
    }

    /// The label of a command.
    pub fn label(self) -> Option<Label> {
        match self {
            PlantEvent::Command(l) => Some(l),
            _ => None,
        }
    }
}

impl fmt::Display for PlantEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            PlantEvent::Command(l) => f.write_str(l.event_name()),
            PlantEvent::Observe(r) => write!(f, "O[{},{}]", r.i, r.j),
            PlantEvent::Place(r) => write!(f, "P[{},{}]", r.i, r.j),
            PlantEvent::LeaderWarning => f.write_str(OB),
        }
    }
}

/// A derived plant: the automaton, and the meaning of each state and event
/// by id (`states[x]`, `events[e]`).
#[derive(Clone, Debug)]
pub struct PlantModel {
    pub automaton: Automaton,
    pub states: Vec<PlantState>,
    pub events: Vec<PlantEvent>,
    /// The prefix of every event name (`A.` for follower A; empty for G).
    pub prefix: String,
    state_ids: FxHashMap<PlantState, StateId>,
    event_ids: FxHashMap<PlantEvent, EventId>,
}

/// A plant model is its automaton with meaning: it can be used wherever
/// the automaton can.
impl std::ops::Deref for PlantModel {
    type Target = Automaton;

    fn deref(&self) -> &Automaton {
        &self.automaton
    }
}

impl PlantModel {
    /// The state that means `s`, if the plant has it.
    pub fn state(&self, s: PlantState) -> Option<StateId> {
        self.state_ids.get(&s).copied()
    }

    /// The event that means `e`, if the plant has it.
    pub fn event(&self, e: PlantEvent) -> Option<EventId> {
        self.event_ids.get(&e).copied()
    }

    /// The successor of `x` under the event meaning `e`.
    pub fn successor(&self, x: StateId, e: PlantEvent) -> Option<StateId> {
        self.automaton.successor(x, self.event(e)?)
    }

    /// The meaning of state `x`.
    pub fn meaning(&self, x: StateId) -> PlantState {
        self.states[x as usize]
    }
}

/// Builds a [`PlantModel`]: every state and event is added by its meaning,
/// and its name is made from that meaning (with the builder's event prefix).
pub struct PlantBuilder {
    b: AutomatonBuilder,
    prefix: String,
    states: Vec<PlantState>,
    events: Vec<PlantEvent>,
    state_ids: FxHashMap<PlantState, StateId>,
    event_ids: FxHashMap<PlantEvent, EventId>,
}

impl PlantBuilder {
    /// A plant called `name` whose event names start with `prefix`.
    pub fn new(name: impl Into<String>, prefix: impl Into<String>) -> Self {
        PlantBuilder {
            b: AutomatonBuilder::new(name),
            prefix: prefix.into(),
            states: Vec::new(),
            events: Vec::new(),
            state_ids: FxHashMap::default(),
            event_ids: FxHashMap::default(),
        }
    }

    /// The event meaning `e`, added on first use.
    pub fn event(&mut self, e: PlantEvent) -> EventId {
        if let Some(&id) = self.event_ids.get(&e) {
            return id;
        }
        let id = self
            .b
            .add_event(&format!("{}{e}", self.prefix), e.controllable());
        debug_assert_eq!(id as usize, self.events.len(), "events are added only here");
        self.events.push(e);
        self.event_ids.insert(e, id);
        id
    }

    /// The state meaning `s`, added on first use.
    pub fn state(&mut self, s: PlantState) -> StateId {
        if let Some(&id) = self.state_ids.get(&s) {
            return id;
        }
        let id = self.b.state(&s.to_string());
        debug_assert_eq!(id as usize, self.states.len(), "states are added only here");
        self.states.push(s);
        self.state_ids.insert(s, id);
        id
    }

    pub fn has_state(&self, s: PlantState) -> bool {
        self.state_ids.contains_key(&s)
    }

    pub fn transition(&mut self, x: StateId, e: PlantEvent, y: StateId) {
        let e = self.event(e);
        self.b.add_transition(x, e, y);
    }

    pub fn set_initial(&mut self, x: StateId) {
        self.b.set_initial(x);
    }

    pub fn set_marked(&mut self, x: StateId) {
        self.b.set_marked(x);
    }

    pub fn build(self) -> PlantModel {
        let tags = self.states.iter().map(|s| s.tag()).collect();
        PlantModel {
            automaton: self.b.build().with_state_tags(tags),
            states: self.states,
            events: self.events,
            prefix: self.prefix,
            state_ids: self.state_ids,
            event_ids: self.event_ids,
        }
    }
}

/// For each event of `from` (by id), the id of the event of the same name
/// in `to`, if `to` has one. Automata share events by name — the rule of
/// parallel composition — so this is how a supervisor's alphabet is aligned
/// with its plant's: once, before a run or a check, never per step.
pub fn event_map(from: &Automaton, to: &Automaton) -> Vec<Option<EventId>> {
    from.alphabet()
        .iter()
        .map(|(_, e)| to.alphabet().get(&e.name))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_state_comes_back_from_its_tag() {
        let big = Region {
            i: 20_000,
            j: 20_000,
        };
        let r = Region { i: 3, j: 7 };
        let states = [
            PlantState::Rest(r),
            PlantState::Detect(big),
            PlantState::LeaderAhead(r),
            PlantState::Unplaced,
            PlantState::Transit { from: r, to: big },
            PlantState::Transit { from: big, to: r },
        ];
        for s in states {
            assert_ne!(s.tag(), 0, "{s}");
            assert_eq!(PlantState::from_tag(s.tag()), Some(s), "{s}");
        }
        let tags: std::collections::BTreeSet<u64> = states.iter().map(|s| s.tag()).collect();
        assert_eq!(tags.len(), states.len(), "distinct states, distinct tags");
        assert_eq!(PlantState::from_tag(0), None);
    }
}
