//! Generated Rust code for a formation: one `no_std` file
//! (`team_controller.rs`) with a module per follower (its partition,
//! Detector, Actuator, its plant's transitions and its own supervisor module
//! S_k), a module per avoidance supervisor S_kl, the move rule's table
//! (`formation::policy::TeamPolicy`, computed by the caller: this module only
//! writes it), and a `Team` that steps them together: every event is
//! broadcast to the modules whose alphabet holds it, and `Team::decide`
//! looks the move up in the rule's table, as the simulator does
//! (docs/formation.md, "Choosing the moves").
//!
//! One file rather than one per follower: the `Team` needs every module's
//! tables, the `math` module is shared, and a flight computer (or a test)
//! compiles it with one `rustc` invocation. The tables, integer widths, the
//! partition, Detector/Actuator and `math` come from `emit::rust`'s
//! emitters, so a follower module answers `locate`/`velocity` exactly as a
//! single-follower `controller.rs` of the same design.
//!
//! Events are numbered team-wide: follower k's events start at
//! `EVENT_BASE[k]`; within a follower, label `l` is `l.index()`, the
//! observation O\[i,j\] of region `r` is `5 + r.index()`, the placement
//! P\[i,j\] is `5 + REGIONS + r.index()`.

use std::fmt::Write as _;

use super::rust::{
    CodegenError, MATH, RUNTIME, emit_partition, escape_doc_brackets, list, lit, str_lit, uint_for,
    vertex_table,
};
use crate::des::Automaton;
use crate::formation::{FormationModel, Modules, Moves, TeamPolicy};
use crate::hybrid::{CertificateTable, Label, Region};

/// The team-wide number of follower k's local event `name` (without the
/// `k.` prefix), if it is one of k's events.
fn local_event(regions: &[Region], local: &str) -> Option<usize> {
    if let Some(l) = Label::from_event_name(local) {
        return Some(Label::ALL.iter().position(|&m| m == l).unwrap());
    }
    let n = regions.len();
    regions.iter().enumerate().find_map(|(k, r)| {
        if local == r.observation_name() {
            Some(5 + k)
        } else if local == format!("P[{},{}]", r.i, r.j) {
            Some(5 + n + k)
        } else {
            None
        }
    })
}

/// CSR transitions: offsets per state, events, targets.
type Csr = (Vec<usize>, Vec<usize>, Vec<usize>);

/// A module's transitions in CSR form over team-wide events, each state's
/// sorted by event.
fn module_csr(
    sup: &Automaton,
    event_of: &dyn Fn(&str) -> Option<usize>,
) -> Result<Csr, CodegenError> {
    let alphabet = sup.alphabet();
    let mut ids = Vec::with_capacity(alphabet.len());
    for (_, ev) in alphabet.iter() {
        ids.push(
            event_of(&ev.name).ok_or_else(|| CodegenError::UnknownEvent {
                event: ev.name.clone(),
            })?,
        );
    }
    let (mut offsets, mut events, mut targets) = (vec![0usize], Vec::new(), Vec::new());
    for x in 0..sup.num_states() as u32 {
        let mut row: Vec<(usize, usize)> = sup
            .edges(x)
            .iter()
            .map(|e| (ids[e.event as usize], e.target as usize))
            .collect();
        row.sort_unstable();
        for (e, t) in row {
            events.push(e);
            targets.push(t);
        }
        offsets.push(events.len());
    }
    Ok((offsets, events, targets))
}

