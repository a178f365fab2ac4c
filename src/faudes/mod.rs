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

mod fast;

use crate::des::{Alphabet, Automaton, AutomatonBuilder, EventId, StateId};
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use rustc_hash::FxHashMap;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::Arc;

// ---------------------------------------------------------------------------
// Tokens
// ---------------------------------------------------------------------------

#[derive(Clone, Debug, PartialEq, Eq)]
enum TokKind {
    /// `<Name attr="v">` or, with `empty`, `<Name/>`.
    Begin {
        name: String,
        attrs: Vec<(String, String)>,
        empty: bool,
    },
    /// `</Name>`.
    End(String),
    /// A quoted string; never a number.
    Quoted(String),
    /// An unquoted word, which may read as a number.
    Word(String),
    /// An option string `+...+` (the text between the plus signs).
    Option(String),
}

#[derive(Clone, Debug)]
struct Tok {
    kind: TokKind,
    start: usize,
    end: usize,
}

impl Tok {
    fn describe(&self) -> String {
        match &self.kind {
            TokKind::Begin { name, .. } => format!("the section start `<{name}>`"),
            TokKind::End(name) => format!("the section end `</{name}>`"),
            TokKind::Quoted(s) => format!("the string \"{s}\""),
            TokKind::Word(s) => format!("`{s}`"),
            TokKind::Option(s) => format!("the option `+{s}+`"),
        }
    }

    /// The value of a name-like token (quoted or unquoted).
    fn string(&self) -> Option<&str> {
        match &self.kind {
            TokKind::Quoted(s) | TokKind::Word(s) => Some(s),
            _ => None,
        }
    }

    /// A decimal index: an unquoted word of digits. libFAUDES reads those as
    /// integers, so `3` in a state list is the anonymous state with index 3.
    fn index(&self) -> Option<&str> {
        match &self.kind {
            TokKind::Word(s) if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) => Some(s),
            _ => None,
        }
    }

    /// Event flags written as a hexadecimal number (`0x0a`).
    fn hex(&self) -> Option<u64> {
        match &self.kind {
            TokKind::Word(s) => {
                let digits = s.strip_prefix("0x")?;
                u64::from_str_radix(digits, 16).ok()
            }
            _ => None,
        }
    }

    fn is_end(&self, name: &str) -> bool {
        matches!(&self.kind, TokKind::End(n) if n == name)
    }
}

/// Splits the text into tokens. Errors are lexical: unterminated strings,
/// options, tags and comments.
struct Lexer<'a> {
    file: &'a Arc<SourceFile>,
    text: &'a str,
    pos: usize,
}

impl<'a> Lexer<'a> {
    fn new(file: &'a Arc<SourceFile>) -> Self {
        Lexer {
            file,
            text: &file.text,
            pos: 0,
        }
    }

    fn peek_byte(&self) -> Option<u8> {
        self.text.as_bytes().get(self.pos).copied()
    }

    fn span(&self, start: usize, end: usize) -> Span {
        Span::new(self.file, start, end)
    }

