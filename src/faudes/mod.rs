//! Reading and writing libFAUDES `.gen` files (the native token format that
//! `Generator::Write` and `System::Write` produce), as pure functions on text.
//!
//! The reader follows what libFAUDES 2.34 itself accepts, found by writing
//! and reading files with its Python module:
//!
//! - the header is either `<Generator> "name"` (old) or
//!   `<Generator name="..." ftype="System">` (new, attributes optional);
//! - sections come in the fixed order `Alphabet`, `States`, `TransRel`,
//!   `InitStates`, `MarkedStates` (short forms `A`, `S`, `T`, `I`, `M`);
//!   `TransRel` is required, the others are optional, and an empty section may
//!   be written `<TransRel/>`;
//! - events carry flags as an option string (`+C+` controllable, `+o+`
//!   unobservable, `+F+` forcible, `+A+`/`+a+` high/low level; capitals set a
//!   flag, small letters clear it) or as a hexadecimal number (`0x01`
//!   controllable, `0x02` observable, `0x04` forcible, `0x08` high level);
//! - states are names, anonymous indices (`7`), names with an explicit index
//!   (`x#12`, all or none of the names in a file), or ranges
//!   `<Consecutive> 4 19 </Consecutive>`; a name without an explicit index
//!   gets the position of its entry as index, as in libFAUDES;
//! - transitions, initial and marked states refer to states by name or by
//!   index;
//! - `%` starts a comment to the end of the line; strings are quoted with `"`
//!   or `'`, and `&lt; &gt; &amp; &quot; &apos;` are the escapes;
//! - attribute tokens after an element (`+X+`, a hexadecimal number, or a
//!   whole `<Section> ... </Section>`) are skipped, as libFAUDES does with
//!   attributes of other generator types;
//! - the XML format of `XWrite` is read too: `<Event name="a">` with
//!   `<Controllable/>` and `<Observable value="false"/>` children inside
//!   `<Alphabet>`, `<StateSet>` with `<State id="1" name="x">` (children
//!   `<Initial/>`, `<Marked/>`) and `<Consecutive from=".." to=".."/>`, and
//!   `<TransitionRelation>` with `<Transition x1=".." event=".." x2=".."/>`.
//!
//! Where libFAUDES is lenient in a way that hides mistakes, this reader is
//! strict and says why: a state used in `TransRel` but not declared in a
//! present `States` section is an error (libFAUDES 2.34 silently adds it), a
//! section out of order or an unknown section is an error (libFAUDES skips
//! everything after `MarkedStates`, so an `InitStates` written after it is
//! silently lost). A nondeterministic transition relation (two targets for
//! one state and event, or several initial states) is read as it is, as
//! libFAUDES does; every command gives it its language meaning
//! ([`ReadOptions`] can refuse it instead). Unquoted `true`, `false`
//! and `inf` are numbers to libFAUDES but names here; the writer quotes them.
//!
//! The writer emits the native format with `ftype="System"`, one element per
//! line, states in index order and transitions sorted by source, event and
//! target, so equal automata give equal text.

// The project-wide error type is `Diagnostic` by value (see the common API);
// errors end a parse, so their size never costs anything on the hot path.
#![allow(clippy::result_large_err)]

mod assemble;
mod error;
mod fast;
mod lex;
mod name_table;
mod native;
mod write;
mod xml;

pub use write::{WriteTooLarge, gen_name_problems, try_write_gen, write_gen, write_gen_to};

use crate::des::Automaton;
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use lex::{Lexer, TokKind};
use native::Parser;
use std::sync::Arc;

/// True when libFAUDES accepts `name` as an event or state name: non-empty
/// printable ASCII without blanks, `"` or `#`.
pub fn is_faudes_symbol(name: &str) -> bool {
    !name.is_empty() && name.bytes().all(|b| SYMBOL_BYTE[b as usize])
}

/// The bytes of a symbol: ASCII graphic but `"` and `#` (a table, as the
/// fast reader tests every name of a file).
static SYMBOL_BYTE: [bool; 256] = {
    let mut t = [false; 256];
    let mut i = 0;
    while i < 256 {
        let b = i as u8;
        t[i] = b.is_ascii_graphic() && b != b'"' && b != b'#';
        i += 1;
    }
    t
};

/// The sections of a native `.gen` file, in the order libFAUDES reads them.
pub(super) const SECTIONS: [(&str, &str); 5] = [
    ("Alphabet", "A"),
    ("States", "S"),
    ("TransRel", "T"),
    ("InitStates", "I"),
    ("MarkedStates", "M"),
];

