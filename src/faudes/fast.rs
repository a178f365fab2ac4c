//! The fast path of the `.gen` reader: the native format as sctc,
//! libFAUDES and most tools write it, read at disk speed.
//!
//! The zero-copy lexer of `lex.rs` over the bytes (an iterator of tokens
//! that borrow the text: no token vector, no `String` per token); no table
//! from libFAUDES' numeric state indices to ids when they are the usual
//! `1..n`, a dense one when compact, a hash only for sparse indices; state
//! names borrowed from the text until they are copied once into the
//! automaton's name storage, and resolved by arithmetic when they follow
//! the pattern `prefix + number` ([`Numbered`]), else by a table looked
//! up a batch of targets at a time (`name_table.rs`); sections reserved
//! from their line counts; transitions packed into CSR rows without a
//! sort when the file lists them by source, as writers do.
//!
//! It keeps no spans. Whenever the input leaves the common subset — an
//! error of any kind, XML, escapes, attributes after elements, explicit
//! `name#index`, implicit states or events, a name clash — it gives up
//! (`None`) and the full reader in `mod.rs` reads the file again, which
//! either accepts it or reports the error with its exact place. So the
//! fast path can only make accepted files faster, never change what is
//! accepted or what an error says; the tests below check that both paths
//! give the same automaton.

use super::lex::zero_copy::{Bail, Lex, R, Tok, attr};
use super::name_table::{BATCH, NameTable, same};
use super::{ReadOptions, hex_flags, is_faudes_symbol, option_flags, section_position};
use crate::des::automaton::{CsrBuilder, RawParts, StateNames};
use crate::des::{Alphabet, Automaton, BitSet, Edge, EventId, StateId};
use rustc_hash::FxHashMap;
use std::sync::Arc;

/// The table from libFAUDES indices to state ids: none at all for the
/// usual `1..n` (and for named states, which are numbered so), dense when
/// the indices are compact, hashed otherwise.
enum IndexTable {
    /// Index `i` is state `i - 1`, for `1 ≤ i ≤ n`.
    Identity(usize),
    Dense(Vec<StateId>),
    Hash(FxHashMap<u32, StateId>),
}

const NONE: StateId = u32::MAX;

impl IndexTable {
    /// The table of `indices` (distinct, in id order).
    fn new(indices: &[u32]) -> Self {
        let n = indices.len();
        if indices
            .iter()
            .enumerate()
            .all(|(i, &d)| d as usize == i + 1)
        {
            return IndexTable::Identity(n);
        }
        let max = indices.iter().copied().max().unwrap_or(0) as usize;
        if max <= 2 * n + 1024 {
            let mut t = vec![NONE; max + 1];
            for (id, &idx) in indices.iter().enumerate() {
                t[idx as usize] = id as StateId;
            }
            IndexTable::Dense(t)
        } else {
            IndexTable::Hash(
                indices
                    .iter()
                    .enumerate()
                    .map(|(id, &idx)| (idx, id as StateId))
                    .collect(),
            )
        }
    }

    #[inline]
    fn get(&self, idx: u64) -> Option<StateId> {
        match self {
            &IndexTable::Identity(n) => (1..=n as u64).contains(&idx).then(|| (idx - 1) as StateId),
            IndexTable::Dense(t) => t.get(idx as usize).copied().filter(|&x| x != NONE),
            IndexTable::Hash(m) => m.get(&u32::try_from(idx).ok()?).copied(),
        }
    }
}

/// State names of one common form, `prefix` followed by the decimal
/// number `base + id` (`q0, q1, …`, `s1, s2, …`: what most tools write), so
/// that a name is resolved by arithmetic instead of a hash lookup.
#[derive(Clone, Copy)]
struct Numbered<'a> {
    prefix: &'a str,
    base: u64,
}

