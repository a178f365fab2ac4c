//! The `.gen` writer: the native format with `ftype="System"`, one element
//! per line, states in index order and transitions sorted by source, event
//! and target (the order of the CSR rows, so nothing is re-sorted), so
//! equal automata give equal text. Names and numbers are appended to one
//! buffer without a `String` each.

use super::is_faudes_symbol;
use super::lex::escape;
use crate::des::{Automaton, StateId};
use rustc_hash::FxHashMap;
use std::fmt::Write as _;

/// Quotes `s` when libFAUDES would not read it back as the same name: when
/// it is empty, does not start with a letter, contains white space, or is
/// one of the words libFAUDES reads as numbers.
fn token(s: &str) -> String {
    let mut out = String::new();
    push_token(&mut out, s);
    out
}

/// [`token`] appended to `out`, without an allocation for the common name
/// that needs neither quotes nor escapes.
fn push_token(out: &mut String, s: &str) {
    let quoted = needs_quotes(s);
    if quoted {
        out.push('"');
    }
    if needs_escapes(s) {
        out.push_str(&escape(s));
    } else {
        out.push_str(s);
    }
    if quoted {
        out.push('"');
    }
}

fn needs_quotes(s: &str) -> bool {
    s.is_empty()
        || !s.as_bytes()[0].is_ascii_alphabetic()
        || (s.bytes().any(|b| b <= b' ' || b >= 0x80) && s.chars().any(char::is_whitespace))
        || matches!(s, "inf" | "true" | "True" | "false" | "False")
}

fn needs_escapes(s: &str) -> bool {
    s.bytes().any(|b| matches!(b, b'<' | b'>' | b'&' | b'"'))
}

/// Appends the decimal digits of `v`.
fn push_u32(out: &mut String, mut v: u32) {
    let mut buf = [0u8; 10];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    // Digits are ASCII.
    out.push_str(std::str::from_utf8(&buf[i..]).unwrap_or_default());
}

/// How the writer refers to the states of one automaton: by name or by
/// libFAUDES index (1-based). Names are checked for quotes and escapes once
/// each, not at every reference: a product's transitions name two states
/// each, and the checks were a third of writing it.
struct StateRefs<'a> {
    a: &'a Automaton,
    named: bool,
    /// Every name is written as it is (no quotes, no escapes).
    plain: bool,
    /// The names' mean length, for reserving the output.
    mean_len: usize,
}

impl<'a> StateRefs<'a> {
    fn new(a: &'a Automaton, named: bool) -> Self {
        let (mut plain, mut total) = (true, 0usize);
        if named {
            for x in 0..a.num_states() as StateId {
                let name = a.given_state_name(x).unwrap_or_default();
                plain &= !needs_quotes(name) && !needs_escapes(name);
                total += name.len();
            }
        }
        let n = a.num_states().max(1);
        let mean_len = if named {
            total / n
        } else {
            n.ilog10() as usize + 1
        };
        StateRefs {
            a,
            named,
            plain,
            mean_len,
        }
    }

    #[inline]
    fn push(&self, out: &mut String, x: StateId) {
        match self.a.given_state_name(x) {
            Some(n) if self.named && self.plain => out.push_str(n),
            Some(n) if self.named => push_token(out, n),
            _ => push_u32(out, x + 1),
        }
    }
}

/// The state names of `a` that libFAUDES cannot take: invalid symbols, and
/// names shared by several states (as (name, count)).
fn bad_state_names(a: &Automaton) -> (Vec<String>, Vec<(String, usize)>) {
    if !a.has_state_names() {
        return (Vec::new(), Vec::new());
    }
    // Borrowed names in a hash map: the writer calls this on every
    // automaton it writes, and a sorted map of owned names cost more than
    // the rest of the writing. Only the (rare) problems are sorted.
    let mut count: FxHashMap<&str, usize> = FxHashMap::default();
    count.reserve(a.num_states());
    for x in 0..a.num_states() as StateId {
        *count
            .entry(a.given_state_name(x).unwrap_or_default())
            .or_default() += 1;
    }
    let mut invalid: Vec<String> = count
        .keys()
        .filter(|n| !is_faudes_symbol(n))
        .map(|n| n.to_string())
        .collect();
    invalid.sort();
    let mut shared: Vec<(String, usize)> = count
        .into_iter()
        .filter(|&(_, c)| c > 1)
        .map(|(n, c)| (n.to_string(), c))
        .collect();
    shared.sort();
    (invalid, shared)
}

