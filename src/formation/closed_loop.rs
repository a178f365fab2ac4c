//! The closed loop of a formation's supervisor with its joint plant, seen as
//! a graph over joint states: what the move rule ([`super::policy`]) is
//! computed on, and what its check explores.
//!
//! Two representations behind one interface, [`JointLoop`]:
//! - [`ExplicitLoop`]: S ‖ G_1 ‖ … ‖ G_N ‖ Seq composed explicitly, for any
//!   supervisor over the joint plant's events (the monolithic one, a user's)
//!   and either kind of moves;
//! - [`ModularLoop`]: the closed loop of the modular supervisor's modules,
//!   never composed: a joint state after placement is numbered densely by
//!   its followers' local states, and successors and predecessors are
//!   computed from the followers' plants and the modules' transition tables
//!   (one move at a time; 79.6 M states for four followers on 4 × 12).
//!
//! Why a module's state is a function of its members' local states, and
//! why that is checked rather than assumed: each module S_m is supcon of its
//! plant G_m ‖ Seq_m against a restriction of that plant, so its state
//! follows its members' plant states; [`ModularLoop::new`] builds that
//! function by walking the module together with its plant and fails when a
//! module state would need two different plant states or the other way
//! round. [`ExplicitLoop::new`] likewise refuses a supervisor whose state is
//! not a function of the followers' local states after placement (one with
//! memory of its own), since the rule is a table over those states.
//!
//! Steps. A joint state's steps are the commands (exit labels; C0 holds and
//! changes nothing) and observations of its followers; placements happen
//! before the loop starts and are its entry points ([`JointLoop::admitted`]).

use super::synth::Modules;
use super::team::{FormationModel, Moves};
use crate::des::automaton::Reverse;
use crate::des::index::TupleIndex;
use crate::des::multi::{Joint, parallel_n_with};
use crate::des::{Automaton, BitSet, EventId, Limits, StateId};
use crate::hybrid::geometry::{Label, Region};
use crate::hybrid::plant_model::{PlantEvent, PlantState};
use std::cell::RefCell;
use std::sync::Arc;

const NONE: u32 = u32::MAX;

/// One step of the closed loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub enum Step {
    /// Follower `follower` is commanded out of its region under `label`.
    Command { follower: usize, label: Label },
    /// Follower `follower`'s crossing is observed.
    Observe { follower: usize },
}

impl Step {
    pub fn follower(self) -> usize {
        match self {
            Step::Command { follower, .. } | Step::Observe { follower } => follower,
        }
    }
}

/// A closed loop over joint states `0..num_states()` (not every id need be
/// reachable; unreachable ones have no predecessors among the reachable).
pub trait JointLoop {
    fn model(&self) -> &FormationModel;

    fn num_states(&self) -> usize;

    /// The joint state right after each placement the supervisor admits,
    /// with the placement, in the order of the placements' regions.
    fn admitted(&self) -> Vec<(Vec<Region>, u32)>;

    /// The followers' local plant states at `x`.
    fn locals(&self, x: u32, out: &mut Vec<StateId>);

    /// The steps of `x` the closed loop allows, with their targets.
    fn successors(&self, x: u32, out: &mut Vec<(Step, u32)>);

    /// The states with a step to `y`, with that step.
    fn predecessors(&self, y: u32, out: &mut Vec<(Step, u32)>);

    /// Every follower at rest in ring 1 (its goal) and the supervisor marked.
    fn is_target(&self, x: u32) -> bool;

    /// Every follower at rest at `x` may hold there: its C0 is allowed.
    fn holds(&self, x: u32) -> bool;

    /// The meaning of follower `k`'s local state `s`.
    fn meaning(&self, k: usize, s: StateId) -> PlantState {
        self.model().plants[k].state(s)
    }

    /// How many followers are in transit at `x`: the observations the
    /// plant will make, whether or not the supervisor allows them.
    fn pending(&self, x: u32) -> usize {
        let mut loc = Vec::new();
        self.locals(x, &mut loc);
        loc.iter()
            .enumerate()
            .filter(|&(k, &s)| self.meaning(k, s).is_moving())
            .count()
    }

    /// [`JointLoop::successors`] of `x` with its [`Facts`]: the move rule's
    /// computation asks for both at every reachable state (10^6 of them),
    /// and a loop finds them together for about the cost of the steps.
    fn successors_with_facts(&self, x: u32, out: &mut Vec<(Step, u32)>) -> Facts {
        self.successors(x, out);
        Facts {
            target: self.is_target(x),
            holds: self.holds(x),
            pending: self.pending(x),
        }
    }

    /// The joint state as text: `A:R[2,3] B:T[1,2>1,3]`.
    fn describe(&self, x: u32) -> String {
        let mut loc = Vec::new();
        self.locals(x, &mut loc);
        describe_locals(self.model(), &loc)
    }
}

