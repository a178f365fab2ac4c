//! Generated Rust controller code: one self-contained, `no_std`-compatible
//! module (`controller.rs`) that a flight computer compiles in, holding the
//! partition, the supervisor as tables and the certified vertex velocities,
//! with the three parts of Fig. 22: the Detector (`locate`, the twin of
//! [`Partition::locate`]), the Supervisor (a state machine stepped on
//! observations) and the Actuator (the multi-affine field of the commanded
//! controller). `docs/controller.md` describes the generated API.
//!
//! What the generated module guarantees:
//! - it uses only `core` (no allocation, no dependencies). `f64::sqrt` and
//!   `f64::atan2` live in `std`, so the module carries its own `math`:
//!   `sqrt` and `hypot` from the division-free inverse-square-root Newton
//!   iteration, corrected with exactly computed residuals (`sqrt` correctly
//!   rounded, `hypot` within one ulp), `atan`/`atan2` ported from fdlibm
//!   (Sun's freely distributable implementation, error below one ulp); the
//!   tests compare them with `std` and drive the generated code through the
//!   simulator's integrator to the same trajectory within 1e-9 m;
//! - `velocity` evaluates the field with the same formulas and in the same
//!   order as `hybrid::RegionGeom::interpolate`, so the only differences to
//!   the simulator are the last-ulp differences of `sqrt`/`atan2`;
//! - tables are `static` CSR arrays with the smallest unsigned integer type
//!   that holds their values, chosen per table;
//! - the output is formatted with `prettyplease` and depends only on its
//!   inputs (byte-identical for the same input).
//!
//! The supervisor is determinised first (subset construction) when it is not
//! deterministic with one initial state, so the generated state machine has a
//! single current state instead of a set. Its semantics on observations
//! follow `hybrid::simulate` (see the generated `Supervisor` docs): a region
//! change O\[i,j\] is taken after the pending command (it is the outcome of
//! the controller that was running), the leader warning `Ob` in the current
//! state (it arrives with the region's O\[i,j\], before the controller acts).
//!
//! [`Partition::locate`]: crate::hybrid::Partition::locate

use std::collections::BTreeMap;
use std::fmt::Write as _;

use crate::des::{Automaton, determinize};
use crate::diagnostics::Diagnostic;
use crate::hybrid::plant::OB;
use crate::hybrid::{CertificateTable, HybridDesign, Label, Region};

/// Where the generated code comes from; it is written into the header and
/// into constants of the generated module.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GenSource {
    /// The specification file, as the user named it (e.g. `specs/formation.sct`).
    pub spec_file: String,
    /// The specification's name inside the file.
    pub spec_name: String,
    /// The name of the supervisor the code implements.
    pub supervisor_name: String,
    /// The sctc version that generated the code (`env!("CARGO_PKG_VERSION")`).
    pub sctc_version: String,
}

/// Why no controller code can be generated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CodegenError {
    #[error(
        "the supervisor `{supervisor}` has no initial state (its language is empty), so there is no controller to generate"
    )]
    EmptySupervisor { supervisor: String },
    #[error(
        "the supervisor's event `{event}` is neither a controller label (C0, Cr_plus, Cr_minus, Ctheta_plus, Ctheta_minus), an observation O[i,j] of a region of the partition, nor the leader warning Ob"
    )]
    UnknownEvent { event: String },
    #[error(
        "the supervisor's event `{event}` is {found}, but a {kind} must be {expected} (the project's event conventions)"
    )]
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

/// The smallest unsigned integer type that holds every value up to `max`.
pub(crate) fn uint_for(max: usize) -> (&'static str, usize) {
    if max <= u8::MAX as usize {
        ("u8", 1)
    } else if max <= u16::MAX as usize {
        ("u16", 2)
    } else {
        ("u32", 4)
    }
}

/// A float literal that reads back to the same bits (`{:?}` prints the
/// shortest round-trip form and always has a `.` or an exponent).
pub(crate) fn lit(x: f64) -> String {
    format!("{x:?}")
}

pub(crate) fn list<T: ToString>(items: impl IntoIterator<Item = T>) -> String {
    items
        .into_iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The label's variant name in the generated `Label` enum.
pub(crate) fn variant(label: Label) -> &'static str {
    match label {
        Label::C0 => "C0",
        Label::RPlus => "CrPlus",
        Label::RMinus => "CrMinus",
        Label::ThetaPlus => "CthetaPlus",
        Label::ThetaMinus => "CthetaMinus",
    }
}

/// A string literal for the generated code (Rust's escapes).
pub(crate) fn str_lit(s: &str) -> String {
    format!("{s:?}")
}

/// What one supervisor event is, by the project's naming conventions.
enum EventKind {
    Label(Label),
    Observation(usize),
    Leader,
}

