//! Supervisory control: controllability with counterexamples, the
//! supremal controllable and nonblocking sublanguage (supcon), and the
//! nonblocking check.
//!
//! Conventions (the same as libFAUDES and CIF): a specification's alphabet
//! may be a subset of the plant's; events it does not mention are treated as
//! self-looped at every spec state, which the parallel composition does by
//! itself since they are private to the plant. Controllability of an event
//! is the plant's attribute.
//!
//! Language semantics need one state per string. A plant or specification
//! with several initial states or a nondeterministic transition relation is
//! therefore determinised first (the result is the same language, so the
//! supervisor is the same); the paper's plant, which starts in every
//! detection state, determinises at almost no cost.

use super::automaton::{Alphabet, Automaton, BitSet, EventId, Reverse, StateId, restrict};
use super::compose::{self, Sync, compose_pruned, compose_raw};
use super::determinize::determinize_cow;
use super::limits::{Cost, Limits};
use super::reach::BfsTree;
use serde::Serialize;
use serde::ser::SerializeStruct;
use std::sync::Arc;

/// Why a DES operation could not be carried out on its inputs.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DesError {
    #[error(
        "the specification `{spec}` uses event `{event}`, which the plant `{plant}` does not have"
    )]
    SpecEventNotInPlant {
        spec: String,
        plant: String,
        event: String,
    },
    #[error("event `{event}` is {plant_kind} in the plant `{plant}` but {spec_kind} in `{spec}`")]
    ControllabilityMismatch {
        event: String,
        plant: String,
        plant_kind: &'static str,
        spec: String,
        spec_kind: &'static str,
    },
    /// A construction outgrew [`Limits`](super::Limits): `limit` states, or
    /// (with `transitions`) the 2^32 - 1 transitions a `u32` offset holds.
    #[error("{what} has more than {} {}", if *transitions { u32::MAX as usize } else { *limit }, if *transitions { "transitions" } else { "states" })]
    StateLimit {
        what: String,
        limit: usize,
        transitions: bool,
    },
    /// A construction whose size is known before it is built
    /// (`multi::product_bound`) would have `states` states, more than the
    /// state limit `limit`.
    #[error("{what} would have {states} states, more than the state limit of {limit}")]
    TooLarge {
        what: String,
        states: u128,
        limit: usize,
    },
    /// A construction would hold more than [`Limits::max_bytes`](super::Limits)
    /// (its tables and what its caller needs per state afterwards), with
    /// `states` states built so far.
    #[error("{what} needs more than {}, the memory limit ({states} states built so far)", super::limits::fmt_bytes(*limit))]
    MemoryLimit {
        what: String,
        limit: usize,
        states: usize,
    },
    /// The system refused an allocation of `bytes` more (`ulimit -v`, or
    /// a machine whose memory is taken), with `states` states built.
    #[error("{what} ran out of memory: {} more could not be allocated ({states} states built so far)", super::limits::fmt_bytes(*bytes))]
    OutOfMemory {
        what: String,
        bytes: usize,
        states: usize,
    },
}