impl<'a> Numbered<'a> {
    /// A name as a non-empty prefix and its trailing number, written
    /// without leading zeros (`q01` is not `q1`: no split, so that every
    /// number has one spelling and the names of a numbered set are exactly
    /// `prefix + (base + id)`).
    #[inline]
    fn split(name: &str) -> Option<(&str, u64)> {
        let b = name.as_bytes();
        // The digits from the end, their value accumulated on the way.
        let (mut i, mut v, mut scale) = (b.len(), 0u64, 1u64);
        while i > 0 && b.len() - i < 18 {
            let d = b[i - 1].wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            v += u64::from(d) * scale;
            scale *= 10;
            i -= 1;
        }
        let digits = b.len() - i;
        let leading_zero = digits > 1 && b[i] == b'0';
        // 18 digits and more left is a longer number: not split.
        let longer = i > 0 && b[i - 1].is_ascii_digit();
        if digits == 0 || i == 0 || leading_zero || longer {
            return None;
        }
        Some((&name[..i], v))
    }

    /// The id of the state `name` names, when it is one of the first `n`.
    /// Equivalent to [`Numbered::split`] and a comparison (a prefix from
    /// `split` ends in no digit, so `name` splits into it exactly when the
    /// rest is all digits), but reads the digits forwards once, which this
    /// test on every state reference of a file needs.
    #[inline]
    fn id(self, name: &str, n: usize) -> Option<StateId> {
        let b = name.as_bytes();
        let p = self.prefix.as_bytes();
        let digits = b.get(p.len()..)?;
        let leading_zero = digits.len() > 1 && digits[0] == b'0';
        if digits.is_empty() || digits.len() > 18 || leading_zero || !same(&b[..p.len()], p) {
            return None;
        }
        let mut v = 0u64;
        for &c in digits {
            let d = c.wrapping_sub(b'0');
            if d > 9 {
                return None;
            }
            v = v * 10 + u64::from(d);
        }
        let k = v.checked_sub(self.base)?;
        (k < n as u64).then_some(k as StateId)
    }
}

/// The states of a file: libFAUDES indices in id order, and the names
/// (copied once, in id order, into the automaton's own name storage).
struct States<'a> {
    /// The indices of anonymous states (named states have `1..=n`, kept
    /// by `by_index` alone).
    indices: Vec<u32>,
    by_index: IndexTable,
    names: StateNames,
    /// Set when every name is numbered (then `by_name` stays empty).
    numbered: Option<Numbered<'a>>,
    /// Name → id for names out of any pattern (else empty).
    by_name: NameTable,
}

impl<'a> States<'a> {
    fn empty() -> Self {
        States {
            indices: Vec::new(),
            by_index: IndexTable::Identity(0),
            names: StateNames::new(),
            numbered: None,
            by_name: NameTable::with_capacity(0),
        }
    }

    /// The number of states: anonymous and named states never mix.
    fn len(&self) -> usize {
        self.indices.len().max(self.names.len())
    }

    /// Whether state `id` is named `name`.
    #[inline]
    fn is(&self, id: StateId, name: &str) -> bool {
        self.names
            .get_bytes(id as usize)
            .is_some_and(|n| same(n, name.as_bytes()))
    }

    /// Whether names are looked up in `by_name`.
    fn hashed(&self) -> bool {
        self.numbered.is_none() && !self.names.is_empty()
    }

    /// [`States::resolve`], trying `guess` first: writers list transitions
    /// by source, so the source of a transition is mostly the previous one
    /// or the next state, and a comparison with its name saves a hash
    /// lookup.
    /// An unquoted number is an index even where a state is named by it
    /// (`"5"`), so it never takes the guess.
    #[inline]
    fn resolve_near(&self, t: Tok<'_>, guess: StateId) -> R<StateId> {
        if let Tok::Quoted(name) | Tok::Word(name) = t
            && self.hashed()
            && t.index_value()?.is_none()
        {
            for g in [guess, guess.wrapping_add(1)] {
                if self.is(g, name) {
                    return Ok(g);
                }
            }
        }
        self.resolve(t)
    }

    /// A state reference: an unquoted number is an index, anything else a name.
    #[inline]
    fn resolve(&self, t: Tok<'_>) -> R<StateId> {
        if let Some(idx) = t.index_value()? {
            return self.by_index.get(idx).ok_or(Bail);
        }
        let name = t.string().ok_or(Bail)?;
        if let Some(numbered) = self.numbered {
            return numbered.id(name, self.len()).ok_or(Bail);
        }
        self.by_name.find(&self.names, name.as_bytes()).ok_or(Bail)
    }
}