/// Writes a module's state type, initial state, CSR tables and `successor`.
/// `n_events` sizes the event type.
fn emit_module_tables(w: &mut String, sup: &Automaton, n_events: usize, csr: &Csr) {
    let (offsets, events, targets) = csr;
    let n = sup.num_states();
    let (state_t, state_b) = uint_for(n.saturating_sub(1));
    let (toff_t, toff_b) = uint_for(events.len());
    let _ = writeln!(
        w,
        "/// A state of `{name}` (sctc's numbering).\npub type State = {state_t};\n\
         /// Number of states.\npub const NUM_STATES: usize = {n};\n\
         /// The initial state.\npub const INITIAL_STATE: State = {init};\n\
         /// Transitions in CSR form: those of state `s` are `TRANSITION_OFFSETS[s]..TRANSITION_OFFSETS[s + 1]`\n\
         /// in [`TRANSITION_EVENTS`] (sorted, team-wide event numbers) and [`TRANSITION_TARGETS`].\n\
         pub static TRANSITION_OFFSETS: [{toff_t}; {n1}] = [{offs}];\n\
         /// The event of each transition.\npub static TRANSITION_EVENTS: [super::Event; {nt}] = [{evs}];\n\
         /// The target of each transition.\npub static TRANSITION_TARGETS: [State; {nt}] = [{tgs}];\n\
         /// The target of `state` under `event`, if `{name}` has that transition.\n\
         pub fn successor(state: State, event: super::Event) -> Option<State> {{\n\
         let lo = TRANSITION_OFFSETS[state as usize] as usize;\n\
         let hi = TRANSITION_OFFSETS[state as usize + 1] as usize;\n\
         match TRANSITION_EVENTS[lo..hi].binary_search(&event) {{ Ok(k) => Some(TRANSITION_TARGETS[lo + k]), Err(_) => None }}\n\
         }}",
        name = sup.name,
        init = sup.initial()[0],
        n1 = n + 1,
        offs = list(offsets),
        nt = events.len(),
        evs = list(events),
        tgs = list(targets),
    );
    let bytes = (n + 1) * toff_b + events.len() * (state_b + uint_for(n_events).1);
    let _ = writeln!(
        w,
        "/// Bytes of this module's transition tables.\npub const TABLE_BYTES: usize = {bytes};"
    );
}

/// Rust module name of a follower (lower case, unique).
fn module_names(names: &[&str]) -> Vec<String> {
    let lower: Vec<String> = names.iter().map(|n| n.to_lowercase()).collect();
    let unique = lower
        .iter()
        .enumerate()
        .all(|(k, a)| lower[..k].iter().all(|b| b != a));
    lower
        .iter()
        .enumerate()
        .map(|(k, n)| {
            if unique {
                format!("follower_{n}")
            } else {
                format!("follower_{k}_{n}")
            }
        })
        .collect()
}