    /// Skips white space and `%` comments.
    fn skip_space(&mut self) {
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b.is_ascii_control() {
                self.pos += 1;
            } else if b == b'%' {
                while let Some(c) = self.peek_byte() {
                    if c == b'\n' {
                        break;
                    }
                    self.pos += 1;
                }
            } else {
                break;
            }
        }
    }

    fn tokenize(mut self) -> Result<Vec<Tok>, Diagnostic> {
        let mut out = Vec::new();
        loop {
            self.skip_space();
            let Some(b) = self.peek_byte() else {
                return Ok(out);
            };
            let start = self.pos;
            let kind = match b {
                b'"' | b'\'' => Some(self.quoted(b)?),
                b'+' => Some(self.option()?),
                b'<' => self.markup()?,
                b'>' => {
                    return Err(Diagnostic::error("unexpected `>`")
                        .at(self.span(start, start + 1))
                        .with_label("a `>` must close a tag")
                        .with_hint("write `&gt;` for a `>` inside a name"));
                }
                _ => Some(self.word()),
            };
            if let Some(kind) = kind {
                out.push(Tok {
                    kind,
                    start,
                    end: self.pos,
                });
            }
        }
    }

    /// Reads up to (excluding) white space, `<` or `>`, decoding escapes.
    fn word(&mut self) -> TokKind {
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b.is_ascii_control() || b == b'<' || b == b'>' {
                break;
            }
            self.pos += 1;
        }
        TokKind::Word(unescape(&self.text[start..self.pos]))
    }

    fn quoted(&mut self, delim: u8) -> Result<TokKind, Diagnostic> {
        self.quoted_string(delim).map(TokKind::Quoted)
    }

    /// Reads a string quoted with `delim` (the cursor is on the opening
    /// quote) and returns its decoded value.
    fn quoted_string(&mut self, delim: u8) -> Result<String, Diagnostic> {
        let open = self.pos;
        self.pos += 1;
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b == delim {
                let value = unescape(&self.text[start..self.pos]);
                self.pos += 1;
                return Ok(value);
            }
            // libFAUDES ends a string at markup; a line break inside a name is
            // never intended, so both mean the closing quote is missing.
            if b == b'<' || b == b'>' || b == b'\n' {
                break;
            }
            self.pos += 1;
        }
        let d = delim as char;
        Err(Diagnostic::error("unterminated string")
            .at(self.span(open, open + 1))
            .with_label(format!("this string has no closing `{d}`"))
            .with_hint(format!(
                "close the string with `{d}` on the same line; write `&lt;` and `&gt;` for `<` and `>`"
            )))
    }

    fn option(&mut self) -> Result<TokKind, Diagnostic> {
        let open = self.pos;
        self.pos += 1;
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b == b'+' {
                let value = self.text[start..self.pos].to_string();
                self.pos += 1;
                return Ok(TokKind::Option(value));
            }
            if b == b'<' || b == b'>' || b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
        Err(Diagnostic::error("unterminated option")
            .at(self.span(open, self.pos.max(open + 1)))
            .with_label("an option like `+C+` needs a closing `+`"))
    }

    /// Reads markup after `<`. Returns `None` for comments, processing
    /// instructions and declarations, which carry no data.
    fn markup(&mut self) -> Result<Option<TokKind>, Diagnostic> {
        let open = self.pos;
        let rest = &self.text[open..];
        let unterminated = |what: &str, lexer: &Self| {
            Diagnostic::error(format!("unterminated {what}"))
                .at(lexer.span(open, open + 1))
                .with_label(format!("this {what} is never closed"))
        };
        if let Some(body) = rest.strip_prefix("<!--") {
            match body.find("-->") {
                Some(i) => {
                    self.pos = open + 4 + i + 3;
                    return Ok(None);
                }
                None => return Err(unterminated("comment", self)),
            }
        }
        if rest.starts_with("<?") || rest.starts_with("<!") {
            match rest.find('>') {
                Some(i) => {
                    self.pos = open + i + 1;
                    return Ok(None);
                }
                None => return Err(unterminated("tag", self)),
            }
        }
        self.pos += 1;
        let closing = self.peek_byte() == Some(b'/');
        if closing {
            self.pos += 1;
        }
        let name_start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b == b'>' || b == b'/' || b == b'<' {
                break;
            }
            self.pos += 1;
        }
        let name = self.text[name_start..self.pos].to_string();
        if name.is_empty() {
            return Err(Diagnostic::error("expected a section name after `<`")
                .at(self.span(open, self.pos.max(open + 1)))
                .with_label("a tag needs a name, like `<States>`")
                .with_hint("write `&lt;` for a `<` inside a name"));
        }
        if closing {
            self.skip_blank();
            if self.peek_byte() != Some(b'>') {
                return Err(unterminated("tag", self));
            }
            self.pos += 1;
            return Ok(Some(TokKind::End(name)));
        }
        let mut attrs = Vec::new();
        loop {
            self.skip_blank();
            match self.peek_byte() {
                None | Some(b'<') => return Err(unterminated("tag", self)),
                Some(b'>') => {
                    self.pos += 1;
                    return Ok(Some(TokKind::Begin {
                        name,
                        attrs,
                        empty: false,
                    }));
                }
                Some(b'/') => {
                    self.pos += 1;
                    if self.peek_byte() != Some(b'>') {
                        return Err(unterminated("tag", self));
                    }
                    self.pos += 1;
                    return Ok(Some(TokKind::Begin {
                        name,
                        attrs,
                        empty: true,
                    }));
                }
                Some(_) => attrs.push(self.attribute()?),
            }
        }
    }

    fn skip_blank(&mut self) {
        while let Some(b) = self.peek_byte() {
            if !(b.is_ascii_whitespace() || b.is_ascii_control()) {
                break;
            }
            self.pos += 1;
        }
    }

    /// `name="value"`, `name='value'` or `name=value` inside a tag.
    fn attribute(&mut self) -> Result<(String, String), Diagnostic> {
        let start = self.pos;
        while let Some(b) = self.peek_byte() {
            if b.is_ascii_whitespace() || b == b'=' || b == b'>' || b == b'/' || b == b'<' {
                break;
            }
            self.pos += 1;
        }
        let name = self.text[start..self.pos].to_string();
        self.skip_blank();
        if self.peek_byte() != Some(b'=') {
            return Err(
                Diagnostic::error(format!("attribute `{name}` has no value"))
                    .at(self.span(start, self.pos.max(start + 1)))
                    .with_label("expected `=` and a value, like name=\"plant\""),
            );
        }
        self.pos += 1;
        self.skip_blank();
        let value = match self.peek_byte() {
            Some(q @ (b'"' | b'\'')) => self.quoted_string(q)?,
            _ => {
                let vs = self.pos;
                while let Some(b) = self.peek_byte() {
                    if b.is_ascii_whitespace() || b == b'>' || b == b'<' {
                        break;
                    }
                    self.pos += 1;
                }
                unescape(&self.text[vs..self.pos])
            }
        };
        Ok((name, value))
    }
}

/// Decodes the XML entity references libFAUDES writes; unknown references
/// are kept verbatim, as libFAUDES does.
fn unescape(s: &str) -> String {
    if !s.contains('&') {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        rest = &rest[i..];
        let decoded = [
            ("&lt;", '<'),
            ("&gt;", '>'),
            ("&amp;", '&'),
            ("&quot;", '"'),
            ("&apos;", '\''),
        ]
        .iter()
        .find(|(ent, _)| rest.starts_with(ent));
        match decoded {
            Some((ent, c)) => {
                out.push(*c);
                rest = &rest[ent.len()..];
            }
            None => {
                out.push('&');
                rest = &rest[1..];
            }
        }
    }
    out.push_str(rest);
    out
}

fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// True when libFAUDES accepts `name` as an event or state name: non-empty
/// printable ASCII without blanks, `"` or `#`.
pub fn is_faudes_symbol(name: &str) -> bool {
    !name.is_empty()
        && name
            .bytes()
            .all(|b| b.is_ascii_graphic() && b != b'"' && b != b'#')
}

// ---------------------------------------------------------------------------
// Parser
// ---------------------------------------------------------------------------

/// The sections of a native `.gen` file, in the order libFAUDES reads them.
const SECTIONS: [(&str, &str); 5] = [
    ("Alphabet", "A"),
    ("States", "S"),
    ("TransRel", "T"),
    ("InitStates", "I"),
    ("MarkedStates", "M"),
];

/// The position of a section in [`SECTIONS`]. The XML format's `StateSet`
/// and `TransitionRelation` stand where `States` and `TransRel` do.
fn section_position(name: &str) -> Option<usize> {
    match name {
        "StateSet" => Some(1),
        "TransitionRelation" => Some(2),
        _ => SECTIONS
            .iter()
            .position(|(long, short)| name == *long || name == *short),
    }
}

