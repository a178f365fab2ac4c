//! Verification of the modular supervisor without building any product
//! automaton: the modular closed loop's state space is explored implicitly,
//! with successors and predecessors computed from the followers' plants and
//! the modules' transition tables, and states held as one bit each.
//!
//! Why this is exact. Each module S_m is supcon of its plant G_m ‖ Seq_m
//! against a restriction of that plant, so its state is a function of its
//! members' local plant states; the code builds that function by walking the
//! module together with its plant and *fails* (instead of assuming) when a
//! module state would need two different plant states or the other way
//! round. With one move at a time (the only interlock supported here) a joint
//! state after placement is "everybody at rest" or "exactly one follower in
//! transit", which gives a dense numbering:
//! index = rank(rest regions) for nobody moving, and an offset per mover
//! plus rank(transit, other rest regions) otherwise (79.6 M states for four
//! followers on 4 × 12: 10 MB per bit set).
//!
//! What is computed, on the reachable states of G ‖ Seq ‖ S_1 ‖ … ‖ S_kl ‖ …
//! from every placement all modules admit:
//! - controllability: every observation the plant can make (the mover's
//!   crossing) is enabled by every module that has it;
//! - nonconflict: every reachable state reaches a state where the plant and
//!   every module are marked (backward search with implicit predecessors);
//! - safety: no reachable state occupies a conflicting pair or a
//!   leader-forbidden region.
//!
//! The tests compare every number with the explicit modular closed loop
//! (`synth::modular_loop`) where that one can be built.

use serde::Serialize;

use super::model::{FormationModel, Local, Moves};
use super::synth::Modules;
use crate::des::{Automaton, BitSet, EventId, StateId};

const NONE: u32 = u32::MAX;

/// The implicit checks of the modular closed loop.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct ImplicitChecks {
    /// Reachable joint states after placement.
    pub states: u64,
    /// Placements every module admits.
    pub admitted: u64,
    pub controllable: bool,
    pub nonconflicting: bool,
    pub blocking_states: u64,
    pub safe: bool,
    /// A state (local states of every follower) that fails a check.
    pub witness: Option<String>,
}

/// Why the implicit verification does not apply.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ImplicitError {
    #[error("the implicit verification supports one move at a time only")]
    Concurrent,
    #[error("module `{0}` is not a function of its followers' plant states")]
    NotStateBased(String),
    #[error("the joint state space has {0} states, more than 2^32 − 1")]
    TooLarge(u64),
}

/// Per follower: its rest and transit states, numbered densely.
struct Locals {
    rest: Vec<StateId>,
    transit: Vec<StateId>,
    /// Plant state → (is transit, dense index).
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
    /// `events[i][e]`: the module's id of member i's plant event e.
    events: Vec<Vec<EventId>>,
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

    /// Does the module, at the team state `locals`, allow follower `f`'s
    /// plant event `e`? (True when `f` is not a member.)
    fn allows(&self, locals: &[StateId], f: usize, e: EventId) -> bool {
        let Some(i) = self.members.iter().position(|&m| m == f) else {
            return true;
        };
        let s = self.state(locals);
        if s == NONE {
            return false;
        }
        let me = self.events[i][e as usize];
        me != NONE && self.sup.successor(s, me).is_some()
    }
}

/// The map from a module's states to its members' local plant states, by
/// walking the module with its plant; fails when it is not a bijection on
/// the run phase.
fn module_table<'a>(
    model: &FormationModel,
    sup: &'a Automaton,
    members: &[usize],
) -> Result<Mod<'a>, ImplicitError> {
    let joint = model.joint_plant(members);
    let g = &joint.automaton;
    let to_plant: Vec<EventId> = sup
        .alphabet()
        .iter()
        .map(|(_, e)| g.alphabet().get(&e.name).unwrap_or(NONE))
        .collect();
    let sizes: Vec<usize> = members
        .iter()
        .map(|&k| model.plants[k].plant.num_states())
        .collect();
    let mut table = vec![NONE; sizes.iter().product()];
    let mut seen = vec![NONE; sup.num_states()];
    let bad = || ImplicitError::NotStateBased(sup.name.clone());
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
            .all(|(&x, &k)| model.plants[k].states[x as usize] != Local::Unplaced);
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
    let events = members
        .iter()
        .map(|&k| {
            let a = model.plants[k].plant.alphabet();
            a.iter()
                .map(|(_, e)| sup.alphabet().get(&e.name).unwrap_or(NONE))
                .collect()
        })
        .collect();
    // Placements: the members' P events in member order (the interlock's).
    let rest: Vec<Vec<String>> = members
        .iter()
        .map(|&k| {
            let name = &model.formation.followers[k].name;
            model.plants[k]
                .states
                .iter()
                .filter_map(|s| match s {
                    Local::Rest(r) => Some(format!("{name}.P[{},{}]", r.i, r.j)),
                    _ => None,
                })
                .collect()
        })
        .collect();
    let rest_sizes: Vec<usize> = rest.iter().map(Vec::len).collect();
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
                let e = sup.alphabet().get(&rest[i][r])?;
                sup.successor(x, e)
            });
        }
        if let Some(x) = st {
            *slot = x;
        }
    }
    Ok(Mod {
        sup,
        members: members.to_vec(),
        table,
        sizes,
        events,
        placed,
        rest_sizes,
    })
}

