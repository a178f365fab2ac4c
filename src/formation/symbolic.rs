//! A formation's monolithic supervisor on the symbolic engine
//! (`crate::symbolic`): the same problem as `synth::monolithic` — plants
//! G_1, …, G_N and the interlock Seq, the safe states as a state
//! requirement — without building the joint product, so that teams of
//! four and five fit.
//!
//! The safety predicate is `FormationModel::joint_safe` written over the
//! followers' local states: per follower the states `alone_safe` admits,
//! and per pair of followers the local-state pairs `pair_safe` refuses.
//!
//! The modular supervisor's closed loop ([`modular`]) is checked on the
//! same encoding, its modules as feedback (`symbolic::Feedback`): a module is
//! synthesised on its members' plants and interlock, so its state is the
//! state of those plants, and the interlock of its members is a function of
//! the whole interlock's. Both are checked, module by module, before a
//! module is written as feedback; a module for which either fails would be
//! a requirement automaton of its own.

use super::synth::Modules;
use super::team::FormationModel;
use crate::des::StateId;
use crate::des::{Automaton, EventId};
use crate::hybrid::plant_model::PlantState;
use crate::symbolic::{self, Feedback, Options, Predicate, Problem, Role, SymbolicError, System};
use std::collections::VecDeque;

/// The formation as a symbolic problem: components G_1, …, G_N, Seq (in
/// that order, as `FormationModel::joint_components`).
pub fn problem(model: &FormationModel) -> Problem {
    let all: Vec<usize> = (0..model.len()).collect();
    let components = model
        .joint_components(&all)
        .into_iter()
        .map(|a| (Role::Plant, a))
        .collect();
    let mut invariants = Vec::new();
    for k in 0..model.len() {
        let states: Vec<StateId> = local_states(model, k)
            .filter(|&(_, s)| model.alone_safe(k, s))
            .map(|(x, _)| x)
            .collect();
        invariants.push(Predicate::In {
            component: k,
            states,
        });
    }
    for k in 0..model.len() {
        for l in k + 1..model.len() {
            let mut tuples = Vec::new();
            for (x, sk) in local_states(model, k) {
                for (y, sl) in local_states(model, l) {
                    if !model.pair_safe(k, sk, l, sl) {
                        tuples.push(vec![x, y]);
                    }
                }
            }
            if !tuples.is_empty() {
                invariants.push(Predicate::Not(Box::new(Predicate::Tuples {
                    components: vec![k, l],
                    tuples,
                })));
            }
        }
    }
    Problem {
        components,
        invariants,
        feedback: Vec::new(),
    }
}

fn local_states(
    model: &FormationModel,
    k: usize,
) -> impl Iterator<Item = (StateId, PlantState)> + '_ {
    model.plants[k]
        .plant
        .states
        .iter()
        .enumerate()
        .map(|(x, &s)| (x as StateId, s))
}

/// The symbolic monolithic supervisor of a formation and its checks.
pub struct SymbolicMonolithic {
    pub stats: symbolic::SupconStats,
    pub verification: symbolic::Verification,
    /// Placements (one region per follower) the supervisor admits.
    pub admitted: f64,
    /// Seconds of the independent verification.
    pub verify_seconds: f64,
}

/// Encodes, synthesises and verifies (controllable, nonblocking, safe,
/// admitted placements), keeping only the figures.
pub fn monolithic(
    model: &FormationModel,
    options: Options,
) -> Result<SymbolicMonolithic, SymbolicError> {
    let system = System::new(&problem(model), options)?;
    let sup = system.supcon()?;
    let t = std::time::Instant::now();
    let verification = sup.verify()?;
    let admitted = admitted(&sup, model.len())?;
    let verify_seconds = t.elapsed().as_secs_f64();
    Ok(SymbolicMonolithic {
        stats: sup.stats(),
        verification,
        admitted,
        verify_seconds,
    })
}

/// The placements a supervisor admits: the interlock places the N
/// followers first, one `P` event each, and no other event changes the
/// state before (C0 is a self-loop), so they are the states at distance N
/// from the initial state.
pub fn admitted(sup: &symbolic::Supervisor<'_>, n: usize) -> Result<f64, SymbolicError> {
    let layer = sup.system.forward_layer(&sup.reachable, n)?;
    Ok(sup.system.count(&layer))
}

/// The modular supervisor's closed loop on the symbolic engine, and its
/// relation to the monolithic one.
pub struct SymbolicModular {
    /// The modules, as requirements, against G ‖ Seq.
    pub controllable: symbolic::Controllability,
    /// G ‖ Seq ‖ every module is nonblocking.
    pub nonconflicting: symbolic::Nonblocking,
    pub safety: symbolic::Safety,
    /// L and Lm of the modular closed loop against the monolithic one.
    pub relation: symbolic::LoopRelation,
    /// Modules written as feedback (the others are requirement automata).
    pub as_feedback: usize,
    pub seconds: f64,
}