/// The team controller of `model` with its `modules` (from
/// `formation::synth::modules`) and one certificate table per follower.
pub fn team_controller_rs(
    model: &FormationModel,
    certs: &[CertificateTable],
    modules: &Modules,
    policy: &TeamPolicy,
    formation_name: &str,
    spec_file: &str,
    sctc_version: &str,
) -> Result<String, CodegenError> {
    let fs = &model.formation.followers;
    let n = fs.len();
    let names: Vec<&str> = fs.iter().map(|f| f.name.as_str()).collect();
    let mods = module_names(&names);
    let regions: Vec<Vec<Region>> = fs
        .iter()
        .map(|f| f.design.partition.regions().collect())
        .collect();
    let mut base = vec![0usize];
    for r in &regions {
        base.push(base.last().unwrap() + 5 + 2 * r.len());
    }
    let n_events = base[n];
    let (event_t, _) = uint_for(n_events);
    let event_of = |name: &str| -> Option<usize> {
        names.iter().enumerate().find_map(|(k, f)| {
            let local = name.strip_prefix(f)?.strip_prefix('.')?;
            local_event(&regions[k], local).map(|e| base[k] + e)
        })
    };
    for m in &modules.modules {
        if m.supervisor.initial().is_empty() {
            return Err(CodegenError::EmptySupervisor {
                supervisor: m.supervisor.name.clone(),
            });
        }
        // The broadcast rule relies on each module's alphabet being all of
        // its members' events.
        let expected: usize = m.members.iter().map(|&k| 5 + 2 * regions[k].len()).sum();
        if m.supervisor.alphabet().len() != expected || !m.supervisor.is_language_deterministic() {
            return Err(CodegenError::Internal(format!(
                "module {} is not deterministic over exactly its followers' events",
                m.supervisor.name
            )));
        }
    }
    let one = |s: &str| s.replace(['\n', '\r'], " ");
    let mut o = String::new();
    let w = &mut o;
    let _ = writeln!(
        w,
        "//! Team controller of the formation `{form}`: {n} followers ({names}) and {nm} modules.\n//!\n\
         //! GENERATED by sctc {ver} from `{file}`. Do not edit: regenerate it from the\n\
         //! specification instead (`sctc build {file}`).\n//!\n\
         //! `core` only (usable under `#![no_std]`, no allocation). One module per\n\
         //! follower (its Detector `locate`, Actuator `velocity`, its plant and its own\n\
         //! supervisor module S_k), one per avoidance supervisor S_kl, the move rule's\n\
         //! table, and [`Team`], which broadcasts each event to the modules that share it\n\
         //! and looks the moves up (sctc's docs/formation.md, \"Choosing the moves\").\n//!\n\
         //! A control step: place every follower once, in order ([`Team::place`]); call\n\
         //! [`Team::decide`]; fly each follower with its module's `velocity` under\n\
         //! [`Team::label`]; when follower `k`'s `locate` changes, [`Team::observe`] it and\n\
         //! decide again.",
        form = one(formation_name),
        names = names.join(", "),
        nm = modules.modules.len(),
        ver = one(sctc_version),
        file = one(spec_file),
    );
    let _ = writeln!(
        w,
        "#![allow(dead_code, clippy::approx_constant, clippy::excessive_precision, clippy::unreadable_literal, clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]\n\
         /// The sctc version that generated this file.\npub const SCTC_VERSION: &str = {};\n\
         /// The specification file.\npub const SPEC_FILE: &str = {};\n\
         /// The formation's name.\npub const FORMATION_NAME: &str = {};\n\
         /// Number of followers.\npub const FOLLOWERS: usize = {n};\n\
         /// The followers' names, in priority order.\npub static FOLLOWER_NAMES: [&str; {n}] = [{}];\n\
         /// Whether a command waits until nobody is moving (`moves = one_at_a_time`).\npub const ONE_AT_A_TIME: bool = {};\n\
         /// A team-wide event number.\npub type Event = {event_t};\n\
         /// Number of team-wide events.\npub const NUM_EVENTS: usize = {n_events};\n\
         /// Follower k's events are `EVENT_BASE[k]..EVENT_BASE[k + 1]`: labels, then O[i,j], then P[i,j] by region index.\n\
         pub static EVENT_BASE: [Event; {}] = [{}];",
        str_lit(sctc_version),
        str_lit(spec_file),
        str_lit(formation_name),
        list(names.iter().map(|s| str_lit(s))),
        model.formation.moves == Moves::OneAtATime,
        n + 1,
        list(&base),
    );

    // Follower modules.
    let mut own = vec![usize::MAX; n];
    for (mi, m) in modules.modules.iter().enumerate() {
        if let [k] = m.members[..] {
            own[k] = mi;
        }
    }
    let mut module_paths = Vec::new();
    for m in &modules.modules {
        let csr = module_csr(&m.supervisor, &event_of)?;
        match m.members[..] {
            [k] => {
                let f = &fs[k];
                let p = &f.design.partition;
                let (ring_t, _) = uint_for(p.rings().max(p.sectors()));
                let _ = writeln!(
                    w,
                    "/// Follower `{}` (offset ({}, {}) m in the leader's frame): its partition, Detector, Actuator\n\
                     /// and its supervisor module `{}`.\npub mod {} {{\nuse super::math;",
                    f.name,
                    lit(f.offset[0]),
                    lit(f.offset[1]),
                    m.supervisor.name,
                    mods[k]
                );
                emit_partition(w, p, ring_t);
                let vt = vertex_table(&f.design, &certs[k])?;
                let nv = vt.vertex_values.len();
                let (ctrl_t, _) = uint_for(nv);
                let _ = writeln!(
                    w,
                    "/// Marks a (region, label) without a certified controller.\npub const NO_CONTROLLER: {ctrl_t} = {nv};\n\
                     /// `CONTROLLER_INDEX[r.index()][l.index()]`: the row of [`VERTEX_VELOCITIES`], or [`NO_CONTROLLER`].\n\
                     pub static CONTROLLER_INDEX: [[{ctrl_t}; 5]; {}] = [{}];\n\
                     /// The certified vertex velocities u(v0..v3) (m/s) of each controller.\n\
                     pub static VERTEX_VELOCITIES: [[[f64; 2]; 4]; {nv}] = [{}];",
                    regions[k].len(),
                    list(
                        vt.controller_index
                            .chunks(5)
                            .map(|row| format!("[{}]", list(row.iter().map(|c| c.unwrap_or(nv)))))
                    ),
                    list(vt.vertex_values.iter().map(|u| format!(
                        "[{}]",
                        list(u.iter().map(|v| format!("[{}, {}]", lit(v[0]), lit(v[1]))))
                    ))),
                );
                w.push_str(RUNTIME);
                emit_module_tables(w, &m.supervisor, n_events, &csr);
                emit_plant(w, model.plants[k].automaton());
                w.push_str("}\n");
                module_paths.push(mods[k].clone());
            }
            _ => {
                let member_names: Vec<&str> = m.members.iter().map(|&k| names[k]).collect();
                let path = format!(
                    "avoid_{}",
                    m.members
                        .iter()
                        .map(|&k| mods[k].trim_start_matches("follower_"))
                        .collect::<Vec<_>>()
                        .join("_")
                );
                let _ = writeln!(
                    w,
                    "/// The avoidance supervisor `{}` of {}.\npub mod {path} {{",
                    m.supervisor.name,
                    member_names.join(" and ")
                );
                emit_module_tables(w, &m.supervisor, n_events, &csr);
                w.push_str("}\n");
                module_paths.push(path);
            }
        }
    }

    let nm = modules.modules.len();
    let members_of = |k: usize| -> Vec<usize> {
        (0..nm)
            .filter(|&mi| modules.modules[mi].members.contains(&k))
            .collect()
    };
    let follower_of_event = (0..n)
        .map(|k| format!("e if e < EVENT_BASE[{}] => {k},", k + 1))
        .collect::<String>();
    let shares = (0..n)
        .map(|k| {
            let ms = members_of(k);
            format!("{k} => &[{}],", list(ms))
        })
        .collect::<String>();
    let succ_arms = module_paths
        .iter()
        .enumerate()
        .map(|(mi, p)| {
            format!("{mi} => {p}::successor(state as {p}::State, event).map(|x| x as u32),")
        })
        .collect::<String>();
    let init = list(
        module_paths
            .iter()
            .map(|p| format!("{p}::INITIAL_STATE as u32")),
    );
    let plant_arms = (0..n)
        .map(|k| {
            let p = &mods[k];
            format!(
                "{k} => {p}::plant_successor(state as {p}::PlantState, event).map(|x| x as u32),"
            )
        })
        .collect::<String>();
    let plant_init = list(mods.iter().map(|p| format!("{p}::PLANT_INITIAL as u32")));
    let marked_arms = (0..n)
        .map(|k| format!("{k} => {}::PLANT_MARKED[state as usize],", mods[k]))
        .collect::<String>();
    let entries: Vec<(u64, usize, Label)> = policy.entries().collect();
    let key_t = if policy
        .radix()
        .iter()
        .try_fold(1u64, |a, &r| a.checked_mul(r))
        .is_some_and(|s| s <= u64::from(u32::MAX))
    {
        "u32"
    } else {
        "u64"
    };
    let label_index = |l: Label| Label::ALL.iter().position(|&m| m == l).unwrap_or(0);
    let _ = writeln!(
        w,
        "/// Number of modules (followers' own, then avoidance supervisors).\npub const NUM_MODULES: usize = {nm};\n\
         /// `OWN_MODULE[k]`: follower k's own module.\npub static OWN_MODULE: [usize; {n}] = [{}];\n\
         /// The follower an event belongs to.\npub fn follower_of(event: Event) -> usize {{ match event {{ {follower_of_event} _ => FOLLOWERS }} }}\n\
         /// The modules whose alphabet holds follower k's events.\npub fn modules_of(k: usize) -> &'static [usize] {{ match k {{ {shares} _ => &[] }} }}\n\
         /// Module `m`'s successor of `state` under `event` (its alphabet holds `event`).\n\
         pub fn module_successor(m: usize, state: u32, event: Event) -> Option<u32> {{ match m {{ {succ_arms} _ => None }} }}\n\
         /// Follower k's plant: the successor of its local `state` under its own event `event` (`event - EVENT_BASE[k]`).\n\
         pub fn plant_successor(k: usize, state: u32, event: u16) -> Option<u32> {{ match k {{ {plant_arms} _ => None }} }}\n\
         /// Whether follower k's local `state` is its goal, at rest in ring 1.\n\
         pub fn plant_marked(k: usize, state: u32) -> bool {{ match k {{ {marked_arms} _ => false }} }}\n\
         /// The initial state of every module.\npub const INITIAL_STATES: [u32; NUM_MODULES] = [{init}];\n\
         /// Every follower's plant in its initial state (not placed).\npub const PLANT_INITIAL_STATES: [u32; FOLLOWERS] = [{plant_init}];\n\
         /// The move rule's key of the followers' local plant states is `sum_k state_k * prod_(j<k) POLICY_RADIX[j]`.\n\
         pub static POLICY_RADIX: [u64; FOLLOWERS] = [{}];\n\
         /// The keys of the joint states where the rule commands a move, sorted.\n\
         pub static POLICY_KEYS: [{key_t}; {}] = [{}];\n\
         /// The move at each key: `follower * 8 + label index`.\n\
         pub static POLICY_MOVES: [u8; {}] = [{}];\n\
         /// The most events the rule takes from an admitted placement to the formation.\n\
         pub const POLICY_LONGEST: u32 = {};",
        list(&own),
        list(policy.radix()),
        entries.len(),
        list(entries.iter().map(|e| e.0)),
        entries.len(),
        list(entries.iter().map(|&(_, k, l)| k * 8 + label_index(l))),
        policy.longest,
    );
    w.push_str(TEAM_RUNTIME);
    w.push_str(MATH);
    let o = escape_doc_brackets(&o);
    let file = syn::parse_file(&o).map_err(|e| CodegenError::Internal(e.to_string()))?;
    Ok(prettyplease::unparse(&file))
}

