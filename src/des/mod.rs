//! Discrete-event systems: automata and the algorithms of supervisory
//! control. This module tree knows nothing of partitions, the DSL or files:
//! it takes automata and returns automata or reports.

pub mod automaton;
pub mod compose;
pub mod control;
pub mod determinize;
pub mod graph;
pub mod guarded;
pub(crate) mod index;
pub mod language;
pub mod limits;
pub mod minimize;
pub mod multi;
pub mod project;
pub mod random;
pub mod reach;

pub use automaton::{
    Alphabet, Automaton, AutomatonBuilder, BitSet, Edge, Event, EventId, StateId, StateLabels,
    StateNames, Subsets, Tuples, codec, restrict,
};
pub use compose::{
    parallel, parallel_all, parallel_all_with, parallel_with, parallel_with_pairs, product,
};
pub use control::{
    Controllability, Counterexample, DesError, Nonblocking, Offender, Supcon, is_controllable,
    is_controllable_with, is_nonblocking, supcon, supcon_with,
};
pub use determinize::{determinize, determinize_with};
pub use language::{Lang, LanguageRelation, Relation, compare, compare_with, included};
pub use limits::{BYTES_PER_STATE, Budget, DEFAULT_MAX_STATES, Limits, fmt_bytes};
pub use minimize::{minimize, minimize_with};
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
