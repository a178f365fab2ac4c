//! Lowering a symbolic supervisor to the data of a guard-form controller
//! (`emit::rust::guard` only formats it): the components' transition tables,
//! which follow the events, and per controllable event the condition under
//! which the supervisor enables it, as one shared table of decision-diagram
//! nodes over the components' location bits.
//!
//! The controller's state is the tuple of component locations, so it never
//! holds the closed loop's state set: its size is the components' tables
//! plus the guards' nodes.

use super::dd::NodeTable;
use super::supervisor::Supervisor;
use crate::des::{EventId, StateId};

/// Marks "no transition" and "not in the alphabet" in the tables.
pub const NONE: u32 = u32::MAX;

/// One component's tables.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ComponentTable {
    pub name: String,
    pub states: u32,
    pub initial: StateId,
    /// `local[e]`: the component's index of union event e, or `NONE`.
    pub local: Vec<u32>,
    /// Local events of the component.
    pub locals: u32,
    /// `next[x * locals + l]`: the target of local event l at state x, or `NONE`.
    pub next: Vec<u32>,
}

/// A node of a guard: if bit `shift` of component `component`'s location is
/// 1 then `hi` else `lo`; ids 0 and 1 are false and true, node k ≥ 2 is
/// `nodes[k - 2]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GuardNode {
    pub component: u16,
    pub shift: u8,
    pub lo: u32,
    pub hi: u32,
}

/// A guard-form controller, ready to format.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GuardController {
    pub name: String,
    pub events: Vec<String>,
    pub controllable: Vec<bool>,
    pub components: Vec<ComponentTable>,
    pub nodes: Vec<GuardNode>,
    /// Per union event: the root of its guard (1, true, for an
    /// uncontrollable event, which a supervisor never disables).
    pub guards: Vec<u32>,
}

/// Why a supervisor cannot be lowered.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LowerError {
    #[error("the supervisor `{0}` is empty: there is no controller to generate")]
    Empty(String),
    #[error(
        "the controller would need {0} components; the generated tables index them with 16 bits"
    )]
    TooManyComponents(usize),
    #[error(transparent)]
    Dd(#[from] super::dd::DdError),
}

impl Supervisor<'_> {
    /// The guard-form controller of this supervisor (see the module header).
    pub fn lower(&self, name: &str) -> Result<GuardController, LowerError> {
        if self.is_empty() {
            return Err(LowerError::Empty(name.to_string()));
        }
        let s = self.system;
        if s.components.len() > usize::from(u16::MAX) {
            return Err(LowerError::TooManyComponents(s.components.len()));
        }
        let guards = self.guards()?;
        let table: NodeTable = self.guard_table(&guards);
        let vars = s.table_vars();
        let nodes = table
            .nodes
            .iter()
            .map(|n| {
                let (component, shift) =
                    vars[n.var as usize].expect("guards are over current bits");
                GuardNode {
                    component: component as u16,
                    shift: shift as u8,
                    lo: n.lo,
                    hi: n.hi,
                }
            })
            .collect();
        let mut roots = vec![1u32; s.alphabet.len()];
        for (g, &r) in guards.iter().zip(&table.roots) {
            roots[g.event as usize] = r;
        }
        let components = s
            .components
            .iter()
            .enumerate()
            .map(|(c, (_, a))| {
                let locals = a.alphabet().len() as u32;
                let mut next = vec![NONE; a.num_states() * locals as usize];
                for (x, e, y) in a.transitions() {
                    next[x as usize * locals as usize + e as usize] = y;
                }
                ComponentTable {
                    name: a.name.clone(),
                    states: a.num_states() as u32,
                    initial: a.initial()[0],
                    local: s.local[c].clone(),
                    locals,
                    next,
                }
            })
            .collect();
        Ok(GuardController {
            name: name.to_string(),
            events: s.alphabet.iter().map(|(_, e)| e.name.clone()).collect(),
            controllable: (0..s.alphabet.len() as EventId)
                .map(|e| s.alphabet.is_controllable(e))
                .collect(),
            components,
            nodes,
            guards: roots,
        })
    }
}