/// Generates `controller.rs` for `design` under `supervisor` (see the module
/// header). `certs` must be the certificate table of `design`; only feasible
/// certificates are put into the vertex velocity table.
pub fn controller_rs(
    design: &HybridDesign,
    certs: &CertificateTable,
    supervisor: &Automaton,
    source: &GenSource,
) -> Result<String, CodegenError> {
    let p = &design.partition;
    if supervisor.initial().is_empty() {
        return Err(CodegenError::EmptySupervisor {
            supervisor: source.supervisor_name.clone(),
        });
    }
    let sup = determinize(supervisor);
    let regions: Vec<Region> = p.regions().collect();
    let region_index: BTreeMap<String, usize> = regions
        .iter()
        .enumerate()
        .map(|(k, r)| (r.observation_name(), k))
        .collect();

    // Classify the supervisor's events.
    let alphabet = sup.alphabet();
    let mut kinds = Vec::with_capacity(alphabet.len());
    for (_, ev) in alphabet.iter() {
        let kind = if let Some(l) = Label::from_event_name(&ev.name) {
            EventKind::Label(l)
        } else if let Some(&k) = region_index.get(&ev.name) {
            EventKind::Observation(k)
        } else if ev.name == OB {
            EventKind::Leader
        } else {
            return Err(CodegenError::UnknownEvent {
                event: ev.name.clone(),
            });
        };
        let should_be_controllable = matches!(kind, EventKind::Label(_));
        if ev.controllable != should_be_controllable {
            let (kind_word, expected, found) = if should_be_controllable {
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
        kinds.push(kind);
    }
    for l in Label::ALL {
        if alphabet.get(l.event_name()).is_none() {
            return Err(CodegenError::MissingLabel {
                label: l.event_name(),
            });
        }
    }

    let n_events = alphabet.len();
    let n_states = sup.num_states();
    let n_trans = sup.num_transitions();
    let n_regions = regions.len();
    // Sentinels are one past the largest id, so the types must hold them.
    let (event_t, event_b) = uint_for(n_events);
    let (state_t, state_b) = uint_for(n_states.saturating_sub(1));
    let (toff_t, toff_b) = uint_for(n_trans);
    let (ring_t, _) = uint_for(p.rings().max(p.sectors()));

    // The enabled-controllable-event table, in the fixed label order (the
    // simulator's order for picking a controller).
    let mut enabled_offsets = vec![0usize];
    let mut enabled = Vec::new();
    let mut ambiguous = 0usize;
    for x in 0..n_states as u32 {
        let before = enabled.len();
        for (k, l) in Label::ALL.into_iter().enumerate() {
            let e = alphabet.get(l.event_name()).expect("checked above");
            if sup.successor(x, e).is_some() {
                enabled.push(k);
            }
        }
        if enabled.len() - before > 1 {
            ambiguous += 1;
        }
        enabled_offsets.push(enabled.len());
    }
    let (eoff_t, eoff_b) = uint_for(enabled.len());

    let VertexTable {
        controller_index,
        vertex_values,
    } = vertex_table(design, certs)?;
    let (ctrl_t, ctrl_b) = uint_for(vertex_values.len());

    let mut label_events = [0usize; 5];
    let mut observation_events = vec![n_events; n_regions];
    let mut leader_event = n_events;
    for (e, kind) in kinds.iter().enumerate() {
        match *kind {
            EventKind::Label(l) => {
                label_events[Label::ALL.iter().position(|&m| m == l).unwrap()] = e
            }
            EventKind::Observation(k) => observation_events[k] = e,
            EventKind::Leader => leader_event = e,
        }
    }

    let mut trans_offsets = vec![0usize];
    let mut trans_events = Vec::with_capacity(n_trans);
    let mut trans_targets = Vec::with_capacity(n_trans);
    for x in 0..n_states as u32 {
        for ed in sup.edges(x) {
            trans_events.push(ed.event as usize);
            trans_targets.push(ed.target as usize);
        }
        trans_offsets.push(trans_events.len());
    }

    // Table sizes, for the docs and for `TABLE_BYTES`.
    let sizes = [
        ("RADII", (p.rings() + 1) * 8),
        ("ANGLES", (p.sectors() + 1) * 8),
        ("LABEL_EVENTS", 5 * event_b),
        ("OBSERVATION_EVENTS", n_regions * event_b),
        ("TRANSITION_OFFSETS", (n_states + 1) * toff_b),
        ("TRANSITION_EVENTS", n_trans * event_b),
        ("TRANSITION_TARGETS", n_trans * state_b),
        ("ENABLED_OFFSETS", (n_states + 1) * eoff_b),
        ("ENABLED_LABELS", enabled.len()),
        ("CONTROLLER_INDEX", n_regions * 5 * ctrl_b),
        ("VERTEX_VELOCITIES", vertex_values.len() * 64),
    ];
    let size = |name: &str| sizes.iter().find(|s| s.0 == name).unwrap().1;
    let table_bytes: usize = sizes.iter().map(|s| s.1).sum();
    let event_names_bytes: usize = alphabet.iter().map(|(_, e)| e.name.len()).sum();

    let initial = sup.initial()[0];
    // Names go into doc comments; a line break there would end the comment.
    let one_line = |s: &str| s.replace(['\n', '\r'], " ");
    let (sup_name, spec_name, spec_file, version) = (
        one_line(&source.supervisor_name),
        one_line(&source.spec_name),
        one_line(&source.spec_file),
        one_line(&source.sctc_version),
    );
    let mut o = String::new();
    let w = &mut o;
    // Header.
    let _ = writeln!(
        w,
        "//! Supervisory controller `{sup}` for the specification `{spec}`.\n//!\n\
         //! GENERATED by sctc {ver} from `{file}`. Do not edit: regenerate it from the\n\
         //! specification instead (`sctc build {file}`).\n//!\n\
         //! The three parts of the paper's Fig. 22, in `core` only (usable under\n\
         //! `#![no_std]`, no allocation, no dependencies):\n\
         //! - the Detector [`locate`]: which region R[i,j] a relative position is in;\n\
         //! - the [`Supervisor`]: stepped on each [`Observation`] (a region change\n\
         //!   O[i,j], the leader warning Ob), it says which controller to run;\n\
         //! - the Actuator [`velocity`]: the certified multi-affine velocity field of\n\
         //!   the commanded controller in the current region.\n//!\n\
         //! A control step: `let r = locate(x, y)?;` when `r` differs from the last\n\
         //! region, `supervisor.observe(Observation::Region(r))` (then\n\
         //! `Observation::LeaderAhead` if the leader is in the region the follower\n\
         //! moves into next); then, with `Command::Run(label)`, command the velocity\n\
         //! `velocity(r, label, x, y)`.\n//!\n\
         //! The partition has {rings} rings and {sectors} sectors; the supervisor has\n\
         //! {n_states} states, {n_trans} transitions and {n_events} events; the tables take\n\
         //! {table_bytes} bytes (plus {event_names_bytes} bytes of event names).\n\
         //! `sqrt` and `atan2` are implemented here (module [`math`]) because `core`\n\
         //! has none: `sqrt` is correctly rounded, `atan2` (fdlibm) is within one ulp.",
        sup = sup_name,
        spec = spec_name,
        ver = version,
        file = spec_file,
        rings = p.rings(),
        sectors = p.sectors(),
    );
    let _ = writeln!(
        w,
        "#![allow(dead_code, clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]"
    );
    let _ = writeln!(
        w,
        "/// The sctc version that generated this file.\npub const SCTC_VERSION: &str = {};\n\
         /// The specification file this file was generated from.\npub const SPEC_FILE: &str = {};\n\
         /// The specification's name.\npub const SPEC_NAME: &str = {};\n\
         /// The supervisor's name.\npub const SUPERVISOR_NAME: &str = {};",
        str_lit(&source.sctc_version),
        str_lit(&source.spec_file),
        str_lit(&source.spec_name),
        str_lit(&source.supervisor_name),
    );
    let _ = writeln!(
        w,
        "/// Bytes taken by all tables of this file (not counting `EVENT_NAMES`).\n\
         pub const TABLE_BYTES: usize = {table_bytes};"
    );

    emit_partition(w, p, ring_t);

    // Events.
    let _ = writeln!(
        w,
        "/// A supervisor event: an index into [`EVENT_NAMES`].\npub type Event = {event_t};\n\
         /// Number of supervisor events.\npub const NUM_EVENTS: usize = {n_events};\n\
         /// \"No such event\": the supervisor's alphabet does not contain it, so it does not restrict it.\n\
         pub const NO_EVENT: Event = {n_events};\n\
         /// The supervisor's event names, by event.\n\
         pub static EVENT_NAMES: [&str; {n_events}] = [{}];\n\
         /// The event of each label, in [`Label::ALL`] order. ({} bytes)\n\
         pub static LABEL_EVENTS: [Event; 5] = [{}];\n\
         /// The event O[i,j] of each region, by [`Region::index`], or [`NO_EVENT`]. ({} bytes)\n\
         pub static OBSERVATION_EVENTS: [Event; {n_regions}] = [{}];\n\
         /// The leader warning Ob, or [`NO_EVENT`] when the supervisor does not mention it.\n\
         pub const LEADER_WARNING: Event = {leader_event};",
        list(alphabet.iter().map(|(_, e)| str_lit(&e.name))),
        size("LABEL_EVENTS"),
        list(label_events),
        size("OBSERVATION_EVENTS"),
        list(&observation_events),
    );

    // Supervisor tables.
    let _ = writeln!(
        w,
        "/// A state of the{det} supervisor `{sup_name}` (sctc's state numbering).\npub type State = {state_t};\n\
         /// Number of supervisor states.\npub const NUM_STATES: usize = {n_states};\n\
         /// The initial state.\npub const INITIAL_STATE: State = {initial};\n\
         /// The supervisor's transitions in CSR form: those of state `s` are\n\
         /// `TRANSITION_OFFSETS[s]..TRANSITION_OFFSETS[s + 1]` in [`TRANSITION_EVENTS`] (sorted) and\n\
         /// [`TRANSITION_TARGETS`]. ({} bytes)\n\
         pub static TRANSITION_OFFSETS: [{toff_t}; {}] = [{}];\n\
         /// The event of each transition. ({} bytes)\n\
         pub static TRANSITION_EVENTS: [Event; {n_trans}] = [{}];\n\
         /// The target state of each transition. ({} bytes)\n\
         pub static TRANSITION_TARGETS: [State; {n_trans}] = [{}];\n\
         /// The controllers the supervisor enables in each state, in CSR form: those of state `s` are\n\
         /// `ENABLED_OFFSETS[s]..ENABLED_OFFSETS[s + 1]` in [`ENABLED_LABELS`]. ({} bytes)\n\
         pub static ENABLED_OFFSETS: [{eoff_t}; {}] = [{}];\n\
         /// The enabled controllers as [`Label::index`] values, in [`Label::ALL`] order; {ambiguous} states enable more than one. ({} bytes)\n\
         pub static ENABLED_LABELS: [u8; {}] = [{}];",
        size("TRANSITION_OFFSETS"),
        n_states + 1,
        list(&trans_offsets),
        size("TRANSITION_EVENTS"),
        list(&trans_events),
        size("TRANSITION_TARGETS"),
        list(&trans_targets),
        size("ENABLED_OFFSETS"),
        n_states + 1,
        list(&enabled_offsets),
        size("ENABLED_LABELS"),
        enabled.len(),
        list(&enabled),
        det = if supervisor.is_language_deterministic() {
            ""
        } else {
            " determinised"
        },
    );

    // Vertex velocities.
    let _ = writeln!(
        w,
        "/// Marks a (region, label) without a certified controller in [`CONTROLLER_INDEX`].\n\
         pub const NO_CONTROLLER: {ctrl_t} = {};\n\
         /// For region `r` and label `l`, `CONTROLLER_INDEX[r.index()][l.index()]` is the row of\n\
         /// [`VERTEX_VELOCITIES`] holding its certified controller, or [`NO_CONTROLLER`]. ({} bytes)\n\
         pub static CONTROLLER_INDEX: [[{ctrl_t}; 5]; {}] = [{}];\n\
         /// The vertex velocities u(v0), u(v1), u(v2), u(v3) (m/s, Cartesian) of each controller\n\
         /// of `{spec_file}` that sctc certified (Theorems 1–2), at v0 = (r_i, θ_j), v1 = (r_{{i+1}}, θ_j), v2 = (r_i, θ_{{j+1}}), v3 = (r_{{i+1}}, θ_{{j+1}}). ({} bytes)\n\
         pub static VERTEX_VELOCITIES: [[[f64; 2]; 4]; {}] = [{}];",
        vertex_values.len(),
        size("CONTROLLER_INDEX"),
        n_regions,
        list(controller_index.chunks(5).map(|row| format!(
            "[{}]",
            list(row.iter().map(|c| c.unwrap_or(vertex_values.len())))
        ))),
        size("VERTEX_VELOCITIES"),
        vertex_values.len(),
        list(vertex_values.iter().map(|u| {
            format!(
                "[{}]",
                list(u.iter().map(|v| format!("[{}, {}]", lit(v[0]), lit(v[1]))))
            )
        })),
    );

    o.push_str(RUNTIME);
    o.push_str(SUPERVISOR_RUNTIME);
    o.push_str(MATH);
    let o = escape_doc_brackets(&o);
    let file = syn::parse_file(&o).map_err(|e| CodegenError::Internal(e.to_string()))?;
    Ok(prettyplease::unparse(&file))
}

/// The vertex velocity table of every feasible (region, label).
pub(crate) struct VertexTable {
    /// `controller_index[region * 5 + label]`: the row in `vertex_values`.
    pub controller_index: Vec<Option<usize>>,
    pub vertex_values: Vec<[[f64; 2]; 4]>,
}

/// The certified vertex velocities of `design`, refusing non-finite ones.
pub(crate) fn vertex_table(
    design: &HybridDesign,
    certs: &CertificateTable,
) -> Result<VertexTable, CodegenError> {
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

/// The partition's constants, `Region` and `Label` (shared with
/// `emit::team_rust`); `ring_t` is the integer type of ring and sector.
pub(crate) fn emit_partition(w: &mut String, p: &crate::hybrid::Partition, ring_t: &str) {
    // Partition.
    let _ = writeln!(
        w,
        "/// Number of rings (n_r − 1); ring 1 is the innermost.\npub const RINGS: usize = {};\n\
         /// Number of sectors (n_θ − 1), anticlockwise from the positive x axis.\npub const SECTORS: usize = {};\n\
         /// Number of regions, RINGS × SECTORS.\npub const REGIONS: usize = {};\n\
         /// The radii r_1 = 0 < … < r_{{n_r}} = R_m in metres: ring i is [RADII[i−1], RADII[i]]. ({} bytes)\n\
         pub static RADII: [f64; {}] = [{}];\n\
         /// The angles θ_1 = 0 < … < θ_{{n_θ}} = 2π in radians: sector j is [ANGLES[j−1], ANGLES[j]]. ({} bytes)\n\
         pub static ANGLES: [f64; {}] = [{}];",
        p.rings(),
        p.sectors(),
        p.rings() * p.sectors(),
        (p.rings() + 1) * 8,
        p.rings() + 1,
        list(p.radii().iter().map(|&x| lit(x))),
        (p.sectors() + 1) * 8,
        p.sectors() + 1,
        list(p.angles().iter().map(|&x| lit(x))),
    );
    let _ = writeln!(
        w,
        "/// A region R[i,j]: 1-based ring `i` (1 innermost) and sector `j`.\n\
         #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]\n\
         pub struct Region {{ pub i: {ring_t}, pub j: {ring_t} }}\n\
         impl Region {{\n\
         /// The region's index in ring-major order (R[1,1] is 0, R[1,2] is 1, …), as the tables use it.\n\
         pub const fn index(self) -> usize {{ (self.i as usize - 1) * SECTORS + (self.j as usize - 1) }}\n\
         /// Whether the region is one of the partition's (1 ≤ i ≤ RINGS, 1 ≤ j ≤ SECTORS).\n\
         pub const fn is_valid(self) -> bool {{ self.i >= 1 && self.j >= 1 && self.i as usize <= RINGS && self.j as usize <= SECTORS }}\n\
         }}"
    );
    let _ = writeln!(
        w,
        "/// The controller labels: the invariant controller C0 and the exit controllers C_r^+, C_r^−, C_θ^+, C_θ^−.\n\
         #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]\n\
         pub enum Label {{ {} }}\n\
         impl Label {{\n\
         /// Every label, in the fixed order the tables use (and in which a command is picked when a supervisor enables several).\n\
         pub const ALL: [Label; 5] = [{}];\n\
         /// The label's event name.\n\
         pub const fn name(self) -> &'static str {{ match self {{ {} }} }}\n\
         /// The label's position in [`Label::ALL`].\n\
         pub const fn index(self) -> usize {{ self as usize }}\n\
         }}",
        list(Label::ALL.map(variant)),
        list(Label::ALL.map(|l| format!("Label::{}", variant(l)))),
        list(Label::ALL.map(|l| format!("Label::{} => {}", variant(l), str_lit(l.event_name())))),
    );
}

/// Escapes the brackets of the paper's notation (R\[i,j\], O\[i,j\],
/// RADII\[i−1\]) in doc comments, which rustdoc would otherwise take for
/// broken intra-doc links. Brackets inside code spans and those of real
/// links, written `` [`Item`] ``, are kept.
pub(crate) fn escape_doc_brackets(code: &str) -> String {
    let mut out = String::with_capacity(code.len() + code.len() / 50);
    for line in code.split_inclusive('\n') {
        let trimmed = line.trim_start();
        if !(trimmed.starts_with("///") || trimmed.starts_with("//!")) {
            out.push_str(line);
            continue;
        }
        let chars: Vec<char> = line.chars().collect();
        let mut in_code = false;
        let mut in_link = false;
        for (k, &c) in chars.iter().enumerate() {
            match c {
                '`' => in_code = !in_code,
                '[' if !in_code && chars.get(k + 1) == Some(&'`') => in_link = true,
                ']' if !in_code && in_link => in_link = false,
                '[' | ']' if !in_code => out.push('\\'),
                _ => {}
            }
            out.push(c);
        }
    }
    out
}

/// The code that does not depend on the design: the Detector and the
/// Actuator (shared with `emit::team_rust`).
pub(crate) const RUNTIME: &str = r#"
/// The Detector: the region that contains (x, y), or `None` outside the
/// control horizon (or for a non-finite point). Rings and sectors are
/// half-open, [r_i, r_{i+1}) and [θ_j, θ_{j+1}), except that the outer circle
/// belongs to the last ring; the origin is in R[1,1]. The same rule as sctc's
/// `Partition::locate`.
pub fn locate(x: f64, y: f64) -> Option<Region> {
    if !(x.is_finite() && y.is_finite()) {
        return None;
    }
    let r = math::hypot(x, y);
    if r > RADII[RINGS] {
        return None;
    }
    let theta = math::angle_0_2pi(x, y);
    let i = RADII[1..RINGS].partition_point(|&ri| ri <= r) + 1;
    let j = ANGLES[1..SECTORS].partition_point(|&tj| tj <= theta) + 1;
    Some(Region { i: i as _, j: j as _ })
}

/// The certified vertex velocities of `label` in `region`, or `None` when
/// sctc certified no such controller there.
pub fn vertex_velocities(region: Region, label: Label) -> Option<&'static [[f64; 2]; 4]> {
    if !region.is_valid() {
        return None;
    }
    let k = CONTROLLER_INDEX[region.index()][label.index()];
    if k == NO_CONTROLLER {
        None
    } else {
        Some(&VERTEX_VELOCITIES[k as usize])
    }
}

/// The Actuator: the velocity (m/s) that controller `label` commands at
/// (x, y) in `region`, the multi-affine interpolation in (r, θ)
/// (1−λ_θ)(1−λ_r)u(v0) + (1−λ_θ)λ_r u(v1) + λ_θ(1−λ_r)u(v2) + λ_θλ_r u(v3) with
/// λ_r = (r − r_i)/(r_{i+1} − r_i), λ_θ = (θ − θ_j)/(θ_{j+1} − θ_j), θ measured
/// continuously across the sector, both clamped to [0, 1] (a point slightly
/// outside the region gets the field of the nearest region point). At the
/// origin λ_θ is 0 in sectors whose middle lies below π and 1 in the others,
/// sctc's convention (`RegionGeom::lambdas`). `None` when no such controller
/// is certified.
pub fn velocity(region: Region, label: Label, x: f64, y: f64) -> Option<[f64; 2]> {
    let u = vertex_velocities(region, label)?;
    let (i, j) = (region.i as usize, region.j as usize);
    let (r_lo, r_hi) = (RADII[i - 1], RADII[i]);
    let (theta_lo, theta_hi) = (ANGLES[j - 1], ANGLES[j]);
    let width = theta_hi - theta_lo;
    let mid = theta_lo + width / 2.0;
    let lr = ((math::hypot(x, y) - r_lo) / (r_hi - r_lo)).clamp(0.0, 1.0);
    let lt = if x == 0.0 && y == 0.0 {
        if mid < core::f64::consts::PI { 0.0 } else { 1.0 }
    } else {
        let theta = mid + math::wrap_pi(math::atan2(y, x) - mid);
        ((theta - theta_lo) / width).clamp(0.0, 1.0)
    };
    let w = [(1.0 - lt) * (1.0 - lr), (1.0 - lt) * lr, lt * (1.0 - lr), lt * lr];
    let mut out = [0.0; 2];
    for k in 0..4 {
        out[0] += w[k] * u[k][0];
        out[1] += w[k] * u[k][1];
    }
    Some(out)
}

"#;

/// The supervisor's lookups and state machine.
const SUPERVISOR_RUNTIME: &str = r#"
/// The target of `state` under `event`, if the supervisor has that transition.
pub fn successor(state: State, event: Event) -> Option<State> {
    let lo = TRANSITION_OFFSETS[state as usize] as usize;
    let hi = TRANSITION_OFFSETS[state as usize + 1] as usize;
    match TRANSITION_EVENTS[lo..hi].binary_search(&event) {
        Ok(k) => Some(TRANSITION_TARGETS[lo + k]),
        Err(_) => None,
    }
}

/// The controllers the supervisor enables in `state`, as [`Label::index`] values.
pub fn enabled_labels(state: State) -> &'static [u8] {
    let lo = ENABLED_OFFSETS[state as usize] as usize;
    let hi = ENABLED_OFFSETS[state as usize + 1] as usize;
    &ENABLED_LABELS[lo..hi]
}

/// The name of a supervisor event.
pub fn event_name(event: Event) -> Option<&'static str> {
    EVENT_NAMES.get(event as usize).copied()
}