/// What the move rule's ranks read of a joint state besides its steps
/// ([`JointLoop::successors_with_facts`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Facts {
    /// [`JointLoop::is_target`].
    pub target: bool,
    /// [`JointLoop::holds`].
    pub holds: bool,
    /// [`JointLoop::pending`].
    pub pending: usize,
}

/// Local states as text: `A:R[2,3] B:T[1,2>1,3]`.
pub fn describe_locals(model: &FormationModel, loc: &[StateId]) -> String {
    let all: Vec<usize> = (0..loc.len()).collect();
    describe_members(model, &all, loc)
}

/// The local states `tuple` of the followers `members`, as text (the first
/// entries of a tuple, one per member).
pub(crate) fn describe_members(
    model: &FormationModel,
    members: &[usize],
    tuple: &[StateId],
) -> String {
    members
        .iter()
        .zip(tuple)
        .map(|(&k, &x)| {
            format!(
                "{}:{}",
                model.formation.followers[k].name,
                model.plants[k].state(x)
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Why a closed loop cannot be seen as a graph over joint states.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LoopError {
    #[error("the modular closed loop is explored implicitly for one move at a time only")]
    Concurrent,
    #[error(
        "`{0}` is not a function of the followers' plant states: the move rule is a table over those states, so it needs a supervisor without memory of its own (every supcon result and module is one)"
    )]
    NotStateBased(String),
    #[error("the joint state space has {0} states, more than 2^32 − 1")]
    TooLarge(u64),
    #[error(transparent)]
    Des(#[from] crate::des::DesError),
}

/// What an event of a joint automaton is: a follower's plant event, or an
/// event of no follower (the interlock's own, which it does not have).
pub(crate) fn event_roles(
    model: &FormationModel,
    a: &Automaton,
) -> Vec<Option<(usize, PlantEvent)>> {
    a.alphabet()
        .iter()
        .map(|(_, e)| {
            model.plants.iter().enumerate().find_map(|(k, fp)| {
                fp.automaton()
                    .alphabet()
                    .get(&e.name)
                    .map(|id| (k, fp.event(id)))
            })
        })
        .collect()
}

/// The step an event is, if it is one of the loop's (not a placement, not C0).
fn step_of(role: Option<(usize, PlantEvent)>) -> Option<Step> {
    match role? {
        (follower, PlantEvent::Command(label)) if label != Label::C0 => {
            Some(Step::Command { follower, label })
        }
        (follower, PlantEvent::Observe(_)) => Some(Step::Observe { follower }),
        _ => None,
    }
}

/// S ‖ G_1 ‖ … ‖ G_N ‖ Seq, composed.
pub struct ExplicitLoop<'a> {
    model: &'a FormationModel,
    cl: Arc<Joint>,
    roles: Vec<Option<(usize, PlantEvent)>>,
    /// The step each event is, if it is one ([`step_of`] of its role).
    steps: Vec<Option<Step>>,
    /// The closed loop's incoming edges, built at the first
    /// [`JointLoop::predecessors`] (the move rule reads its steps forwards
    /// once and keeps them, `policy::Steps`; millions of edges to bucket).
    reverse: std::sync::OnceLock<Reverse>,
    /// Per follower, the closed loop's id of its C0.
    hold: Vec<Option<EventId>>,
    /// Per event, the follower whose C0 it is (`NONE`: nobody's).
    hold_of: Vec<u32>,
}

/// The closed loop of `sup` with the team's joint plant, composed: G_1, …,
/// G_N, Seq and `sup`, in that order (so a state's first N components are
/// the followers' local states). What [`ExplicitLoop`] explores and
/// `check safe(S, V)` checks; a caller that needs both composes it once.
pub fn closed_loop(
    model: &FormationModel,
    sup: &Automaton,
    limits: &Limits,
) -> Result<Joint, crate::des::DesError> {
    let all: Vec<usize> = (0..model.len()).collect();
    let comps = model.joint_components(&all);
    let mut refs: Vec<&Automaton> = comps.iter().collect();
    refs.push(sup);
    parallel_n_with(&refs, "closed loop", limits)
}

impl<'a> ExplicitLoop<'a> {
    /// The closed loop of `sup`, a supervisor over the joint plant's events.
    pub fn new(model: &'a FormationModel, sup: &Automaton) -> Result<Self, LoopError> {
        Self::with_limits(model, sup, &Limits::NONE)
    }

    /// [`ExplicitLoop::new`], its product within `limits`.
    pub fn with_limits(
        model: &'a FormationModel,
        sup: &Automaton,
        limits: &Limits,
    ) -> Result<Self, LoopError> {
        let cl = closed_loop(model, sup, limits)?;
        Self::of_closed_loop(model, &sup.name, Arc::new(cl))
    }

    /// The loop over `cl`, the [`closed_loop`] of the supervisor `name`.
    pub fn of_closed_loop(
        model: &'a FormationModel,
        name: &str,
        cl: Arc<Joint>,
    ) -> Result<Self, LoopError> {
        let n = model.len();
        assert_eq!(cl.width, n + 2, "a closed loop of the followers, Seq and S");
        let roles = event_roles(model, &cl.automaton);
        let hold: Vec<Option<EventId>> = (0..n)
            .map(|k| {
                roles
                    .iter()
                    .position(|r| *r == Some((k, PlantEvent::Command(Label::C0))))
                    .map(|e| e as EventId)
            })
            .collect();
        let mut hold_of = vec![NONE; roles.len()];
        for (k, c0) in hold.iter().enumerate() {
            if let Some(c0) = *c0 {
                hold_of[c0 as usize] = k as u32;
            }
        }
        // The rule is keyed by the followers' local states: after placement
        // no two closed-loop states may share them. One bit per tuple of
        // local states when their number is moderate (formation3: 10^7
        // tuples, 1.3 MB), an index of the tuples seen otherwise.
        let sizes: Vec<u64> = model
            .plants
            .iter()
            .map(|p| p.automaton().num_states() as u64)
            .collect();
        let space = sizes
            .iter()
            .try_fold(1u64, |p, &n| p.checked_mul(n))
            .filter(|&p| p <= 1 << 28);
        let mut bits = space.map(|p| BitSet::new(p as usize));
        let mut seen = TupleIndex::new(&sizes);
        let mut locals: Vec<StateId> = Vec::new();
        for x in 0..cl.automaton.num_states() as u32 {
            let loc = &cl.tuple(x)[..n];
            if loc
                .iter()
                .enumerate()
                .any(|(k, &s)| model.plants[k].state(s) == PlantState::Unplaced)
            {
                continue;
            }
            let new = match &mut bits {
                Some(bits) => {
                    let key = loc
                        .iter()
                        .zip(&sizes)
                        .fold(0u64, |k, (&s, &n)| k * n + u64::from(s));
                    bits.insert(key as usize)
                }
                None => {
                    seen.intern(loc, &mut locals)
                        .map_err(|e| e.at("the closed loop's local states".into(), x as usize))?
                        .1
                }
            };
            if !new {
                return Err(LoopError::NotStateBased(name.to_string()));
            }
        }
        Ok(ExplicitLoop {
            model,
            reverse: std::sync::OnceLock::new(),
            cl,
            steps: roles.iter().map(|&r| step_of(r)).collect(),
            roles,
            hold,
            hold_of,
        })
    }

    /// The composed closed loop.
    pub fn automaton(&self) -> &Automaton {
        &self.cl.automaton
    }
}

impl JointLoop for ExplicitLoop<'_> {
    fn model(&self) -> &FormationModel {
        self.model
    }

    fn num_states(&self) -> usize {
        self.cl.automaton.num_states()
    }

    fn admitted(&self) -> Vec<(Vec<Region>, u32)> {
        let n = self.model.len();
        let a = &self.cl.automaton;
        let mut frontier: Vec<StateId> = a.initial().to_vec();
        for _ in 0..n {
            let mut next = Vec::new();
            for &x in &frontier {
                for e in a.edges(x) {
                    if matches!(
                        self.roles[e.event as usize],
                        Some((_, PlantEvent::Place(_)))
                    ) {
                        next.push(e.target);
                    }
                }
            }
            frontier = next;
        }
        let mut out: Vec<(Vec<Region>, u32)> = frontier
            .into_iter()
            .map(|x| {
                let placement = self.cl.tuple(x)[..n]
                    .iter()
                    .enumerate()
                    .map(|(k, &s)| {
                        self.model.plants[k]
                            .state(s)
                            .region()
                            .expect("a placed follower is at rest in a region")
                    })
                    .collect();
                (placement, x)
            })
            .collect();
        out.sort();
        out.dedup();
        out
    }

    fn locals(&self, x: u32, out: &mut Vec<StateId>) {
        out.clear();
        out.extend_from_slice(&self.cl.tuple(x)[..self.model.len()]);
    }

    fn successors(&self, x: u32, out: &mut Vec<(Step, u32)>) {
        out.clear();
        for e in self.cl.automaton.edges(x) {
            if let Some(step) = self.steps[e.event as usize] {
                out.push((step, e.target));
            }
        }
    }

    /// One pass over the row of `x` and its tuple: a C0 is seen in the row
    /// (as [`Automaton::successor`] sees it: the first edge of the event).
    fn successors_with_facts(&self, x: u32, out: &mut Vec<(Step, u32)>) -> Facts {
        let n = self.model.len();
        if n > 64 {
            self.successors(x, out);
            return Facts {
                target: self.is_target(x),
                holds: self.holds(x),
                pending: self.pending(x),
            };
        }
        out.clear();
        // Followers whose C0 has been seen, and those whose C0 loops at x.
        let (mut seen, mut held) = (0u64, 0u64);
        for e in self.cl.automaton.edges(x) {
            if let Some(step) = self.steps[e.event as usize] {
                out.push((step, e.target));
            } else {
                let k = self.hold_of[e.event as usize];
                if k != NONE && seen & (1 << k) == 0 {
                    seen |= 1 << k;
                    if e.target == x {
                        held |= 1 << k;
                    }
                }
            }
        }
        let (mut holds, mut home, mut pending) = (true, true, 0);
        for (k, &s) in self.cl.tuple(x)[..n].iter().enumerate() {
            match self.model.plants[k].state(s) {
                PlantState::Rest(r) => {
                    holds &= held & (1 << k) != 0;
                    home &= r.i == 1;
                }
                st => {
                    home = false;
                    pending += usize::from(st.is_moving());
                }
            }
        }
        Facts {
            target: home && self.cl.automaton.is_marked(x),
            holds,
            pending,
        }
    }

    fn predecessors(&self, y: u32, out: &mut Vec<(Step, u32)>) {
        out.clear();
        let reverse = self
            .reverse
            .get_or_init(|| Reverse::new(&self.cl.automaton));
        for e in reverse.incoming(y) {
            if let Some(step) = self.steps[e.event as usize] {
                out.push((step, e.target));
            }
        }
    }

    fn is_target(&self, x: u32) -> bool {
        let n = self.model.len();
        self.cl.automaton.is_marked(x)
            && self.cl.tuple(x)[..n].iter().enumerate().all(
                |(k, &s)| matches!(self.model.plants[k].state(s), PlantState::Rest(r) if r.i == 1),
            )
    }

    fn holds(&self, x: u32) -> bool {
        let n = self.model.len();
        self.cl.tuple(x)[..n].iter().enumerate().all(|(k, &s)| {
            !matches!(self.model.plants[k].state(s), PlantState::Rest(_))
                || self.hold[k].is_some_and(|c0| self.cl.automaton.successor(x, c0) == Some(x))
        })
    }
}

/// Per follower: its rest and transit states, numbered densely.
struct Locals {
    rest: Vec<StateId>,
    transit: Vec<StateId>,
    /// Plant state → (is transit, dense index); `NONE` index for `U`.
    dense: Vec<(bool, u32)>,
}

/// One module: its supervisor, its members, the table from members' local
/// plant states to its state, and event ids per member.
struct Mod<'a> {
    sup: &'a Automaton,
    members: Vec<usize>,
    /// Dense table over the members' plant states (row-major in member order).
    table: Vec<u32>,
    sizes: Vec<usize>,
    /// Which of its members' plant events the module allows in each of its
    /// states: bit `s · row + first[i] + e` for member i's plant event e.
    /// The move rule's computation asks this for every step of 10^6 joint
    /// states; one bit read beats a search of the module's row.
    allows: BitSet,
    row: usize,
    first: Vec<usize>,
    /// The module's state after its placement events, over the members'
    /// rest indices (row-major); NONE where it refuses the placement.
    placed: Vec<u32>,
    rest_sizes: Vec<usize>,
}