/// The `Team` state machine: independent of the formation's numbers.
const TEAM_RUNTIME: &str = r#"
/// An event some module refused: the event and the module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rejected {
    pub event: Event,
    pub module: usize,
}

/// The modules' states, every follower's plant state and running label.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Team {
    /// Each module's current state.
    pub states: [u32; NUM_MODULES],
    /// Each follower's local plant state (`U`, `R[i,j]`, `T[s>t]`).
    pub locals: [u32; FOLLOWERS],
    /// Each follower's label as `Label::index` (0 is C0, holding).
    pub labels: [u8; FOLLOWERS],
}

impl Default for Team {
    fn default() -> Self {
        Self::new()
    }
}

/// The rule's move for the followers' local states `locals`: (follower,
/// label index), or `None` to wait (or hold, at the formation).
pub fn policy_move(locals: &[u32; FOLLOWERS]) -> Option<(usize, u8)> {
    let mut key: u64 = 0;
    for k in (0..FOLLOWERS).rev() {
        key = key * POLICY_RADIX[k] + locals[k] as u64;
    }
    let k = POLICY_KEYS.binary_search_by(|&x| (x as u64).cmp(&key)).ok()?;
    let m = POLICY_MOVES[k];
    Some(((m / 8) as usize, m % 8))
}