/// The events looked up last, direct-mapped by a few bytes of the name:
/// a small alphabet used in no particular order (a random plant) is then
/// resolved by one comparison instead of a hash lookup.
struct EventCache([EventId; 256]);

impl EventCache {
    const EMPTY: EventId = EventId::MAX;
    /// An alphabet this small is looked up in the cache alone.
    const SMALL: usize = 256;

    fn new() -> Self {
        EventCache([Self::EMPTY; 256])
    }

    #[inline]
    fn get(&mut self, alphabet: &Alphabet, name: &str) -> R<EventId> {
        let b = name.as_bytes();
        let (&first, &last) = b.first().zip(b.last()).ok_or(Bail)?;
        let k = (b.len() * 37 + usize::from(first) * 11 + usize::from(last)) & 255;
        let id = self.0[k];
        if id != Self::EMPTY && same(alphabet.name(id).as_bytes(), b) {
            return Ok(id);
        }
        let id = alphabet.get(name).ok_or(Bail)?;
        self.0[k] = id;
        Ok(id)
    }
}

/// State references waiting for a batched lookup by name, in file order.
struct Lookups<'a> {
    len: usize,
    /// The name, or empty when `id` already holds the state (no state has
    /// an empty name).
    key: [&'a [u8]; BATCH],
    id: [StateId; BATCH],
}

impl<'a> Lookups<'a> {
    fn new() -> Self {
        Lookups {
            len: 0,
            key: [&[]; BATCH],
            id: [0; BATCH],
        }
    }

    fn is_full(&self) -> bool {
        self.len == BATCH
    }

    /// Adds a reference: an index is resolved at once, a name waits.
    #[inline(always)]
    fn push(&mut self, t: Tok<'a>, states: &States) -> R<()> {
        let k = self.len;
        match t.index_value()? {
            Some(idx) => {
                self.id[k] = states.by_index.get(idx).ok_or(Bail)?;
                self.key[k] = &[];
            }
            None => match t.string() {
                Some(name) if !name.is_empty() => self.key[k] = name.as_bytes(),
                _ => return Err(Bail),
            },
        }
        self.len += 1;
        Ok(())
    }

    /// The states of the references pushed, in order; empties the batch.
    fn resolve(&mut self, states: &States) -> R<&[StateId]> {
        let n = std::mem::take(&mut self.len);
        states
            .by_name
            .find_batch(&states.names, &self.key[..n], &mut self.id)
            .ok_or(Bail)?;
        Ok(&self.id[..n])
    }
}

/// Transitions whose targets wait for a batched lookup, in file order.
struct Pending<'a> {
    source: [StateId; BATCH],
    event: [EventId; BATCH],
    targets: Lookups<'a>,
}

impl<'a> Pending<'a> {
    fn new() -> Self {
        Pending {
            source: [0; BATCH],
            event: [0; BATCH],
            targets: Lookups::new(),
        }
    }

    #[inline]
    fn push(&mut self, x: StateId, event: EventId, t: Tok<'a>, states: &States) -> R<()> {
        let k = self.targets.len;
        self.source[k] = x;
        self.event[k] = event;
        self.targets.push(t, states)
    }

    /// Resolves the targets and pushes the transitions.
    fn flush(&mut self, states: &States, out: &mut CsrBuilder) -> R<()> {
        let targets = self.targets.resolve(states)?;
        for (k, &target) in targets.iter().enumerate() {
            out.push(
                self.source[k],
                Edge {
                    event: self.event[k],
                    target,
                },
            );
        }
        Ok(())
    }
}

struct Reader<'a> {
    lex: Lex<'a>,
    peeked: Option<Tok<'a>>,
    options: ReadOptions,
}