pub fn check_alphabets(plant: &Automaton, spec: &Automaton) -> Result<(), DesError> {
    for (_, e) in spec.alphabet().iter() {
        match plant.alphabet().get(&e.name) {
            None => {
                return Err(DesError::SpecEventNotInPlant {
                    spec: spec.name.clone(),
                    plant: plant.name.clone(),
                    event: e.name.clone(),
                });
            }
            Some(p) if plant.alphabet().is_controllable(p) != e.controllable => {
                // A specification read from a plain libFAUDES Generator has
                // no controllability flags at all; only a spec that marks an
                // event controllable which the plant says is uncontrollable
                // is a contradiction worth stopping for.
                if e.controllable {
                    let kind = |c: bool| if c { "controllable" } else { "uncontrollable" };
                    return Err(DesError::ControllabilityMismatch {
                        event: e.name.clone(),
                        plant: plant.name.clone(),
                        plant_kind: kind(false),
                        spec: spec.name.clone(),
                        spec_kind: kind(true),
                    });
                }
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// One violation of controllability: in the reachable product state
/// (plant_state, spec_state) the plant can take the uncontrollable `event`
/// (an id of [`Controllability::alphabet`], the plant's) and the
/// specification cannot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Offender {
    pub plant_state: String,
    pub spec_state: String,
    pub event: EventId,
}

/// A counterexample as data, the one type of every witness (controllability,
/// nonblocking, language relations, the model's checks): a string of events
/// as ids of `alphabet`; for a controllability failure the uncontrollable
/// event the plant can take after it (an id of the same alphabet); and, where
/// relevant, the name of the state the string reaches; for a livelock, the
/// events of the cycle that can repeat forever after the string. Names are
/// looked up only at the edge: [`Counterexample::names`], `Display` (text)
/// and the JSON form `{"string": [names], "uncontrollable_event": name,
/// "state": name, "cycle": [names]}` (the optional keys left out when absent).
#[derive(Clone, Debug)]
pub struct Counterexample {
    /// The alphabet the event ids index (shared with the automaton).
    pub alphabet: Arc<Alphabet>,
    pub string: Vec<EventId>,
    pub uncontrollable_event: Option<EventId>,
    pub state: Option<String>,
    pub cycle: Option<Vec<EventId>>,
}

impl Counterexample {
    /// A plain string of `a`'s events.
    pub fn of(a: &Automaton, string: Vec<EventId>) -> Self {
        Counterexample {
            alphabet: a.alphabet_arc().clone(),
            string,
            uncontrollable_event: None,
            state: None,
            cycle: None,
        }
    }

    /// The string's events by name.
    pub fn names(&self) -> Vec<String> {
        self.string
            .iter()
            .map(|&e| self.alphabet.name(e).to_string())
            .collect()
    }

    /// The cycle's events by name, if any.
    pub fn cycle_names(&self) -> Option<Vec<String>> {
        self.cycle.as_ref().map(|c| {
            c.iter()
                .map(|&e| self.alphabet.name(e).to_string())
                .collect()
        })
    }

    /// The uncontrollable event's name, if any.
    pub fn uncontrollable_name(&self) -> Option<&str> {
        self.uncontrollable_event.map(|e| self.alphabet.name(e))
    }
}

/// Text: the events separated by spaces (`ε` when empty), then
/// `then σ` for a controllability failure.
impl std::fmt::Display for Counterexample {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&super::show_string(&self.names()))?;
        if let Some(u) = self.uncontrollable_name() {
            write!(f, " then {u}")?;
        }
        if let Some(c) = self.cycle_names() {
            write!(f, " then forever {}", super::show_string(&c))?;
        }
        Ok(())
    }
}

/// Equal when they name the same events and state (the alphabets may be
/// different objects numbering events differently).
impl PartialEq for Counterexample {
    fn eq(&self, other: &Self) -> bool {
        self.names() == other.names()
            && self.uncontrollable_name() == other.uncontrollable_name()
            && self.state == other.state
            && self.cycle_names() == other.cycle_names()
    }
}

impl Eq for Counterexample {}

impl Serialize for Counterexample {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let n = 1
            + usize::from(self.uncontrollable_event.is_some())
            + usize::from(self.state.is_some())
            + usize::from(self.cycle.is_some());
        let mut st = s.serialize_struct("Counterexample", n)?;
        st.serialize_field("string", &self.names())?;
        if let Some(u) = self.uncontrollable_name() {
            st.serialize_field("uncontrollable_event", u)?;
        }
        if let Some(x) = &self.state {
            st.serialize_field("state", x)?;
        }
        if let Some(c) = self.cycle_names() {
            st.serialize_field("cycle", &c)?;
        }
        st.end()
    }
}

#[derive(Clone, Debug)]
pub struct Controllability {
    pub controllable: bool,
    pub counterexample: Option<Counterexample>,
    /// Every offending (state pair, event), in breadth-first order.
    pub offenders: Vec<Offender>,
    /// The alphabet the offenders' event ids index (the plant's; the
    /// counterexample carries its own).
    pub alphabet: Arc<Alphabet>,
}

/// JSON: `{"controllable", "counterexample", "offenders": [{"plant_state",
/// "spec_state", "event"}]}`, events by name.
impl Serialize for Controllability {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Named<'a> {
            plant_state: &'a str,
            spec_state: &'a str,
            event: &'a str,
        }
        let offenders: Vec<Named> = self
            .offenders
            .iter()
            .map(|o| Named {
                plant_state: &o.plant_state,
                spec_state: &o.spec_state,
                event: self.alphabet.name(o.event),
            })
            .collect();
        let mut st = s.serialize_struct("Controllability", 3)?;
        st.serialize_field("controllable", &self.controllable)?;
        st.serialize_field("counterexample", &self.counterexample)?;
        st.serialize_field("offenders", &offenders)?;
        st.end()
    }
}

/// Is L(H) ∩ L(G) controllable with respect to L(G) and the plant's
/// uncontrollable events?
pub fn is_controllable(plant: &Automaton, spec: &Automaton) -> Result<Controllability, DesError> {
    is_controllable_with(plant, spec, &Limits::NONE)
}

