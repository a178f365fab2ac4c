//! A formation's team controller (`V_team_controller.rs`), written from its
//! lowered tables ([`TeamTables`], docs/formation.md): one `no_std` file
//! with a module per follower (its partition, Detector, Actuator, plant and
//! own supervisor module S_k), a module per avoidance supervisor S_kl, the
//! move rule's table, and the `Team` (`runtime/team.rs`) that steps them
//! together: every event is broadcast to the modules whose alphabet holds
//! it, and `Team::decide` looks the move up in the rule's table, as the
//! simulator does.
//!
//! One file rather than one per follower: the `Team` needs every module's
//! tables, the `math` module is shared, and a flight computer (or a test)
//! compiles it with one `rustc` invocation. A follower module answers
//! `locate`/`velocity` exactly as a single-follower `controller.rs` of the
//! same design (the same runtime files).

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::{ACTUATOR, DETECTOR, Items, TEAM, doc, file, int, one_line, uint};
use crate::lower::{CodegenError, Csr, TeamTables};

/// A module's (or a plant's) state type; its conversions to and from the
/// team's `u32` states, written without a cast where none is needed.
struct StateType {
    ty: TokenStream,
    narrow: bool,
}

impl StateType {
    fn of(states: usize) -> StateType {
        let (ty, bytes) = uint(states.saturating_sub(1));
        StateType {
            ty,
            narrow: bytes < 4,
        }
    }