/// What the Detector tells the supervisor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Observation {
    /// The follower entered this region: the event O[i,j].
    Region(Region),
    /// The leader is in the region the follower would enter next: the event Ob.
    LeaderAhead,
}

impl Observation {
    /// The observation's supervisor event, or [`NO_EVENT`] when the supervisor does not mention it.
    pub fn event(self) -> Event {
        match self {
            Observation::Region(r) => {
                if r.is_valid() { OBSERVATION_EVENTS[r.index()] } else { NO_EVENT }
            }
            Observation::LeaderAhead => LEADER_WARNING,
        }
    }
}

/// What the supervisor tells the Actuator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Command {
    /// Run this controller.
    Run(Label),
    /// No controller is enabled until a further observation arrives (after
    /// O[i,j] of a region whose inward neighbour holds the leader, the
    /// supervisor waits for Ob).
    Wait,
}

/// An observation the supervisor cannot take in its current state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rejected {
    pub state: State,
    pub observation: Observation,
}

/// The supervisor as a state machine over observations.
///
/// A region change O[i,j] is the outcome of the controller that was
/// running, so `observe` first takes the pending command's event (when a
/// controller is commanded) and then O[i,j]. The leader warning Ob arrives
/// together with the O[i,j] of the region it concerns, before any
/// controller acts there, so it is taken in the current state. An
/// observation the supervisor does not mention is not restricted by it:
/// O[i,j] then only completes the pending command, Ob changes nothing. This
/// is how sctc's simulator steps a supervisor. Call `observe` once per
/// region change, not on every reading.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Supervisor {
    state: State,
}

