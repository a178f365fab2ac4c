//! Verification of the modular supervisor without building any product
//! automaton: the modular closed loop's state space is explored implicitly,
//! with successors and predecessors computed from the followers' plants and
//! the modules' transition tables, and states held as one bit each.
//!
//! The state space is [`ModularLoop`]'s (`closed_loop`): a dense numbering
//! of the joint states after placement, one move at a time, with every
//! module's state a function of its members' local plant states — checked,
//! not assumed (79.6 M states for four followers on 4 × 12: 10 MB per bit
//! set).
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
//! (`synth::modular_product`) where that one can be built.

use serde::Serialize;

use super::closed_loop::{JointLoop, LoopError, ModularLoop, Step};
use super::synth::Modules;
use super::team::FormationModel;
use crate::des::{BitSet, StateId};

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

/// Verifies the modular supervisor on the implicit state space (module
/// header; the state space is [`ModularLoop`]'s).
pub fn verify_modular(
    model: &FormationModel,
    modules: &Modules,
) -> Result<ImplicitChecks, LoopError> {
    let lp = ModularLoop::new(model, modules)?;
    let n = model.len();
    let all: Vec<usize> = (0..n).collect();
    let total = lp.num_states();
    let mut reached = BitSet::new(total);
    let mut queue: Vec<u32> = Vec::new();
    let admitted = lp.admitted();
    for &(_, x) in &admitted {
        if reached.insert(x as usize) {
            queue.push(x);
        }
    }
    let mut checks = ImplicitChecks {
        states: 0,
        admitted: admitted.len() as u64,
        controllable: true,
        nonconflicting: true,
        blocking_states: 0,
        safe: true,
        witness: None,
    };
    let mut marked: Vec<u32> = Vec::new();
    let mut loc: Vec<StateId> = Vec::with_capacity(n);
    let mut steps = Vec::new();
    let mut head = 0;
    while head < queue.len() {
        let x = queue[head];
        head += 1;
        lp.locals(x, &mut loc);
        if checks.safe && !model.joint_safe(&all, &loc) {
            checks.safe = false;
            checks.witness.get_or_insert_with(|| lp.describe(x));
        }
        if lp.is_target(x) {
            marked.push(x);
        }
        lp.plant_steps(x, &mut steps);
        for &(step, allowed, y) in &steps {
            if !allowed {
                // A crossing is uncontrollable: refusing it is a
                // controllability failure; a command may be refused.
                if matches!(step, Step::Observe { .. }) && checks.controllable {
                    checks.controllable = false;
                    checks.witness.get_or_insert_with(|| lp.describe(x));
                }
                continue;
            }
            if reached.insert(y as usize) {
                queue.push(y);
            }
        }
    }
    checks.states = queue.len() as u64;
    drop(queue);
    // Backward from the marked states through allowed steps between
    // reached states.
    let mut coreach = BitSet::new(total);
    let mut stack: Vec<u32> = Vec::new();
    for &x in &marked {
        coreach.insert(x as usize);
        stack.push(x);
    }
    let mut pred = Vec::new();
    while let Some(y) = stack.pop() {
        lp.predecessors(y, &mut pred);
        for &(_, x) in &pred {
            let xi = x as usize;
            if reached.contains(xi) && coreach.insert(xi) {
                stack.push(x);
            }
        }
    }
    for x in reached.iter() {
        if !coreach.contains(x) {
            checks.blocking_states += 1;
            if checks.nonconflicting {
                checks.nonconflicting = false;
                checks.witness.get_or_insert_with(|| lp.describe(x as u32));
            }
        }
    }
    Ok(checks)
}