impl Team {
    /// Every module in its initial state, no follower placed, every follower holding.
    pub const fn new() -> Self {
        Team { states: INITIAL_STATES, locals: PLANT_INITIAL_STATES, labels: [0; FOLLOWERS] }
    }

    /// The states after `event`, broadcast to every module that shares it,
    /// or the first module that refuses it.
    pub fn after(&self, event: Event) -> Result<[u32; NUM_MODULES], Rejected> {
        let mut next = self.states;
        for &m in modules_of(follower_of(event)) {
            match module_successor(m, next[m], event) {
                Some(x) => next[m] = x,
                None => return Err(Rejected { event, module: m }),
            }
        }
        Ok(next)
    }

    /// Takes follower `k`'s own event `local` (its number within the
    /// follower): in every module that shares it, and in its plant.
    fn take(&mut self, k: usize, local: u16) -> Result<(), Rejected> {
        let event = EVENT_BASE[k] + local as Event;
        let next = self.after(event)?;
        let Some(x) = plant_successor(k, self.locals[k], local) else {
            return Err(Rejected { event, module: NUM_MODULES + k });
        };
        self.states = next;
        self.locals[k] = x;
        Ok(())
    }

    /// Follower k's running label, as `Label::index` of its module's `Label`.
    pub fn label(&self, k: usize) -> u8 {
        self.labels[k]
    }