/// The value of attribute `key` of a tag.
fn attr<'t>(attrs: &'t [(String, String)], key: &str) -> Option<&'t str> {
    attrs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// An XML flag element such as `<Controllable/>` or
/// `<Observable value="false"/>`: set unless `value` says false.
fn flag_value(attrs: &[(String, String)]) -> bool {
    !matches!(attr(attrs, "value"), Some("false" | "False" | "0"))
}

/// A state as declared in `<States>`: its libFAUDES index and name.
struct StateDecl {
    name: Option<String>,
    start: usize,
    end: usize,
}

struct Parser<'a> {
    file: &'a Arc<SourceFile>,
    toks: Vec<Tok>,
    pos: usize,
    options: ReadOptions,
}

impl<'a> Parser<'a> {
    fn span(&self, start: usize, end: usize) -> Span {
        Span::new(self.file, start, end)
    }

    fn tok_span(&self, t: &Tok) -> Span {
        self.span(t.start, t.end)
    }

    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos)
    }

    fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).cloned();
        if t.is_some() {
            self.pos += 1;
        }
        t
    }

    /// The error for a file that ends inside the section opened by `open`.
    /// The caret goes under the last token of the file: a position past the
    /// end of the text cannot be shown.
    fn truncated(&self, open: &Tok, section: &str) -> Diagnostic {
        let d = Diagnostic::error(format!(
            "the file ends inside section `{section}`: expected `</{section}>`"
        ))
        .with_hint("the file may be truncated");
        match self.toks.last() {
            Some(last) if last.start != open.start => d
                .at(self.tok_span(last))
                .with_label(format!("the file ends after this, before `</{section}>`"))
                .with_secondary(self.tok_span(open), "the section starts here"),
            Some(last) => d
                .at(self.tok_span(last))
                .with_label(format!("the file ends after this, before `</{section}>`")),
            None => {
                let end = self.file.text.len();
                d.at(self.span(end, end))
            }
        }
    }

    /// Skips a whole section whose start tag was just read.
    fn skip_section(&mut self, open: &Tok, name: &str) -> Result<(), Diagnostic> {
        let mut depth = 1usize;
        while depth > 0 {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, name));
            };
            match &t.kind {
                TokKind::Begin { empty: false, .. } => depth += 1,
                TokKind::End(_) => depth -= 1,
                _ => {}
            }
        }
        Ok(())
    }

    /// Skips attribute tokens after an element of a set, as libFAUDES does:
    /// options, hexadecimal flags and whole sections other than `Consecutive`.
    /// Stops at the next name, index or end tag.
    fn skip_attributes(&mut self) -> Result<(), Diagnostic> {
        loop {
            let Some(t) = self.peek().cloned() else {
                return Ok(());
            };
            match &t.kind {
                TokKind::Option(_) => self.pos += 1,
                TokKind::Word(_) if t.hex().is_some() => self.pos += 1,
                TokKind::Begin { name, empty, .. } if name != "Consecutive" => {
                    self.pos += 1;
                    if !empty {
                        let name = name.clone();
                        self.skip_section(&t, &name)?;
                    }
                }
                _ => return Ok(()),
            }
        }
    }

    fn parse(mut self) -> Result<Automaton, Diagnostic> {
        let Some(head) = self.next() else {
            let end = self.file.text.len();
            return Err(Diagnostic::error("empty file: expected `<Generator>`")
                .at(self.span(end, end))
                .with_label("nothing here"));
        };
        let (attrs, empty) = match &head.kind {
            TokKind::Begin { name, attrs, empty } if name == "Generator" => (attrs.clone(), *empty),
            _ => {
                return Err(Diagnostic::error(format!(
                    "expected `<Generator>`, found {}",
                    head.describe()
                ))
                .at(self.tok_span(&head))
                .with_label("a libFAUDES generator file starts with `<Generator>`"));
            }
        };
        let mut name = attrs
            .iter()
            .find(|(k, _)| k == "name")
            .map(|(_, v)| v.clone())
            .unwrap_or_else(|| "Generator".to_string());
        if empty {
            return Ok(AutomatonBuilder::new(name).build());
        }
        // The old header names the generator with a string after the tag.
        if let Some(t) = self.peek()
            && let Some(s) = t.string()
        {
            name = s.to_string();
            self.pos += 1;
        }

        let mut alphabet: Option<Alphabet> = None;
        let mut states: Option<BTreeMap<u64, StateDecl>> = None;
        let mut by_name: FxHashMap<String, u64> = FxHashMap::default();
        // Transitions as (source index, event, target index).
        let mut trans: Vec<(u64, EventId, u64)> = Vec::new();
        let mut initial: Vec<u64> = Vec::new();
        let mut marked: Vec<u64> = Vec::new();
        let mut next_section = 0usize;
        let mut seen_transrel = false;

        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(&head, "Generator"));
            };
            let (sec, sec_empty) = match &t.kind {
                TokKind::End(n) if n == "Generator" => {
                    if !seen_transrel {
                        return Err(missing_transrel(self.tok_span(&t)));
                    }
                    break;
                }
                TokKind::Begin { name, empty, .. } => (name.clone(), *empty),
                _ => {
                    return Err(Diagnostic::error(format!(
                        "expected a section start such as `<TransRel>`, found {}",
                        t.describe()
                    ))
                    .at(self.tok_span(&t))
                    .with_label("unexpected here")
                    .with_hint(
                        "a generator holds the sections Alphabet, States, TransRel, InitStates, MarkedStates",
                    ));
                }
            };
            let Some(k) = section_position(&sec) else {
                return Err(Diagnostic::error(format!("unknown section `<{sec}>`"))
                    .at(self.tok_span(&t))
                    .with_label(
                        "expected one of Alphabet, States, TransRel, InitStates, MarkedStates",
                    )
                    .with_hint("libFAUDES cannot read this section into a generator either"));
            };
            if k < next_section {
                let expected: Vec<&str> = SECTIONS[next_section..].iter().map(|s| s.0).collect();
                let expected = if expected.is_empty() {
                    "`</Generator>`".to_string()
                } else {
                    format!("one of {} or `</Generator>`", expected.join(", "))
                };
                return Err(Diagnostic::error(format!(
                    "section `<{sec}>` is out of order or repeated"
                ))
                .at(self.tok_span(&t))
                .with_label(format!("expected {expected} here"))
                .with_hint(
                    "libFAUDES reads Alphabet, States, TransRel, InitStates, MarkedStates in this order and silently ignores a section that comes too late",
                ));
            }
            if k > 2 && !seen_transrel {
                return Err(missing_transrel(self.tok_span(&t)));
            }
            next_section = k + 1;
            match k {
                0 => {
                    alphabet = Some(if sec_empty {
                        Alphabet::new()
                    } else {
                        self.alphabet(&t, &sec)?
                    })
                }
                1 => {
                    let decls = if sec_empty {
                        BTreeMap::new()
                    } else if sec == "StateSet" {
                        let (decls, i, m) = self.xml_states(&t, &sec)?;
                        initial = i;
                        marked = m;
                        decls
                    } else {
                        self.states(&t, &sec)?
                    };
                    for (&idx, d) in &decls {
                        if let Some(n) = &d.name {
                            by_name.insert(n.clone(), idx);
                        }
                    }
                    states = Some(decls);
                }
                2 => {
                    seen_transrel = true;
                    if sec_empty {
                    } else if sec == "TransitionRelation" {
                        let st = states.get_or_insert_with(BTreeMap::new);
                        let al = alphabet.get_or_insert_with(Alphabet::new);
                        trans = self.xml_transrel(&t, &sec, al, st, &by_name)?;
                    } else {
                        trans =
                            self.transrel(&t, &sec, &mut alphabet, &mut states, &mut by_name)?;
                    }
                }
                _ => {
                    let target = if k == 3 { &mut initial } else { &mut marked };
                    if !sec_empty {
                        let st = states.get_or_insert_with(BTreeMap::new);
                        *target = self.state_set(&t, &sec, st, &by_name)?;
                    }
                }
            }
        }
        if let Some(t) = self.peek() {
            return Err(Diagnostic::error(format!(
                "unexpected {} after `</Generator>`",
                t.describe()
            ))
            .at(self.tok_span(t))
            .with_label("the generator has ended"));
        }
        build(
            self.file,
            name,
            alphabet.unwrap_or_default(),
            states.unwrap_or_default(),
            &trans,
            &initial,
            &marked,
        )
    }

    /// Reads the element list of `<Alphabet>`.
    fn alphabet(&mut self, open: &Tok, sec: &str) -> Result<Alphabet, Diagnostic> {
        let mut alphabet = Alphabet::new();
        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, sec));
            };
            if t.is_end(sec) {
                return Ok(alphabet);
            }
            if let TokKind::Begin { name, attrs, empty } = &t.kind
                && name == "Event"
            {
                self.xml_event(&t, attrs, *empty, &mut alphabet)?;
                continue;
            }
            let Some(name) = t.string().map(str::to_string) else {
                return Err(self.unexpected(&t, sec, "an event name"));
            };
            self.check_symbol(&t, &name, "event")?;
            let (mut controllable, mut observable) = match alphabet.get(&name) {
                Some(id) => {
                    let e = alphabet.event(id);
                    (e.controllable, e.observable)
                }
                None => (false, true),
            };
            if let Some(a) = self.peek().cloned() {
                if let TokKind::Option(flags) = &a.kind {
                    self.pos += 1;
                    for c in flags.chars() {
                        match c {
                            'C' => controllable = true,
                            'c' => controllable = false,
                            'O' => observable = true,
                            'o' => observable = false,
                            // Forcible and high/low level flags are accepted and
                            // dropped: supervisory control here needs neither.
                            _ => {}
                        }
                    }
                } else if let Some(bits) = a.hex() {
                    self.pos += 1;
                    controllable = bits & 0x01 != 0;
                    observable = bits & 0x02 != 0;
                }
            }
            self.skip_attributes()?;
            let id = alphabet.insert(&name, controllable);
            let e = alphabet.event_mut(id);
            e.controllable = controllable;
            e.observable = observable;
        }
    }

    fn check_symbol(&self, t: &Tok, name: &str, what: &str) -> Result<(), Diagnostic> {
        if is_faudes_symbol(name) {
            return Ok(());
        }
        Err(Diagnostic::error(format!("invalid {what} name \"{name}\""))
            .at(self.tok_span(t))
            .with_label("not a valid libFAUDES name")
            .with_hint(
                "names must be non-empty printable ASCII without blanks, `\"` or `#` (libFAUDES rejects others)",
            ))
    }

    fn unexpected(&self, t: &Tok, sec: &str, expected: &str) -> Diagnostic {
        Diagnostic::error(format!(
            "expected {expected} or `</{sec}>` in section `{sec}`, found {}",
            t.describe()
        ))
        .at(self.tok_span(t))
        .with_label(format!("expected {expected} here"))
    }

    /// Reads the element list of `<States>`: names, indices, `name#index`
    /// and `<Consecutive>` ranges.
    fn states(&mut self, open: &Tok, sec: &str) -> Result<BTreeMap<u64, StateDecl>, Diagnostic> {
        let mut decls: BTreeMap<u64, StateDecl> = BTreeMap::new();
        let mut names: FxHashMap<String, (usize, usize)> = FxHashMap::default();
        // libFAUDES gives a name without `#index` the position of its entry.
        let mut next_index = 1u64;
        let mut implicit: Option<Tok> = None;
        let mut explicit: Option<Tok> = None;
        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, sec));
            };
            if t.is_end(sec) {
                break;
            }
            if let TokKind::Begin { name, empty, .. } = &t.kind
                && name == "Consecutive"
            {
                if *empty {
                    return Err(self.bad_range(&t));
                }
                let (lo, hi) = self.consecutive(&t)?;
                self.room_for(&t, decls.len(), hi - lo + 1)?;
                for idx in lo..=hi {
                    self.declare_anonymous(&mut decls, &t, idx)?;
                    next_index += 1;
                }
                self.skip_attributes()?;
                continue;
            }
            if let Some(digits) = t.index() {
                let idx = self.parse_index(&t, digits)?;
                self.declare_anonymous(&mut decls, &t, idx)?;
                next_index += 1;
                self.skip_attributes()?;
                continue;
            }
            let Some(raw) = t.string().map(str::to_string) else {
                return Err(self.unexpected(&t, sec, "a state name or index"));
            };
            let (name, idx) = match raw.find('#') {
                Some(p) if p + 1 < raw.len() => {
                    let digits = &raw[p + 1..];
                    if !digits.bytes().all(|b| b.is_ascii_digit()) {
                        return Err(Diagnostic::error(format!(
                            "invalid state index `{digits}` in \"{raw}\""
                        ))
                        .at(self.tok_span(&t))
                        .with_label("expected `name#index` with a decimal index"));
                    }
                    explicit.get_or_insert_with(|| t.clone());
                    (raw[..p].to_string(), self.parse_index(&t, digits)?)
                }
                _ => {
                    implicit.get_or_insert_with(|| t.clone());
                    (raw.clone(), next_index)
                }
            };
            self.check_symbol(&t, &name, "state")?;
            if let Some(&(s, e)) = names.get(&name) {
                return Err(
                    Diagnostic::error(format!("state \"{name}\" is declared twice"))
                        .at(self.tok_span(&t))
                        .with_label("second declaration")
                        .with_secondary(self.span(s, e), "first declared here"),
                );
            }
            if let Some(prev) = decls.get(&idx) {
                return Err(self.duplicate_index(&t, idx, prev));
            }
            names.insert(name.clone(), (t.start, t.end));
            decls.insert(
                idx,
                StateDecl {
                    name: Some(name),
                    start: t.start,
                    end: t.end,
                },
            );
            next_index += 1;
            self.skip_attributes()?;
        }
        if let (Some(i), Some(e)) = (implicit, explicit) {
            return Err(Diagnostic::error(
                "state names with and without an explicit `#index` are mixed",
            )
            .at(self.tok_span(&i))
            .with_label("this name has no `#index`")
            .with_secondary(self.tok_span(&e), "this name has one")
            .with_hint(
                "give every named state an explicit index, or none (libFAUDES rejects the mix)",
            ));
        }
        Ok(decls)
    }

    fn parse_index(&self, t: &Tok, digits: &str) -> Result<u64, Diagnostic> {
        match digits.parse::<u64>() {
            Ok(v) if v >= 1 && v <= u32::MAX as u64 => Ok(v),
            _ => Err(Diagnostic::error(format!("invalid state index `{digits}`"))
                .at(self.tok_span(t))
                .with_label("state indices run from 1 to 4294967295")),
        }
    }

    /// Declares the anonymous state `idx` at token `t`; an index declared
    /// twice is an error pointing at both places.
    fn declare_anonymous(
        &self,
        decls: &mut BTreeMap<u64, StateDecl>,
        t: &Tok,
        idx: u64,
    ) -> Result<(), Diagnostic> {
        if let Some(prev) = decls.get(&idx) {
            return Err(self.duplicate_index(t, idx, prev));
        }
        decls.insert(
            idx,
            StateDecl {
                name: None,
                start: t.start,
                end: t.end,
            },
        );
        Ok(())
    }

    /// Ok when `declared` states and `more` of them fit the state limit: a
    /// 40-byte `<Consecutive>` range can declare four billion states.
    fn room_for(&self, t: &Tok, declared: usize, more: u64) -> Result<(), Diagnostic> {
        let limit = self.options.max_states;
        if (declared as u64).saturating_add(more) <= limit as u64 {
            return Ok(());
        }
        Err(Diagnostic::error(format!(
            "this range declares {more} states, more than the limit of {limit}"
        ))
        .at(self.tok_span(t))
        .with_label(format!("{more} states"))
        .with_hint("raise the limit with `--max-states N` if the file is meant to hold that many"))
    }

    fn duplicate_index(&self, t: &Tok, idx: u64, prev: &StateDecl) -> Diagnostic {
        Diagnostic::error(format!("state index {idx} is declared twice"))
            .at(self.tok_span(t))
            .with_label(format!("this declares index {idx} again"))
            .with_secondary(self.span(prev.start, prev.end), "first declared here")
            .with_hint("a name without `#index` takes the position of its entry as index")
    }

    fn bad_range(&self, t: &Tok) -> Diagnostic {
        Diagnostic::error("invalid range of consecutive states")
            .at(self.tok_span(t))
            .with_label(
                "expected `<Consecutive> first last </Consecutive>` with 1 <= first <= last",
            )
    }

    /// Reads `first last </Consecutive>` after the start tag `open`.
    fn consecutive(&mut self, open: &Tok) -> Result<(u64, u64), Diagnostic> {
        let mut bounds = Vec::new();
        for _ in 0..2 {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, "Consecutive"));
            };
            let Some(d) = t.index() else {
                return Err(self.bad_range(&t));
            };
            bounds.push((self.parse_index(&t, d)?, t));
        }
        let Some(end) = self.next() else {
            return Err(self.truncated(open, "Consecutive"));
        };
        if !end.is_end("Consecutive") {
            return Err(self.unexpected(&end, "Consecutive", "nothing more"));
        }
        let (lo, hi) = (bounds[0].0, bounds[1].0);
        if hi < lo {
            return Err(self.bad_range(&bounds[1].1));
        }
        Ok((lo, hi))
    }

    /// Resolves a state reference (a name or an index) in `TransRel`,
    /// `InitStates` or `MarkedStates`.
    fn state_ref(
        &self,
        t: &Tok,
        states: &BTreeMap<u64, StateDecl>,
        by_name: &FxHashMap<String, u64>,
        sec: &str,
    ) -> Result<u64, Diagnostic> {
        if let Some(d) = t.index() {
            let idx = d.parse::<u64>().unwrap_or(0);
            if states.contains_key(&idx) {
                return Ok(idx);
            }
            return Err(Diagnostic::error(format!("undefined state index {d}"))
                .at(self.tok_span(t))
                .with_label("no state has this index")
                .with_hint("declare the state in <States> (an unquoted number is an index; quote it for a state named by digits)"));
        }
        let Some(name) = t.string() else {
            return Err(self.unexpected(t, sec, "a state"));
        };
        if name.contains('#') {
            return Err(Diagnostic::error(format!(
                "state reference \"{name}\" has an index suffix"
            ))
            .at(self.tok_span(t))
            .with_label("write the name without `#index`, or the index alone"));
        }
        by_name.get(name).copied().ok_or_else(|| {
            Diagnostic::error(format!("undefined state \"{name}\""))
                .at(self.tok_span(t))
                .with_label("this state is not declared")
                .with_hint("declare it in <States>")
        })
    }

    #[allow(clippy::type_complexity)]
    fn transrel(
        &mut self,
        open: &Tok,
        sec: &str,
        alphabet: &mut Option<Alphabet>,
        states: &mut Option<BTreeMap<u64, StateDecl>>,
        by_name: &mut FxHashMap<String, u64>,
    ) -> Result<Vec<(u64, EventId, u64)>, Diagnostic> {
        // With an absent or empty <Alphabet> or <States>, libFAUDES (since
        // 2.24e) declares events and states by their use in TransRel; so do we.
        let implicit_events = alphabet.as_ref().is_none_or(Alphabet::is_empty);
        let implicit_states = states.as_ref().is_none_or(BTreeMap::is_empty);
        let alphabet = alphabet.get_or_insert_with(Alphabet::new);
        let states = states.get_or_insert_with(BTreeMap::new);
        let mut out = Vec::new();
        // The first transition seen for each (source, event), to report
        // nondeterminism with both targets.
        let mut first: FxHashMap<(u64, EventId), (u64, usize, usize)> = FxHashMap::default();
        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, sec));
            };
            if t.is_end(sec) {
                return Ok(out);
            }
            let parts = [
                t.clone(),
                self.element(open, sec)?,
                self.element(open, sec)?,
            ];
            let mut ids = [0u64; 2];
            for (slot, tok) in [(0usize, &parts[0]), (1, &parts[2])] {
                if implicit_states && tok.string().is_some() && !tok.is_end(sec) {
                    ids[slot] = implicit_state(self, tok, states, by_name)?;
                } else {
                    ids[slot] = self.state_ref(tok, states, by_name, sec)?;
                }
            }
            let et = &parts[1];
            let Some(ev_name) = et.string() else {
                return Err(self.unexpected(et, sec, "an event name"));
            };
            let ev = match alphabet.get(ev_name) {
                Some(e) => e,
                None if implicit_events => {
                    self.check_symbol(et, ev_name, "event")?;
                    alphabet.insert(ev_name, false)
                }
                None => {
                    return Err(Diagnostic::error(format!("undefined event \"{ev_name}\""))
                        .at(self.tok_span(et))
                        .with_label("this event is not in the alphabet")
                        .with_hint("declare it in <Alphabet>"));
                }
            };
            self.skip_attributes()?;
            let (x, y) = (ids[0], ids[1]);
            let span = (parts[0].start, parts[2].end);
            self.record(&mut first, states, alphabet, (x, ev, y), span)?;
            out.push((x, ev, y));
        }
    }

    /// Checks that transition `(x, ev, y)`, written at `span`, keeps the
    /// transition function deterministic (unless the options allow
    /// nondeterminism), and remembers it in `first`.
    fn record(
        &self,
        first: &mut FxHashMap<(u64, EventId), (u64, usize, usize)>,
        states: &BTreeMap<u64, StateDecl>,
        alphabet: &Alphabet,
        (x, ev, y): (u64, EventId, u64),
        (start, end): (usize, usize),
    ) -> Result<(), Diagnostic> {
        match first.get(&(x, ev)) {
            Some(&(y0, s, e)) if y0 != y && !self.options.allow_nondeterminism => {
                let sname = state_label(states, x);
                Err(Diagnostic::error(format!(
                    "nondeterministic transition: state {sname} has two targets for event \"{}\": {} and {}",
                    alphabet.name(ev),
                    state_label(states, y0),
                    state_label(states, y)
                ))
                .at(self.span(start, end))
                .with_label(format!("second target {}", state_label(states, y)))
                .with_secondary(self.span(s, e), format!("first target {}", state_label(states, y0)))
                .with_hint("sctc requires a deterministic transition function in .gen input"))
            }
            Some(_) => Ok(()),
            None => {
                first.insert((x, ev), (y, start, end));
                Ok(())
            }
        }
    }

    // -- The XML format of libFAUDES's XWrite ------------------------------

    /// Reads the children of an XML element opened by `open` (unless it was
    /// empty), handing each child tag to `child`; other content is an error.
    fn xml_children(
        &mut self,
        open: &Tok,
        tag: &str,
        empty: bool,
        mut child: impl FnMut(&str, &[(String, String)]),
    ) -> Result<(), Diagnostic> {
        if empty {
            return Ok(());
        }
        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, tag));
            };
            if t.is_end(tag) {
                return Ok(());
            }
            match &t.kind {
                TokKind::Begin { name, attrs, empty } => {
                    child(name, attrs);
                    if !empty {
                        let name = name.clone();
                        self.skip_section(&t, &name)?;
                    }
                }
                _ => return Err(self.unexpected(&t, tag, "an element")),
            }
        }
    }

    /// `<Event name="a"> <Controllable/> <Observable value="false"/> </Event>`.
    fn xml_event(
        &mut self,
        t: &Tok,
        attrs: &[(String, String)],
        empty: bool,
        alphabet: &mut Alphabet,
    ) -> Result<(), Diagnostic> {
        let Some(name) = attr(attrs, "name").map(str::to_string) else {
            return Err(Diagnostic::error("an <Event> element needs a name")
                .at(self.tok_span(t))
                .with_label("expected name=\"...\" here"));
        };
        self.check_symbol(t, &name, "event")?;
        let (mut controllable, mut observable) = (false, true);
        self.xml_children(t, "Event", empty, |child, a| match child {
            "Controllable" => controllable = flag_value(a),
            "Observable" => observable = flag_value(a),
            _ => {}
        })?;
        let id = alphabet.insert(&name, controllable);
        let e = alphabet.event_mut(id);
        e.controllable = controllable;
        e.observable = observable;
        Ok(())
    }

    /// `<StateSet>` with `<State id=".." name="..">` (children `<Initial/>`,
    /// `<Marked/>`) and `<Consecutive from=".." to=".."/>`.
    #[allow(clippy::type_complexity)]
    fn xml_states(
        &mut self,
        open: &Tok,
        sec: &str,
    ) -> Result<(BTreeMap<u64, StateDecl>, Vec<u64>, Vec<u64>), Diagnostic> {
        let mut decls: BTreeMap<u64, StateDecl> = BTreeMap::new();
        let mut names: FxHashMap<String, (usize, usize)> = FxHashMap::default();
        let (mut initial, mut marked) = (Vec::new(), Vec::new());
        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, sec));
            };
            if t.is_end(sec) {
                return Ok((decls, initial, marked));
            }
            let TokKind::Begin {
                name: tag,
                attrs,
                empty,
            } = &t.kind
            else {
                return Err(self.unexpected(&t, sec, "a <State> element"));
            };
            let index_attr = |key: &str| -> Result<u64, Diagnostic> {
                let v = attr(attrs, key).unwrap_or("");
                match v.parse::<u64>() {
                    Ok(i) if i >= 1 && i <= u32::MAX as u64 => Ok(i),
                    _ => Err(Diagnostic::error(format!(
                        "<{tag}> needs a state index {key}=\"N\" with N >= 1"
                    ))
                    .at(self.tok_span(&t))
                    .with_label(format!("`{key}` is missing or not a positive number"))),
                }
            };
            match tag.as_str() {
                "State" => {
                    let idx = index_attr("id")?;
                    if let Some(prev) = decls.get(&idx) {
                        return Err(self.duplicate_index(&t, idx, prev));
                    }
                    let name = attr(attrs, "name")
                        .filter(|n| !n.is_empty())
                        .map(str::to_string);
                    if let Some(n) = &name {
                        self.check_symbol(&t, n, "state")?;
                        if let Some(&(s, e)) = names.get(n) {
                            return Err(Diagnostic::error(format!(
                                "state \"{n}\" is declared twice"
                            ))
                            .at(self.tok_span(&t))
                            .with_label("second declaration")
                            .with_secondary(self.span(s, e), "first declared here"));
                        }
                        names.insert(n.clone(), (t.start, t.end));
                    }
                    decls.insert(
                        idx,
                        StateDecl {
                            name,
                            start: t.start,
                            end: t.end,
                        },
                    );
                    let (mut is_init, mut is_marked) = (false, false);
                    self.xml_children(&t, "State", *empty, |child, a| match child {
                        "Initial" => is_init = flag_value(a),
                        "Marked" => is_marked = flag_value(a),
                        _ => {}
                    })?;
                    if is_init {
                        initial.push(idx);
                    }
                    if is_marked {
                        marked.push(idx);
                    }
                }
                "Consecutive" => {
                    let (lo, hi) = (index_attr("from")?, index_attr("to")?);
                    if hi < lo {
                        return Err(self.bad_range(&t));
                    }
                    self.room_for(&t, decls.len(), hi - lo + 1)?;
                    for idx in lo..=hi {
                        self.declare_anonymous(&mut decls, &t, idx)?;
                    }
                    self.xml_children(&t, "Consecutive", *empty, |_, _| {})?;
                }
                _ => {
                    // libFAUDES skips unknown elements in a state set.
                    if !*empty {
                        let tag = tag.clone();
                        self.skip_section(&t, &tag)?;
                    }
                }
            }
        }
    }

    /// `<TransitionRelation>` with `<Transition x1=".." event=".." x2=".."/>`;
    /// states are given by index or by name.
    fn xml_transrel(
        &mut self,
        open: &Tok,
        sec: &str,
        alphabet: &Alphabet,
        states: &BTreeMap<u64, StateDecl>,
        by_name: &FxHashMap<String, u64>,
    ) -> Result<Vec<(u64, EventId, u64)>, Diagnostic> {
        let mut out = Vec::new();
        let mut first: FxHashMap<(u64, EventId), (u64, usize, usize)> = FxHashMap::default();
        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, sec));
            };
            if t.is_end(sec) {
                return Ok(out);
            }
            let TokKind::Begin {
                name: tag,
                attrs,
                empty,
            } = &t.kind
            else {
                return Err(self.unexpected(&t, sec, "a <Transition> element"));
            };
            if tag != "Transition" {
                if !*empty {
                    let tag = tag.clone();
                    self.skip_section(&t, &tag)?;
                }
                continue;
            }
            let state = |key: &str| -> Result<u64, Diagnostic> {
                let v = attr(attrs, key).unwrap_or("");
                let found = if !v.is_empty() && v.bytes().all(|b| b.is_ascii_digit()) {
                    v.parse::<u64>().ok().filter(|i| states.contains_key(i))
                } else {
                    by_name.get(v).copied()
                };
                found.ok_or_else(|| {
                    Diagnostic::error(format!("undefined state \"{v}\" in {key}"))
                        .at(self.tok_span(&t))
                        .with_label(format!("`{key}` names no state of the StateSet"))
                })
            };
            let (x, y) = (state("x1")?, state("x2")?);
            let ev_name = attr(attrs, "event").unwrap_or("");
            let Some(ev) = alphabet.get(ev_name) else {
                return Err(Diagnostic::error(format!("undefined event \"{ev_name}\""))
                    .at(self.tok_span(&t))
                    .with_label("this event is not in the alphabet")
                    .with_hint("declare it in <Alphabet>"));
            };
            self.xml_children(&t, "Transition", *empty, |_, _| {})?;
            self.record(&mut first, states, alphabet, (x, ev, y), (t.start, t.end))?;
            out.push((x, ev, y));
        }
    }

    /// The next token inside a transition; the file or section must not end.
    fn element(&mut self, open: &Tok, sec: &str) -> Result<Tok, Diagnostic> {
        let Some(t) = self.next() else {
            return Err(self.truncated(open, sec));
        };
        if matches!(t.kind, TokKind::End(_)) {
            return Err(Diagnostic::error("incomplete transition")
                .at(self.tok_span(&t))
                .with_label("expected an event or a target state before this")
                .with_hint("a transition is written `source event target`"));
        }
        Ok(t)
    }

    /// Reads `<InitStates>` or `<MarkedStates>`.
    fn state_set(
        &mut self,
        open: &Tok,
        sec: &str,
        states: &BTreeMap<u64, StateDecl>,
        by_name: &FxHashMap<String, u64>,
    ) -> Result<Vec<u64>, Diagnostic> {
        let mut out = Vec::new();
        loop {
            let Some(t) = self.next() else {
                return Err(self.truncated(open, sec));
            };
            if t.is_end(sec) {
                return Ok(out);
            }
            if let TokKind::Begin { name, empty, .. } = &t.kind {
                if name == "Consecutive" {
                    if *empty {
                        return Err(self.bad_range(&t));
                    }
                    let (lo, hi) = self.consecutive(&t)?;
                    for idx in lo..=hi {
                        if !states.contains_key(&idx) {
                            return Err(Diagnostic::error(format!(
                                "range {lo}..{hi} includes undefined state index {idx}"
                            ))
                            .at(self.tok_span(&t))
                            .with_label("not every index of this range is a state"));
                        }
                        out.push(idx);
                    }
                    continue;
                }
                // libFAUDES ignores other sections inside state sets.
                self.pos -= 1;
                self.skip_attributes()?;
                continue;
            }
            out.push(self.state_ref(&t, states, by_name, sec)?);
            self.skip_attributes()?;
        }
    }
}

