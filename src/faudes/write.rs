//! The `.gen` writer: the native format with `ftype="System"`, one element
//! per line, states in index order and transitions sorted by source, event
//! and target (the order of the CSR rows, so nothing is re-sorted), so
//! equal automata give equal text. Each state is named once, in
//! `<States>`; every other reference is its index. Names and numbers are
//! appended to one buffer without a `String` each, grown by fallible
//! allocation ([`try_write_gen`]).

use super::is_faudes_symbol;
use super::lex::escape;
use crate::des::{Automaton, StateId, StateLabels, StateNames};
use rustc_hash::FxHashMap;

/// Quotes `s` when libFAUDES would not read it back as the same name: when
/// it is empty, does not start with a letter, contains white space, or is
/// one of the words libFAUDES reads as numbers.
fn token(s: &str) -> String {
    let mut out = String::new();
    push_token(&mut out, s);
    out
}

/// Where [`push_token`] appends: a plain `String` or the fallible [`Out`].
trait Push {
    fn push_str(&mut self, s: &str);
    fn push(&mut self, c: char);
}

impl Push for String {
    fn push_str(&mut self, s: &str) {
        String::push_str(self, s)
    }
    fn push(&mut self, c: char) {
        String::push(self, c)
    }
}

impl Push for Out<'_> {
    fn push_str(&mut self, s: &str) {
        Out::push_str(self, s)
    }
    fn push(&mut self, c: char) {
        Out::push(self, c)
    }
}