/// The dense numbering of run-phase joint states (module header).
struct Numbering {
    rests: Vec<u64>,
    transits: Vec<u64>,
    /// Offset of "follower k moving".
    offsets: Vec<u64>,
    total: u64,
}

impl Numbering {
    fn new(locals: &[Locals]) -> Numbering {
        let rests: Vec<u64> = locals.iter().map(|l| l.rest.len() as u64).collect();
        let transits: Vec<u64> = locals.iter().map(|l| l.transit.len() as u64).collect();
        let all: u64 = rests.iter().product();
        let mut offsets = Vec::new();
        let mut total = all;
        for k in 0..rests.len() {
            offsets.push(total);
            total += transits[k] * all / rests[k];
        }
        Numbering {
            rests,
            transits,
            offsets,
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
            Some(m) => {
                let others: u64 = self.rests.iter().product::<u64>() / self.rests[m];
                self.offsets[m] + u64::from(dense[m].1) * others + rank
            }
        }
    }

    fn decode(&self, mut x: u64, out: &mut [(bool, u32)]) {
        let n = self.rests.len();
        let mover = (0..n).rev().find(|&k| x >= self.offsets[k]);
        if let Some(m) = mover {
            x -= self.offsets[m];
            let others: u64 = self.rests.iter().product::<u64>() / self.rests[m];
            out[m] = (true, (x / others) as u32);
            x %= others;
        }
        for (k, o) in out.iter_mut().enumerate() {
            if Some(k) != mover {
                *o = (false, (x % self.rests[k]) as u32);
                x /= self.rests[k];
            }
        }
        debug_assert!(self.transits.len() == n);
    }
}