/// [`is_controllable`] within `limits`.
pub fn is_controllable_with(
    plant: &Automaton,
    spec: &Automaton,
    limits: &Limits,
) -> Result<Controllability, DesError> {
    check_alphabets(plant, spec)?;
    // Only the spec needs one state per string: a violation is a string that
    // reaches a plant state enabling σ while *no* spec state reached by the
    // same string enables it.
    let spec = determinize_cow(spec, limits)?;
    let spec = spec.as_ref();
    // The breadth-first tree's parent, order and queue, per product state.
    let after = Cost {
        per_state: 16,
        ..Cost::default()
    };
    let composed = compose_raw(plant, spec, Sync::Parallel, limits, after)?;
    let prod = composed.into_automaton(plant, spec);
    let guarded = GuardedRows::new(plant, spec);
    let tree = BfsTree::new(&prod);
    let mut offenders = Vec::new();
    let mut counterexample = None;
    for &k in &tree.order {
        let (x, y) = match prod.state_tuple(k) {
            Some(&[x, y]) => (x, y),
            _ => unreachable!("a composition's states are pairs"),
        };
        for &(ev, se) in guarded.row(x) {
            if spec.successor(y, se).is_none() {
                let name = plant.alphabet().name(ev).to_string();
                if counterexample.is_none() {
                    // The string's ids are the product's; so is σ's, so
                    // that one alphabet indexes the whole counterexample.
                    counterexample = Some(Counterexample {
                        alphabet: prod.alphabet_arc().clone(),
                        string: tree.events_to(k),
                        uncontrollable_event: prod.alphabet().get(&name),
                        state: Some(format!("({}, {})", plant.state_name(x), spec.state_name(y))),
                        cycle: None,
                    });
                }
                offenders.push(Offender {
                    plant_state: plant.state_name(x),
                    spec_state: spec.state_name(y),
                    event: ev,
                });
            }
        }
    }
    Ok(Controllability {
        controllable: offenders.is_empty(),
        counterexample,
        offenders,
        alphabet: plant.alphabet_arc().clone(),
    })
}

/// Per plant state, the uncontrollable events it enables that the
/// specification's alphabet has, each once, as (plant event, spec event):
/// the only edges a controllability test must look at. Testing a product
/// state against its plant state's whole row instead made the test
/// quadratic in the alphabet — a plant state with one controllable edge
/// per event (`idle -take[k]->`) was rescanned at every product state it
/// appears in (issue 19: 3.2 s at 40 000 events, 11 s at 80 000).
struct GuardedRows {
    offsets: Vec<u32>,
    edges: Vec<(EventId, EventId)>,
}

impl GuardedRows {
    fn new(plant: &Automaton, spec: &Automaton) -> Self {
        let in_spec: Vec<EventId> = plant
            .alphabet()
            .iter()
            .map(|(_, e)| match spec.alphabet().get(&e.name) {
                Some(se) if !e.controllable => se,
                _ => u32::MAX,
            })
            .collect();
        let mut offsets = Vec::with_capacity(plant.num_states() + 1);
        let mut edges: Vec<(EventId, EventId)> = Vec::new();
        offsets.push(0);
        for x in 0..plant.num_states() as StateId {
            let start = edges.len();
            for e in plant.edges(x) {
                let se = in_spec[e.event as usize];
                // Rows are sorted by event: a nondeterministic plant lists
                // an event twice in a row, and it counts once.
                let repeated = edges.len() > start && edges[edges.len() - 1].0 == e.event;
                if se != u32::MAX && !repeated {
                    edges.push((e.event, se));
                }
            }
            offsets.push(edges.len() as u32);
        }
        GuardedRows { offsets, edges }
    }