impl Default for Supervisor {
    fn default() -> Self {
        Supervisor::new()
    }
}

impl Supervisor {
    /// The supervisor in its initial state, before the first observation.
    pub const fn new() -> Self {
        Supervisor { state: INITIAL_STATE }
    }

    /// The current state.
    pub const fn state(&self) -> State {
        self.state
    }

    /// The command in the current state: the first enabled controller in
    /// [`Label::ALL`] order, or [`Command::Wait`].
    pub fn command(&self) -> Command {
        match enabled_labels(self.state).first() {
            Some(&k) => Command::Run(Label::ALL[k as usize]),
            None => Command::Wait,
        }
    }

    /// The state after the pending command, or the current one when there is none.
    fn after_command(&self) -> State {
        match self.command() {
            Command::Run(label) => {
                successor(self.state, LABEL_EVENTS[label.index()]).unwrap_or(self.state)
            }
            Command::Wait => self.state,
        }
    }

    /// Steps on an observation (see the type's docs) and returns the new
    /// command. A region outside the partition is rejected.
    pub fn observe(&mut self, observation: Observation) -> Result<Command, Rejected> {
        let from = match observation {
            Observation::Region(r) => {
                if !r.is_valid() {
                    return Err(Rejected { state: self.state, observation });
                }
                self.after_command()
            }
            Observation::LeaderAhead => self.state,
        };
        let event = observation.event();
        if event == NO_EVENT {
            self.state = from;
            return Ok(self.command());
        }
        match successor(from, event) {
            Some(next) => {
                self.state = next;
                Ok(self.command())
            }
            None => Err(Rejected { state: self.state, observation }),
        }
    }
}
"#;

