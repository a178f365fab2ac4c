//! A supervisory-control problem encoded on decision diagrams: plant and
//! requirement automata, state requirements over their locations, and what
//! the fixpoints need (initial, marked and valid states, and per event its
//! guards and transition relation).
//!
//! Encoding. Component c with n_c states has ⌈log2 n_c⌉ location bits; a
//! state's code is its id in binary, most significant bit first. Each bit
//! has a current variable and a next-state ("primed") variable right below
//! it, so renaming one into the other keeps the order and is linear. The
//! components' blocks of bits are laid out in the order `order.rs` chooses.
//!
//! Relations. Event e's relation is the conjunction, over the components
//! that have e in their alphabet, of that component's transitions on e
//! (current and next bits of those components only); the other components
//! keep their location, which the image computation gets for free by
//! quantifying and renaming only the participants' bits. Events with the
//! same participants and the same controllability are merged into one
//! cluster (a disjunction of relations over the same variables) for the
//! fixpoints; the per-event relations stay for counterexamples and guards.
//! No relation over all the variables is ever built.
//!
//! Feedback. A requirement may also be given by its enabling condition, a
//! [`Feedback`]: per event a predicate over the components' current
//! locations, conjoined into that event's requirement enabling and
//! relation. It has no bits of its own: it is what a requirement automaton
//! amounts to when its state is a function of the other components'
//! locations (a formation's module, whose state is its members' plant
//! state), and encoding such an automaton by its own state numbers makes
//! the reachable sets' diagrams tie those numbers to the plant's bits, which
//! is what made the modular closed loop of three followers take minutes.
//! A guard may read components the event does not move; a cluster records
//! them (`reads`), so that the chained searches run it again when they move.

use super::dd::{Bdd, Dd, DdError, Renaming};
use super::order;
use crate::des::automaton::Alphabet;
use crate::des::control::check_alphabets;
use crate::des::{Automaton, DesError, EventId, StateId};
use oxidd::VarNo;
use std::collections::BTreeMap;
use std::sync::Arc;

/// What a component is in the problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Role {
    /// Part of the plant G: its events' controllability counts.
    Plant,
    /// A requirement automaton: it restricts the events it shares.
    Requirement,
}

/// A predicate over the components' locations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Predicate {
    Const(bool),
    /// Component `component` is in one of `states`.
    In {
        component: usize,
        states: Vec<StateId>,
    },
    /// The tuple of the locations of `components` is one of `tuples`.
    Tuples {
        components: Vec<usize>,
        tuples: Vec<Vec<StateId>>,
    },
    Not(Box<Predicate>),
    And(Vec<Predicate>),
    Or(Vec<Predicate>),
}

impl Predicate {
    /// The components it mentions.
    pub fn support(&self, out: &mut Vec<usize>) {
        match self {
            Predicate::Const(_) => {}
            Predicate::In { component, .. } => out.push(*component),
            Predicate::Tuples { components, .. } => out.extend(components),
            Predicate::Not(p) => p.support(out),
            Predicate::And(v) | Predicate::Or(v) => v.iter().for_each(|p| p.support(out)),
        }
    }
}

/// A problem: plants, requirement automata, state requirements
/// (`invariants`: every state of the controlled behaviour satisfies each;
/// CIF's `requirement invariant`, a formation's safety), and requirements
/// given by their enabling conditions (`feedback`).
#[derive(Clone, Debug, Default)]
pub struct Problem {
    pub components: Vec<(Role, Automaton)>,
    pub invariants: Vec<Predicate>,
    pub feedback: Vec<Feedback>,
}

/// A requirement as state feedback (module header, "Feedback"): event
/// `enabled[i].0` may occur only where `enabled[i].1` holds; the events it
/// does not name it leaves alone. Its marking and its start are predicates
/// too: a state of the closed loop is marked only where `marked` holds, and
/// only an initial state where `initial` holds (`Const(false)`: the
/// requirement has no initial state).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Feedback {
    pub name: String,
    pub enabled: Vec<(String, Predicate)>,
    pub marked: Predicate,
    pub initial: Predicate,
}

