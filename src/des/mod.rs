//! Discrete-event systems: automata and the algorithms of supervisory
//! control. This module tree knows nothing of partitions, the DSL or files:
//! it takes automata and returns automata or reports.

pub mod automaton;
pub mod compose;
pub mod control;
pub mod determinize;
pub mod graph;
pub mod language;
pub mod minimize;
pub mod multi;
pub mod random;
pub mod reach;

pub use automaton::{
    Alphabet, Automaton, AutomatonBuilder, BitSet, Edge, Event, EventId, StateId, restrict,
};
pub use compose::{parallel, parallel_all, parallel_with_pairs, product};
pub use control::{
    Controllability, Counterexample, DesError, Nonblocking, Offender, Supcon, is_controllable,
    is_nonblocking, supcon,
};
pub use determinize::determinize;
pub use language::{Lang, LanguageRelation, Relation, compare, included};
pub use minimize::minimize;
pub use reach::{accessible, coaccessible, trim};

/// An event string as text: its events separated by spaces, `ε` when empty.
pub fn show_string(s: &[String]) -> String {
    if s.is_empty() {
        "ε".to_string()
    } else {
        s.join(" ")
    }
}

#[cfg(test)]
mod tests;