/// `sqrt`, `hypot`, `atan` and `atan2` for `core`, where `f64` has none.
pub(crate) const MATH: &str = r#"
/// Elementary functions `core` lacks. `sqrt` and `hypot` start from the
/// division-free inverse square root iteration and correct the result with
/// residuals computed exactly by Dekker's product; `sqrt` is then correctly
/// rounded, `hypot` within one ulp. `atan` and
/// `atan2` are fdlibm's (Sun Microsystems, "Permission to use, copy, modify,
/// and distribute this software is freely granted, provided that this notice
/// is preserved."), with an error below one ulp.
pub mod math {
    use core::f64::consts::{PI, TAU};

    /// a − c², computed with a single rounding.
    fn residual(a: f64, c: f64) -> f64 {
        let p = c * c;
        let s = 134217729.0 * c;
        let hi = s - (s - c);
        let lo = c - hi;
        let e = ((hi * hi - p) + 2.0 * hi * lo) + lo * lo;
        (a - p) - e
    }

    /// 2^e for −1022 ≤ e ≤ 1023.
    const fn pow2(e: i32) -> f64 {
        f64::from_bits(((1023 + e) as u64) << 52)
    }

    /// 1/√a to about one ulp for a normal positive `a`: the bit-level guess
    /// of the "fast inverse square root" and four Newton steps, which need
    /// no division (the relative error goes 3.4e-2, 1.7e-3, 4.4e-6, 2.9e-11,
    /// then rounding).
    fn rsqrt(a: f64) -> f64 {
        let mut y = f64::from_bits(0x5fe6_eb50_c7b5_37a9 - (a.to_bits() >> 1));
        for _ in 0..4 {
            y *= 1.5 - 0.5 * a * y * y;
        }
        y
    }

