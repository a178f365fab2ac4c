//! An automaton as a transition table: one shape for `sctc show` (text,
//! JSON, CSV), `report.json` and `report.html`. Rows come in the
//! automaton's transition order (by source state, then event, then target).

use crate::des::Automaton;
use serde::Serialize;
use std::fmt::Write as _;

/// A state of the table.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StateRow {
    pub name: String,
    pub initial: bool,
    pub marked: bool,
}

/// One transition, by names.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TransitionRow {
    pub source: String,
    pub event: String,
    pub controllable: bool,
    pub target: String,
}

/// Every state and transition of an automaton.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TransitionTable {
    pub name: String,
    pub states: Vec<StateRow>,
    pub transitions: Vec<TransitionRow>,
}

impl TransitionTable {
    pub fn of(a: &Automaton) -> Self {
        let initial: std::collections::BTreeSet<u32> = a.initial().iter().copied().collect();
        TransitionTable {
            name: a.name.clone(),
            states: (0..a.num_states() as u32)
                .map(|x| StateRow {
                    name: a.state_name(x),
                    initial: initial.contains(&x),
                    marked: a.is_marked(x),
                })
                .collect(),
            transitions: a
                .transitions()
                .map(|(x, e, y)| TransitionRow {
                    source: a.state_name(x),
                    event: a.alphabet().name(e).to_string(),
                    controllable: a.alphabet().is_controllable(e),
                    target: a.state_name(y),
                })
                .collect(),
        }
    }

    /// Aligned columns for a terminal; `→` marks initial states, `*` marked ones.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let initial: Vec<&str> = self
            .states
            .iter()
            .filter(|s| s.initial)
            .map(|s| s.name.as_str())
            .collect();
        let marked: Vec<&str> = self
            .states
            .iter()
            .filter(|s| s.marked)
            .map(|s| s.name.as_str())
            .collect();
        let _ = writeln!(
            out,
            "{}: {} states, {} transitions\ninitial: {}\nmarked: {}",
            self.name,
            self.states.len(),
            self.transitions.len(),
            initial.join(", "),
            marked.join(", ")
        );
        let w_src = self
            .transitions
            .iter()
            .map(|t| t.source.chars().count())
            .chain([6])
            .max()
            .unwrap_or(6);
        let w_ev = self
            .transitions
            .iter()
            .map(|t| t.event.chars().count() + 2)
            .chain([5])
            .max()
            .unwrap_or(5);
        let _ = writeln!(out, "{:<w_src$}  {:<w_ev$}  target", "source", "event");
        for t in &self.transitions {
            // Uncontrollable events carry a `!`, as in libFAUDES listings.
            let ev = if t.controllable {
                t.event.clone()
            } else {
                format!("{} !", t.event)
            };
            let _ = writeln!(out, "{:<w_src$}  {:<w_ev$}  {}", t.source, ev, t.target);
        }
        out.push_str("(! = uncontrollable)\n");
        out
    }

    /// RFC 4180 CSV: `source,event,controllable,target`.
    pub fn to_csv(&self) -> String {
        let field = |s: &str| {
            if s.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", s.replace('"', "\"\""))
            } else {
                s.to_string()
            }
        };
        let mut out = String::from("source,event,controllable,target\n");
        for t in &self.transitions {
            let _ = writeln!(
                out,
                "{},{},{},{}",
                field(&t.source),
                field(&t.event),
                t.controllable,
                field(&t.target)
            );
        }
        out
    }
}
