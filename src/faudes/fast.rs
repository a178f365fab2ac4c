//! The fast path of the `.gen` reader: the native format as sctc,
//! libFAUDES and most tools write it, read at disk speed.
//!
//! The zero-copy lexer of `lex.rs` over the bytes (an iterator of tokens
//! that borrow the text: no token vector, no `String` per token), a dense table from
//! libFAUDES' numeric state indices to state ids (a hash only for sparse
//! indices), state names borrowed from the text until they are copied once
//! into the automaton's name storage, and transitions packed into CSR rows
//! without a sort when the file lists them by source, as writers do.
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
use super::{ReadOptions, is_faudes_symbol, section_position};
use crate::des::automaton::{CsrBuilder, RawParts, StateNames};
use crate::des::{Alphabet, Automaton, BitSet, Edge, StateId};
use hashbrown::HashTable;
use rustc_hash::{FxBuildHasher, FxHashMap};
use std::hash::BuildHasher;
use std::sync::Arc;

/// The table from libFAUDES indices to state ids: dense when the indices
/// are compact (the usual `1..n`), hashed otherwise.
enum IndexTable {
    Dense(Vec<StateId>),
    Hash(FxHashMap<u64, StateId>),
}

const NONE: StateId = u32::MAX;

impl IndexTable {
    fn new(indices: impl Iterator<Item = u64> + Clone, n: usize) -> Self {
        let max = indices.clone().max().unwrap_or(0);
        if max as usize <= 2 * n + 1024 {
            let mut t = vec![NONE; max as usize + 1];
            for (id, idx) in indices.enumerate() {
                t[idx as usize] = id as StateId;
            }
            IndexTable::Dense(t)
        } else {
            IndexTable::Hash(
                indices
                    .enumerate()
                    .map(|(id, idx)| (idx, id as StateId))
                    .collect(),
            )
        }
    }

    #[inline]
    fn get(&self, idx: u64) -> Option<StateId> {
        match self {
            IndexTable::Dense(t) => t.get(idx as usize).copied().filter(|&x| x != NONE),
            IndexTable::Hash(m) => m.get(&idx).copied(),
        }
    }
}

/// The states of a file: libFAUDES indices in id order, and the names
/// (copied once, in id order, into the automaton's own name storage).
struct States {
    indices: Vec<u64>,
    by_index: IndexTable,
    names: StateNames,
    /// Name → id, the table holding ids only: a key is compared against
    /// `names`, whose text is dense (a few bytes per state), so a lookup
    /// touches a 4-byte slot and that text instead of a 24-byte entry
    /// and the file's text far away, and costs no memory per name.
    by_name: HashTable<StateId>,
}

#[inline]
fn name_hash(name: &str) -> u64 {
    FxBuildHasher.hash_one(name)
}

impl States {
    fn empty() -> Self {
        States {
            indices: Vec::new(),
            by_index: IndexTable::Dense(Vec::new()),
            names: StateNames::new(),
            by_name: HashTable::new(),
        }
    }

    fn len(&self) -> usize {
        self.indices.len()
    }

    /// [`States::resolve`], trying `guess` first: writers list transitions
    /// by source, so the source of a transition is mostly the previous one
    /// or the next state, and a comparison with its name saves a hash
    /// lookup.
    #[inline]
    fn resolve_near(&self, t: Tok<'_>, guess: StateId) -> R<StateId> {
        if let Tok::Quoted(name) | Tok::Word(name) = t
            && !self.names.is_empty()
        {
            for g in [guess, guess.wrapping_add(1)] {
                if self.names.get(g as usize) == Some(name) {
                    return Ok(g);
                }
            }
        }
        self.resolve(t)
    }