impl Mod<'_> {
    fn placed(&self, dense: &[(bool, u32)]) -> u32 {
        let mut k = 0usize;
        for (i, &m) in self.members.iter().enumerate() {
            k = k * self.rest_sizes[i] + dense[m].1 as usize;
        }
        self.placed[k]
    }

    fn state(&self, locals: &[StateId]) -> u32 {
        let mut k = 0usize;
        for (i, &m) in self.members.iter().enumerate() {
            k = k * self.sizes[i] + locals[m] as usize;
        }
        self.table[k]
    }

    /// Does the module in state `s` (NONE: it has none there) allow its
    /// `i`-th member's plant event `e`?
    fn allows_at(&self, s: u32, i: usize, e: EventId) -> bool {
        if s == NONE {
            return false;
        }
        self.allows
            .contains(s as usize * self.row + self.first[i] + e as usize)
    }
}

/// The map from a module's states to its members' local plant states, by
/// walking the module with its plant; fails when it is not a bijection on
/// the run phase.
fn module_table<'a>(
    model: &FormationModel,
    sup: &'a Automaton,
    members: &[usize],
) -> Result<Mod<'a>, LoopError> {
    let joint = model.joint_plant(members);
    let g = &joint.automaton;
    let to_plant: Vec<EventId> = sup
        .alphabet()
        .iter()
        .map(|(_, e)| g.alphabet().get(&e.name).unwrap_or(NONE))
        .collect();
    let sizes: Vec<usize> = members
        .iter()
        .map(|&k| model.plants[k].automaton().num_states())
        .collect();
    let mut table = vec![NONE; sizes.iter().product()];
    let mut seen = vec![NONE; sup.num_states()];
    let bad = || LoopError::NotStateBased(sup.name.clone());
    let mut stack: Vec<(StateId, StateId)> = Vec::new();
    if let (Some(&s), Some(&p)) = (sup.initial().first(), g.initial().first()) {
        seen[s as usize] = p;
        stack.push((s, p));
    }
    while let Some((s, p)) = stack.pop() {
        let t = &joint.tuple(p)[..members.len()];
        let placed = t
            .iter()
            .zip(members)
            .all(|(&x, &k)| model.plants[k].state(x) != PlantState::Unplaced);
        if placed {
            let mut k = 0usize;
            for (i, &x) in t.iter().enumerate() {
                k = k * sizes[i] + x as usize;
            }
            if table[k] == NONE {
                table[k] = s;
            } else if table[k] != s {
                return Err(bad());
            }
        }
        for e in sup.edges(s) {
            let pe = to_plant[e.event as usize];
            let Some(q) = (pe != NONE).then(|| g.successor(p, pe)).flatten() else {
                return Err(bad());
            };
            match seen[e.target as usize] {
                NONE => {
                    seen[e.target as usize] = q;
                    stack.push((e.target, q));
                }
                old if old != q => return Err(bad()),
                _ => {}
            }
        }
    }
    let events: Vec<Vec<EventId>> = members
        .iter()
        .map(|&k| {
            let a = model.plants[k].automaton().alphabet();
            a.iter()
                .map(|(_, e)| sup.alphabet().get(&e.name).unwrap_or(NONE))
                .collect()
        })
        .collect();
    // Placements: the members' P events in member order (the interlock's),
    // over the members' regions in their plants' rest order.
    let place: Vec<Vec<EventId>> = members
        .iter()
        .map(|&k| {
            let fp = &model.plants[k];
            fp.rest
                .iter()
                .map(|&x| {
                    let r = fp.state(x).region().expect("a rest state has a region");
                    let pe = fp
                        .plant
                        .event(PlantEvent::Place(r))
                        .expect("every region has its placement");
                    let name = fp.automaton().alphabet().name(pe);
                    sup.alphabet().get(name).unwrap_or(NONE)
                })
                .collect()
        })
        .collect();
    let rest_sizes: Vec<usize> = place.iter().map(Vec::len).collect();
    let mut placed = vec![NONE; rest_sizes.iter().product()];
    for (k, slot) in placed.iter_mut().enumerate() {
        let mut idx = Vec::with_capacity(members.len());
        let mut rem = k;
        for &size in rest_sizes.iter().rev() {
            idx.push(rem % size);
            rem /= size;
        }
        idx.reverse();
        let mut st = sup.initial().first().copied();
        for (i, &r) in idx.iter().enumerate() {
            st = st.and_then(|x| {
                let e = place[i][r];
                (e != NONE).then(|| sup.successor(x, e)).flatten()
            });
        }
        if let Some(x) = st {
            *slot = x;
        }
    }
    let mut first = Vec::with_capacity(events.len());
    let mut row = 0usize;
    for ev in &events {
        first.push(row);
        row += ev.len();
    }
    // The module's events back to (member, plant event).
    let mut back: Vec<Option<usize>> = vec![None; sup.alphabet().len()];
    for (i, ev) in events.iter().enumerate() {
        for (e, &me) in ev.iter().enumerate() {
            if me != NONE {
                back[me as usize] = Some(first[i] + e);
            }
        }
    }
    let mut allows = BitSet::new(sup.num_states() * row);
    for s in 0..sup.num_states() {
        for e in sup.edges(s as StateId) {
            if let Some(bit) = back[e.event as usize] {
                allows.insert(s * row + bit);
            }
        }
    }
    Ok(Mod {
        sup,
        members: members.to_vec(),
        table,
        sizes,
        allows,
        row,
        first,
        placed,
        rest_sizes,
    })
}

