//! `controller.rs`: a single follower's controller, written from its
//! lowered tables ([`ControllerTables`], docs/controller.md): the
//! partition, the supervisor as tables and the certified vertex velocities,
//! with the three parts of Fig. 22 — the Detector (`locate`, the twin of
//! `Partition::locate`), the Supervisor (a state machine stepped on
//! observations) and the Actuator (the multi-affine field of the commanded
//! controller). The Supervisor's semantics on observations follow
//! `hybrid::simulate` (see the generated `Supervisor` docs).

use quote::quote;

use super::{ACTUATOR, DETECTOR, Items, SUPERVISOR, doc, file, int, one_line, uint};
use crate::lower::{CodegenError, ControllerTables};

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

/// The file `controller.rs` of `t` (module header).
pub fn controller_rs(t: &ControllerTables, source: &GenSource) -> Result<String, CodegenError> {
    let n_events = t.event_names.len();
    let n_states = t.states;
    let n_trans = t.transitions.events.len();
    let n_regions = t.observation_events.len();
    // Sentinels are one past the largest id, so the types must hold them.
    let (event_t, event_b) = uint(n_events);
    let (state_t, _) = uint(n_states.saturating_sub(1));
    let mut items = Items::default();
    let (version, spec_file, spec_name, sup_name) = (
        &source.sctc_version,
        &source.spec_file,
        &source.spec_name,
        &source.supervisor_name,
    );
    items.constant(
        "SCTC_VERSION",
        "The sctc version that generated this file.",
        quote! { &str },
        quote! { #version },
    )?;
    items.constant(
        "SPEC_FILE",
        "The specification file this file was generated from.",
        quote! { &str },
        quote! { #spec_file },
    )?;
    items.constant(
        "SPEC_NAME",
        "The specification's name.",
        quote! { &str },
        quote! { #spec_name },
    )?;
    items.constant(
        "SUPERVISOR_NAME",
        "The supervisor's name.",
        quote! { &str },
        quote! { #sup_name },
    )?;
    // The table bytes are counted as the tables are written and the total
    // goes last; its item is inserted here afterwards.
    let total_at = items.0.len();
    let mut bytes = items.partition(&t.radii, &t.angles)?;

    // Events.
    let nev = int(n_events as u64);
    items.push(quote! {
        #[doc = " A supervisor event: an index into [`EVENT_NAMES`]."]
        pub type Event = #event_t;
    })?;
    items.constant(
        "NUM_EVENTS",
        "Number of supervisor events.",
        quote! { usize },
        {
            let v = int(n_events as u64);
            quote! { #v }
        },
    )?;
    items.constant(
        "NO_EVENT",
        "\"No such event\": the supervisor's alphabet does not contain it, so it does not restrict it.",
        quote! { Event },
        quote! { #nev },
    )?;
    let names = &t.event_names;
    let d = doc("The supervisor's event names, by event.");
    items.push(quote! { #d pub static EVENT_NAMES: [&str; #nev] = [#(#names),*]; })?;
    bytes += items.uint_table(
        "LABEL_EVENTS",
        &format!(
            "The event of each label, in [`Label::ALL`] order. ({} bytes)",
            5 * event_b
        ),
        Some(quote! { Event }),
        &t.label_events,
    )?;
    bytes += items.uint_table(
        "OBSERVATION_EVENTS",
        &format!(
            "The event O[i,j] of each region, by [`Region::index`], or [`NO_EVENT`]. ({} bytes)",
            n_regions * event_b
        ),
        Some(quote! { Event }),
        &t.observation_events,
    )?;
    let leader = int(t.leader_event as u64);
    items.constant(
        "LEADER_WARNING",
        "The leader warning Ob, or [`NO_EVENT`] when the supervisor does not mention it.",
        quote! { Event },
        quote! { #leader },
    )?;

    // Supervisor tables.
    let det = if t.determinised { " determinised" } else { "" };
    let d = doc(&format!(
        "A state of the{det} supervisor `{}` (sctc's state numbering).",
        one_line(sup_name)
    ));
    items.push(quote! { #d pub type State = #state_t; })?;
    items.constant(
        "NUM_STATES",
        "Number of supervisor states.",
        quote! { usize },
        {
            let v = int(n_states as u64);
            quote! { #v }
        },
    )?;
    let initial = int(t.initial as u64);
    items.constant(
        "INITIAL_STATE",
        "The initial state.",
        quote! { State },
        quote! { #initial },
    )?;
    let (toff_t, toff_b) = uint(n_trans);
    bytes += items.uint_table(
        "TRANSITION_OFFSETS",
        &format!(
            "The supervisor's transitions in CSR form: those of state `s` are\n`TRANSITION_OFFSETS[s]..TRANSITION_OFFSETS[s + 1]` in [`TRANSITION_EVENTS`] (sorted) and\n[`TRANSITION_TARGETS`]. ({} bytes)",
            (n_states + 1) * toff_b
        ),
        Some(toff_t),
        &t.transitions.offsets,
    )?;
    bytes += items.uint_table(
        "TRANSITION_EVENTS",
        &format!(
            "The event of each transition. ({} bytes)",
            n_trans * event_b
        ),
        Some(quote! { Event }),
        &t.transitions.events,
    )?;
    bytes += items.uint_table(
        "TRANSITION_TARGETS",
        &format!(
            "The target state of each transition. ({} bytes)",
            n_trans * uint(n_states.saturating_sub(1)).1
        ),
        Some(quote! { State }),
        &t.transitions.targets,
    )?;
    let (eoff_t, eoff_b) = uint(t.enabled.len());
    bytes += items.uint_table(
        "ENABLED_OFFSETS",
        &format!(
            "The controllers the supervisor enables in each state, in CSR form: those of state `s` are\n`ENABLED_OFFSETS[s]..ENABLED_OFFSETS[s + 1]` in [`ENABLED_LABELS`]. ({} bytes)",
            (n_states + 1) * eoff_b
        ),
        Some(eoff_t),
        &t.enabled_offsets,
    )?;
    bytes += items.uint_table(
        "ENABLED_LABELS",
        &format!(
            "The enabled controllers as [`Label::index`] values, in [`Label::ALL`] order; {} states enable more than one. ({} bytes)",
            t.ambiguous,
            t.enabled.len()
        ),
        Some(quote! { u8 }),
        &t.enabled,
    )?;
    bytes += items.vertices(&t.vertices, &one_line(spec_file))?;
    let event_names_bytes: usize = t.event_names.iter().map(String::len).sum();
    let mut head = Items::default();
    head.constant(
        "TABLE_BYTES",
        "Bytes taken by all tables of this file (not counting `EVENT_NAMES`).",
        quote! { usize },
        {
            let v = int(bytes as u64);
            quote! { #v }
        },
    )?;
    items.0.splice(total_at..total_at, head.0);

    items.runtime(DETECTOR)?;
    items.runtime(ACTUATOR)?;
    items.runtime(SUPERVISOR)?;
    items.math()?;

    let rings = t.radii.len() - 1;
    let sectors = t.angles.len() - 1;
    let header = format!(
        "Supervisory controller `{sup}` for the specification `{spec}`.\n\n\
         GENERATED by sctc {ver} from `{file}`. Do not edit: regenerate it from the\n\
         specification instead (`sctc build {file}`).\n\n\
         The three parts of the paper's Fig. 22, in `core` only (usable under\n\
         `#![no_std]`, no allocation, no dependencies):\n\
         - the Detector [`locate`]: which region R[i,j] a relative position is in;\n\
         - the [`Supervisor`]: stepped on each [`Observation`] (a region change\n  \
           O[i,j], the leader warning Ob), it says which controller to run;\n\
         - the Actuator [`velocity`]: the certified multi-affine velocity field of\n  \
           the commanded controller in the current region.\n\n\
         A control step: `let r = locate(x, y)?;` when `r` differs from the last\n\
         region, `supervisor.observe(Observation::Region(r))` (then\n\
         `Observation::LeaderAhead` if the leader is in the region the follower\n\
         moves into next); then, with `Command::Run(label)`, command the velocity\n\
         `velocity(r, label, x, y)`.\n\n\
         The partition has {rings} rings and {sectors} sectors; the supervisor has\n\
         {n_states} states, {n_trans} transitions and {n_events} events; the tables take\n\
         {bytes} bytes (plus {event_names_bytes} bytes of event names).\n\
         `sqrt` and `atan2` are implemented here (module [`math`]) because `core`\n\
         has none: `sqrt` is correctly rounded, `atan2` (fdlibm) is within one ulp.",
        sup = one_line(sup_name),
        spec = one_line(spec_name),
        ver = one_line(version),
        file = one_line(spec_file),
    );
    Ok(file(&header, items))
}