    /// A state reference: an unquoted number is an index, anything else a name.
    #[inline]
    fn resolve(&self, t: Tok<'_>) -> R<StateId> {
        if let Some(d) = t.index() {
            let idx: u64 = d.parse().map_err(|_| Bail)?;
            return self.by_index.get(idx).ok_or(Bail);
        }
        let name = t.string().ok_or(Bail)?;
        self.by_name
            .find(name_hash(name), |&id| {
                self.names.get(id as usize) == Some(name)
            })
            .copied()
            .ok_or(Bail)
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
        let mut alphabet = Alphabet::new();
        loop {
            let t = self.next()?;
            if t == Tok::End(sec) {
                return Ok(alphabet);
            }
            let name = t.string().ok_or(Bail)?;
            if !is_faudes_symbol(name) || alphabet.contains(name) {
                return Err(Bail);
            }
            let (mut controllable, mut observable) = (false, true);
            match self.peek()? {
                Some(Tok::Option(flags)) => {
                    self.peeked = None;
                    for c in flags.chars() {
                        match c {
                            'C' => controllable = true,
                            'c' => controllable = false,
                            'O' => observable = true,
                            'o' => observable = false,
                            _ => {}
                        }
                    }
                }
                Some(a) if a.hex().is_some() => {
                    self.peeked = None;
                    let bits = a.hex().unwrap_or(0);
                    controllable = bits & 0x01 != 0;
                    observable = bits & 0x02 != 0;
                }
                _ => {}
            }
            self.no_attribute()?;
            let id = alphabet.insert(name, controllable);
            alphabet.event_mut(id).observable = observable;
        }
    }

    fn states(&mut self, sec: &str) -> R<States> {
        let mut st = States::empty();
        let mut anonymous = false;
        let mut next_index = 1u64;
        loop {
            let t = self.next()?;
            if t == Tok::End(sec) {
                break;
            }
            match t {
                Tok::Begin {
                    name: "Consecutive",
                    empty: false,
                    ..
                } => {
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
                    st.indices.extend(lo..=hi);
                    anonymous = true;
                    next_index += hi - lo + 1;
                }
                _ if t.index().is_some() => {
                    let idx = Self::parse_index(t.index().unwrap_or_default())?;
                    st.indices.push(idx);
                    anonymous = true;
                    next_index += 1;
                }
                Tok::Quoted(name) | Tok::Word(name) => {
                    if name.contains('#') || !is_faudes_symbol(name) {
                        return Err(Bail);
                    }
                    let id = st.len() as StateId;
                    let hash = name_hash(name);
                    let States { names, by_name, .. } = &mut st;
                    match by_name.entry(
                        hash,
                        |&k| names.get(k as usize) == Some(name),
                        |&k| name_hash(names.get(k as usize).unwrap_or_default()),
                    ) {
                        // A name clash: the full reader says where.
                        hashbrown::hash_table::Entry::Occupied(_) => return Err(Bail),
                        hashbrown::hash_table::Entry::Vacant(v) => {
                            v.insert(id);
                        }
                    }
                    names.push(name);
                    st.indices.push(next_index);
                    next_index += 1;
                }
                _ => return Err(Bail),
            }
            // An anonymous state is named by its index, which may clash
            // with a name: the full reader checks and says so.
            if anonymous && !st.names.is_empty() {
                return Err(Bail);
            }
            self.no_attribute()?;
        }
        // States are numbered in increasing libFAUDES index (names come
        // in increasing order, so only anonymous states are ever sorted).
        if !st.indices.windows(2).all(|w| w[0] < w[1]) {
            st.indices.sort_unstable();
            if st.indices.windows(2).any(|w| w[0] == w[1]) {
                return Err(Bail);
            }
        }
        st.by_index = IndexTable::new(st.indices.iter().copied(), st.len());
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
        let mut out = CsrBuilder::new(states.len());
        let (mut last, mut last_event, mut last_target) = (0, 0, 0);
        let mut first = true;
        loop {
            let t = self.next_plain()?;
            if t == Tok::End(sec) {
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
            // Events and targets follow patterns too (a plant with an
            // observation event per region lists them in region order):
            // the previous one or the next is tried before a hash lookup.
            let e = self.next_plain()?.string().ok_or(Bail)?;
            let event = [last_event, last_event + 1]
                .into_iter()
                .find(|&g| (g as usize) < alphabet.len() && alphabet.name(g) == e)
                .map_or_else(|| alphabet.get(e).ok_or(Bail), Ok)?;
            last_event = event;
            let target = states.resolve_near(self.next_plain()?, last_target)?;
            last_target = target.wrapping_add(1);
            out.push(x, Edge { event, target });
        }
    }

    fn state_set(&mut self, sec: &str, states: &States) -> R<Vec<StateId>> {
        let mut out = Vec::new();
        loop {
            let t = self.next()?;
            if t == Tok::End(sec) {
                return Ok(out);
            }
            out.push(states.resolve(t)?);
            self.no_attribute()?;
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
        let dense = states
            .indices
            .iter()
            .enumerate()
            .all(|(i, &d)| d == i as u64 + 1);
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
            state_names: names,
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
}
