//! The two supervisors of a formation and their checks.
//!
//! - Monolithic: `des::supcon` on the joint plant G ‖ Seq against H.
//! - Modular: per follower S_k = supcon(G_k ‖ Seq_k, H_k), which is the
//!   single-follower S_f,k ‖ S_Ca,k in one synthesis (reach and keep ring 1,
//!   avoid the regions near the leader), plus one avoidance supervisor
//!   S_kl = supcon(G_k ‖ G_l ‖ Seq_kl, H_kl) per pair of followers with
//!   conflicting regions (H_kl forbids only the pair's conflicts).
//!
//! Nothing is assumed of either: each closed loop is composed with the
//! plant's components (so every state's local plant states are known), and
//! controllability (against G ‖ Seq), nonblocking (for the modular one:
//! nonconflicting), safety (no reachable state occupies a conflicting pair
//! or a region near the leader) and the language relation between the two
//! are computed, each with a shortest counterexample when it fails.

use serde::Serialize;

use super::closed_loop::event_roles;
use super::team::FormationModel;
use crate::des::multi::{Joint, parallel_n};
use crate::des::reach::BfsTree;
use crate::des::{
    self, Automaton, Controllability, Counterexample, DesError, LanguageRelation, Nonblocking,
    StateId,
};
use crate::hybrid::geometry::Region;
use crate::hybrid::plant_model::{PlantEvent, event_map};

/// Safety of a closed loop: the first unsafe reachable state, if any.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Safety {
    pub safe: bool,
    /// A shortest string to an unsafe state (event ids of the closed loop),
    /// with that state.
    pub counterexample: Option<Counterexample>,
    /// That state's local states, e.g. `A:T[2,3>1,3] B:R[1,2]`.
    pub state: Option<String>,
}

/// The checks of one closed loop.
#[derive(Clone, Debug, Serialize)]
pub struct LoopChecks {
    pub states: usize,
    pub transitions: usize,
    pub controllable: Controllability,
    pub nonblocking: Nonblocking,
    pub safety: Safety,
    /// Placements (one region per follower, in follower order) the supervisor
    /// admits.
    pub admitted: usize,
}

/// A safe placement the supervisor refuses, and why.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Refused {
    pub placement: Vec<Region>,
    pub reason: String,
}

/// The monolithic supervisor and its checks.
pub struct Monolithic {
    pub joint: Joint,
    pub spec_states: usize,
    pub supervisor: Automaton,
    pub checks: LoopChecks,
    pub refused: Vec<Refused>,
}

/// One component of the modular supervisor.
pub struct Module {
    /// Follower indices it watches (one: S_f ‖ S_Ca; two: avoidance).
    pub members: Vec<usize>,
    pub plant_states: usize,
    pub supervisor: Automaton,
    pub controllable: Controllability,
    pub nonblocking: Nonblocking,
}

/// The modular supervisor's components.
pub struct Modules {
    pub modules: Vec<Module>,
}

/// The modular closed loop and its checks.
pub struct ModularProduct {
    pub closed_loop: Joint,
    /// Nonconflicting = the composed closed loop is nonblocking.
    pub checks: LoopChecks,
}

/// Safety of a composition whose first `members.len()` components are the
/// members' plants.
pub fn safety(model: &FormationModel, members: &[usize], cl: &Joint) -> Safety {
    // Every state of a composition is reachable: when all are safe, no
    // search for the shortest way to an unsafe one is needed.
    let n = cl.automaton.num_states() as StateId;
    if (0..n).all(|k| model.joint_safe(members, &cl.tuple(k)[..members.len()])) {
        return Safety {
            safe: true,
            counterexample: None,
            state: None,
        };
    }
    let tree = BfsTree::new(&cl.automaton);
    for &k in &tree.order {
        let t = &cl.tuple(k)[..members.len()];
        if !model.joint_safe(members, t) {
            let state = super::closed_loop::describe_members(model, members, t);
            return Safety {
                safe: false,
                counterexample: Some(Counterexample {
                    state: Some(state.clone()),
                    ..Counterexample::of(&cl.automaton, tree.events_to(k))
                }),
                state: Some(state),
            };
        }
    }
    Safety {
        safe: true,
        counterexample: None,
        state: None,
    }
}