    /// `f(STATE, event)` called with the team's `state: u32`, as `Option<u32>`.
    fn call(&self, path: TokenStream, f: TokenStream) -> TokenStream {
        if self.narrow {
            quote! { #path::#f(#path::State::try_from(state).ok()?, event).map(u32::from) }
        } else {
            quote! { #path::#f(state, event) }
        }
    }
}

/// A CSR transition table (`PREFIX_OFFSETS`, `_EVENTS`, `_TARGETS`) and its
/// lookup `fn_name(state, event)`; returns the tables' bytes.
fn csr(
    items: &mut Items,
    prefix: &str,
    fn_name: &str,
    state_t: TokenStream,
    event_t: TokenStream,
    what: &str,
    c: &Csr,
) -> Result<usize, CodegenError> {
    let (off_t, _) = uint(c.events.len());
    let mut bytes = items.uint_table(
        &format!("{prefix}_OFFSETS"),
        &format!(
            "{what} in CSR form: those of state `s` are `{prefix}_OFFSETS[s]..{prefix}_OFFSETS[s + 1]`\nin [`{prefix}_EVENTS`] (sorted) and [`{prefix}_TARGETS`]."
        ),
        Some(off_t),
        &c.offsets,
    )?;
    bytes += items.uint_table(
        &format!("{prefix}_EVENTS"),
        "The event of each transition.",
        Some(event_t.clone()),
        &c.events,
    )?;
    bytes += items.uint_table(
        &format!("{prefix}_TARGETS"),
        "The target of each transition.",
        Some(state_t.clone()),
        &c.targets,
    )?;
    let (off, evs, tgs, f) = (
        format_ident!("{prefix}_OFFSETS"),
        format_ident!("{prefix}_EVENTS"),
        format_ident!("{prefix}_TARGETS"),
        format_ident!("{fn_name}"),
    );
    let d = doc("The target of `state` under `event`, if there is that transition.");
    items.push(quote! {
        #d
        pub fn #f(state: #state_t, event: #event_t) -> Option<#state_t> {
            let lo = #off[state as usize] as usize;
            let hi = #off[state as usize + 1] as usize;
            match #evs[lo..hi].binary_search(&event) {
                Ok(k) => Some(#tgs[lo + k]),
                Err(_) => None,
            }
        }
    })?;
    Ok(bytes)
}

/// The file of `t` (module header).
pub fn team_controller_rs(
    t: &TeamTables,
    spec_file: &str,
    sctc_version: &str,
) -> Result<String, CodegenError> {
    let n = t.followers.len();
    let nm = t.modules.len();
    let n_events = *t.event_bases.last().expect("the bases end with the count");
    // At least u16, so that a follower's own event numbers (u16) and the
    // labels (u8) convert into it without a cast.
    let (event_t, _) = uint(n_events.max(256));
    let mut items = Items::default();
    let names: Vec<&str> = t.followers.iter().map(|f| f.name.as_str()).collect();
    let (nl, nml) = (int(n as u64), int(nm as u64));
    items.constant(
        "SCTC_VERSION",
        "The sctc version that generated this file.",
        quote! { &str },
        quote! { #sctc_version },
    )?;
    items.constant(
        "SPEC_FILE",
        "The specification file.",
        quote! { &str },
        quote! { #spec_file },
    )?;
    let formation = &t.formation;
    items.constant(
        "FORMATION_NAME",
        "The formation's name.",
        quote! { &str },
        quote! { #formation },
    )?;
    items.constant(
        "FOLLOWERS",
        "Number of followers.",
        quote! { usize },
        quote! { #nl },
    )?;
    let d = doc("The followers' names, in priority order.");
    items.push(quote! { #d pub static FOLLOWER_NAMES: [&str; #nl] = [#(#names),*]; })?;
    let one = t.one_at_a_time;
    items.constant(
        "ONE_AT_A_TIME",
        "Whether a command waits until nobody is moving (`moves = one_at_a_time`).",
        quote! { bool },
        quote! { #one },
    )?;
    items.push(quote! {
        #[doc = " A team-wide event number."]
        pub type Event = #event_t;
    })?;
    let nev = int(n_events as u64);
    items.constant(
        "NUM_EVENTS",
        "Number of team-wide events.",
        quote! { usize },
        quote! { #nev },
    )?;
    items.uint_table(
        "EVENT_BASE",
        "Follower k's events are `EVENT_BASE[k]..EVENT_BASE[k + 1]`: labels, then O[i,j], then P[i,j] by region index.",
        Some(quote! { Event }),
        &t.event_bases,
    )?;

    // Module paths: a follower's own module lives in its follower module.
    let mut paths: Vec<TokenStream> = vec![TokenStream::new(); nm];
    let mut module_items: Vec<Option<Items>> = (0..nm).map(|_| None).collect();
    let mut module_types: Vec<StateType> = Vec::with_capacity(nm);
    for (mi, m) in t.modules.iter().enumerate() {
        let mut mitems = Items::default();
        let st = StateType::of(m.states);
        let ty = st.ty.clone();
        let d = doc(&format!(
            "A state of `{}` (sctc's numbering).",
            one_line(&m.name)
        ));
        mitems.push(quote! { #d pub type State = #ty; })?;
        let (ns, init) = (int(m.states as u64), int(m.initial as u64));
        mitems.constant(
            "NUM_STATES",
            "Number of states.",
            quote! { usize },
            quote! { #ns },
        )?;
        mitems.constant(
            "INITIAL_STATE",
            "The initial state.",
            quote! { State },
            quote! { #init },
        )?;
        let bytes = csr(
            &mut mitems,
            "TRANSITION",
            "successor",
            quote! { State },
            quote! { super::Event },
            "The module's transitions over team-wide events",
            &m.transitions,
        )?;
        let b = int(bytes as u64);
        mitems.constant(
            "TABLE_BYTES",
            "Bytes of this module's transition tables.",
            quote! { usize },
            quote! { #b },
        )?;
        module_types.push(st);
        module_items[mi] = Some(mitems);
    }

    // Follower modules.
    for f in &t.followers {
        let mut fi = Items::default();
        fi.push(quote! { use super::math; })?;
        fi.partition(&f.radii, &f.angles)?;
        fi.vertices(&f.vertices, &one_line(spec_file))?;
        fi.runtime(DETECTOR)?;
        fi.runtime(ACTUATOR)?;
        // Its own module's tables.
        let own = module_items[f.own_module]
            .take()
            .expect("each follower has its own module");
        fi.0.extend(own.0);
        let path = format_ident!("{}", f.module);
        paths[f.own_module] = quote! { #path };
        // Its plant.
        let pst = StateType::of(f.plant_marked.len());
        let pty = pst.ty.clone();
        fi.push(quote! {
            #[doc = " A state of this follower's plant (U, R\\[i,j\\], T\\[s>t\\]; sctc's numbering)."]
            pub type PlantState = #pty;
        })?;
        let pi = int(f.plant_initial as u64);
        fi.constant(
            "PLANT_INITIAL",
            "The plant's initial state, U (not placed).",
            quote! { PlantState },
            quote! { #pi },
        )?;
        let marked = &f.plant_marked;
        let ml = int(marked.len() as u64);
        let d = doc("`PLANT_MARKED[s]`: state `s` is the follower's goal, at rest in ring 1.");
        fi.push(quote! { #d pub static PLANT_MARKED: [bool; #ml] = [#(#marked),*]; })?;
        csr(
            &mut fi,
            "PLANT",
            "plant_successor",
            quote! { PlantState },
            quote! { super::Event },
            "The plant's transitions over its own event numbers (labels, then O[i,j], then P[i,j])",
            &f.plant,
        )?;
        let text = format!(
            "Follower `{}` (offset ({}, {}) m in the leader's frame): its partition, Detector, Actuator,\nits supervisor module `{}` and its plant.",
            one_line(&f.name),
            f.offset[0],
            f.offset[1],
            one_line(&t.modules[f.own_module].name)
        );
        items.module(&f.module, &text, fi)?;
    }
    // Avoidance modules.
    for (mi, m) in t.modules.iter().enumerate() {
        let Some(mitems) = module_items[mi].take() else {
            continue;
        };
        let name = format!(
            "avoid_{}",
            m.members
                .iter()
                .map(|&k| t.followers[k].module.trim_start_matches("follower_"))
                .collect::<Vec<_>>()
                .join("_")
        );
        let members: Vec<&str> = m.members.iter().map(|&k| names[k]).collect();
        let text = format!(
            "The avoidance supervisor `{}` of {}.",
            one_line(&m.name),
            members.join(" and ")
        );
        let ident = format_ident!("{name}");
        paths[mi] = quote! { #ident };
        items.module(&name, &text, mitems)?;
    }

    // The team's lookups.
    items.constant(
        "NUM_MODULES",
        "Number of modules (followers' own, then avoidance supervisors).",
        quote! { usize },
        quote! { #nml },
    )?;
    let own: Vec<usize> = t.followers.iter().map(|f| f.own_module).collect();
    items.uint_table(
        "OWN_MODULE",
        "`OWN_MODULE[k]`: follower k's own module.",
        Some(quote! { usize }),
        &own,
    )?;
    let ks: Vec<_> = (0..n).map(|k| int(k as u64)).collect();
    let next_k: Vec<_> = (1..=n).map(|k| int(k as u64)).collect();
    let d = doc("The follower an event belongs to.");
    items.push(quote! {
        #d
        pub fn follower_of(event: Event) -> usize {
            match event {
                #(e if e < EVENT_BASE[#next_k] => #ks,)*
                _ => FOLLOWERS,
            }
        }
    })?;
    let shares: Vec<TokenStream> = (0..n)
        .map(|k| {
            let ms = (0..nm)
                .filter(|&mi| t.modules[mi].members.contains(&k))
                .map(|mi| int(mi as u64));
            quote! { &[#(#ms),*] }
        })
        .collect();
    let d = doc("The modules whose alphabet holds follower k's events.");
    items.push(quote! {
        #d
        pub fn modules_of(k: usize) -> &'static [usize] {
            match k {
                #(#ks => #shares,)*
                _ => &[],
            }
        }
    })?;
    let ms: Vec<_> = (0..nm).map(|m| int(m as u64)).collect();
    let calls: Vec<TokenStream> = (0..nm)
        .map(|m| module_types[m].call(paths[m].clone(), quote! { successor }))
        .collect();
    let d = doc("Module `m`'s successor of `state` under `event` (its alphabet holds `event`).");
    items.push(quote! {
        #d
        pub fn module_successor(m: usize, state: u32, event: Event) -> Option<u32> {
            match m {
                #(#ms => #calls,)*
                _ => None,
            }
        }
    })?;
    let plant_calls: Vec<TokenStream> = t
        .followers
        .iter()
        .map(|f| {
            let path = format_ident!("{}", f.module);
            let st = StateType::of(f.plant_marked.len());
            if st.narrow {
                quote! { #path::plant_successor(#path::PlantState::try_from(state).ok()?, event).map(u32::from) }
            } else {
                quote! { #path::plant_successor(state, event) }
            }
        })
        .collect();
    let d = doc(
        "Follower k's plant: the successor of its local `state` under its own event `event` (`event - EVENT_BASE[k]`).",
    );
    items.push(quote! {
        #d
        pub fn plant_successor(k: usize, state: u32, event: Event) -> Option<u32> {
            match k {
                #(#ks => #plant_calls,)*
                _ => None,
            }
        }
    })?;
    let marked: Vec<TokenStream> = t
        .followers
        .iter()
        .map(|f| {
            let path = format_ident!("{}", f.module);
            quote! { #path::PLANT_MARKED.get(state as usize).copied().unwrap_or(false) }
        })
        .collect();
    let d = doc("Whether follower k's local `state` is its goal, at rest in ring 1.");
    items.push(quote! {
        #d
        pub fn plant_marked(k: usize, state: u32) -> bool {
            match k {
                #(#ks => #marked,)*
                _ => false,
            }
        }
    })?;
    let inits: Vec<TokenStream> = (0..nm)
        .map(|m| {
            let p = &paths[m];
            if module_types[m].narrow {
                quote! { #p::INITIAL_STATE as u32 }
            } else {
                quote! { #p::INITIAL_STATE }
            }
        })
        .collect();
    let d = doc("The initial state of every module.");
    items.push(quote! { #d pub const INITIAL_STATES: [u32; NUM_MODULES] = [#(#inits),*]; })?;
    let plant_inits: Vec<TokenStream> = t
        .followers
        .iter()
        .map(|f| {
            let p = format_ident!("{}", f.module);
            if StateType::of(f.plant_marked.len()).narrow {
                quote! { #p::PLANT_INITIAL as u32 }
            } else {
                quote! { #p::PLANT_INITIAL }
            }
        })
        .collect();
    let d = doc("Every follower's plant in its initial state (not placed).");
    items.push(
        quote! { #d pub const PLANT_INITIAL_STATES: [u32; FOLLOWERS] = [#(#plant_inits),*]; },
    )?;
    let radix: Vec<_> = t.policy_radix.iter().map(|&r| int(r)).collect();
    let d = doc(
        "The move rule's key of the followers' local plant states is `sum_k state_k * prod_(j<k) POLICY_RADIX[j]`.",
    );
    items.push(quote! { #d pub static POLICY_RADIX: [u64; FOLLOWERS] = [#(#radix),*]; })?;
    let keys: Vec<_> = t.policy_keys.iter().map(|&k| int(k)).collect();
    let kl = int(keys.len() as u64);
    let d = doc(&format!(
        "The keys of the {} joint states where the rule commands a move, sorted.",
        keys.len()
    ));
    items.push(quote! {
        #d
        #[allow(clippy::unreadable_literal)]
        pub static POLICY_KEYS: [u64; #kl] = [#(#keys),*];
    })?;
    items.uint_table(
        "POLICY_MOVES",
        "The move at each key: `follower * 8 + label index`.",
        Some(quote! { u8 }),
        &t.policy_moves,
    )?;
    let longest = int(u64::from(t.policy_longest));
    items.constant(
        "POLICY_LONGEST",
        "The most events the rule takes from an admitted placement to the formation.",
        quote! { u32 },
        quote! { #longest },
    )?;
    items.runtime(TEAM)?;
    items.math()?;

    let header = format!(
        "Team controller of the formation `{form}`: {n} followers ({names}) and {nm} modules.\n\n\
         GENERATED by sctc {ver} from `{file}`. Do not edit: regenerate it from the\n\
         specification instead (`sctc build {file}`).\n\n\
         `core` only (usable under `#![no_std]`, no allocation). One module per\n\
         follower (its Detector `locate`, Actuator `velocity`, its plant and its own\n\
         supervisor module S_k), one per avoidance supervisor S_kl, the move rule's\n\
         table, and [`Team`], which broadcasts each event to the modules that share it\n\
         and looks the moves up (sctc's docs/formation.md, \"Choosing the moves\").\n\n\
         A control step: place every follower once, in order ([`Team::place`]); call\n\
         [`Team::decide`]; fly each follower with its module's `velocity` under\n\
         [`Team::label`]; when follower `k`'s `locate` changes, [`Team::observe`] it and\n\
         decide again. [`Team::in_formation`] says when everyone is in place.",
        form = one_line(&t.formation),
        names = names.join(", "),
        ver = one_line(sctc_version),
        file = one_line(spec_file),
    );
    Ok(file(&header, items))
}