/// The dense numbering of run-phase joint states (module header): nobody
/// moving, rank of the rest regions; follower m moving, an offset per mover
/// plus rank of (its transit, the others' rest regions).
struct Numbering {
    rests: Vec<u64>,
    /// Offset of "follower k moving".
    offsets: Vec<u64>,
    /// Per follower k, the product of the others' rest counts: the stride of
    /// its transit index when it is the one moving (kept, not divided out
    /// at every query: the rule's computation asks 10^7 of them).
    others: Vec<u64>,
    total: u64,
}

impl Numbering {
    fn new(locals: &[Locals]) -> Numbering {
        let rests: Vec<u64> = locals.iter().map(|l| l.rest.len() as u64).collect();
        let all: u64 = rests.iter().product();
        let others: Vec<u64> = rests.iter().map(|&r| all / r).collect();
        let mut offsets = Vec::new();
        let mut total = all;
        for (k, l) in locals.iter().enumerate() {
            offsets.push(total);
            total += l.transit.len() as u64 * others[k];
        }
        Numbering {
            rests,
            offsets,
            others,
            total,
        }
    }

    /// `dense[k]` = (is transit, index) of each follower.
    fn encode(&self, dense: &[(bool, u32)]) -> u64 {
        let mover = dense.iter().position(|d| d.0);
        let mut rank = 0u64;
        for (k, d) in dense.iter().enumerate().rev() {
            if Some(k) != mover {
                rank = rank * self.rests[k] + u64::from(d.1);
            }
        }
        match mover {
            None => rank,
            Some(m) => self.offsets[m] + u64::from(dense[m].1) * self.others[m] + rank,
        }
    }

