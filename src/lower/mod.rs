//! Lowering: from the checked model to the finished data an emitter
//! formats. Every decision about generated code is taken here — which
//! supervisor state machine (determinised), what each of its events is
//! (aligned with the plant's typed events, never read from a name), which
//! controllers each state enables, which integer widths the tables need,
//! the team's event numbering and move-rule table — so that `emit::rust`
//! only writes items.
//!
//! ```text
//!   design + certificates + supervisor ──controller──▶ ControllerTables ──emit::rust──▶ controller.rs
//!   formation + modules + move rule ─────team───────▶ TeamTables ───────emit::rust──▶ V_team_controller.rs
//! ```

pub mod controller;
pub mod team;

pub use controller::{ControllerTables, EventKind, VertexTable};
pub use team::{FollowerTables, ModuleTables, TeamTables};

use crate::diagnostics::Diagnostic;
use crate::hybrid::Region;

/// Why no controller code can be generated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CodegenError {
    #[error(
        "the supervisor `{supervisor}` has no initial state (its language is empty), so there is no controller to generate"
    )]
    EmptySupervisor { supervisor: String },
    #[error(
        "the supervisor's event `{event}` is none of the plant's: a controller label (C0, Cr_plus, Cr_minus, Ctheta_plus, Ctheta_minus), an observation O[i,j] of a region of the partition, or the leader warning Ob"
    )]
    UnknownEvent { event: String },
    #[error("the supervisor's event `{event}` is {found}, but the plant's {kind} is {expected}")]
    WrongControllability {
        event: String,
        kind: &'static str,
        found: &'static str,
        expected: &'static str,
    },
    #[error(
        "the supervisor does not mention the controller label `{label}`, so it does not restrict it, and the generated code has no plant model to decide when `{label}` is possible"
    )]
    MissingLabel { label: &'static str },
    #[error(
        "the vertex velocity of {label} in {region} is not a finite number; the certificate table is broken"
    )]
    NonFinite { region: Region, label: &'static str },
    #[error("the generated code does not parse, which is a bug in sctc: {0}")]
    Internal(String),
}

impl CodegenError {
    /// The error as a diagnostic without a location; the caller adds the
    /// span of the supervisor's declaration.
    pub fn to_diagnostic(&self) -> Diagnostic {
        let hint = match self {
            CodegenError::EmptySupervisor { .. } => {
                "the synthesis removed every state; see the supcon report for why"
            }
            CodegenError::MissingLabel { .. } => {
                "generate from the supervisor composed with the plant (supcon's result), or add the label to the supervisor's alphabet"
            }
            CodegenError::Internal(_) => "please report this with the input that caused it",
            _ => "controller code is generated only for supervisors over the plant's events",
        };
        Diagnostic::error(self.to_string()).with_hint(hint)
    }
}

/// The smallest unsigned integer type that holds every value up to `max`,
/// and its size in bytes.
pub fn uint_for(max: usize) -> (&'static str, usize) {
    if max <= u8::MAX as usize {
        ("u8", 1)
    } else if max <= u16::MAX as usize {
        ("u16", 2)
    } else {
        ("u32", 4)
    }
}

/// A table in CSR form: the entries of row `x` are
/// `offsets[x]..offsets[x + 1]` in `events` (sorted) and `targets`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Csr {
    pub offsets: Vec<usize>,
    pub events: Vec<usize>,
    pub targets: Vec<usize>,
}

impl Csr {
    /// The rows of `rows` (each `(event, target)`), each sorted by event.
    pub fn of(rows: impl IntoIterator<Item = Vec<(usize, usize)>>) -> Csr {
        let mut c = Csr {
            offsets: vec![0],
            ..Csr::default()
        };
        for mut row in rows {
            row.sort_unstable();
            for (e, t) in row {
                c.events.push(e);
                c.targets.push(t);
            }
            c.offsets.push(c.events.len());
        }
        c
    }

    pub fn rows(&self) -> usize {
        self.offsets.len() - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_types_are_the_smallest_that_hold_the_values() {
        assert_eq!(uint_for(0), ("u8", 1));
        assert_eq!(uint_for(255), ("u8", 1));
        assert_eq!(uint_for(256), ("u16", 2));
        assert_eq!(uint_for(65535), ("u16", 2));
        assert_eq!(uint_for(65536), ("u32", 4));
    }

    #[test]
    fn csr_rows_are_sorted_by_event() {
        let c = Csr::of([vec![(3, 0), (1, 2)], vec![], vec![(0, 1)]]);
        assert_eq!(c.offsets, [0, 2, 2, 3]);
        assert_eq!(c.events, [1, 3, 0]);
        assert_eq!(c.targets, [2, 0, 1]);
        assert_eq!(c.rows(), 3);
    }
}