/// Declares a state by its use in `TransRel` when the file has no `<States>`.
fn implicit_state(
    p: &Parser<'_>,
    t: &Tok,
    states: &mut BTreeMap<u64, StateDecl>,
    by_name: &mut FxHashMap<String, u64>,
) -> Result<u64, Diagnostic> {
    if let Some(d) = t.index() {
        let idx = p.parse_index(t, d)?;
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

fn state_label(states: &BTreeMap<u64, StateDecl>, idx: u64) -> String {
    match states.get(&idx).and_then(|d| d.name.as_ref()) {
        Some(n) => format!("\"{n}\""),
        None => format!("#{idx}"),
    }
}

fn missing_transrel(span: Span) -> Diagnostic {
    Diagnostic::error("missing section `<TransRel>`")
        .at(span)
        .with_label("expected `<TransRel>` before this")
        .with_hint(
            "libFAUDES requires a TransRel section, or TransitionRelation in its XML format (it may be empty: `<TransRel/>`)",
        )
}

/// Packs the parsed parts into an [`Automaton`], numbering states in
/// increasing libFAUDES index.
fn build(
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

// ---------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------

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
    let needs_quotes = s.is_empty()
        || !s.as_bytes()[0].is_ascii_alphabetic()
        || (s.bytes().any(|b| b <= b' ' || b >= 0x80) && s.chars().any(char::is_whitespace))
        || matches!(s, "inf" | "true" | "True" | "false" | "False");
    if needs_quotes {
        out.push('"');
    }
    if s.bytes().any(|b| matches!(b, b'<' | b'>' | b'&' | b'"')) {
        out.push_str(&escape(s));
    } else {
        out.push_str(s);
    }
    if needs_quotes {
        out.push('"');
    }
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

/// Appends state `x` as the writer refers to it: its name, or its
/// libFAUDES index (1-based).
fn push_state(out: &mut String, a: &Automaton, x: StateId, named: bool) {
    match a.given_state_name(x) {
        Some(n) if named => push_token(out, n),
        _ => push_u32(out, x + 1),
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

fn state_list(out: &mut String, a: &Automaton, section: &str, xs: &[StateId], named: bool) {
    if xs.is_empty() {
        let _ = writeln!(out, "<{section}/>");
        return;
    }
    let _ = writeln!(out, "<{section}>");
    for &x in xs {
        push_state(out, a, x, named);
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
    if n == 0 {
        let _ = writeln!(out, "<States/>");
    } else if named {
        let _ = writeln!(out, "<States>");
        for x in 0..n as StateId {
            push_state(&mut out, a, x, true);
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
        out.reserve(a.num_transitions() * 16);
        for (x, e, y) in a.transitions() {
            push_state(&mut out, a, x, named);
            out.push(' ');
            out.push_str(&events[e as usize]);
            out.push(' ');
            push_state(&mut out, a, y, named);
            out.push('\n');
        }
        let _ = writeln!(out, "</TransRel>");
    }
    let _ = writeln!(out);
    state_list(&mut out, a, "InitStates", a.initial(), named);
    let marked: Vec<StateId> = a.marked_states().collect();
    state_list(&mut out, a, "MarkedStates", &marked, named);
    let _ = writeln!(out);
    let _ = writeln!(out, "</Generator>");
    out
}
