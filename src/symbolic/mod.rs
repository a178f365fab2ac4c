//! The symbolic engine: supervisory control on binary decision diagrams,
//! with the interface of the explicit one (`des::supcon`,
//! `des::is_controllable`, `des::is_nonblocking`) for a set of plant and
//! requirement automata plus state requirements, so that problems whose
//! product the explicit engine cannot build still fit.
//!
//! - `dd.rs`: the OxiDD manager and the operations the engine uses, counted;
//! - `order.rs`: the static variable order (FORCE);
//! - `system.rs`: the encoding (location bits per component, a relation
//!   per event over its participants only, clustered by participants);
//! - `fixpoint.rs`: chained searches by clusters for sets, breadth-first
//!   ones for layers, supcon, the checks, shortest counterexamples;
//! - `language.rs`: inclusion and equality of the languages of two
//!   compositions, both directions in one search over completed operands;
//! - `supervisor.rs`: what a symbolic supervisor answers (counts, checks,
//!   enabledness, rank, guards) and its export to an explicit automaton.
//!
//! Like `des/`, it does no I/O and knows nothing of partitions or files.

pub mod controller;
pub mod dd;
pub mod fixpoint;
pub mod language;
pub mod order;
pub mod supervisor;
pub mod system;

pub use dd::{DEFAULT_MAX_NODES, DdError, NodeTable, OpCounts, TableNode};
pub use fixpoint::{Controllability, LoopRelation, Nonblocking, Phases, Safety, Search};
pub use language::LanguageComparison;
pub use supervisor::{Guard, SupconStats, Supervisor, Verification};
pub use system::{
    EventGroup, Feedback, Options, OrderChoice, Predicate, Problem, Role, SymbolicError, System,
};

#[cfg(test)]
mod tests;
