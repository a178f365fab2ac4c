//! Packing what the full reader found into an [`Automaton`]: states in
//! increasing libFAUDES index, names, transitions, initial and marked
//! states; and the states a file declares only by their use.

use super::lex::Tok;
use super::native::{Parser, StateDecl};
use crate::des::{Alphabet, Automaton, AutomatonBuilder, EventId, StateId};
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use rustc_hash::FxHashMap;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Declares a state by its use in `TransRel` when the file has no `<States>`.
pub(super) fn implicit_state(
    p: &Parser<'_>,
    t: &Tok,
    states: &mut BTreeMap<u64, StateDecl>,
    by_name: &mut FxHashMap<String, u64>,
) -> Result<u64, Diagnostic> {
    if let Some(d) = t.index() {
        let idx = p.parse_index(t, d)?;
        if !states.contains_key(&idx) {
            p.room_for(t, states.len(), 1)?;
        }
        states.entry(idx).or_insert(StateDecl {
            name: None,
            start: t.start,
            end: t.end,
        });
        return Ok(idx);
    }
    let name = t.string().unwrap_or_default();
    if let Some(&idx) = by_name.get(name) {
        return Ok(idx);
    }
    p.check_symbol(t, name, "state")?;
    p.room_for(t, states.len(), 1)?;
    let idx = states.keys().next_back().map_or(1, |k| k + 1);
    states.insert(
        idx,
        StateDecl {
            name: Some(name.to_string()),
            start: t.start,
            end: t.end,
        },
    );
    by_name.insert(name.to_string(), idx);
    Ok(idx)
}

pub(super) fn state_label(states: &BTreeMap<u64, StateDecl>, idx: u64) -> String {
    match states.get(&idx).and_then(|d| d.name.as_ref()) {
        Some(n) => format!("\"{n}\""),
        None => format!("#{idx}"),
    }
}

/// Packs the parsed parts into an [`Automaton`], numbering states in
/// increasing libFAUDES index.
pub(super) fn build(
    file: &Arc<SourceFile>,
    name: String,
    alphabet: Alphabet,
    states: BTreeMap<u64, StateDecl>,
    trans: &[(u64, EventId, u64)],
    initial: &[u64],
    marked: &[u64],
) -> Result<Automaton, Diagnostic> {
    let any_named = states.values().any(|d| d.name.is_some());
    let dense = states.keys().copied().eq(1..=states.len() as u64);
    let mut b = AutomatonBuilder::new(name);
    *b.alphabet_mut() = alphabet;
    let mut id: FxHashMap<u64, StateId> = FxHashMap::default();
    if !any_named && dense {
        for &idx in states.keys() {
            id.insert(idx, b.add_state());
        }
    } else {
        // Anonymous states keep their libFAUDES index as name, so messages
        // name the number the user sees in the file.
        let mut taken: FxHashMap<String, (usize, usize)> = FxHashMap::default();
        for (&idx, d) in &states {
            let n = d.name.clone().unwrap_or_else(|| idx.to_string());
            if let Some(&(s, e)) = taken.get(&n) {
                return Err(Diagnostic::error(format!(
                    "state name \"{n}\" is also the index of an anonymous state"
                ))
                .at(Span::new(file, d.start, d.end))
                .with_label("this clashes")
                .with_secondary(Span::new(file, s, e), "with this state")
                .with_hint("rename the state so that it is not a number"));
            }
            taken.insert(n.clone(), (d.start, d.end));
            id.insert(idx, b.state(&n));
        }
    }
    // Every index below was checked against the state set when it was read,
    // so the lookups cannot fail.
    for &(x, e, y) in trans {
        b.add_transition(id[&x], e, id[&y]);
    }
    for x in initial {
        b.set_initial(id[x]);
    }
    for x in marked {
        b.set_marked(id[x]);
    }
    Ok(b.build())
}