/// Verifies the modular supervisor on the implicit state space (module
/// header).
pub fn verify_modular(
    model: &FormationModel,
    modules: &Modules,
) -> Result<ImplicitChecks, ImplicitError> {
    if model.formation.moves != Moves::OneAtATime {
        return Err(ImplicitError::Concurrent);
    }
    let n = model.len();
    let all: Vec<usize> = (0..n).collect();
    let locals: Vec<Locals> = model
        .plants
        .iter()
        .map(|p| {
            let mut rest = Vec::new();
            let mut transit = Vec::new();
            let mut dense = vec![(false, NONE); p.states.len()];
            for (x, s) in p.states.iter().enumerate() {
                match s {
                    Local::Rest(_) => {
                        dense[x] = (false, rest.len() as u32);
                        rest.push(x as StateId);
                    }
                    Local::Transit { .. } => {
                        dense[x] = (true, transit.len() as u32);
                        transit.push(x as StateId);
                    }
                    Local::Unplaced => {}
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
        return Err(ImplicitError::TooLarge(num.total));
    }
    let mods: Vec<Mod> = modules
        .modules
        .iter()
        .map(|m| module_table(model, &m.supervisor, &m.members))
        .collect::<Result<_, _>>()?;
    let plant_of = |dense: &[(bool, u32)], out: &mut Vec<StateId>| {
        out.clear();
        for (k, &(t, i)) in dense.iter().enumerate() {
            out.push(if t {
                locals[k].transit[i as usize]
            } else {
                locals[k].rest[i as usize]
            });
        }
    };
    let allowed = |loc: &[StateId], f: usize, e: EventId| mods.iter().all(|m| m.allows(loc, f, e));
    let describe = |loc: &[StateId]| {
        loc.iter()
            .enumerate()
            .map(|(k, &x)| {
                let g = &model.plants[k].plant;
                format!("{}:{}", model.formation.followers[k].name, g.state_name(x))
            })
            .collect::<Vec<_>>()
            .join(" ")
    };
    let total = num.total as usize;
    let mut reached = BitSet::new(total);
    let mut queue: Vec<u32> = Vec::new();
    // Placements every module admits: each module's state exists there.
    let mut admitted = 0u64;
    let mut dense = vec![(false, 0u32); n];
    let mut loc: Vec<StateId> = Vec::with_capacity(n);
    let rest_total: u64 = num.rests.iter().product();
    for x in 0..rest_total {
        num.decode(x, &mut dense);
        plant_of(&dense, &mut loc);
        if mods.iter().all(|m| {
            let p = m.placed(&dense);
            p != NONE && p == m.state(&loc)
        }) {
            admitted += 1;
            reached.insert(x as usize);
            queue.push(x as u32);
        }
    }
    let mut checks = ImplicitChecks {
        states: 0,
        admitted,
        controllable: true,
        nonconflicting: true,
        blocking_states: 0,
        safe: true,
        witness: None,
    };
    let mut marked: Vec<u32> = Vec::new();
    let mut next = vec![(false, 0u32); n];
    let mut head = 0;
    while head < queue.len() {
        let x = queue[head];
        head += 1;
        num.decode(u64::from(x), &mut dense);
        plant_of(&dense, &mut loc);
        if checks.safe && !model.joint_safe(&all, &loc) {
            checks.safe = false;
            checks.witness.get_or_insert_with(|| describe(&loc));
        }
        let mover = dense.iter().position(|d| d.0);
        if mover.is_none()
            && loc
                .iter()
                .enumerate()
                .all(|(k, &s)| model.plants[k].plant.is_marked(s))
            && mods.iter().all(|m| m.sup.is_marked(m.state(&loc)))
        {
            marked.push(x);
        }
        for k in 0..n {
            if mover.is_some_and(|m| m != k) {
                continue;
            }
            let g = &model.plants[k].plant;
            for e in g.edges(loc[k]) {
                if e.target == loc[k] {
                    continue; // C0 holds: no new state
                }
                let ok = allowed(&loc, k, e.event);
                if !ok {
                    if !g.alphabet().is_controllable(e.event) && checks.controllable {
                        checks.controllable = false;
                        checks.witness.get_or_insert_with(|| describe(&loc));
                    }
                    continue;
                }
                next.copy_from_slice(&dense);
                next[k] = locals[k].dense[e.target as usize];
                let y = num.encode(&next) as usize;
                if reached.insert(y) {
                    queue.push(y as u32);
                }
            }
        }
    }
    checks.states = queue.len() as u64;
    drop(queue);
    // Backward from the marked states through allowed edges between
    // reached states. Predecessors: of a rest state, the transits whose
    // crossing ends there; of a transit, its source at rest.
    let reverse: Vec<crate::des::automaton::Reverse> = model
        .plants
        .iter()
        .map(|p| crate::des::automaton::Reverse::new(&p.plant))
        .collect();
    let mut coreach = BitSet::new(total);
    let mut stack: Vec<u32> = Vec::new();
    for &x in &marked {
        coreach.insert(x as usize);
        stack.push(x);
    }
    let mut prev = vec![(false, 0u32); n];
    let mut ploc: Vec<StateId> = Vec::with_capacity(n);
    while let Some(y) = stack.pop() {
        num.decode(u64::from(y), &mut dense);
        plant_of(&dense, &mut loc);
        let mover = dense.iter().position(|d| d.0);
        for k in 0..n {
            if mover.is_some_and(|m| m != k) {
                continue;
            }
            for e in reverse[k].incoming(loc[k]) {
                if e.target == loc[k] {
                    continue;
                }
                let src = locals[k].dense[e.target as usize];
                if src.1 == NONE {
                    continue; // from the unplaced state
                }
                // A transit's predecessor is at rest; a rest state's is a
                // transit, and only when nobody else is moving.
                prev.copy_from_slice(&dense);
                prev[k] = src;
                if prev.iter().filter(|d| d.0).count() > 1 {
                    continue;
                }
                let x = num.encode(&prev) as usize;
                if !reached.contains(x) || coreach.contains(x) {
                    continue;
                }
                plant_of(&prev, &mut ploc);
                if allowed(&ploc, k, e.event) {
                    coreach.insert(x);
                    stack.push(x as u32);
                }
            }
        }
    }
    for x in reached.iter() {
        if !coreach.contains(x) {
            checks.blocking_states += 1;
            if checks.nonconflicting {
                checks.nonconflicting = false;
                num.decode(x as u64, &mut dense);
                plant_of(&dense, &mut loc);
                checks.witness.get_or_insert_with(|| describe(&loc));
            }
        }
    }
    Ok(checks)
}