    fn decode(&self, mut x: u64, out: &mut [(bool, u32)]) {
        let n = self.rests.len();
        let mover = (0..n).rev().find(|&k| x >= self.offsets[k]);
        if let Some(m) = mover {
            x -= self.offsets[m];
            let others = self.others[m];
            out[m] = (true, (x / others) as u32);
            x %= others;
        }
        for (k, o) in out.iter_mut().enumerate() {
            if Some(k) != mover {
                *o = (false, (x % self.rests[k]) as u32);
                x /= self.rests[k];
            }
        }
    }
}

/// The modular supervisor's closed loop, explored implicitly (module header).
pub struct ModularLoop<'a> {
    model: &'a FormationModel,
    locals: Vec<Locals>,
    num: Numbering,
    mods: Vec<Mod<'a>>,
    reverse: Vec<Reverse>,
    /// Per follower, its plant's id of C0.
    hold: Vec<Option<EventId>>,
    /// Per follower, the modules it is a member of, with its position
    /// among their members.
    mods_of: Vec<Vec<(usize, usize)>>,
    /// Buffers of the queries (the rule's computation asks a few per joint
    /// state, 10^6 states), so that none allocates.
    scratch: RefCell<Scratch>,
}

/// A query's buffers: a joint state's dense local states, a neighbour's,
/// and both as plant states.
#[derive(Default)]
struct Scratch {
    dense: Vec<(bool, u32)>,
    other: Vec<(bool, u32)>,
    loc: Vec<StateId>,
    other_loc: Vec<StateId>,
    steps: Vec<(Step, bool, u32)>,
    /// Each module's state at `loc`.
    mstates: Vec<u32>,
}