    /// Places follower `k` in R[i,j] (`region_index` = its `Region::index`);
    /// the followers are placed once each, in order.
    pub fn place(&mut self, k: usize, region_index: usize) -> Result<(), Rejected> {
        let regions = (EVENT_BASE[k + 1] - EVENT_BASE[k]) as usize / 2 - 2;
        self.take(k, (5 + regions + region_index) as u16)
    }

    /// Follower `k` entered the region with index `region_index`: its
    /// observation, after which it holds (C0) until the next decision.
    pub fn observe(&mut self, k: usize, region_index: usize) -> Result<(), Rejected> {
        self.take(k, (5 + region_index) as u16)?;
        self.labels[k] = 0;
        Ok(())
    }

    /// The move rule: while its table has a move for the followers' local
    /// states, command it (a follower commanded once per call at most).
    /// Returns which followers were commanded. A move the modules refuse
    /// is not taken (it never happens for the rule sctc computed from these
    /// modules).
    pub fn decide(&mut self) -> [bool; FOLLOWERS] {
        let mut commanded = [false; FOLLOWERS];
        while let Some((k, l)) = policy_move(&self.locals) {
            if k >= FOLLOWERS || commanded[k] || self.labels[k] != 0 || self.take(k, l as u16).is_err() {
                break;
            }
            self.labels[k] = l;
            commanded[k] = true;
        }
        commanded
    }

    /// Whether the team is in its formation: every follower at rest in
    /// ring 1 (the rule then holds everyone for ever).
    pub fn in_formation(&self) -> bool {
        (0..FOLLOWERS).all(|k| self.labels[k] == 0 && plant_marked(k, self.locals[k]))
    }

    /// Follower k's local plant state.
    pub fn local(&self, k: usize) -> u32 {
        self.locals[k]
    }

    /// Whether every module enables C0 for follower `k` (holding is allowed).
    pub fn may_hold(&self, k: usize) -> bool {
        self.after(EVENT_BASE[k]).is_ok()
    }
}
"#;

/// Writes a follower's plant as CSR tables over its own event numbers
/// (labels, then O\[i,j\], then P\[i,j\]: the plant's own event ids) and
/// `plant_successor`.
fn emit_plant(w: &mut String, g: &Automaton) {
    let n = g.num_states();
    let (state_t, _) = uint_for(n.saturating_sub(1));
    let (mut offsets, mut events, mut targets) = (vec![0usize], Vec::new(), Vec::new());
    for x in 0..n as u32 {
        let mut row: Vec<(u32, u32)> = g.edges(x).iter().map(|e| (e.event, e.target)).collect();
        row.sort_unstable();
        for (e, t) in row {
            events.push(e as usize);
            targets.push(t as usize);
        }
        offsets.push(events.len());
    }
    let (off_t, _) = uint_for(events.len());
    let marked: Vec<bool> = (0..n as u32).map(|x| g.is_marked(x)).collect();
    let _ = writeln!(
        w,
        "/// A state of this follower's plant (U, R[i,j], T[s>t]; sctc's numbering).\npub type PlantState = {state_t};\n\
         /// The plant's initial state, U (not placed).\npub const PLANT_INITIAL: PlantState = {};\n\
         /// `PLANT_MARKED[s]`: state `s` is the follower's goal, at rest in ring 1.\n\
         pub static PLANT_MARKED: [bool; {n}] = [{}];\n\
         /// The plant's transitions in CSR form over its own event numbers.\n\
         pub static PLANT_OFFSETS: [{off_t}; {}] = [{}];\n\
         /// The event of each plant transition.\npub static PLANT_EVENTS: [u16; {}] = [{}];\n\
         /// The target of each plant transition.\npub static PLANT_TARGETS: [PlantState; {}] = [{}];\n\
         /// The plant's successor of `state` under its own event `event`.\n\
         pub fn plant_successor(state: PlantState, event: u16) -> Option<PlantState> {{\n\
         let lo = PLANT_OFFSETS[state as usize] as usize;\n\
         let hi = PLANT_OFFSETS[state as usize + 1] as usize;\n\
         match PLANT_EVENTS[lo..hi].binary_search(&event) {{ Ok(k) => Some(PLANT_TARGETS[lo + k]), Err(_) => None }}\n\
         }}",
        g.initial()[0],
        list(&marked),
        n + 1,
        list(&offsets),
        events.len(),
        list(&events),
        targets.len(),
        list(&targets),
    );
}