impl Problem {
    /// Plants and requirement automata, no state requirement.
    pub fn new(plants: &[&Automaton], requirements: &[&Automaton]) -> Problem {
        let components = plants
            .iter()
            .map(|a| (Role::Plant, (*a).clone()))
            .chain(
                requirements
                    .iter()
                    .map(|a| (Role::Requirement, (*a).clone())),
            )
            .collect();
        Problem {
            components,
            invariants: Vec::new(),
            feedback: Vec::new(),
        }
    }

    /// The product of the component state counts: the explicit engine's
    /// worst case, and what `--engine auto` decides by.
    pub fn product_bound(&self) -> f64 {
        self.components
            .iter()
            .map(|(_, a)| a.num_states() as f64)
            .product()
    }
}

/// How the variable order is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub enum OrderChoice {
    /// FORCE with the interlock refinement (`order.rs`).
    #[default]
    Heuristic,
    /// The components in the order given.
    Declared,
}

/// Engine options.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// The manager's node capacity.
    pub max_nodes: usize,
    pub order: OrderChoice,
    /// Synthesise on the reachable states of the product (the default,
    /// and what the explicit engine does) or on every valid state, as CIF
    /// does (the controlled predicate then counts unreachable states too).
    pub full_domain: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            max_nodes: super::dd::DEFAULT_MAX_NODES,
            order: OrderChoice::Heuristic,
            full_domain: false,
        }
    }
}