impl<'a> ModularLoop<'a> {
    pub fn new(model: &'a FormationModel, modules: &'a Modules) -> Result<Self, LoopError> {
        if model.formation.moves != Moves::OneAtATime {
            return Err(LoopError::Concurrent);
        }
        let locals: Vec<Locals> = model
            .plants
            .iter()
            .map(|p| {
                let mut rest = Vec::new();
                let mut transit = Vec::new();
                let mut dense = vec![(false, NONE); p.plant.states.len()];
                for (x, s) in p.plant.states.iter().enumerate() {
                    match s {
                        PlantState::Rest(_) => {
                            dense[x] = (false, rest.len() as u32);
                            rest.push(x as StateId);
                        }
                        PlantState::Transit { .. } => {
                            dense[x] = (true, transit.len() as u32);
                            transit.push(x as StateId);
                        }
                        _ => {}
                    }
                }
                Locals {
                    rest,
                    transit,
                    dense,
                }
            })
            .collect();
        let num = Numbering::new(&locals);
        if num.total >= u64::from(u32::MAX) {
            return Err(LoopError::TooLarge(num.total));
        }
        let mods: Vec<Mod> = modules
            .modules
            .iter()
            .map(|m| module_table(model, &m.supervisor, &m.members))
            .collect::<Result<_, _>>()?;
        Ok(ModularLoop {
            model,
            num,
            reverse: model
                .plants
                .iter()
                .map(|p| Reverse::new(p.automaton()))
                .collect(),
            hold: model
                .plants
                .iter()
                .map(|p| p.plant.event(PlantEvent::Command(Label::C0)))
                .collect(),
            mods_of: (0..model.len())
                .map(|k| {
                    mods.iter()
                        .enumerate()
                        .filter_map(|(m, md)| {
                            md.members.iter().position(|&f| f == k).map(|i| (m, i))
                        })
                        .collect()
                })
                .collect(),
            mods,
            locals,
            scratch: RefCell::new(Scratch::default()),
        })
    }

    /// The dense local states of `x`, in `out`.
    fn dense_into(&self, x: u32, out: &mut Vec<(bool, u32)>) {
        out.clear();
        out.resize(self.model.len(), (false, 0));
        self.num.decode(u64::from(x), out);
    }

    fn plant_of(&self, dense: &[(bool, u32)], out: &mut Vec<StateId>) {
        out.clear();
        for (k, &(t, i)) in dense.iter().enumerate() {
            out.push(if t {
                self.locals[k].transit[i as usize]
            } else {
                self.locals[k].rest[i as usize]
            });
        }
    }

    /// Every module allows follower `f`'s plant event `e` at `loc` (a
    /// module `f` is no member of does not restrict it).
    fn allowed(&self, loc: &[StateId], f: usize, e: EventId) -> bool {
        self.mods_of[f]
            .iter()
            .all(|&(m, i)| self.mods[m].allows_at(self.mods[m].state(loc), i, e))
    }