impl<'a> Reader<'a> {
    #[inline]
    fn next(&mut self) -> R<Tok<'a>> {
        match self.peeked.take() {
            Some(t) => Ok(t),
            None => self.lex.next_tok()?.ok_or(Bail),
        }
    }

    #[inline]
    fn peek(&mut self) -> R<Option<Tok<'a>>> {
        if self.peeked.is_none() {
            self.peeked = self.lex.next_tok()?;
        }
        Ok(self.peeked)
    }

    /// Bails when the next token is an attribute the full reader would skip.
    #[inline]
    fn no_attribute(&mut self) -> R<()> {
        match self.peek()? {
            Some(t) if t.is_attribute() => Err(Bail),
            _ => Ok(()),
        }
    }

    fn parse_index(d: &str) -> R<u64> {
        match d.parse::<u64>() {
            Ok(v) if v >= 1 && v <= u32::MAX as u64 => Ok(v),
            _ => Err(Bail),
        }
    }

    fn alphabet(&mut self, sec: &str) -> R<Alphabet> {
        let (lines, _) = self.lex.lines_until_end(sec);
        let mut alphabet = Alphabet::with_capacity(lines);
        loop {
            let t = self.next()?;
            if t.is_end(sec) {
                return Ok(alphabet);
            }
            let name = t.string().ok_or(Bail)?;
            if !is_faudes_symbol(name) || alphabet.contains(name) {
                return Err(Bail);
            }
            let mut attributes = (false, true);
            match self.peek()? {
                Some(Tok::Option(flags)) => {
                    self.peeked = None;
                    attributes = option_flags(flags, attributes);
                }
                Some(a) if a.hex().is_some() => {
                    self.peeked = None;
                    attributes = hex_flags(a.hex().unwrap_or(0));
                }
                _ => {}
            }
            let (controllable, observable) = attributes;
            self.no_attribute()?;
            let id = alphabet.insert(name, controllable);
            alphabet.set_attributes(id, controllable, observable);
        }
    }

    fn states(&mut self, sec: &str) -> R<States<'a>> {
        let (lines, bytes) = self.lex.lines_until_end(sec);
        let mut st = States::empty();
        st.names = StateNames::with_capacity(lines, bytes.saturating_sub(lines));
        let mut anonymous = false;
        let mut hashed = false;
        let mut first = true;
        loop {
            let t = self.next_plain()?;
            if t.is_end(sec) {
                break;
            }
            match t {
                Tok::Begin {
                    name: "Consecutive",
                    empty: false,
                    ..
                } if first => {
                    let lo = Self::parse_index(self.next()?.index().ok_or(Bail)?)?;
                    let hi = Self::parse_index(self.next()?.index().ok_or(Bail)?)?;
                    if self.next()? != Tok::End("Consecutive") || hi < lo {
                        return Err(Bail);
                    }
                    if (st.len() as u64).saturating_add(hi - lo + 1)
                        > self.options.max_states as u64
                    {
                        return Err(Bail);
                    }
                    // (`parse_index` bounds both by `u32::MAX`.)
                    st.indices.extend(lo as u32..=hi as u32);
                    anonymous = true;
                }
                // An attribute after the previous state (the full reader
                // skips it) is left to the full reader.
                _ if !first && t.is_attribute() => return Err(Bail),
                _ if t.index().is_some() => {
                    let idx = Self::parse_index(t.index().unwrap_or_default())?;
                    st.indices.push(idx as u32);
                    anonymous = true;
                }
                Tok::Quoted(name) | Tok::Word(name) => {
                    // (A symbol holds no `#`: no `name#index` here.)
                    if !is_faudes_symbol(name) {
                        return Err(Bail);
                    }
                    let id = st.len() as StateId;
                    if !hashed {
                        let numbered = match (st.numbered, id) {
                            (None, 0) => {
                                st.numbered = Numbered::split(name)
                                    .map(|(prefix, base)| Numbered { prefix, base });
                                st.numbered.is_some()
                            }
                            (Some(n), _) => n.id(name, id as usize + 1) == Some(id),
                            (None, _) => false,
                        };
                        // Out of the pattern: the names go into `by_name`
                        // once all are read.
                        hashed = !numbered;
                    }
                    st.names.push(name);
                }
                _ => return Err(Bail),
            }
            first = false;
            // An anonymous state is named by its index, which may clash
            // with a name: the full reader checks and says so.
            if anonymous && !st.names.is_empty() {
                return Err(Bail);
            }
        }
        // Every state counts against the limit, not only ranges (the full
        // reader says where the limit is passed).
        if st.len() > self.options.max_states {
            return Err(Bail);
        }
        if hashed {
            st.numbered = None;
            // A name clash: the full reader says where.
            st.by_name = NameTable::build(&st.names).ok_or(Bail)?;
        }
        // States are numbered in increasing libFAUDES index (names come
        // in increasing order, so only anonymous states are ever sorted).
        if !st.indices.windows(2).all(|w| w[0] < w[1]) {
            st.indices.sort_unstable();
            if st.indices.windows(2).any(|w| w[0] == w[1]) {
                return Err(Bail);
            }
        }
        st.by_index = if st.names.is_empty() {
            IndexTable::new(&st.indices)
        } else {
            IndexTable::Identity(st.names.len())
        };
        Ok(st)
    }

    /// The next token, a plain word read without the general lexer when
    /// it is one (see [`Lex::plain_word`]).
    #[inline]
    fn next_plain(&mut self) -> R<Tok<'a>> {
        if self.peeked.is_none()
            && let Some(w) = self.lex.plain_word()
        {
            return Ok(Tok::Word(w));
        }
        self.next()
    }

    fn transrel(&mut self, sec: &str, alphabet: &Alphabet, states: &States) -> R<CsrBuilder> {
        let (lines, _) = self.lex.lines_until_end(sec);
        let mut out = CsrBuilder::with_capacity(states.len(), lines);
        let mut pending = Pending::new();
        let mut events = EventCache::new();
        let hashed = states.hashed();
        let (mut last, mut last_event, mut last_target) = (0, 0, 0);
        let mut first = true;
        loop {
            let t = self.next_plain()?;
            if t.is_end(sec) {
                pending.flush(states, &mut out)?;
                return Ok(out);
            }
            // An attribute after the previous transition (the full reader
            // skips it): the general path checked it by a peek.
            if !first && t.is_attribute() {
                return Err(Bail);
            }
            first = false;
            let x = states.resolve_near(t, last)?;
            last = x;
            // A small alphabet's names stay in L1: the cache finds an event
            // by one comparison. A large one's do not, but its events follow
            // patterns (a plant with an observation event per region lists
            // them in region order): the previous one or the next is tried
            // before the cache and a hash lookup. Targets follow patterns too.
            let e = self.next_plain()?.string().ok_or(Bail)?;
            let event = if alphabet.len() <= EventCache::SMALL {
                events.get(alphabet, e)?
            } else {
                match [last_event, last_event + 1].into_iter().find(|&g| {
                    (g as usize) < alphabet.len() && same(alphabet.name(g).as_bytes(), e.as_bytes())
                }) {
                    Some(g) => g,
                    None => events.get(alphabet, e)?,
                }
            };
            last_event = event;
            let t = self.next_plain()?;
            if hashed {
                // Targets are where a random file's lookups miss the
                // cache: they are resolved a batch at a time.
                pending.push(x, event, t, states)?;
                if pending.targets.is_full() {
                    pending.flush(states, &mut out)?;
                }
                continue;
            }
            let target = states.resolve_near(t, last_target)?;
            last_target = target.wrapping_add(1);
            out.push(x, Edge { event, target });
        }
    }

    fn state_set(&mut self, sec: &str, states: &States) -> R<Vec<StateId>> {
        let mut out = Vec::new();
        let mut batch = Lookups::new();
        let mut first = true;
        loop {
            let t = self.next_plain()?;
            if t.is_end(sec) {
                out.extend_from_slice(batch.resolve(states)?);
                return Ok(out);
            }
            // An attribute after a state: the full reader skips it.
            if !first && t.is_attribute() {
                return Err(Bail);
            }
            first = false;
            if states.hashed() {
                // Marked states are a random sample: looked up in batches.
                batch.push(t, states)?;
                if batch.is_full() {
                    out.extend_from_slice(batch.resolve(states)?);
                }
            } else {
                out.push(states.resolve(t)?);
            }
        }
    }

    fn parse(&mut self) -> R<Automaton> {
        let Tok::Begin {
            name: "Generator",
            attrs,
            empty: false,
        } = self.next()?
        else {
            return Err(Bail);
        };
        let mut name = attr(attrs, "name")?.unwrap_or("Generator");
        if let Some(s) = self.peek()?.and_then(Tok::string) {
            name = s;
            self.peeked = None;
        }
        let mut alphabet: Option<Alphabet> = None;
        let mut states: Option<States> = None;
        let mut trans = None;
        let (mut initial, mut marked) = (Vec::new(), Vec::new());
        let mut next_section = 0usize;
        let mut seen_transrel = false;
        loop {
            let (sec, empty) = match self.next()? {
                Tok::End("Generator") if seen_transrel => break,
                Tok::Begin { name, empty, .. } => (name, empty),
                _ => return Err(Bail),
            };
            let k = section_position(sec).ok_or(Bail)?;
            if k < next_section
                || (k > 2 && !seen_transrel)
                || matches!(sec, "StateSet" | "TransitionRelation")
            {
                return Err(Bail);
            }
            next_section = k + 1;
            match k {
                0 => {
                    alphabet = Some(if empty {
                        Alphabet::new()
                    } else {
                        self.alphabet(sec)?
                    })
                }
                1 => {
                    states = Some(if empty {
                        States::empty()
                    } else {
                        self.states(sec)?
                    })
                }
                2 => {
                    seen_transrel = true;
                    if !empty {
                        // Events and states declared by their use alone
                        // (no or an empty Alphabet or States) are left to
                        // the full reader.
                        let (Some(al), Some(st)) = (&alphabet, &states) else {
                            return Err(Bail);
                        };
                        if al.is_empty() || st.len() == 0 {
                            return Err(Bail);
                        }
                        trans = Some(self.transrel(sec, al, st)?);
                    }
                }
                _ => {
                    if !empty {
                        let st = states.get_or_insert_with(States::empty);
                        let set = self.state_set(sec, st)?;
                        if k == 3 {
                            initial = set;
                        } else {
                            marked = set;
                        }
                    }
                }
            }
        }
        if self.peek()?.is_some() {
            return Err(Bail);
        }
        let states = states.unwrap_or_else(States::empty);
        let n = states.len();
        let dense = matches!(states.by_index, IndexTable::Identity(_));
        let mut names = states.names;
        if names.is_empty() && !dense {
            for d in &states.indices {
                names.push_with(|buf| {
                    use std::fmt::Write as _;
                    let _ = write!(buf, "{d}");
                });
            }
        }
        let (offsets, edges) = trans.unwrap_or_else(|| CsrBuilder::new(n)).finish();
        let mut marked_set = BitSet::new(n);
        for x in marked {
            marked_set.insert(x as usize);
        }
        let a = RawParts {
            name: name.to_string(),
            alphabet: Arc::new(alphabet.unwrap_or_default()),
            labels: crate::des::StateLabels::names(names),
            initial,
            marked: marked_set,
            offsets,
            edges,
        }
        .into_automaton();
        if !self.options.allow_nondeterminism && !a.is_deterministic() {
            // The full reader reports both transitions.
            return Err(Bail);
        }
        Ok(a)
    }
}