/// The placements a supervisor admits: the states after its strings of one
/// placement event per follower from its initial state (the interlock
/// places in order).
pub fn admitted(model: &FormationModel, sup: &Automaton, n: usize) -> Vec<StateId> {
    let roles = event_roles(model, sup);
    let mut frontier: Vec<StateId> = sup.initial().to_vec();
    for _ in 0..n {
        let mut next = Vec::new();
        for &x in &frontier {
            for e in sup.edges(x) {
                if matches!(roles[e.event as usize], Some((_, PlantEvent::Place(_)))) {
                    next.push(e.target);
                }
            }
        }
        frontier = next;
    }
    frontier
}

fn loop_checks(
    model: &FormationModel,
    members: &[usize],
    plant: &Automaton,
    components: &[Automaton],
    sup: &Automaton,
) -> Result<(LoopChecks, Joint), DesError> {
    let mut refs: Vec<&Automaton> = components.iter().collect();
    refs.push(sup);
    let cl = parallel_n(&refs, "closed loop");
    let checks = LoopChecks {
        states: cl.automaton.num_states(),
        transitions: cl.automaton.num_transitions(),
        controllable: des::is_controllable(plant, &cl.automaton)?,
        nonblocking: des::is_nonblocking(&cl.automaton),
        safety: safety(model, members, &cl),
        admitted: admitted(model, &cl.automaton, members.len()).len(),
    };
    Ok((checks, cl))
}

/// Placements that are safe but not admitted, with the reason.
pub fn refused(model: &FormationModel, joint: &Joint, sup: &Automaton) -> Vec<Refused> {
    let n = model.len();
    let admitted_set: std::collections::BTreeSet<Vec<Region>> = placements_of(model, joint, sup, n);
    let mut out = Vec::new();
    let all: Vec<usize> = (0..n).collect();
    // Walk the plant's placement strings; each leaf is a placement.
    for leaf in admitted(model, &joint.automaton, n) {
        let t = &joint.tuple(leaf)[..n];
        let placement: Vec<Region> = t
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                model.plants[k]
                    .state(x)
                    .region()
                    .expect("a placement leaf has every follower at rest")
            })
            .collect();
        if !model.joint_safe(&all, t) || admitted_set.contains(&placement) {
            continue;
        }
        // Safe but refused: is the formation reachable at all inside H?
        let reason = if formation_reachable_in(model, joint, leaf) {
            "every safe route to the formation can be forced by uncontrollable crossings into a conflict or a dead end".to_string()
        } else {
            "no safe sequence of moves reaches the formation from here".to_string()
        };
        out.push(Refused { placement, reason });
    }
    out
}

/// The placements (regions) a supervisor admits, read through the plant:
/// the supervisor's placement strings are replayed in the joint plant.
fn placements_of(
    model: &FormationModel,
    joint: &Joint,
    sup: &Automaton,
    n: usize,
) -> std::collections::BTreeSet<Vec<Region>> {
    let g = &joint.automaton;
    let roles = event_roles(model, sup);
    let to_plant = event_map(sup, g);
    let mut out = std::collections::BTreeSet::new();
    let mut frontier: Vec<(StateId, StateId)> = vec![(sup.initial()[0], g.initial()[0])];
    for _ in 0..n {
        let mut next = Vec::new();
        for &(x, y) in &frontier {
            for e in sup.edges(x) {
                if matches!(roles[e.event as usize], Some((_, PlantEvent::Place(_))))
                    && let Some(ge) = to_plant[e.event as usize]
                    && let Some(y2) = g.successor(y, ge)
                {
                    next.push((e.target, y2));
                }
            }
        }
        frontier = next;
    }
    for (_, y) in frontier {
        let t = joint.tuple(y);
        out.insert(
            (0..n)
                .map(|k| {
                    model.plants[k]
                        .state(t[k])
                        .region()
                        .expect("a placement has every follower at rest")
                })
                .collect(),
        );
    }
    out
}

/// Is the formation (a marked state) reachable from the joint plant state
/// `from` through safe states only, ignoring control?
fn formation_reachable_in(model: &FormationModel, joint: &Joint, from: StateId) -> bool {
    let all: Vec<usize> = (0..model.len()).collect();
    let g = &joint.automaton;
    let mut seen = des::BitSet::new(g.num_states());
    let mut stack = vec![from];
    seen.insert(from as usize);
    while let Some(x) = stack.pop() {
        if g.is_marked(x) {
            return true;
        }
        for e in g.edges(x) {
            let y = e.target;
            if model.joint_safe(&all, &joint.tuple(y)[..all.len()]) && seen.insert(y as usize) {
                stack.push(y);
            }
        }
    }
    false
}