    /// [`ModularLoop::allowed`] with every module's state at `loc` known.
    fn allowed_in(&self, mstates: &[u32], f: usize, e: EventId) -> bool {
        self.mods_of[f]
            .iter()
            .all(|&(m, i)| self.mods[m].allows_at(mstates[m], i, e))
    }

    fn module_states_into(&self, loc: &[StateId], out: &mut Vec<u32>) {
        out.clear();
        out.extend(self.mods.iter().map(|m| m.state(loc)));
    }

    /// The plant's steps of `x` (not C0, not placements), each with whether
    /// every module allows it, and the target.
    pub(crate) fn plant_steps(&self, x: u32, out: &mut Vec<(Step, bool, u32)>) {
        let mut sc = self.scratch.borrow_mut();
        let Scratch {
            dense,
            other,
            loc,
            mstates,
            ..
        } = &mut *sc;
        self.steps_into(x, dense, other, loc, mstates, out);
    }

    /// The steps the modules allow from `x` into `out`, leaving `x`'s
    /// local and module states in `sc`.
    fn allowed_steps(&self, x: u32, sc: &mut Scratch, out: &mut Vec<(Step, u32)>) {
        let Scratch {
            dense,
            other,
            loc,
            steps,
            mstates,
            ..
        } = sc;
        self.steps_into(x, dense, other, loc, mstates, steps);
        out.clear();
        out.extend(steps.iter().filter(|s| s.1).map(|&(s, _, y)| (s, y)));
    }

    fn steps_into(
        &self,
        x: u32,
        dense: &mut Vec<(bool, u32)>,
        next: &mut Vec<(bool, u32)>,
        loc: &mut Vec<StateId>,
        mstates: &mut Vec<u32>,
        out: &mut Vec<(Step, bool, u32)>,
    ) {
        out.clear();
        self.dense_into(x, dense);
        self.plant_of(dense, loc);
        self.module_states_into(loc, mstates);
        let mover = dense.iter().position(|d| d.0);
        next.clear();
        next.extend_from_slice(dense);
        for k in 0..self.model.len() {
            if mover.is_some_and(|m| m != k) {
                continue;
            }
            let fp = &self.model.plants[k];
            for e in fp.automaton().edges(loc[k]) {
                if e.target == loc[k] {
                    continue; // C0 holds: no new state
                }
                let Some(step) = step_of(Some((k, fp.event(e.event)))) else {
                    continue;
                };
                next[k] = self.locals[k].dense[e.target as usize];
                let y = self.num.encode(next) as u32;
                next[k] = dense[k];
                out.push((step, self.allowed_in(mstates, k, e.event), y));
            }
        }
    }

    /// Each module's state at the followers' local states `loc`, in the
    /// order of [`Modules::modules`]; `None` where some module has no state
    /// for them.
    pub fn module_states(&self, loc: &[StateId]) -> Option<Vec<StateId>> {
        self.mods
            .iter()
            .map(|m| Some(m.state(loc)).filter(|&s| s != NONE))
            .collect()
    }

    /// The number of joint states after placement (reachable or not).
    pub fn total(&self) -> u64 {
        self.num.total
    }

    /// Is the local state tuple of every module defined at `x` and marked?
    fn modules_marked(&self, loc: &[StateId]) -> bool {
        self.mods.iter().all(|m| {
            let s = m.state(loc);
            s != NONE && m.sup.is_marked(s)
        })
    }
}