    /// The square root, correctly rounded: `a` is scaled by an even power of
    /// two into the range where the residuals cannot under- or overflow,
    /// √a is approximated by a·rsqrt(a) and one Newton correction, and of
    /// that value and its two neighbours the one with the nearest square wins.
    pub fn sqrt(a: f64) -> f64 {
        if !(a > 0.0) || a == f64::INFINITY {
            return if a == 0.0 || a == f64::INFINITY { a } else { f64::NAN };
        }
        let (a, scale) = if a < pow2(-900) {
            (a * pow2(1000), pow2(-500))
        } else if a > pow2(900) {
            (a * pow2(-1000), pow2(500))
        } else {
            (a, 1.0)
        };
        let y = rsqrt(a);
        let r = a * y;
        let r = r + residual(a, r) * (0.5 * y);
        let mut best = r;
        let mut best_residual = residual(a, r).abs();
        for c in [f64::from_bits(r.to_bits() - 1), f64::from_bits(r.to_bits() + 1)] {
            let e = residual(a, c).abs();
            if e < best_residual {
                best = c;
                best_residual = e;
            }
        }
        best * scale
    }

    /// x² as an unevaluated sum hi + lo (Dekker's exact product).
    fn square(x: f64) -> (f64, f64) {
        let p = x * x;
        let s = 134217729.0 * x;
        let hi = s - (s - x);
        let lo = x - hi;
        (p, ((hi * hi - p) + 2.0 * hi * lo) + lo * lo)
    }