/// Reads `text` on the fast path; `None` when the full reader must.
pub(super) fn parse(text: &str, options: &ReadOptions) -> Option<Automaton> {
    Reader {
        lex: Lex { text, pos: 0 },
        peeked: None,
        options: *options,
    }
    .parse()
    .ok()
}

#[cfg(test)]
mod tests {
    use super::super::{Lexer, Parser, ReadOptions, write_gen};
    use crate::des::random::{RandomParams, SplitMix64, random_alphabet, random_automaton};
    use crate::des::{Automaton, StateId};
    use crate::diagnostics::SourceFile;

    /// The full reader alone.
    fn full(text: &str, options: &ReadOptions) -> Result<Automaton, String> {
        let f = SourceFile::new("t.gen", text);
        let toks = Lexer::new(&f).tokenize().map_err(|d| d.message)?;
        Parser {
            file: &f,
            toks,
            pos: 0,
            options: *options,
        }
        .parse()
        .map_err(|d| d.message)
    }

    /// Everything an automaton holds, for comparison.
    fn parts(a: &Automaton) -> String {
        let events: Vec<_> = a
            .alphabet()
            .iter()
            .map(|(_, e)| (e.name.clone(), e.controllable, e.observable))
            .collect();
        let names: Vec<String> = if a.has_state_names() {
            (0..a.num_states() as StateId)
                .map(|x| a.state_name(x))
                .collect()
        } else {
            Vec::new()
        };
        let trans: Vec<_> = a.transitions().collect();
        let marked: Vec<_> = a.marked_states().collect();
        format!(
            "{} {events:?} {} {names:?} {trans:?} {:?} {marked:?}",
            a.name,
            a.num_states(),
            a.initial()
        )
    }