impl JointLoop for ModularLoop<'_> {
    fn model(&self) -> &FormationModel {
        self.model
    }

    fn num_states(&self) -> usize {
        self.num.total as usize
    }

    fn admitted(&self) -> Vec<(Vec<Region>, u32)> {
        let n = self.model.len();
        let rest_total: u64 = self.num.rests.iter().product();
        let mut dense = vec![(false, 0u32); n];
        let mut loc: Vec<StateId> = Vec::with_capacity(n);
        let mut out = Vec::new();
        if rest_total == 0 {
            return out;
        }
        // The rest states in placement order (the first follower slowest),
        // so that the sort below finds them sorted, or nearly.
        let mut digits = vec![0u32; n];
        'all: loop {
            for (d, &i) in dense.iter_mut().zip(&digits) {
                *d = (false, i);
            }
            let x = self.num.encode(&dense);
            self.plant_of(&dense, &mut loc);
            if self.mods.iter().all(|m| {
                let p = m.placed(&dense);
                p != NONE && p == m.state(&loc)
            }) {
                let placement = loc
                    .iter()
                    .enumerate()
                    .map(|(k, &s)| self.meaning(k, s).region().expect("at rest"))
                    .collect();
                out.push((placement, x as u32));
            }
            let mut k = n;
            loop {
                if k == 0 {
                    break 'all;
                }
                k -= 1;
                digits[k] += 1;
                if u64::from(digits[k]) < self.num.rests[k] {
                    break;
                }
                digits[k] = 0;
            }
        }
        out.sort();
        out
    }

    fn locals(&self, x: u32, out: &mut Vec<StateId>) {
        let mut sc = self.scratch.borrow_mut();
        self.dense_into(x, &mut sc.dense);
        self.plant_of(&sc.dense, out);
    }

    fn successors(&self, x: u32, out: &mut Vec<(Step, u32)>) {
        self.allowed_steps(x, &mut self.scratch.borrow_mut(), out);
    }

    /// The steps, and the facts from the same local and module states.
    fn successors_with_facts(&self, x: u32, out: &mut Vec<(Step, u32)>) -> Facts {
        let mut sc = self.scratch.borrow_mut();
        self.allowed_steps(x, &mut sc, out);
        let Scratch {
            dense,
            loc,
            mstates,
            ..
        } = &*sc;
        let moving = dense.iter().any(|d| d.0);
        let target = !moving
            && loc
                .iter()
                .enumerate()
                .all(|(k, &s)| self.model.plants[k].automaton().is_marked(s))
            && self
                .mods
                .iter()
                .zip(mstates.iter())
                .all(|(m, &s)| s != NONE && m.sup.is_marked(s));
        Facts {
            target,
            holds: self.holds_in(dense, loc, mstates),
            pending: self.pending(x),
        }
    }

    fn predecessors(&self, y: u32, out: &mut Vec<(Step, u32)>) {
        out.clear();
        let mut sc = self.scratch.borrow_mut();
        let Scratch {
            dense,
            other: prev,
            loc,
            other_loc: ploc,
            ..
        } = &mut *sc;
        self.dense_into(y, dense);
        self.plant_of(dense, loc);
        let mover = dense.iter().position(|d| d.0);
        prev.clear();
        prev.extend_from_slice(dense);
        for k in 0..self.model.len() {
            if mover.is_some_and(|m| m != k) {
                continue;
            }
            let fp = &self.model.plants[k];
            for e in self.reverse[k].incoming(loc[k]) {
                if e.target == loc[k] {
                    continue;
                }
                let src = self.locals[k].dense[e.target as usize];
                if src.1 == NONE {
                    continue; // from the unplaced state
                }
                let Some(step) = step_of(Some((k, fp.event(e.event)))) else {
                    continue;
                };
                // A transit's predecessor is at rest; a rest state's is a
                // transit, and only when nobody else is moving.
                prev[k] = src;
                if prev.iter().filter(|d| d.0).count() <= 1 {
                    self.plant_of(prev, ploc);
                    if self.allowed(ploc, k, e.event) {
                        out.push((step, self.num.encode(prev) as u32));
                    }
                }
                prev[k] = dense[k];
            }
        }
    }

    /// One move at a time: the states numbered after the all-at-rest ones
    /// have exactly one follower in transit.
    fn pending(&self, x: u32) -> usize {
        usize::from(u64::from(x) >= self.num.offsets.first().copied().unwrap_or(u64::MAX))
    }

    fn is_target(&self, x: u32) -> bool {
        let mut sc = self.scratch.borrow_mut();
        let Scratch { dense, loc, .. } = &mut *sc;
        self.dense_into(x, dense);
        if dense.iter().any(|d| d.0) {
            return false;
        }
        self.plant_of(dense, loc);
        loc.iter()
            .enumerate()
            .all(|(k, &s)| self.model.plants[k].automaton().is_marked(s))
            && self.modules_marked(loc)
    }

    fn holds(&self, x: u32) -> bool {
        let mut sc = self.scratch.borrow_mut();
        let Scratch {
            dense,
            loc,
            mstates,
            ..
        } = &mut *sc;
        self.dense_into(x, dense);
        self.plant_of(dense, loc);
        self.module_states_into(loc, mstates);
        self.holds_in(dense, loc, mstates)
    }
}

impl ModularLoop<'_> {
    /// [`JointLoop::holds`] at the dense local states `dense`, plant states
    /// `loc` and module states `mstates` of one joint state.
    fn holds_in(&self, dense: &[(bool, u32)], loc: &[StateId], mstates: &[u32]) -> bool {
        (0..self.model.len()).all(|k| {
            dense[k].0
                || self.hold[k].is_some_and(|c0| {
                    self.model.plants[k].automaton().successor(loc[k], c0) == Some(loc[k])
                        && self.allowed_in(mstates, k, c0)
                })
        })
    }
}

/// The states of `lp` reachable from its admitted placements.
pub fn reachable(lp: &dyn JointLoop) -> BitSet {
    let mut seen = BitSet::new(lp.num_states());
    let mut stack: Vec<u32> = Vec::new();
    for (_, x) in lp.admitted() {
        if seen.insert(x as usize) {
            stack.push(x);
        }
    }
    let mut out = Vec::new();
    while let Some(x) = stack.pop() {
        lp.successors(x, &mut out);
        for &(_, y) in &out {
            if seen.insert(y as usize) {
                stack.push(y);
            }
        }
    }
    seen
}