/// Why the symbolic engine could not answer.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SymbolicError {
    #[error(transparent)]
    Des(#[from] DesError),
    #[error(transparent)]
    Dd(#[from] DdError),
    #[error("a symbolic problem needs at least one plant")]
    NoPlant,
    #[error("a state requirement names component {0}, which the problem does not have")]
    BadComponent(usize),
    #[error("component `{0}` has more than 2^31 states")]
    TooManyStates(String),
    #[error("the requirement `{guard}` guards the event `{event}`, which no plant has")]
    UnknownGuardEvent { guard: String, event: String },
}

const NONE: EventId = u32::MAX;

/// One event's data.
pub(crate) struct EventData {
    pub participants: Vec<usize>,
    /// Where every plant that has the event can take it (current bits).
    pub plant_enabled: Bdd,
    /// Where every requirement automaton that has it can take it.
    pub requirement_enabled: Bdd,
    /// Over the participants' current and next bits, plants only.
    pub plant_relation: Bdd,
    /// Plants and requirements.
    pub relation: Bdd,
    /// The guards' condition on it (module header, "Feedback"), also in
    /// `requirement_enabled` and `relation`; `None` when no guard names it.
    pub guard: Option<Bdd>,
    pub cluster: usize,
}

/// Events with the same participants and controllability, merged.
pub(crate) struct Cluster {
    pub controllable: bool,
    /// The components its events move.
    pub participants: Vec<usize>,
    /// Components its guards read but its events do not move.
    pub reads: Vec<usize>,
    /// The other clusters that move or read a component it moves: the
    /// only ones whose images can change when it adds states, in an
    /// unrestricted search (`fixpoint.rs`, `System::saturate`).
    pub dependents: Vec<usize>,
    pub relation: Bdd,
    /// Current bits of the participants, as a cube.
    pub cube: Bdd,
    pub cube_next: Bdd,
    pub to_current: Renaming,
    pub to_next: Renaming,
}

/// An encoded problem (see the module header).
pub struct System {
    pub(crate) dd: Dd,
    /// The components, determinised where they were not.
    pub(crate) components: Vec<(Role, Automaton)>,
    /// The union alphabet: plants' events first, in component order; the
    /// plants' controllability.
    pub(crate) alphabet: Arc<Alphabet>,
    /// `local[c][e]`: component c's id of union event e, or `NONE`.
    pub(crate) local: Vec<Vec<EventId>>,
    /// Per component, its current-state variables, most significant first.
    pub(crate) bits: Vec<Vec<VarNo>>,
    /// Components, first to last in the variable order.
    pub order: Vec<usize>,
    pub(crate) events: Vec<EventData>,
    pub(crate) clusters: Vec<Cluster>,
    /// The clusters in the order chained searches apply them.
    pub(crate) chain_order: Vec<usize>,
    pub(crate) initial: Bdd,
    pub(crate) marked: Bdd,
    /// Where every plant is marked, and where every requirement (automaton
    /// or guard) is: `marked` is their conjunction.
    pub(crate) plant_marked: Bdd,
    pub(crate) requirement_marked: Bdd,
    /// The guards whose `initial` admits no initial state of the components.
    pub(crate) guards_without_start: Vec<String>,
    pub(crate) valid: Bdd,
    pub(crate) invariant: Bdd,
    pub(crate) options: Options,
    /// [`System::reachable_set`], once computed.
    pub(crate) reach_memo: std::cell::OnceCell<Bdd>,
    /// Seconds spent encoding.
    pub encode_seconds: f64,
}

/// The BDD of a set of codes over `vars` (most significant first): `codes`
/// sorted and distinct. One `ite` per node of the result's tree, so
/// O(|codes| · |vars|).
pub(crate) fn set_of(dd: &Dd, vars: &[VarNo], codes: &[u128]) -> Result<Bdd, DdError> {
    fn rec(dd: &Dd, vars: &[VarNo], codes: &[u128], depth: usize) -> Result<Bdd, DdError> {
        if codes.is_empty() {
            return Ok(dd.f());
        }
        let left = vars.len() - depth;
        if left == 0 || (left < 128 && codes.len() as u128 == 1u128 << left) {
            return Ok(dd.t());
        }
        let bit = left - 1;
        let split = codes.partition_point(|c| (c >> bit) & 1 == 0);
        let lo = rec(dd, vars, &codes[..split], depth + 1)?;
        let hi = rec(dd, vars, &codes[split..], depth + 1)?;
        if lo == hi {
            return Ok(lo);
        }
        dd.ite(dd.var(vars[depth]), &hi, &lo)
    }
    debug_assert!(codes.windows(2).all(|w| w[0] < w[1]));
    rec(dd, vars, codes, 0)
}

fn width(n: usize) -> u32 {
    if n <= 1 {
        0
    } else {
        usize::BITS - (n - 1).leading_zeros()
    }
}

impl System {
    /// Encodes `problem`. Errors: a requirement event no plant has, or a
    /// requirement flagging controllable what the plant says is not
    /// (`des::supcon`'s rules), no plant, a predicate naming a component
    /// that does not exist.
    pub fn new(problem: &Problem, options: Options) -> Result<System, SymbolicError> {
        let start = std::time::Instant::now();
        if !problem.components.iter().any(|(r, _)| *r == Role::Plant) {
            return Err(SymbolicError::NoPlant);
        }
        let components: Vec<(Role, Automaton)> = problem
            .components
            .iter()
            .map(|(r, a)| {
                if a.is_language_deterministic() {
                    (*r, a.clone())
                } else {
                    (*r, crate::des::determinize(a))
                }
            })
            .collect();
        for (_, a) in &components {
            if a.num_states() > 1 << 31 {
                return Err(SymbolicError::TooManyStates(a.name.clone()));
            }
        }
        let alphabet = union_alphabet(&components)?;
        let n = components.len();
        let local: Vec<Vec<EventId>> = components
            .iter()
            .map(|(_, a)| {
                alphabet
                    .iter()
                    .map(|(_, e)| a.alphabet().get(&e.name).unwrap_or(NONE))
                    .collect()
            })
            .collect();
        let participants: Vec<Vec<usize>> = (0..alphabet.len())
            .map(|e| (0..n).filter(|&c| local[c][e] != NONE).collect())
            .collect();
        let mut predicate_edges = Vec::new();
        for p in &problem.invariants {
            let mut s = Vec::new();
            p.support(&mut s);
            if let Some(&c) = s.iter().find(|&&c| c >= n) {
                return Err(SymbolicError::BadComponent(c));
            }
            s.sort_unstable();
            s.dedup();
            predicate_edges.push(s);
        }
        let guard_predicates = problem.feedback.iter().flat_map(|g| {
            g.enabled
                .iter()
                .map(|(_, p)| p)
                .chain([&g.marked, &g.initial])
        });
        for p in guard_predicates {
            let mut s = Vec::new();
            p.support(&mut s);
            if let Some(&c) = s.iter().find(|&&c| c >= n) {
                return Err(SymbolicError::BadComponent(c));
            }
            s.sort_unstable();
            s.dedup();
            if s.len() > 1 {
                predicate_edges.push(s);
            }
        }
        // Per union event, the guards' conditions on it and the components
        // they read.
        let mut guard_of: Vec<Vec<&Predicate>> = vec![Vec::new(); alphabet.len()];
        for g in &problem.feedback {
            for (name, p) in &g.enabled {
                let Some(e) = alphabet.get(name) else {
                    return Err(SymbolicError::UnknownGuardEvent {
                        guard: g.name.clone(),
                        event: name.clone(),
                    });
                };
                guard_of[e as usize].push(p);
            }
        }
        let widths: Vec<u32> = components
            .iter()
            .map(|(_, a)| width(a.num_states()))
            .collect();
        let order = match options.order {
            OrderChoice::Declared => (0..n).collect(),
            OrderChoice::Heuristic => order::choose(&widths, &participants, &predicate_edges),
        };
        let mut bits = vec![Vec::new(); n];
        let mut next: VarNo = 0;
        for &c in &order {
            bits[c] = (0..widths[c]).map(|k| next + 2 * k).collect();
            next += 2 * widths[c];
        }
        let total_states: f64 = components
            .iter()
            .map(|(_, a)| a.num_states() as f64)
            .product();
        // A cache of 2^16 entries for small problems; 2^22 (about 100 MB)
        // once the product could be large.
        let cache_log2 = if total_states < 1e6 { 16 } else { 22 };
        let dd = Dd::new(next, options.max_nodes, cache_log2);

        let mut valid = dd.t();
        let mut initial = dd.t();
        let mut plant_marked = dd.t();
        let mut requirement_marked = dd.t();
        for (c, (r, a)) in components.iter().enumerate() {
            let all: Vec<u128> = (0..a.num_states() as u128).collect();
            valid = dd.and(&valid, &set_of(&dd, &bits[c], &all)?)?;
            let init: Vec<u128> = a.initial().iter().map(|&x| u128::from(x)).collect();
            initial = dd.and(&initial, &set_of(&dd, &bits[c], &init)?)?;
            let m: Vec<u128> = a.marked_states().map(u128::from).collect();
            let m = set_of(&dd, &bits[c], &m)?;
            match r {
                Role::Plant => plant_marked = dd.and(&plant_marked, &m)?,
                Role::Requirement => requirement_marked = dd.and(&requirement_marked, &m)?,
            }
        }
        let mut guards_without_start = Vec::new();
        for g in &problem.feedback {
            let start = predicate(&dd, &bits, &order, &g.initial)?;
            let both = dd.and(&initial, &start)?;
            if both == dd.f() && initial != dd.f() {
                guards_without_start.push(g.name.clone());
            }
            initial = both;
            let m = predicate(&dd, &bits, &order, &g.marked)?;
            requirement_marked = dd.and(&requirement_marked, &m)?;
        }
        let marked = dd.and(&plant_marked, &requirement_marked)?;
        let mut invariant = dd.t();
        for p in &problem.invariants {
            let b = predicate(&dd, &bits, &order, p)?;
            invariant = dd.and(&invariant, &b)?;
        }

        // Per component and event: its transitions as interleaved codes.
        let mut events: Vec<EventData> = Vec::with_capacity(alphabet.len());
        let mut clusters: Vec<Cluster> = Vec::new();
        let mut cluster_of: BTreeMap<(bool, Vec<usize>), usize> = BTreeMap::new();
        let mut per_comp_event: Vec<Vec<Vec<(StateId, StateId)>>> = components
            .iter()
            .map(|(_, a)| vec![Vec::new(); a.alphabet().len()])
            .collect();
        for (c, (_, a)) in components.iter().enumerate() {
            for (x, e, y) in a.transitions() {
                per_comp_event[c][e as usize].push((x, y));
            }
        }
        for (e, ev) in alphabet.iter() {
            let mut plant_enabled = dd.t();
            let mut requirement_enabled = dd.t();
            let mut plant_relation = dd.t();
            let mut req_relation = dd.t();
            for &c in &participants[e as usize] {
                let pairs = &per_comp_event[c][local[c][e as usize] as usize];
                let inter: Vec<VarNo> = bits[c].iter().flat_map(|&v| [v, v + 1]).collect();
                let b = bits[c].len();
                let mut codes: Vec<u128> = pairs
                    .iter()
                    .map(|&(x, y)| interleave(u128::from(x), u128::from(y), b))
                    .collect();
                codes.sort_unstable();
                codes.dedup();
                let rel = set_of(&dd, &inter, &codes)?;
                let mut src: Vec<u128> = pairs.iter().map(|&(x, _)| u128::from(x)).collect();
                src.sort_unstable();
                src.dedup();
                let en = set_of(&dd, &bits[c], &src)?;
                match components[c].0 {
                    Role::Plant => {
                        plant_enabled = dd.and(&plant_enabled, &en)?;
                        plant_relation = dd.and(&plant_relation, &rel)?;
                    }
                    Role::Requirement => {
                        requirement_enabled = dd.and(&requirement_enabled, &en)?;
                        req_relation = dd.and(&req_relation, &rel)?;
                    }
                }
            }
            let mut guard = None;
            for p in &guard_of[e as usize] {
                let b = predicate(&dd, &bits, &order, p)?;
                guard = Some(match guard {
                    None => b,
                    Some(g) => dd.and(&g, &b)?,
                });
            }
            if let Some(g) = &guard {
                requirement_enabled = dd.and(&requirement_enabled, g)?;
                req_relation = dd.and(&req_relation, g)?;
            }
            let relation = dd.and(&plant_relation, &req_relation)?;
            let key = (ev.controllable, participants[e as usize].clone());
            let k = match cluster_of.get(&key) {
                Some(&k) => {
                    clusters[k].relation = dd.or(&clusters[k].relation, &relation)?;
                    k
                }
                None => {
                    let cur: Vec<VarNo> = key.1.iter().flat_map(|&c| bits[c].clone()).collect();
                    let nxt: Vec<VarNo> = cur.iter().map(|v| v + 1).collect();
                    let to_current: Vec<(VarNo, VarNo)> = cur.iter().map(|&v| (v + 1, v)).collect();
                    let to_next: Vec<(VarNo, VarNo)> = cur.iter().map(|&v| (v, v + 1)).collect();
                    clusters.push(Cluster {
                        controllable: ev.controllable,
                        participants: key.1.clone(),
                        reads: Vec::new(),
                        dependents: Vec::new(),
                        relation: relation.clone(),
                        cube: dd.cube(&cur)?,
                        cube_next: dd.cube(&nxt)?,
                        to_current: dd.renaming(&to_current),
                        to_next: dd.renaming(&to_next),
                    });
                    cluster_of.insert(key, clusters.len() - 1);
                    clusters.len() - 1
                }
            };
            let mut read = Vec::new();
            for p in &guard_of[e as usize] {
                p.support(&mut read);
            }
            let c = &mut clusters[k];
            for r in read {
                if !c.participants.contains(&r) && !c.reads.contains(&r) {
                    c.reads.push(r);
                }
            }
            c.reads.sort_unstable();
            events.push(EventData {
                participants: participants[e as usize].clone(),
                plant_enabled,
                requirement_enabled,
                plant_relation,
                relation,
                guard,
                cluster: k,
            });
        }
        for k in 0..clusters.len() {
            let moved = &clusters[k].participants;
            let dependents = (0..clusters.len())
                .filter(|&j| {
                    j != k
                        && clusters[j]
                            .participants
                            .iter()
                            .chain(&clusters[j].reads)
                            .any(|c| moved.contains(c))
                })
                .collect();
            clusters[k].dependents = dependents;
        }
        // Chained searches take the clusters by the first variable of their
        // relation, top of the order first (`fixpoint.rs`).
        let first_var = |k: usize| {
            clusters[k]
                .participants
                .iter()
                .filter_map(|&c| bits[c].first().copied())
                .min()
                .unwrap_or(VarNo::MAX)
        };
        let mut chain_order: Vec<usize> = (0..clusters.len()).collect();
        chain_order.sort_by_key(|&k| first_var(k));
        dd.sample();
        Ok(System {
            chain_order,
            dd,
            components,
            alphabet,
            local,
            bits,
            order,
            events,
            clusters,
            initial,
            marked,
            plant_marked,
            requirement_marked,
            guards_without_start,
            valid,
            invariant,
            options,
            reach_memo: std::cell::OnceCell::new(),
            encode_seconds: start.elapsed().as_secs_f64(),
        })
    }

    pub fn alphabet(&self) -> &Arc<Alphabet> {
        &self.alphabet
    }

    pub fn components(&self) -> &[(Role, Automaton)] {
        &self.components
    }

    pub fn num_vars(&self) -> u32 {
        self.dd.num_vars()
    }

    /// The decision-diagram manager (for reports: node and operation counts).
    pub fn dd(&self) -> &Dd {
        &self.dd
    }

    /// States (tuples) in `set`, exactly while the count fits 128 bits.
    pub fn count(&self, set: &Bdd) -> f64 {
        // Every set the engine counts is over current bits only, so each
        // assignment of the next bits counts once: divide them out.
        let half = f64::from(self.dd.num_vars() / 2);
        self.dd.sat_count(set) / 2f64.powf(half)
    }

    /// The location tuple of the least state of `set` (variable order,
    /// 0 before 1), if any.
    pub fn pick(&self, set: &Bdd) -> Option<Vec<StateId>> {
        let cube = self.dd.pick(set)?;
        Some(
            self.bits
                .iter()
                .map(|vars| {
                    vars.iter().fold(0u32, |acc, &v| {
                        (acc << 1) | u32::from(cube[v as usize].unwrap_or(false))
                    })
                })
                .collect(),
        )
    }

    /// The BDD of one state.
    pub fn state(&self, tuple: &[StateId]) -> Result<Bdd, DdError> {
        let mut f = self.dd.t();
        for &c in self.order.iter().rev() {
            let vars = &self.bits[c];
            let b = vars.len();
            for (k, &v) in vars.iter().enumerate().rev() {
                let bit = (tuple[c] >> (b - 1 - k)) & 1 == 1;
                f = self.dd.and(&self.dd.literal(v, bit)?, &f)?;
            }
        }
        Ok(f)
    }

    /// Does `set` hold the state `tuple`?
    pub fn contains(&self, set: &Bdd, tuple: &[StateId]) -> bool {
        let mut value = vec![false; self.dd.num_vars() as usize];
        for (c, vars) in self.bits.iter().enumerate() {
            let b = vars.len();
            for (k, &v) in vars.iter().enumerate() {
                value[v as usize] = (tuple[c] >> (b - 1 - k)) & 1 == 1;
            }
        }
        self.dd.eval(set, |v| value[v as usize])
    }

    /// The successor of `tuple` under union event `e` in the product of
    /// every component (plants and requirements), if all that have it can
    /// take it.
    pub fn successor(&self, tuple: &[StateId], e: EventId) -> Option<Vec<StateId>> {
        let ev = &self.events[e as usize];
        if let Some(g) = &ev.guard
            && !self.contains(g, tuple)
        {
            return None;
        }
        let mut next = tuple.to_vec();
        for &c in &ev.participants {
            let a = &self.components[c].1;
            next[c] = a.successor(tuple[c], self.local[c][e as usize])?;
        }
        Some(next)
    }

    /// The name of a state: its components' state names joined by `|`.
    pub fn state_name(&self, tuple: &[StateId]) -> String {
        let mut s = String::new();
        for (c, (_, a)) in self.components.iter().enumerate() {
            if c > 0 {
                s.push('|');
            }
            a.write_state_name(tuple[c], &mut s);
        }
        s
    }

    /// The initial tuple, if every component has an initial state.
    pub fn initial_tuple(&self) -> Option<Vec<StateId>> {
        self.components
            .iter()
            .map(|(_, a)| a.initial().first().copied())
            .collect()
    }

    /// The BDD of a predicate over the components' locations (as the
    /// problem's state requirements are encoded).
    pub fn predicate_bdd(&self, p: &Predicate) -> Result<Bdd, SymbolicError> {
        let mut s = Vec::new();
        p.support(&mut s);
        if let Some(&c) = s.iter().find(|&&c| c >= self.components.len()) {
            return Err(SymbolicError::BadComponent(c));
        }
        Ok(predicate(&self.dd, &self.bits, &self.order, p)?)
    }

    /// The marked states of the product (every component marked), for
    /// callers that build their own searches on the engine's sets.
    pub fn marked(&self) -> &Bdd {
        &self.marked
    }

    /// A set of union events prepared for preimages: their relations
    /// merged per set of participants (the cluster of each event), so that
    /// one relational product per participant set answers for all of them.
    pub fn event_group(&self, events: &[EventId]) -> Result<EventGroup, DdError> {
        let mut parts: BTreeMap<usize, Bdd> = BTreeMap::new();
        for &e in events {
            let ev = &self.events[e as usize];
            let r = match parts.remove(&ev.cluster) {
                Some(r) => self.dd.or(&r, &ev.relation)?,
                None => ev.relation.clone(),
            };
            parts.insert(ev.cluster, r);
        }
        Ok(EventGroup {
            parts: parts.into_iter().collect(),
        })
    }

    /// The states with an event of `group` into `s` (in the product of
    /// every component: each participant takes it, the others stay).
    pub fn group_preimage(&self, s: &Bdd, group: &EventGroup) -> Result<Bdd, DdError> {
        let mut out = self.dd.f();
        for (k, rel) in &group.parts {
            let c = &self.clusters[*k];
            let p = self.dd.rename(s, &c.to_next)?;
            let pre = self.dd.and_exists(&p, rel, &c.cube_next)?;
            out = self.dd.or(&out, &pre)?;
        }
        Ok(out)
    }
}

/// Events prepared by [`System::event_group`]: per cluster (participant
/// set and controllability), the disjunction of the events' relations.
pub struct EventGroup {
    parts: Vec<(usize, Bdd)>,
}

/// x and y, b bits each, interleaved x's bit then y's, most significant first.
fn interleave(x: u128, y: u128, b: usize) -> u128 {
    let mut code = 0u128;
    for k in (0..b).rev() {
        code = (code << 2) | (((x >> k) & 1) << 1) | ((y >> k) & 1);
    }
    code
}

/// The union alphabet with the plants' controllability, after the same
/// checks `des::supcon` makes between a plant and a specification.
fn union_alphabet(components: &[(Role, Automaton)]) -> Result<Arc<Alphabet>, DesError> {
    let mut alphabet = Alphabet::new();
    let mut plant_names = Vec::new();
    for (r, a) in components {
        if *r == Role::Plant {
            plant_names.push(a.name.clone());
            for (_, e) in a.alphabet().iter() {
                let id = alphabet.insert(&e.name, e.controllable);
                if alphabet.is_controllable(id) != e.controllable {
                    let kind = |c: bool| if c { "controllable" } else { "uncontrollable" };
                    return Err(DesError::ControllabilityMismatch {
                        event: e.name.clone(),
                        plant: plant_names[0].clone(),
                        plant_kind: kind(alphabet.is_controllable(id)),
                        spec: a.name.clone(),
                        spec_kind: kind(e.controllable),
                    });
                }
            }
        }
    }
    // A requirement is checked against the plants' union as a specification
    // against one plant.
    let mut plant = crate::des::AutomatonBuilder::from_parts(
        plant_names.join(" || "),
        alphabet.clone(),
        Vec::new(),
        0,
    );
    plant.add_state();
    let plant = plant.build();
    for (r, a) in components {
        if *r == Role::Requirement {
            check_alphabets(&plant, a)?;
        }
    }
    Ok(Arc::new(alphabet))
}

/// The BDD of a predicate.
fn predicate(dd: &Dd, bits: &[Vec<VarNo>], order: &[usize], p: &Predicate) -> Result<Bdd, DdError> {
    Ok(match p {
        Predicate::Const(b) => dd.constant(*b),
        Predicate::In { component, states } => {
            let mut codes: Vec<u128> = states.iter().map(|&x| u128::from(x)).collect();
            codes.sort_unstable();
            codes.dedup();
            set_of(dd, &bits[*component], &codes)?
        }
        Predicate::Tuples { components, tuples } => {
            // Components in variable order: their blocks are contiguous and
            // increasing, so a tuple is one code over their concatenated bits.
            let pos = |c: usize| order.iter().position(|&x| x == c).unwrap_or(usize::MAX);
            let mut idx: Vec<usize> = (0..components.len()).collect();
            idx.sort_by_key(|&i| pos(components[i]));
            let vars: Vec<VarNo> = idx
                .iter()
                .flat_map(|&i| bits[components[i]].clone())
                .collect();
            if vars.len() <= 128 {
                let mut codes: Vec<u128> = tuples
                    .iter()
                    .map(|t| {
                        idx.iter().fold(0u128, |acc, &i| {
                            let b = bits[components[i]].len();
                            (acc << b) | u128::from(t[i])
                        })
                    })
                    .collect();
                codes.sort_unstable();
                codes.dedup();
                set_of(dd, &vars, &codes)?
            } else {
                // Wider than a code: a disjunction of conjunctions.
                let mut f = dd.f();
                for t in tuples {
                    let mut m = dd.t();
                    for (i, &c) in components.iter().enumerate() {
                        m = dd.and(&m, &set_of(dd, &bits[c], &[u128::from(t[i])])?)?;
                    }
                    f = dd.or(&f, &m)?;
                }
                f
            }
        }
        Predicate::Not(q) => dd.not(&predicate(dd, bits, order, q)?)?,
        Predicate::And(v) => {
            let mut f = dd.t();
            for q in v {
                f = dd.and(&f, &predicate(dd, bits, order, q)?)?;
            }
            f
        }
        Predicate::Or(v) => {
            let mut f = dd.f();
            for q in v {
                f = dd.or(&f, &predicate(dd, bits, order, q)?)?;
            }
            f
        }
    })
}