/// The monolithic supervisor on the whole team.
pub fn monolithic(model: &FormationModel) -> Result<Monolithic, DesError> {
    let all: Vec<usize> = (0..model.len()).collect();
    let components = model.joint_components(&all);
    let refs: Vec<&Automaton> = components.iter().collect();
    let joint = parallel_n(&refs, "G");
    let h = model.spec(&all, &joint);
    let sup = des::supcon(&joint.automaton, &h)?.supervisor;
    let (checks, _) = loop_checks(model, &all, &joint.automaton, &components, &sup)?;
    let refused = refused(model, &joint, &sup);
    Ok(Monolithic {
        spec_states: h.num_states(),
        joint,
        supervisor: sup,
        checks,
        refused,
    })
}

/// The modular supervisor's components (no joint product is built).
pub fn modules(model: &FormationModel) -> Result<Modules, DesError> {
    let n = model.len();
    let mut modules = Vec::new();
    for k in 0..n {
        modules.push(module(model, &[k])?);
    }
    for c in &model.conflicts {
        if !c.pairs.is_empty() {
            modules.push(module(model, &[c.first, c.second])?);
        }
    }
    Ok(Modules { modules })
}

fn module(model: &FormationModel, members: &[usize]) -> Result<Module, DesError> {
    let joint = model.joint_plant(members);
    let h = if members.len() == 1 {
        model.spec(members, &joint)
    } else {
        pair_spec(model, members, &joint)
    };
    let sup = des::supcon(&joint.automaton, &h)?.supervisor;
    let names: Vec<&str> = members
        .iter()
        .map(|&k| model.formation.followers[k].name.as_str())
        .collect();
    let sup = sup.named(format!("S_{}", names.join("")));
    Ok(Module {
        members: members.to_vec(),
        plant_states: joint.automaton.num_states(),
        controllable: des::is_controllable(&joint.automaton, &sup)?,
        nonblocking: des::is_nonblocking(&sup),
        supervisor: sup,
    })
}

/// H_kl: the pair's joint plant without the states where the two occupy a
/// conflicting pair.
fn pair_spec(model: &FormationModel, members: &[usize], joint: &Joint) -> Automaton {
    let (k, l) = (members[0], members[1]);
    let n = joint.automaton.num_states();
    let mut keep = des::BitSet::new(n);
    for x in 0..n {
        let t = joint.tuple(x as StateId);
        let (sk, sl) = (model.plants[k].state(t[0]), model.plants[l].state(t[1]));
        if model.pair_safe(k, sk, l, sl) {
            keep.insert(x);
        }
    }
    des::restrict(&joint.automaton, &keep).named("H_pair")
}

/// The modular closed loop: G_1 ‖ … ‖ G_N ‖ Seq ‖ every module, and its checks.
pub fn modular_product(
    model: &FormationModel,
    modules: &Modules,
) -> Result<ModularProduct, DesError> {
    let all: Vec<usize> = (0..model.len()).collect();
    let mut components = model.joint_components(&all);
    let plant_refs: Vec<&Automaton> = components.iter().collect();
    let plant = parallel_n(&plant_refs, "G");
    for m in &modules.modules {
        components.push(m.supervisor.clone());
    }
    let refs: Vec<&Automaton> = components.iter().collect();
    let cl = parallel_n(&refs, "modular closed loop");
    let checks = LoopChecks {
        states: cl.automaton.num_states(),
        transitions: cl.automaton.num_transitions(),
        controllable: des::is_controllable(&plant.automaton, &cl.automaton)?,
        nonblocking: des::is_nonblocking(&cl.automaton),
        safety: safety(model, &all, &cl),
        admitted: admitted(model, &cl.automaton, all.len()).len(),
    };
    Ok(ModularProduct {
        closed_loop: cl,
        checks,
    })
}

/// L and Lm of the modular closed loop against the monolithic supervisor.
pub fn relation(modular: &ModularProduct, mono: &Monolithic) -> LanguageRelation {
    des::compare(&modular.closed_loop.automaton, &mono.supervisor)
}