    #[inline]
    fn row(&self, x: StateId) -> &[(EventId, EventId)] {
        &self.edges[self.offsets[x as usize] as usize..self.offsets[x as usize + 1] as usize]
    }
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Nonblocking {
    pub nonblocking: bool,
    /// A shortest string to a reachable state from which no marked state
    /// can be reached, with that state.
    pub counterexample: Option<Counterexample>,
    /// How many reachable states block.
    pub blocking_states: usize,
}

/// Is every reachable state coaccessible?
pub fn is_nonblocking(g: &Automaton) -> Nonblocking {
    let tree = BfsTree::new(g);
    let coacc = super::reach::coaccessible_set(g);
    let mut first = None;
    let mut count = 0;
    for &x in &tree.order {
        if !coacc.contains(x as usize) {
            count += 1;
            first.get_or_insert(x);
        }
    }
    Nonblocking {
        nonblocking: first.is_none(),
        counterexample: first.map(|x| Counterexample {
            state: Some(g.state_name(x)),
            ..Counterexample::of(g, tree.events_to(x))
        }),
        blocking_states: count,
    }
}

/// The result of [`supcon`].
#[derive(Clone, Debug)]
pub struct Supcon {
    /// A trim automaton with Lm = sup C(Lm(G) ∩ Lm(H)) and L = its prefix
    /// closure; empty (no states) when the supremal sublanguage is empty.
    pub supervisor: Automaton,
    /// Why the result is empty, when it is.
    pub empty_reason: Option<String>,
    /// Statistics: product states explored (states whose plant can take an
    /// uncontrollable event the spec forbids are explored but not expanded),
    /// and how many rounds of the controllability/coaccessibility fixpoint ran.
    pub product_states: usize,
    pub rounds: usize,
}

/// Why a product state was removed.
#[derive(Clone, Copy)]
enum Cause {
    Alive,
    /// The plant can take this uncontrollable event, the spec cannot.
    SpecForbids(EventId),
    /// This uncontrollable event leads to a removed state.
    Uncontrollable(EventId, StateId),
    /// No marked state can be reached any more.
    Blocking,
}

/// The supremal controllable and nonblocking sublanguage of
/// Lm(G) ∩ Lm(H) with respect to L(G), as a trim automaton over the plant's
/// alphabet (the standard state-based fixpoint on G ‖ H).
pub fn supcon(plant: &Automaton, spec: &Automaton) -> Result<Supcon, DesError> {
    supcon_with(plant, spec, &Limits::NONE)
}

/// [`supcon`] within `limits` (the determinisations and the product count).
pub fn supcon_with(
    plant: &Automaton,
    spec: &Automaton,
    limits: &Limits,
) -> Result<Supcon, DesError> {
    check_alphabets(plant, spec)?;
    let plant = determinize_cow(plant, limits)?;
    let spec = determinize_cow(spec, limits)?;
    let (plant, spec) = (plant.as_ref(), spec.as_ref());
    let guarded = GuardedRows::new(plant, spec);

    // A product state where the plant can take an uncontrollable event the
    // spec forbids is removed whatever else happens, so it is not expanded.
    let mut cause: Vec<Cause> = Vec::new();
    let mut worklist: Vec<StateId> = Vec::new();
    // What the fixpoint holds beside the product, per state: the cause (12
    // bytes), the worklist and stack (4 each), the reverse rows' offsets
    // (4), three bit sets, and the supervisor's offsets and tuples (12);
    // per transition the reverse rows and the supervisor's rows (8 each).
    let after = Cost {
        per_state: 40,
        per_transition: 16,
        ..Cost::default()
    };
    let mut refused = false;
    // A spec whose states follow the plant's (a restriction of it) and that
    // no state's leaf test would cut: the product is the spec's own states
    // (`compose::covered`), every one alive.
    let forbids = |x: StateId, y: StateId| {
        guarded
            .row(x)
            .iter()
            .any(|&(_, se)| spec.successor(y, se).is_none())
    };
    let covered = compose::covered(plant, spec, limits, after, &mut |_, x, y| forbids(x, y));
    let composed = match covered {
        Some(c) => {
            let c = c?;
            let n = c.tuples.len() / 2;
            if cause.try_reserve_exact(n).is_err() {
                refused = true;
            } else {
                cause.resize(n, Cause::Alive);
            }
            c
        }
        None => compose_pruned(plant, spec, Sync::Parallel, limits, after, |k, x, y| {
            // Grown fallibly, as the composition's own tables are: a refused
            // allocation prunes the state and is reported below.
            if cause.try_reserve(1).is_err() || worklist.try_reserve(1).is_err() {
                refused = true;
                return true;
            }
            cause.push(Cause::Alive);
            for &(ev, se) in guarded.row(x) {
                if spec.successor(y, se).is_none() {
                    cause[k] = Cause::SpecForbids(ev);
                    worklist.push(k as StateId);
                    return true;
                }
            }
            false
        })?,
    };
    if refused {
        return Err(DesError::OutOfMemory {
            what: format!("the synthesis supcon({}, {})", plant.name, spec.name),
            bytes: cause.capacity() * size_of::<Cause>(),
            states: cause.len(),
        });
    }
    let prod = composed.into_automaton(plant, spec);
    let n = prod.num_states();
    let uc: Vec<bool> = prod
        .alphabet()
        .iter()
        .map(|(_, e)| !e.controllable)
        .collect();
    let rev = Reverse::new(&prod);
    let mut rounds = 0;
    let mut stack: Vec<StateId> = Vec::new();
    // `live` mirrors `cause[k] == Alive` as one bit a state; it is what the
    // rounds below test on every edge they follow, and what `pending` is
    // copied from.
    let mut live = BitSet::new(n);
    for (k, c) in cause.iter().enumerate() {
        if matches!(c, Cause::Alive) {
            live.insert(k);
        }
    }
    // Once no initial state survives, the answer is empty whatever further
    // rounds would remove, so the loop stops there: on a random product of
    // 10^6 states with an empty result that cut 16 rounds to 2.
    let mut pending = BitSet::new(n);
    loop {
        rounds += 1;
        // Controllability: a state with an uncontrollable edge into a removed
        // state must go too.
        while let Some(y) = worklist.pop() {
            for e in rev.incoming(y) {
                let x = e.target;
                if uc[e.event as usize] && live.contains(x as usize) {
                    live.remove(x as usize);
                    cause[x as usize] = Cause::Uncontrollable(e.event, y);
                    worklist.push(x);
                }
            }
        }
        if !prod.initial().iter().any(|&x| live.contains(x as usize)) {
            break;
        }
        // Coaccessibility: `pending` holds the survivors not yet shown to
        // reach a marked state; one test-and-clear per edge does the work of
        // "is it live" and "is it new", and what is left pending blocks.
        pending.clone_from(&live);
        for x in prod.marked_states() {
            if pending.take(x as usize) {
                stack.push(x);
            }
        }
        while let Some(y) = stack.pop() {
            for e in rev.incoming(y) {
                if pending.take(e.target as usize) {
                    stack.push(e.target);
                }
            }
        }
        for k in pending.iter() {
            live.remove(k);
            cause[k] = Cause::Blocking;
            worklist.push(k as StateId);
        }
        if worklist.is_empty() {
            break;
        }
    }
    // The reverse rows are the fixpoint's alone: freed before the
    // supervisor is copied out, so that the two are never held at once.
    drop((pending, rev, worklist));
    // The rounds worked on every survivor; removals may have cut some off
    // from the initial states, and the supervisor is the reachable part.
    let mut keep = BitSet::new(n);
    for &x in prod.initial() {
        if live.contains(x as usize) && keep.insert(x as usize) {
            stack.push(x);
        }
    }
    while let Some(x) = stack.pop() {
        for e in prod.edges(x) {
            if live.contains(e.target as usize) && keep.insert(e.target as usize) {
                stack.push(e.target);
            }
        }
    }

    let empty_reason = if keep.count() == 0 {
        Some(explain_empty(plant, spec, &prod, &cause))
    } else {
        None
    };
    drop((cause, live, stack));
    // The supervisor's states keep their (plant, spec) pairs: named
    // `x|y` when shown.
    let mut sup = restrict(&prod, &keep);
    sup.name = format!("supcon({},{})", plant.name, spec.name);
    Ok(Supcon {
        supervisor: sup,
        empty_reason,
        product_states: n,
        rounds,
    })
}

/// Follows the removal causes from the first initial product state to the
/// root cause, producing the uncontrollable string that forced it out.
fn explain_empty(plant: &Automaton, spec: &Automaton, prod: &Automaton, cause: &[Cause]) -> String {
    if plant.initial().is_empty() {
        return format!("the plant `{}` has no initial state", plant.name);
    }
    if spec.initial().is_empty() {
        return format!("the specification `{}` has no initial state", spec.name);
    }
    let Some(&start) = prod.initial().first() else {
        return "the product of plant and specification has no initial state".into();
    };
    let name = |e: EventId| prod.alphabet().name(e).to_string();
    let mut string = Vec::new();
    let mut k = start;
    // Causes point to states removed strictly earlier, so this terminates.
    loop {
        match cause[k as usize] {
            Cause::Uncontrollable(e, next) => {
                string.push(name(e));
                k = next;
            }
            Cause::SpecForbids(e) => {
                let s = if string.is_empty() {
                    "at the initial state".to_string()
                } else {
                    format!("after the uncontrollable string `{}`", string.join(" "))
                };
                return format!(
                    "{s} the plant can take the uncontrollable event `{}`, which the specification forbids; the initial state cannot be kept",
                    name(e)
                );
            }
            Cause::Blocking => {
                let s = if string.is_empty() {
                    "from the initial state".to_string()
                } else {
                    format!("after the uncontrollable string `{}`", string.join(" "))
                };
                return if prod.num_marked() == 0 {
                    "no marked state is reachable: no state is marked in both plant and specification".to_string()
                } else {
                    format!(
                        "{s} no marked state can be reached under control; the initial state cannot be kept"
                    )
                };
            }
            Cause::Alive => {
                return "the initial state is not coaccessible".to_string();
            }
        }
    }
}