/// [`token`] appended to `out`, without an allocation for the common name
/// that needs neither quotes nor escapes.
fn push_token(out: &mut impl Push, s: &str) {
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

/// Whether every state name of `labels` (`n` states) is a libFAUDES
/// symbol, unique, and free of `|`, decided without building the names
/// where it can: the names of composed states are unique and valid when
/// their components' are and contain no `|` (the separator), which is
/// what a product of automata with good names has. `None` when only the
/// built names can tell (they are then checked one by one).
fn labels_ok(labels: &StateLabels, n: usize) -> Option<bool> {
    match labels {
        // An anonymous state is named by its index: a symbol, unique.
        StateLabels::Anonymous => Some(true),
        StateLabels::Names(names) => {
            let (invalid, shared) = name_problems(names.iter().take(n));
            Some(invalid.is_empty() && shared.is_empty() && !names.iter().any(|m| m.contains('|')))
        }
        StateLabels::Tuples(t) => {
            let mut ok = true;
            for (i, part) in t.parts().iter().enumerate() {
                // The states of a part that the tuples use: at most their
                // largest id plus one.
                let used = (0..t.len() as StateId)
                    .map(|x| t.get(x)[i] as usize + 1)
                    .max()
                    .unwrap_or(0);
                ok &= labels_ok(part, used)?;
            }
            Some(ok)
        }
        StateLabels::Subsets(_) => None,
    }
}

/// The invalid names and the names shared by several states, of `names`.
fn name_problems<'n>(names: impl Iterator<Item = &'n str>) -> (Vec<String>, Vec<(String, usize)>) {
    // Borrowed names in a hash map: the writer calls this on every
    // automaton it writes, and a sorted map of owned names cost more than
    // the rest of the writing. Only the (rare) problems are sorted.
    let mut count: FxHashMap<&str, usize> = FxHashMap::default();
    for name in names {
        *count.entry(name).or_default() += 1;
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

/// The state names of `a` that libFAUDES cannot take: invalid symbols, and
/// names shared by several states (as (name, count)).
fn bad_state_names(a: &Automaton) -> (Vec<String>, Vec<(String, usize)>) {
    if !a.has_state_names() {
        return (Vec::new(), Vec::new());
    }
    if let StateLabels::Names(names) = a.labels() {
        return name_problems(names.iter());
    }
    if labels_ok(a.labels(), a.num_states()) == Some(true) {
        return (Vec::new(), Vec::new());
    }
    // Composed or set names whose parts do not settle it: build them.
    let mut built = StateNames::new();
    for x in 0..a.num_states() as StateId {
        built.push_with(|buf| a.write_state_name(x, buf));
    }
    name_problems(built.iter())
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

fn state_list(out: &mut Out, section: &str, xs: &[StateId]) {
    if xs.is_empty() {
        out.line(&format!("<{section}/>"));
        return;
    }
    out.line(&format!("<{section}>"));
    for &x in xs {
        out.index(x);
        out.push('\n');
    }
    out.line(&format!("</{section}>"));
}

/// The output text, grown by fallible allocation: a product's file can be
/// gigabytes, and a refused allocation must end in an error, not an abort.
/// After a failure every push is dropped and `failed` says so. With a
/// `sink`, the text is handed on a chunk at a time instead of being kept.
struct Out<'w> {
    s: String,
    failed: bool,
    sink: Option<&'w mut dyn std::io::Write>,
    io_error: Option<std::io::Error>,
}

/// How much text [`write_gen_to`] keeps before handing it on.
const CHUNK: usize = 1 << 20;

impl Out<'_> {
    #[inline]
    fn push_str(&mut self, t: &str) {
        if self.s.capacity() - self.s.len() < t.len() && !self.grow(t.len()) {
            return;
        }
        self.s.push_str(t);
    }

    #[inline]
    fn push(&mut self, c: char) {
        let mut b = [0u8; 4];
        self.push_str(c.encode_utf8(&mut b));
    }

    fn line(&mut self, t: &str) {
        self.push_str(t);
        self.push('\n');
    }

    /// A state by its libFAUDES index (1-based).
    #[inline]
    fn index(&mut self, x: StateId) {
        let mut buf = [0u8; 10];
        self.push_str(u32_digits(x + 1, &mut buf));
    }

    /// Makes room for `at_least` more bytes: hands the text on when there
    /// is a sink, else grows the buffer. False when that failed.
    #[cold]
    fn grow(&mut self, at_least: usize) -> bool {
        if self.failed {
            return false;
        }
        if self.sink.is_some() && self.s.len() >= CHUNK {
            if !self.flush() {
                return false;
            }
            if self.s.capacity() - self.s.len() >= at_least {
                return true;
            }
        }
        let more = at_least.max(self.s.len()).max(1 << 12);
        if self.s.try_reserve(more).is_err() {
            self.failed = true;
            self.s = String::new();
            return false;
        }
        true
    }

    /// Hands the text so far to the sink.
    fn flush(&mut self) -> bool {
        if let Some(w) = self.sink.as_mut()
            && let Err(e) = w.write_all(self.s.as_bytes())
        {
            self.io_error = Some(e);
            self.failed = true;
            return false;
        }
        self.s.clear();
        true
    }
}

/// The decimal digits of `v`, in `buf`.
fn u32_digits(mut v: u32, buf: &mut [u8; 10]) -> &str {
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
    std::str::from_utf8(&buf[i..]).unwrap_or_default()
}

/// The memory the output of [`try_write_gen`] could not get.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WriteTooLarge {
    /// The bytes written when the allocation failed.
    pub written: usize,
}

/// Writes `a` as a libFAUDES System in the native format. libFAUDES 2.34
/// reads the result back, and so does [`parse_gen`], giving the same states,
/// names, events, flags, transitions, initial and marked states, provided
/// [`gen_name_problems`] finds nothing. Each state's name is written once,
/// in `<States>` (a composed state's built from its components' names
/// there and only there); transitions and state sets refer to states by
/// their index, which libFAUDES reads as well: the full name at every
/// reference made a 17-automaton product's file 281 MB for 62 720
/// states. State names libFAUDES cannot take (invalid symbols, or one name
/// for several states) make the writer number the states instead and list
/// their names in comments; event names must be valid symbols for
/// libFAUDES to accept the file.
pub fn write_gen(a: &Automaton) -> String {
    match try_write_gen(a) {
        Ok(s) => s,
        Err(e) => panic!("no memory for a .gen file of {} bytes and more", e.written),
    }
}