    fn same(text: &str, options: &ReadOptions) -> bool {
        let fast = super::parse(text, options);
        match (fast, full(text, options)) {
            (Some(f), Ok(g)) => {
                assert_eq!(parts(&f), parts(&g), "{text}");
                true
            }
            (Some(f), Err(e)) => panic!(
                "fast path accepts what the full reader rejects ({e}): {}\n{text}",
                parts(&f)
            ),
            (None, _) => false,
        }
    }

    #[test]
    fn the_fast_path_reads_what_the_writer_writes_as_the_full_reader_does() {
        let options = ReadOptions::default();
        for seed in 0..300u64 {
            let mut rng = SplitMix64::new(0xfa57_0000 + seed);
            let alphabet = random_alphabet(&mut rng, 1 + (seed % 5) as usize, 0.5);
            let params = RandomParams {
                states: 1 + (seed % 9) as usize,
                density: 0.4,
                marked: 0.4,
                unreachable: (seed % 3 == 1) as usize,
                blocking: (seed % 4 == 2) as usize,
                named_states: seed % 2 == 0,
                initial_states: (seed % 5) as usize % 3,
                nondeterminism: if seed % 3 == 0 { 0.3 } else { 0.0 },
            };
            let a = random_automaton(&mut rng, &format!("g{seed}"), &alphabet, &params);
            let text = write_gen(&a);
            assert!(
                same(&text, &options),
                "the fast path gave up on the writer's output:\n{text}"
            );
            // Strict mode: nondeterministic input goes to the full reader.
            let strict = ReadOptions {
                allow_nondeterminism: false,
                ..options
            };
            assert_eq!(same(&text, &strict), a.is_deterministic(), "{text}");
        }
    }

