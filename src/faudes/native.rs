//! The full reader of the native `.gen` format: sections, elements and
//! state references, with an exact error for every mistake. The XML
//! format's sections are in `xml.rs`, the packing into an automaton in
//! `assemble.rs`.

use super::assemble::{build, implicit_state, state_label};
use super::error::missing_transrel;
use super::lex::{Tok, TokKind};
use super::{ReadOptions, SECTIONS, hex_flags, is_faudes_symbol, option_flags, section_position};
use crate::des::{Alphabet, Automaton, AutomatonBuilder, EventId};
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use rustc_hash::FxHashMap;
use std::collections::BTreeMap;
use std::sync::Arc;

/// A state as declared in `<States>`: its libFAUDES index and name.
pub(super) struct StateDecl {
    pub(super) name: Option<String>,
    pub(super) start: usize,
    pub(super) end: usize,
}

pub(super) struct Parser<'a> {
    pub(super) file: &'a Arc<SourceFile>,
    pub(super) toks: Vec<Tok>,
    pub(super) pos: usize,
    pub(super) options: ReadOptions,
}

impl<'a> Parser<'a> {
    pub(super) fn span(&self, start: usize, end: usize) -> Span {
        Span::new(self.file, start, end)
    }

    pub(super) fn tok_span(&self, t: &Tok) -> Span {
        self.span(t.start, t.end)
    }

    pub(super) fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos)
    }

    pub(super) fn next(&mut self) -> Option<Tok> {
        let t = self.toks.get(self.pos).cloned();
        if t.is_some() {
            self.pos += 1;
        }
        t
    }

    /// The error for a file that ends inside the section opened by `open`.
    /// The caret goes under the last token of the file: a position past the
    /// end of the text cannot be shown.
    pub(super) fn truncated(&self, open: &Tok, section: &str) -> Diagnostic {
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
    pub(super) fn skip_section(&mut self, open: &Tok, name: &str) -> Result<(), Diagnostic> {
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
    pub(super) fn skip_attributes(&mut self) -> Result<(), Diagnostic> {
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

    pub(super) fn parse(mut self) -> Result<Automaton, Diagnostic> {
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
    pub(super) fn alphabet(&mut self, open: &Tok, sec: &str) -> Result<Alphabet, Diagnostic> {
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
                    (controllable, observable) = option_flags(flags, (controllable, observable));
                } else if let Some(bits) = a.hex() {
                    self.pos += 1;
                    (controllable, observable) = hex_flags(bits);
                }
            }
            self.skip_attributes()?;
            let id = alphabet.insert(&name, controllable);
            alphabet.set_attributes(id, controllable, observable);
        }
    }

    pub(super) fn check_symbol(&self, t: &Tok, name: &str, what: &str) -> Result<(), Diagnostic> {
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

    pub(super) fn unexpected(&self, t: &Tok, sec: &str, expected: &str) -> Diagnostic {
        Diagnostic::error(format!(
            "expected {expected} or `</{sec}>` in section `{sec}`, found {}",
            t.describe()
        ))
        .at(self.tok_span(t))
        .with_label(format!("expected {expected} here"))
    }

    /// Reads the element list of `<States>`: names, indices, `name#index`
    /// and `<Consecutive>` ranges.
    pub(super) fn states(
        &mut self,
        open: &Tok,
        sec: &str,
    ) -> Result<BTreeMap<u64, StateDecl>, Diagnostic> {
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
                self.room_for(&t, decls.len(), 1)?;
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
            self.room_for(&t, decls.len(), 1)?;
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

    pub(super) fn parse_index(&self, t: &Tok, digits: &str) -> Result<u64, Diagnostic> {
        match digits.parse::<u64>() {
            Ok(v) if v >= 1 && v <= u32::MAX as u64 => Ok(v),
            _ => Err(Diagnostic::error(format!("invalid state index `{digits}`"))
                .at(self.tok_span(t))
                .with_label("state indices run from 1 to 4294967295")),
        }
    }

    /// Declares the anonymous state `idx` at token `t`; an index declared
    /// twice is an error pointing at both places.
    pub(super) fn declare_anonymous(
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

    /// Ok when `declared` states and `more` of them fit the state limit
    /// (`--max-states`), checked before they are stored: a 40-byte
    /// `<Consecutive>` range can declare four billion states, and every
    /// state a file declares counts, named, numbered or used in `TransRel`.
    pub(super) fn room_for(&self, t: &Tok, declared: usize, more: u64) -> Result<(), Diagnostic> {
        let limit = self.options.max_states;
        let total = (declared as u64).saturating_add(more);
        if total <= limit as u64 {
            return Ok(());
        }
        let d = if more == 1 {
            Diagnostic::error(format!(
                "the file declares more than {limit} states, the limit"
            ))
            .with_label(format!("state number {total}"))
        } else if declared == 0 {
            Diagnostic::error(format!(
                "this range declares {more} states, more than the limit of {limit}"
            ))
            .with_label(format!("{more} states"))
        } else {
            Diagnostic::error(format!(
                "with this range the file declares {total} states, more than the limit of {limit}"
            ))
            .with_label(format!("{more} more states"))
        };
        Err(d.at(self.tok_span(t)).with_hint(
            "raise the limit with `--max-states N` if the file is meant to hold that many",
        ))
    }

    pub(super) fn duplicate_index(&self, t: &Tok, idx: u64, prev: &StateDecl) -> Diagnostic {
        Diagnostic::error(format!("state index {idx} is declared twice"))
            .at(self.tok_span(t))
            .with_label(format!("this declares index {idx} again"))
            .with_secondary(self.span(prev.start, prev.end), "first declared here")
            .with_hint("a name without `#index` takes the position of its entry as index")
    }

    pub(super) fn bad_range(&self, t: &Tok) -> Diagnostic {
        Diagnostic::error("invalid range of consecutive states")
            .at(self.tok_span(t))
            .with_label(
                "expected `<Consecutive> first last </Consecutive>` with 1 <= first <= last",
            )
    }

    /// Reads `first last </Consecutive>` after the start tag `open`.
    pub(super) fn consecutive(&mut self, open: &Tok) -> Result<(u64, u64), Diagnostic> {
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
    pub(super) fn state_ref(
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
    pub(super) fn transrel(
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
    /// nondeterminism), and remembers it in `first` (only then).
    pub(super) fn record(
        &self,
        first: &mut FxHashMap<(u64, EventId), (u64, usize, usize)>,
        states: &BTreeMap<u64, StateDecl>,
        alphabet: &Alphabet,
        (x, ev, y): (u64, EventId, u64),
        (start, end): (usize, usize),
    ) -> Result<(), Diagnostic> {
        // The map serves this error alone: nothing to remember when
        // nondeterminism is allowed (the default).
        if self.options.allow_nondeterminism {
            return Ok(());
        }
        match first.get(&(x, ev)) {
            Some(&(y0, s, e)) if y0 != y => {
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

    /// The next token inside a transition; the file or section must not end.
    pub(super) fn element(&mut self, open: &Tok, sec: &str) -> Result<Tok, Diagnostic> {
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
    pub(super) fn state_set(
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
