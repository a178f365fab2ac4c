//! A formation's monolithic supervisor on the symbolic engine
//! (`crate::symbolic`): the same problem as `synth::monolithic` — plants
//! G_1, …, G_N and the interlock Seq, the safe states as a state
//! requirement — without building the joint product, so that teams of
//! four and five fit.
//!
//! The safety predicate is `FormationModel::joint_safe` written over the
//! followers' local states: per follower the states `alone_safe` admits,
//! and per pair of followers the local-state pairs `pair_safe` refuses.

use super::synth::Modules;
use super::team::FormationModel;
use crate::des::StateId;
use crate::hybrid::plant_model::PlantState;
use crate::symbolic::{self, Options, Predicate, Problem, Role, SymbolicError, System};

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
    pub seconds: f64,
}

/// Checks the modular closed loop G ‖ Seq ‖ S_1 ‖ … (the modules from
/// `synth::modules`) symbolically — controllable, nonconflicting, safe —
/// and compares its languages with the monolithic supervisor `mono`
/// (computed on `mono.system`, whose components are G_1, …, G_N, Seq as
/// [`problem`] lays them out), moved into the modular system's manager.
pub fn modular(
    model: &FormationModel,
    modules: &Modules,
    mono: &symbolic::Supervisor<'_>,
    options: Options,
) -> Result<SymbolicModular, SymbolicError> {
    let t = std::time::Instant::now();
    let mut p = problem(model);
    let plants = p.components.len();
    for m in &modules.modules {
        p.components.push((Role::Requirement, m.supervisor.clone()));
    }
    let sys = System::new(&p, options)?;
    let controllable = sys.is_controllable()?;
    let nonconflicting = sys.is_nonblocking()?;
    let safety = sys.is_safe()?;
    let table = mono
        .system
        .dd()
        .table_of(std::slice::from_ref(&mono.reachable));
    let map: Vec<usize> = (0..plants).collect();
    let predicate = sys.import(&table, &mono.system.table_vars(), &map)?;
    let relation = sys.compare_with_predicate(&predicate[0])?;
    Ok(SymbolicModular {
        controllable,
        nonconflicting,
        safety,
        relation,
        seconds: t.elapsed().as_secs_f64(),
    })
}