/// The position of a section in [`SECTIONS`]. The XML format's `StateSet`
/// and `TransitionRelation` stand where `States` and `TransRel` do.
pub(super) fn section_position(name: &str) -> Option<usize> {
    match name {
        "StateSet" => Some(1),
        "TransitionRelation" => Some(2),
        _ => SECTIONS
            .iter()
            .position(|(long, short)| name == *long || name == *short),
    }
}

/// The value of attribute `key` of a tag.
pub(super) fn attr<'t>(attrs: &'t [(String, String)], key: &str) -> Option<&'t str> {
    attrs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// An XML flag element such as `<Controllable/>` or
/// `<Observable value="false"/>`: set unless `value` says false.
pub(super) fn flag_value(attrs: &[(String, String)]) -> bool {
    !matches!(attr(attrs, "value"), Some("false" | "False" | "0"))
}

/// An event's `(controllable, observable)` after the native format's
/// option token (`+C+`, `+o+`, …: the text between the pluses) is applied
/// to `attributes`. Forcible and high/low level flags are accepted and
/// dropped: supervisory control here needs neither.
pub(super) fn option_flags(flags: &str, attributes: (bool, bool)) -> (bool, bool) {
    flags.chars().fold(attributes, |(c, o), f| match f {
        'C' => (true, o),
        'c' => (false, o),
        'O' => (c, true),
        'o' => (c, false),
        _ => (c, o),
    })
}

/// An event's `(controllable, observable)` from libFAUDES' hexadecimal
/// attribute word (bit 0 controllable, bit 1 observable).
pub(super) fn hex_flags(bits: u64) -> (bool, bool) {
    (bits & 0x01 != 0, bits & 0x02 != 0)
}

/// How strict [`parse_gen_with`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadOptions {
    /// Accept several targets for one state and event (the default, as
    /// libFAUDES does); false makes the reader refuse them with the places
    /// of both transitions.
    pub allow_nondeterminism: bool,
    /// The most states a file may declare (`--max-states`).
    pub max_states: usize,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            allow_nondeterminism: true,
            max_states: crate::des::DEFAULT_MAX_STATES,
        }
    }
}

/// Reads a libFAUDES `.gen` file (a Generator or a System) in the native
/// or XML format. Every error is a [`Diagnostic`] with the exact location.
/// A nondeterministic transition relation is kept as it is.
pub fn parse_gen(file: &Arc<SourceFile>) -> Result<Automaton, Diagnostic> {
    parse_gen_with(file, &ReadOptions::default())
}

/// [`parse_gen`] with explicit [`ReadOptions`].
pub fn parse_gen_with(
    file: &Arc<SourceFile>,
    options: &ReadOptions,
) -> Result<Automaton, Diagnostic> {
    if let Some(a) = fast::parse(&file.text, options) {
        return Ok(a);
    }
    let toks = Lexer::new(file).tokenize()?;
    Parser {
        file,
        toks,
        pos: 0,
        options: *options,
    }
    .parse()
}

/// Where event `name` is declared in a `.gen` file that has been read:
/// its entry in the alphabet (native or XML), or else its first use in
/// the transition relation. The reader keeps no spans for the automaton;
/// an error about an event recovers its place this way, only when shown.
pub fn event_span(file: &Arc<SourceFile>, name: &str) -> Option<Span> {
    let toks = Lexer::new(file).tokenize().ok()?;
    let mut section: Option<usize> = None;
    let mut first_use = None;
    for t in &toks {
        match &t.kind {
            TokKind::Begin {
                name: tag, attrs, ..
            } => {
                if tag == "Event" && attr(attrs, "name") == Some(name) {
                    return Some(Span::new(file, t.start, t.end));
                }
                if tag == "Transition" && attr(attrs, "event") == Some(name) && first_use.is_none()
                {
                    first_use = Some(Span::new(file, t.start, t.end));
                }
                if let Some(k) = section_position(tag) {
                    section = Some(k);
                }
            }
            TokKind::End(tag) if section_position(tag).is_some() => section = None,
            _ if t.string() == Some(name) => match section {
                Some(0) => return Some(Span::new(file, t.start, t.end)),
                Some(2) if first_use.is_none() => first_use = Some(Span::new(file, t.start, t.end)),
                _ => {}
            },
            _ => {}
        }
    }
    first_use
}