    #[test]
    fn hand_written_files_agree_or_go_to_the_full_reader() {
        let options = ReadOptions::default();
        let taken = [
            // An unquoted number is an index, also beside states named by
            // numbers: `1` here is state "2" (index 1), not state "1".
            "<Generator><Alphabet> a </Alphabet><States> \"2\" \"1\" </States><TransRel> \"2\" a \"1\" 1 a 2 </TransRel></Generator>",
            "<Generator> \"g\" <Alphabet> a +C+ b 0x03 'c' +o+ </Alphabet> <States> x 'y' </States> <TransRel> x a y y c x </TransRel> </Generator>",
            "<Generator>\n% comment\n<A> a </A> <S> <Consecutive> 3 5 </Consecutive> 9 </S> <T> 3 a 9 9 a 3 3 a 9 </T> <I> 3 </I> <M> 9 5 </M>\n</Generator>\n",
            "<?xml version=\"1.0\"?><!-- c --><Generator name='n' ftype=\"System\"><Alphabet/><States/><TransRel/></Generator>",
            "<Generator><Alphabet> a </Alphabet><States> 2 1 </States><TransRel> 1 a 2 2 a 1 </TransRel><InitStates> 2 </InitStates></Generator>",
        ];
        for t in taken {
            assert!(same(t, &options), "{t}");
        }
        // Each of these leaves the common subset: the full reader decides.
        let left = [
            "<Generator><Alphabet> a&amp;b </Alphabet><States> x </States><TransRel/></Generator>",
            "<Generator><Alphabet> a </Alphabet><States> x#3 </States><TransRel/></Generator>",
            "<Generator><Alphabet> a </Alphabet><States> x 2 </States><TransRel/></Generator>",
            "<Generator><Alphabet> a </Alphabet><TransRel> x a y </TransRel></Generator>",
            "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel> x a x +A+ </TransRel></Generator>",
            "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel> x a x </TransRel></Generator> extra",
            "<Generator><Alphabet> a </Alphabet><States> x </States><TransRel> x b x </TransRel></Generator>",
            "<Generator><Alphabet> a </Alphabet><States> x x </States><TransRel/></Generator>",
            "<Generator><X a=b/><Alphabet/><TransRel/></Generator>",
            "<Generator><StateSet><State id=\"1\"/></StateSet><TransitionRelation/></Generator>",
            "<Generator><Alphabet> a </Alphabet><States> <Consecutive> 1 4294967295 </Consecutive> </States><TransRel/></Generator>",
        ];
        for t in left {
            assert!(!same(t, &options), "the fast path took {t}");
        }
    }