/// [`write_gen`], with an error instead of an abort when the memory for
/// the text is refused.
pub fn try_write_gen(a: &Automaton) -> Result<String, WriteTooLarge> {
    let mut out = Out {
        s: String::new(),
        failed: false,
        sink: None,
        io_error: None,
    };
    emit(a, &mut out);
    if out.failed {
        return Err(WriteTooLarge {
            written: out.s.len(),
        });
    }
    Ok(out.s)
}

/// [`write_gen`] handed to `w` a megabyte at a time, so that writing a
/// product of millions of states does not hold its whole text (which can
/// be larger than the automaton) in memory. The library opens no file:
/// the caller gives the writer.
pub fn write_gen_to(a: &Automaton, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let mut out = Out {
        s: String::with_capacity(CHUNK + (1 << 12)),
        failed: false,
        sink: Some(w),
        io_error: None,
    };
    emit(a, &mut out);
    if !out.failed {
        out.flush();
    }
    match out.io_error {
        Some(e) => Err(e),
        None if out.failed => Err(std::io::Error::from(std::io::ErrorKind::OutOfMemory)),
        None => Ok(()),
    }
}

/// The text of `a` into `out`.
fn emit(a: &Automaton, out: &mut Out) {
    out.line(&format!(
        "<Generator name=\"{}\" ftype=\"System\">",
        escape(&a.name)
    ));
    out.line(&format!(
        "% {} states, {} events, {} transitions; written by sctc",
        a.num_states(),
        a.alphabet().len(),
        a.num_transitions()
    ));
    out.push('\n');
    if a.alphabet().is_empty() {
        out.line("<Alphabet/>");
    } else {
        out.line("<Alphabet>");
        for (_, e) in a.alphabet().iter() {
            let flags = match (e.controllable, e.observable) {
                (true, true) => " +C+",
                (true, false) => " +Co+",
                (false, false) => " +o+",
                (false, true) => "",
            };
            push_token(out, &e.name);
            out.line(flags);
        }
        out.line("</Alphabet>");
    }
    out.push('\n');
    let n = a.num_states();
    let (invalid, shared) = bad_state_names(a);
    let named = a.has_state_names() && invalid.is_empty() && shared.is_empty();
    let mut name = String::new();
    if a.has_state_names() && !named {
        out.line("% State names libFAUDES cannot take (invalid or shared); states by index:");
        for x in 0..n as StateId {
            name.clear();
            a.write_state_name(x, &mut name);
            let shown: String = name
                .chars()
                .map(|c| if c.is_control() { ' ' } else { c })
                .collect();
            out.line(&format!("%   {} = {shown}", x + 1));
        }
    }
    if n == 0 {
        out.line("<States/>");
    } else if named {
        out.line("<States>");
        for x in 0..n as StateId {
            name.clear();
            a.write_state_name(x, &mut name);
            push_token(out, &name);
            out.push('\n');
        }
        out.line("</States>");
    } else {
        out.line(&format!(
            "<States>\n<Consecutive> 1 {n} </Consecutive>\n</States>"
        ));
    }
    out.push('\n');
    // CSR rows are sorted by (event, target) and come in source order, so
    // the transitions are already sorted by source, event and target.
    if a.num_transitions() == 0 {
        out.line("<TransRel/>");
    } else {
        out.line("<TransRel>");
        let events: Vec<String> = a.alphabet().iter().map(|(_, e)| token(&e.name)).collect();
        for (x, e, y) in a.transitions() {
            out.index(x);
            out.push(' ');
            out.push_str(&events[e as usize]);
            out.push(' ');
            out.index(y);
            out.push('\n');
        }
        out.line("</TransRel>");
    }
    out.push('\n');
    state_list(out, "InitStates", a.initial());
    let marked: Vec<StateId> = a.marked_states().collect();
    state_list(out, "MarkedStates", &marked);
    out.push('\n');
    out.line("</Generator>");
}
