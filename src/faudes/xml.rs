//! The XML format of libFAUDES's `XWrite`, read by the full reader:
//! `<Event>` elements in `<Alphabet>`, `<StateSet>` with `<State>` and
//! `<Consecutive>`, and `<TransitionRelation>` with `<Transition>`.

use super::lex::{Tok, TokKind};
use super::native::{Parser, StateDecl};
use super::{attr, flag_value};
use crate::des::{Alphabet, EventId};
use crate::diagnostics::Diagnostic;
use rustc_hash::FxHashMap;
use std::collections::BTreeMap;

impl Parser<'_> {
    /// Reads the children of an XML element opened by `open` (unless it was
    /// empty), handing each child tag to `child`; other content is an error.
    pub(super) fn xml_children(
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
    pub(super) fn xml_event(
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
        alphabet.set_attributes(id, controllable, observable);
        Ok(())
    }

    /// `<StateSet>` with `<State id=".." name="..">` (children `<Initial/>`,
    /// `<Marked/>`) and `<Consecutive from=".." to=".."/>`.
    #[allow(clippy::type_complexity)]
    pub(super) fn xml_states(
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
                    self.room_for(&t, decls.len(), 1)?;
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
    pub(super) fn xml_transrel(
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
}