    /// A random automaton of `n` states (named by `name`), written out.
    fn written(seed: u64, n: usize, name: impl Fn(usize) -> String) -> String {
        let mut rng = SplitMix64::new(seed);
        let alphabet = random_alphabet(&mut rng, 4, 0.5);
        let params = RandomParams {
            states: n,
            density: 0.5,
            marked: 0.3,
            named_states: false,
            ..RandomParams::default()
        };
        let a = random_automaton(&mut rng, "g", &alphabet, &params);
        let names: Vec<String> = (0..n).map(name).collect();
        write_gen(&a.with_state_names(names))
    }

    #[test]
    fn every_naming_scheme_reads_as_the_full_reader_reads_it() {
        let options = ReadOptions::default();
        let n = 300; // several batches of lookups, and the table grows
        type Naming = Box<dyn Fn(usize) -> String>;
        let schemes: [(&str, Naming); 7] = [
            ("numbered from 0", Box::new(|k| format!("q{k}"))),
            ("numbered from 1", Box::new(|k| format!("s{}", k + 1))),
            (
                "numbered from 7, long prefix",
                Box::new(|k| format!("M1.idle_{}", k + 7)),
            ),
            (
                "numbers shuffled",
                Box::new(|k| format!("q{}", (k * 7919) % 300)),
            ),
            ("leading zeros", Box::new(|k| format!("q{k:03}"))),
            (
                "the pattern breaks late",
                Box::new(|k| {
                    if k == 299 {
                        "last".into()
                    } else {
                        format!("q{k}")
                    }
                }),
            ),
            (
                "words",
                Box::new(|k| format!("{}|{}", ["idle", "busy", "down"][k % 3], k / 3)),
            ),
        ];
        for (what, name) in &schemes {
            for seed in 0..4 {
                let text = written(0x5eed_0000 + seed, n, name);
                assert!(
                    same(&text, &options),
                    "{what}: the fast path gave up:\n{text}"
                );
            }
        }
    }

    #[test]
    fn a_reference_to_no_state_goes_to_the_full_reader_under_every_scheme() {
        let options = ReadOptions::default();
        // `q01` is not `q1`, `q300` is one past the last, `q-1` and `q`
        // are no numbers: none may resolve to a state.
        type Naming = fn(usize) -> String;
        let schemes: [(&str, Naming); 2] = [
            ("numbered", |k| format!("q{k}")),
            ("shuffled", |k| format!("q{}", (k * 7919) % 300)),
        ];
        for (what, name) in schemes {
            let text = written(0x5eed_1000, 300, name);
            assert!(same(&text, &options), "{what}");
            for bad in ["q01", "q300", "q-1", "q", "q1x", "Q1"] {
                let broken = text.replacen(
                    "\n</TransRel>",
                    &format!("\nq1 {} {bad}\n</TransRel>", "a"),
                    1,
                );
                let event = text
                    .split("<Alphabet>")
                    .nth(1)
                    .and_then(|t| t.split_whitespace().next())
                    .unwrap_or_default();
                let broken = broken.replace("\nq1 a ", &format!("\nq1 {event} "));
                assert!(
                    super::parse(&broken, &options).is_none(),
                    "{what}: {bad} resolved"
                );
                assert!(full(&broken, &options).is_err(), "{what}: {bad}");
            }
        }
        // Two states of one name, out of any pattern (the writer never
        // writes that: it is edited in): the full reader says where.
        let text = written(0x5eed_2000, 300, |k| format!("x{}", (k * 7919) % 300));
        assert!(same(&text, &options));
        let clash = text.replacen("\nx0\n", "\nx1\n", 1);
        assert_ne!(clash, text);
        assert!(super::parse(&clash, &options).is_none());
        assert!(full(&clash, &options).is_err());
    }
}