/// What keeps [`write_gen`]'s output from being an exact copy of `a` that
/// libFAUDES can read, one sentence each; empty when there is nothing.
/// Event names that are not libFAUDES symbols make the file unreadable for
/// libFAUDES; state names that are invalid or shared by several states make
/// the writer fall back to anonymous states (listing the names in comments).
pub fn gen_name_problems(a: &Automaton) -> Vec<String> {
    let mut out: Vec<String> = a
        .alphabet()
        .iter()
        .filter(|(_, e)| !is_faudes_symbol(&e.name))
        .map(|(_, e)| format!("event name \"{}\" is not a valid libFAUDES name", e.name))
        .collect();
    let (invalid, shared) = bad_state_names(a);
    for n in invalid {
        out.push(format!(
            "state name \"{n}\" is not a valid libFAUDES name; states are written by index"
        ));
    }
    for (n, c) in shared {
        out.push(format!(
            "state name \"{n}\" is shared by {c} states; states are written by index"
        ));
    }
    out
}

fn state_list(out: &mut String, refs: &StateRefs, section: &str, xs: &[StateId]) {
    if xs.is_empty() {
        let _ = writeln!(out, "<{section}/>");
        return;
    }
    let _ = writeln!(out, "<{section}>");
    for &x in xs {
        refs.push(out, x);
        out.push('\n');
    }
    let _ = writeln!(out, "</{section}>");
}

/// Writes `a` as a libFAUDES System in the native format. libFAUDES 2.34
/// reads the result back, and so does [`parse_gen`], giving the same states,
/// names, events, flags, transitions, initial and marked states, provided
/// [`gen_name_problems`] finds nothing. State names libFAUDES cannot take
/// (invalid symbols, or one name for several states) make the writer number
/// the states instead and list their names in comments; event names must be
/// valid symbols for libFAUDES to accept the file.
pub fn write_gen(a: &Automaton) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<Generator name=\"{}\" ftype=\"System\">",
        escape(&a.name)
    );
    let _ = writeln!(
        out,
        "% {} states, {} events, {} transitions; written by sctc",
        a.num_states(),
        a.alphabet().len(),
        a.num_transitions()
    );
    let _ = writeln!(out);
    if a.alphabet().is_empty() {
        let _ = writeln!(out, "<Alphabet/>");
    } else {
        let _ = writeln!(out, "<Alphabet>");
        for (_, e) in a.alphabet().iter() {
            let flags = match (e.controllable, e.observable) {
                (true, true) => " +C+",
                (true, false) => " +Co+",
                (false, false) => " +o+",
                (false, true) => "",
            };
            let _ = writeln!(out, "{}{flags}", token(&e.name));
        }
        let _ = writeln!(out, "</Alphabet>");
    }
    let _ = writeln!(out);
    let n = a.num_states();
    let (invalid, shared) = bad_state_names(a);
    let named = a.has_state_names() && invalid.is_empty() && shared.is_empty();
    if a.has_state_names() && !named {
        let _ = writeln!(
            out,
            "% State names libFAUDES cannot take (invalid or shared); states by index:"
        );
        for x in 0..n as StateId {
            let name: String = a
                .state_name(x)
                .chars()
                .map(|c| if c.is_control() { ' ' } else { c })
                .collect();
            let _ = writeln!(out, "%   {} = {name}", x + 1);
        }
    }
    let refs = StateRefs::new(a, named);
    if n == 0 {
        let _ = writeln!(out, "<States/>");
    } else if named {
        let _ = writeln!(out, "<States>");
        out.reserve(n * (refs.mean_len + 1));
        for x in 0..n as StateId {
            refs.push(&mut out, x);
            out.push('\n');
        }
        let _ = writeln!(out, "</States>");
    } else {
        let _ = writeln!(
            out,
            "<States>\n<Consecutive> 1 {n} </Consecutive>\n</States>"
        );
    }
    let _ = writeln!(out);
    // CSR rows are sorted by (event, target) and come in source order, so
    // the transitions are already sorted by source, event and target.
    if a.num_transitions() == 0 {
        let _ = writeln!(out, "<TransRel/>");
    } else {
        let _ = writeln!(out, "<TransRel>");
        let events: Vec<String> = a.alphabet().iter().map(|(_, e)| token(&e.name)).collect();
        // A line: two states, an event (a short one assumed), three blanks.
        out.reserve(a.num_transitions() * (2 * refs.mean_len + 8));
        for (x, e, y) in a.transitions() {
            refs.push(&mut out, x);
            out.push(' ');
            out.push_str(&events[e as usize]);
            out.push(' ');
            refs.push(&mut out, y);
            out.push('\n');
        }
        let _ = writeln!(out, "</TransRel>");
    }
    let _ = writeln!(out);
    state_list(&mut out, &refs, "InitStates", a.initial());
    let marked: Vec<StateId> = a.marked_states().collect();
    state_list(&mut out, &refs, "MarkedStates", &marked);
    let _ = writeln!(out);
    let _ = writeln!(out, "</Generator>");
    out
}