/// Checks the modular closed loop G ‖ Seq ‖ S_1 ‖ … (the modules from
/// `synth::modules`) symbolically — controllable, nonconflicting, safe —
/// and compares its languages with the monolithic supervisor `mono`
/// (computed on `mono.system`, whose components are G_1, …, G_N, Seq as
/// [`problem`] lays them out), moved into the modular system's manager.
/// Each module is feedback over its members' plants and the interlock
/// ([`module_feedback`]) where that is exact, else a requirement automaton.
pub fn modular(
    model: &FormationModel,
    modules: &Modules,
    mono: &symbolic::Supervisor<'_>,
    options: Options,
) -> Result<SymbolicModular, SymbolicError> {
    let t = std::time::Instant::now();
    let (p, as_feedback) = modular_problem(model, modules);
    let sys = System::new(&p, options)?;
    let controllable = sys.is_controllable()?;
    let nonconflicting = sys.is_nonblocking()?;
    let safety = sys.is_safe()?;
    let relation = compare_with_monolithic(&sys, mono)?;
    Ok(SymbolicModular {
        controllable,
        nonconflicting,
        safety,
        relation,
        as_feedback,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// The modular closed loop G ‖ Seq ‖ S_1 ‖ … as a symbolic problem: the
/// components and safety of [`problem`], each module as feedback
/// ([`module_feedback`]) where that is exact, else a requirement automaton;
/// with the number of modules written as feedback.
pub fn modular_problem(model: &FormationModel, modules: &Modules) -> (Problem, usize) {
    let mut p = problem(model);
    let mut as_feedback = 0;
    for (j, m) in modules.modules.iter().enumerate() {
        match module_feedback(model, &m.members, &m.supervisor) {
            Some(mut g) => {
                g.name = format!("module {j}");
                p.feedback.push(g);
                as_feedback += 1;
            }
            None => p.components.push((Role::Requirement, m.supervisor.clone())),
        }
    }
    (p, as_feedback)
}

/// L and Lm of the closed loop `sys` (of [`modular_problem`]) against the
/// monolithic supervisor `mono` (of [`problem`]: the same plants, first in
/// both), whose states are moved into `sys`'s manager.
pub fn compare_with_monolithic(
    sys: &System,
    mono: &symbolic::Supervisor<'_>,
) -> Result<symbolic::LoopRelation, SymbolicError> {
    let table = mono
        .system
        .dd()
        .table_of(std::slice::from_ref(&mono.reachable));
    let map: Vec<usize> = (0..mono.system.components().len()).collect();
    let predicate = sys.import(&table, &mono.system.table_vars(), &map)?;
    sys.compare_with_predicate(&predicate[0])
}

/// A module as feedback over the components of [`problem`] (G_1, …, G_N,
/// Seq): exact when the module's state is a function of its members'
/// plant states and their interlock's (checked here: the module walked in
/// step with its joint plant reaches each plant state with one module
/// state at most, and back), and the members' interlock state a function
/// of the whole interlock's (Seq walked in step with it). Then, in G ‖ Seq
/// ‖ module, the module is in the state that the members' locations and
/// the interlock's determine, and it enables an event exactly where that
/// state does. `None` when either map is not a function.
pub fn module_feedback(
    model: &FormationModel,
    members: &[usize],
    module: &Automaton,
) -> Option<Feedback> {
    let n = model.len();
    let joint = model.joint_plant(members);
    let plant = &joint.automaton;
    // φ: module state → joint plant state, one-to-one.
    let phi = lockstep(module, plant, true)?;
    // ψ: Seq state → the members' interlock state (the last component).
    let all: Vec<usize> = (0..n).collect();
    let seq = model.joint_components(&all).pop()?;
    let sub = model.joint_components(members).pop()?;
    let psi = lockstep(&seq, &sub, false)?;
    // The Seq states over each state of the members' interlock.
    let mut over: Vec<Vec<StateId>> = vec![Vec::new(); sub.num_states()];
    for (q, image) in psi.iter().enumerate() {
        if let Some(r) = image {
            over[*r as usize].push(q as StateId);
        }
    }
    let mut components: Vec<usize> = members.to_vec();
    components.push(n);
    // The tuples (members' locations, Seq's) of the module states `keep`.
    let tuples = |keep: &dyn Fn(StateId) -> bool| -> Vec<Vec<StateId>> {
        let mut out = Vec::new();
        for (m, image) in phi.iter().enumerate() {
            let Some(x) = image else { continue };
            if !keep(m as StateId) {
                continue;
            }
            let t = joint.tuple(*x);
            let (locals, interlock) = t.split_at(members.len());
            for &q in &over[interlock[0] as usize] {
                let mut v = locals.to_vec();
                v.push(q);
                out.push(v);
            }
        }
        out
    };
    let mut enabled = Vec::new();
    for (e, ev) in module.alphabet().iter() {
        let has = |m: StateId| module.successor(m, e).is_some();
        enabled.push((
            ev.name.clone(),
            Predicate::Tuples {
                components: components.clone(),
                tuples: tuples(&has),
            },
        ));
    }
    let marked = Predicate::Tuples {
        components: components.clone(),
        tuples: tuples(&|m| module.is_marked(m)),
    };
    let initial = Predicate::Const(!module.initial().is_empty());
    Some(Feedback {
        name: module.name.clone(),
        enabled,
        marked,
        initial,
    })
}

/// `a` walked in step with `b` from their initial states (each
/// deterministic, one initial state; the events of `a` that `b` does not
/// have move `a` alone): the state of `b` that each reachable state of `a`
/// is reached with. `None` when `b` has an event `a` lacks (it would move
/// `b` alone, so `b`'s state would not follow `a`'s), when a state of `a`
/// is reached with two (not a function), when `into` and `a` takes an
/// event of `b` that `b` cannot (`a` is then not inside `b`), or when
/// `into` and two states of `a` meet one of `b` (not one-to-one). Without
/// `into`, an event of `b` that `b` cannot take where `a` can is not
/// followed: in the closed loop the module, inside `b`'s product, refuses
/// it.
fn lockstep(a: &Automaton, b: &Automaton, into: bool) -> Option<Vec<Option<StateId>>> {
    if b.alphabet()
        .iter()
        .any(|(_, ev)| a.alphabet().get(&ev.name).is_none())
    {
        return None;
    }
    let mut map: Vec<Option<StateId>> = vec![None; a.num_states()];
    let (&[x0], &[y0]) = (a.initial(), b.initial()) else {
        // No state of `a` is reachable: the map is empty.
        return (a.initial().is_empty()).then(|| map.clone());
    };
    let events: Vec<Option<EventId>> = a
        .alphabet()
        .iter()
        .map(|(_, ev)| b.alphabet().get(&ev.name))
        .collect();
    let mut queue = VecDeque::from([(x0, y0)]);
    map[x0 as usize] = Some(y0);
    while let Some((x, y)) = queue.pop_front() {
        for edge in a.edges(x) {
            let y2 = match events[edge.event as usize] {
                None => y,
                Some(f) => match b.successor(y, f) {
                    Some(y2) => y2,
                    None if into => return None,
                    None => continue,
                },
            };
            match map[edge.target as usize] {
                Some(seen) if seen != y2 => return None,
                Some(_) => {}
                None => {
                    map[edge.target as usize] = Some(y2);
                    queue.push_back((edge.target, y2));
                }
            }
        }
    }
    if into {
        let mut hit = vec![false; b.num_states()];
        for y in map.iter().flatten() {
            if std::mem::replace(&mut hit[*y as usize], true) {
                return None;
            }
        }
    }
    Some(map)
}

#[cfg(test)]
mod tests {
    use super::lockstep;
    use crate::des::{Automaton, AutomatonBuilder};

    /// An automaton over `events` (all controllable) with the given
    /// transitions between states named by number, 0 initial.
    fn aut(events: &[&str], edges: &[(u32, &str, u32)]) -> Automaton {
        let mut b = AutomatonBuilder::new("t");
        let ids: Vec<_> = events.iter().map(|e| b.add_event(e, true)).collect();
        let n = edges.iter().map(|&(x, _, y)| x.max(y)).max().unwrap_or(0) + 1;
        let states: Vec<_> = (0..n).map(|k| b.state(&k.to_string())).collect();
        b.set_initial(states[0]);
        for &(x, e, y) in edges {
            let k = events.iter().position(|n| *n == e).unwrap();
            b.add_transition(states[x as usize], ids[k], states[y as usize]);
        }
        b.build()
    }

    #[test]
    fn lockstep_maps_only_what_is_a_function() {
        let plant = aut(&["a", "b"], &[(0, "a", 1), (1, "b", 0)]);
        // A copy: one-to-one.
        let m = aut(&["a", "b"], &[(0, "a", 1), (1, "b", 0)]);
        assert_eq!(lockstep(&m, &plant, true), Some(vec![Some(0), Some(1)]));
        // Two module states over one plant state: not one-to-one.
        let m2 = aut(&["a", "b"], &[(0, "a", 1), (1, "b", 2), (2, "a", 1)]);
        assert_eq!(lockstep(&m2, &plant, true), None);
        // The plant has an event the module lacks: it would move alone.
        let m3 = aut(&["a"], &[(0, "a", 1)]);
        assert_eq!(lockstep(&m3, &plant, true), None);
        // The module takes what the plant cannot: not inside it.
        let m4 = aut(&["a", "b"], &[(0, "b", 1)]);
        assert_eq!(lockstep(&m4, &plant, true), None);
        // Without `into`, such a step is not followed, and an event of the
        // first alone moves it alone.
        let seq = aut(&["a", "b", "c"], &[(0, "a", 1), (1, "c", 2), (2, "b", 0)]);
        assert_eq!(
            lockstep(&seq, &plant, false),
            Some(vec![Some(0), Some(1), Some(1)])
        );
    }
}