    /// √(x² + y²), nearly correctly rounded (within one ulp; in the tests
    /// never more than one ulp from `std`): the sum of squares is formed
    /// exactly as a double-double hi + lo and √hi is corrected by one
    /// Newton step on the exact residual hi − r² plus lo.
    pub fn hypot(x: f64, y: f64) -> f64 {
        let (px, ex) = square(x);
        let (py, ey) = square(y);
        let s = px + py;
        let b = s - px;
        let err = (px - (s - b)) + (py - b) + ex + ey;
        let hi = s + err;
        let lo = err - (hi - s);
        if hi == 0.0 {
            return 0.0;
        }
        if hi < pow2(-900) || hi > pow2(900) {
            // Far outside any control horizon; exactness matters less than range.
            return sqrt(hi);
        }
        let inv = rsqrt(hi);
        let r = hi * inv;
        r + (residual(hi, r) + lo) * (0.5 * inv)
    }

    /// `x` modulo 2π in [0, 2π). For |x| < 4π, which covers every angle
    /// difference this module forms, it is bit for bit what
    /// `f64::rem_euclid(x, TAU)` computes: the remainder `x ∓ 2π` is exact
    /// there by Sterbenz's lemma, as `%` is. It avoids `%`, which compiles to
    /// a call of `fmod` that a bare-metal target may not link. Further out a
    /// multiple of 2π is removed first, with rounding.
    pub fn rem_tau(x: f64) -> f64 {
        if !x.is_finite() {
            return f64::NAN;
        }
        let mut r = x;
        if !(r.abs() < 2.0 * TAU) {
            r -= ((r / TAU) as i64 as f64) * TAU;
        }
        if r >= TAU {
            r -= TAU;
        } else if r <= -TAU {
            r += TAU;
        }
        if r < 0.0 { r + TAU } else { r }
    }

    /// `x` wrapped into (−π, π]. Kept out of line: inlined into a whole
    /// control step (locate, observe, velocity) its branches made the step
    /// about 85 instead of 62 ns in sctc's benchmark, with the parts timing
    /// the same either way.
    #[inline(never)]
    pub fn wrap_pi(x: f64) -> f64 {
        let mut y = rem_tau(x);
        if y > PI {
            y -= TAU;
        }
        y
    }

    /// The polar angle of (x, y) in [0, 2π); the origin has angle 0, whatever
    /// the signs of its zero coordinates.
    pub fn angle_0_2pi(x: f64, y: f64) -> f64 {
        if x == 0.0 && y == 0.0 {
            return 0.0;
        }
        let t = atan2(y, x);
        let t = if t < 0.0 { t + TAU } else { t };
        if t >= TAU { 0.0 } else { t }
    }

