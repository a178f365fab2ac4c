//! Discrete-event systems: automata and the algorithms of supervisory
//! control. This module tree knows nothing of partitions, the DSL or files:
//! it takes automata and returns automata or reports.

pub mod automaton;
pub mod random;

pub use automaton::{Alphabet, Automaton, AutomatonBuilder, BitSet, Edge, Event, EventId, StateId};
