//! The tables of a single follower's generated controller (`controller.rs`,
//! docs/controller.md): the supervisor as a deterministic state machine
//! over its events, what each event is, the controllers each state enables
//! and the certified vertex velocities.
//!
//! The supervisor is determinised first (subset construction) when it is
//! not deterministic with one initial state, so the generated state machine
//! has a single current state instead of a set. Its events are aligned by
//! name with the plant's — G with the leader warning, the alphabet every
//! plant of the design has — whose typed table ([`PlantEvent`]) says what
//! each is; an event the plant lacks, or whose controllability differs from
//! the plant's, cannot be generated.

use super::{CodegenError, Csr};
use crate::des::{Automaton, determinize};
use crate::hybrid::plant::leader_plant_in;
use crate::hybrid::plant_model::{PlantEvent, event_map};
use crate::hybrid::{CertificateTable, HybridDesign, Label, Region};

/// What one supervisor event is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    Label(Label),
    /// The observation O\[i,j\] of the region with this ring-major index.
    Observation(usize),
    Leader,
}

/// The certified vertex velocities of every feasible (region, label).
#[derive(Clone, Debug, PartialEq)]
pub struct VertexTable {
    /// `controller_index[region * 5 + label]`: the row in `vertex_values`.
    pub controller_index: Vec<Option<usize>>,
    pub vertex_values: Vec<[[f64; 2]; 4]>,
}

impl VertexTable {
    /// The certified vertex velocities of `design`, refusing non-finite ones.
    pub fn of(design: &HybridDesign, certs: &CertificateTable) -> Result<Self, CodegenError> {
        let regions: Vec<Region> = design.partition.regions().collect();
        let mut controller_index = vec![None; regions.len() * 5];
        let mut vertex_values: Vec<[[f64; 2]; 4]> = Vec::new();
        for (k, &r) in regions.iter().enumerate() {
            for (m, l) in Label::ALL.into_iter().enumerate() {
                if let Some(c) = certs.get(r, l).filter(|c| c.feasible) {
                    if c.vertex_values.iter().flatten().any(|v| !v.is_finite()) {
                        return Err(CodegenError::NonFinite {
                            region: r,
                            label: l.event_name(),
                        });
                    }
                    controller_index[k * 5 + m] = Some(vertex_values.len());
                    vertex_values.push(c.vertex_values);
                }
            }
        }
        Ok(VertexTable {
            controller_index,
            vertex_values,
        })
    }
}

/// Everything `controller.rs` holds besides its fixed runtime.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerTables {
    pub radii: Vec<f64>,
    pub angles: Vec<f64>,
    /// The supervisor's event names and kinds, by event id.
    pub event_names: Vec<String>,
    pub event_kinds: Vec<EventKind>,
    /// The event of each label, in [`Label::ALL`] order.
    pub label_events: [usize; 5],
    /// The event O\[i,j\] of each region (ring-major), `event_names.len()`
    /// when the supervisor does not mention it.
    pub observation_events: Vec<usize>,
    /// The leader warning, or `event_names.len()`.
    pub leader_event: usize,
    pub states: usize,
    pub initial: usize,
    /// Whether the supervisor had to be determinised.
    pub determinised: bool,
    pub transitions: Csr,
    /// The labels each state enables (as [`Label::ALL`] positions, in that
    /// order), in CSR form with no targets.
    pub enabled_offsets: Vec<usize>,
    pub enabled: Vec<usize>,
    /// States enabling more than one controller.
    pub ambiguous: usize,
    pub vertices: VertexTable,
}

impl ControllerTables {
    /// The tables of `supervisor` on `design` (module header).
    pub fn of(
        design: &HybridDesign,
        certs: &CertificateTable,
        supervisor: &Automaton,
        supervisor_name: &str,
    ) -> Result<Self, CodegenError> {
        let p = &design.partition;
        if supervisor.initial().is_empty() {
            return Err(CodegenError::EmptySupervisor {
                supervisor: supervisor_name.to_string(),
            });
        }
        let sup = determinize(supervisor);
        // Every event a plant of this design has: G with the warning Ob.
        let plant = leader_plant_in(design, certs, &[]);
        let to_plant = event_map(&sup, &plant.automaton);
        let alphabet = sup.alphabet();
        let mut event_kinds = Vec::with_capacity(alphabet.len());
        for (e, ev) in alphabet.iter() {
            let Some(pe) = to_plant[e as usize] else {
                return Err(CodegenError::UnknownEvent {
                    event: ev.name.clone(),
                });
            };
            let meaning = plant.events[pe as usize];
            let kind = match meaning {
                PlantEvent::Command(l) => EventKind::Label(l),
                PlantEvent::Observe(r) => EventKind::Observation((r.i - 1) * p.sectors() + r.j - 1),
                PlantEvent::LeaderWarning => EventKind::Leader,
                PlantEvent::Place(_) => {
                    return Err(CodegenError::UnknownEvent {
                        event: ev.name.clone(),
                    });
                }
            };
            if ev.controllable != meaning.controllable() {
                let (kind_word, expected, found) = if meaning.controllable() {
                    ("controller label", "controllable", "uncontrollable")
                } else {
                    ("observation", "uncontrollable", "controllable")
                };
                return Err(CodegenError::WrongControllability {
                    event: ev.name.clone(),
                    kind: kind_word,
                    found,
                    expected,
                });
            }
            event_kinds.push(kind);
        }
        let n_events = alphabet.len();
        let mut label_events = [n_events; 5];
        let mut observation_events = vec![n_events; p.rings() * p.sectors()];
        let mut leader_event = n_events;
        for (e, kind) in event_kinds.iter().enumerate() {
            match *kind {
                EventKind::Label(l) => label_events[label_index(l)] = e,
                EventKind::Observation(k) => observation_events[k] = e,
                EventKind::Leader => leader_event = e,
            }
        }
        if let Some(k) = label_events.iter().position(|&e| e == n_events) {
            return Err(CodegenError::MissingLabel {
                label: Label::ALL[k].event_name(),
            });
        }
        let n_states = sup.num_states();
        // The enabled controllers, in the fixed label order (the
        // simulator's order for picking one).
        let mut enabled_offsets = vec![0usize];
        let mut enabled = Vec::new();
        let mut ambiguous = 0usize;
        for x in 0..n_states as u32 {
            let before = enabled.len();
            for (k, &e) in label_events.iter().enumerate() {
                if sup.successor(x, e as u32).is_some() {
                    enabled.push(k);
                }
            }
            if enabled.len() - before > 1 {
                ambiguous += 1;
            }
            enabled_offsets.push(enabled.len());
        }
        let transitions = Csr::of((0..n_states as u32).map(|x| {
            sup.edges(x)
                .iter()
                .map(|ed| (ed.event as usize, ed.target as usize))
                .collect()
        }));
        Ok(ControllerTables {
            radii: p.radii().to_vec(),
            angles: p.angles().to_vec(),
            event_names: alphabet.iter().map(|(_, e)| e.name.clone()).collect(),
            event_kinds,
            label_events,
            observation_events,
            leader_event,
            states: n_states,
            initial: sup.initial()[0] as usize,
            determinised: !supervisor.is_language_deterministic(),
            transitions,
            enabled_offsets,
            enabled,
            ambiguous,
            vertices: VertexTable::of(design, certs)?,
        })
    }
}

/// The label's position in [`Label::ALL`].
pub fn label_index(l: Label) -> usize {
    Label::ALL
        .iter()
        .position(|&m| m == l)
        .expect("every label is in ALL")
}