    const ATAN_HI: [f64; 4] = [
        4.63647609000806093515e-01,
        7.85398163397448278999e-01,
        9.82793723247329054082e-01,
        1.57079632679489655800e+00,
    ];
    const ATAN_LO: [f64; 4] = [
        2.26987774529616870924e-17,
        3.06161699786838301793e-17,
        1.39033110312309984516e-17,
        6.12323399573676603587e-17,
    ];
    const AT: [f64; 11] = [
        3.33333333333329318027e-01,
        -1.99999999998764832476e-01,
        1.42857142725034663711e-01,
        -1.11111104054623557880e-01,
        9.09088713343650656196e-02,
        -7.69187620504482999495e-02,
        6.66107313738753120669e-02,
        -5.83357013379057348645e-02,
        4.97687799461593236017e-02,
        -3.65315727442169155270e-02,
        1.62858201153657823623e-02,
    ];
    const PI_LO: f64 = 1.2246467991473531772e-16;

    /// The arc tangent (fdlibm's `atan`).
    pub fn atan(x: f64) -> f64 {
        let ix = ((x.to_bits() >> 32) as u32) & 0x7fff_ffff;
        let negative = x.to_bits() >> 63 != 0;
        if ix >= 0x4410_0000 {
            if x.is_nan() {
                return x;
            }
            let z = ATAN_HI[3] + ATAN_LO[3];
            return if negative { -z } else { z };
        }
        let (id, x) = if ix < 0x3fdc_0000 {
            if ix < 0x3e40_0000 {
                return x;
            }
            (None, x)
        } else {
            let x = x.abs();
            if ix < 0x3ff3_0000 {
                if ix < 0x3fe6_0000 {
                    (Some(0), (2.0 * x - 1.0) / (2.0 + x))
                } else {
                    (Some(1), (x - 1.0) / (x + 1.0))
                }
            } else if ix < 0x4003_8000 {
                (Some(2), (x - 1.5) / (1.0 + 1.5 * x))
            } else {
                (Some(3), -1.0 / x)
            }
        };
        let z = x * x;
        let w = z * z;
        let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
        let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
        match id {
            None => x - x * (s1 + s2),
            Some(id) => {
                let z = ATAN_HI[id] - ((x * (s1 + s2) - ATAN_LO[id]) - x);
                if negative { -z } else { z }
            }
        }
    }

    /// The angle of (x, y) in [−π, π] (fdlibm's `atan2`).
    pub fn atan2(y: f64, x: f64) -> f64 {
        if x.is_nan() || y.is_nan() {
            return x + y;
        }
        if x == 1.0 {
            return atan(y);
        }
        let (xb, yb) = (x.to_bits(), y.to_bits());
        let m = ((yb >> 63) | ((xb >> 62) & 2)) as u32;
        let ix = ((xb >> 32) as u32) & 0x7fff_ffff;
        let iy = ((yb >> 32) as u32) & 0x7fff_ffff;
        let (lx, ly) = (xb as u32, yb as u32);
        if (iy | ly) == 0 {
            return match m {
                0 | 1 => y,
                2 => PI,
                _ => -PI,
            };
        }
        if (ix | lx) == 0 {
            return if m & 1 != 0 { -PI / 2.0 } else { PI / 2.0 };
        }
        if ix == 0x7ff0_0000 {
            return if iy == 0x7ff0_0000 {
                match m {
                    0 => PI / 4.0,
                    1 => -PI / 4.0,
                    2 => 3.0 * PI / 4.0,
                    _ => -3.0 * PI / 4.0,
                }
            } else {
                match m {
                    0 => 0.0,
                    1 => -0.0,
                    2 => PI,
                    _ => -PI,
                }
            };
        }
        if ix + (64 << 20) < iy || iy == 0x7ff0_0000 {
            return if m & 1 != 0 { -PI / 2.0 } else { PI / 2.0 };
        }
        let z = if m & 2 != 0 && iy + (64 << 20) < ix {
            0.0
        } else {
            atan((y / x).abs())
        };
        match m {
            0 => z,
            1 => -z,
            2 => PI - (z - PI_LO),
            _ => (z - PI_LO) - PI,
        }
    }
}
"#;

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
    fn doc_brackets_are_escaped_outside_code_and_links() {
        let check = |input: &str, expected: &str| assert_eq!(escape_doc_brackets(input), expected);
        check("/// R[i,j]\n", "/// R\\[i,j\\]\n");
        check(
            "//! see [`Supervisor`] in R[1,1]\n",
            "//! see [`Supervisor`] in R\\[1,1\\]\n",
        );
        check(
            "/// `A[s]..A[s + 1]` stays\n",
            "/// `A[s]..A[s + 1]` stays\n",
        );
        check("let a = [1, 2];\n", "let a = [1, 2];\n");
    }

    #[test]
    fn floats_are_written_so_that_they_read_back_exactly() {
        for x in [0.0, -0.0, 1.0, 0.1, 1e-17, -2.5e300, std::f64::consts::PI] {
            let text = lit(x);
            assert!(text.contains('.') || text.contains('e'), "{text}");
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), x.to_bits());
        }
    }
}
