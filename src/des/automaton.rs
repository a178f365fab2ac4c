//! The automaton G = (X, Σ, α, X0, Xm) and its builder.
//!
//! States and events are dense `u32` indices. Transitions are stored in
//! compressed sparse row form: the outgoing edges of state `x` are
//! `edges[offsets[x]..offsets[x + 1]]`, sorted by (event, target). That is
//! 8 bytes per transition plus 4 per state, which is what lets the
//! algorithms in this module tree run on millions of states, and the sorted
//! rows make `successor` a binary search and composition a merge.
//!
//! The type can hold a nondeterministic transition relation (several targets
//! for one state and event) because determinisation needs an input, and a
//! set of initial states because the paper's plant starts in every detection
//! state. Algorithms with language semantics deal with both explicitly (see
//! `determinize::language_deterministic`).

use hashbrown::HashTable;
use rustc_hash::{FxBuildHasher, FxHashMap};
use serde::Serialize;
use std::hash::BuildHasher;
use std::sync::Arc;

pub mod codec;

/// Index of a state in an [`Automaton`].
pub type StateId = u32;
/// Index of an event in an [`Alphabet`].
pub type EventId = u32;

/// An event with the attributes supervisory control needs.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Event {
    pub name: String,
    pub controllable: bool,
    /// Kept for partial observation; every algorithm here assumes full observation.
    pub observable: bool,
}

/// An interned set of events. Event ids are positions in insertion order,
/// so an alphabet built in a deterministic order numbers its events the same
/// way every time.
///
/// Each name is stored once, in its [`Event`]; the index is a table of
/// ids hashed by those names (a plant with an observation event per region
/// has hundreds of thousands of events, and a second copy of every name as
/// a map key doubled the alphabet's memory and allocations).
#[derive(Clone, Default)]
pub struct Alphabet {
    events: Vec<Event>,
    index: HashTable<EventId>,
}

#[inline]
fn name_hash(name: &str) -> u64 {
    FxBuildHasher.hash_one(name)
}

impl std::fmt::Debug for Alphabet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(&self.events).finish()
    }
}

impl Alphabet {
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty alphabet with room for `n` events.
    pub fn with_capacity(n: usize) -> Self {
        Alphabet {
            events: Vec::with_capacity(n),
            index: HashTable::with_capacity(n),
        }
    }

    /// Interns `name`. An event that is already present keeps its id and
    /// attributes.
    pub fn insert(&mut self, name: &str, controllable: bool) -> EventId {
        let Alphabet { events, index } = self;
        let entry = index.entry(
            name_hash(name),
            |&id| events[id as usize].name == name,
            |&id| name_hash(&events[id as usize].name),
        );
        match entry {
            hashbrown::hash_table::Entry::Occupied(o) => *o.get(),
            hashbrown::hash_table::Entry::Vacant(v) => {
                let id = events.len() as EventId;
                events.push(Event {
                    name: name.to_string(),
                    controllable,
                    observable: true,
                });
                v.insert(id);
                id
            }
        }
    }

    #[inline]
    pub fn get(&self, name: &str) -> Option<EventId> {
        self.index
            .find(name_hash(name), |&id| self.events[id as usize].name == name)
            .copied()
    }

    pub fn event(&self, id: EventId) -> &Event {
        &self.events[id as usize]
    }

    /// Sets an event's attributes (its name, the key of the index, stays).
    pub fn set_attributes(&mut self, id: EventId, controllable: bool, observable: bool) {
        let e = &mut self.events[id as usize];
        e.controllable = controllable;
        e.observable = observable;
    }

    pub fn name(&self, id: EventId) -> &str {
        &self.events[id as usize].name
    }

    pub fn is_controllable(&self, id: EventId) -> bool {
        self.events[id as usize].controllable
    }

    pub fn len(&self) -> usize {
        self.events.len()
    }

    pub fn is_empty(&self) -> bool {
        self.events.is_empty()
    }

    pub fn iter(&self) -> impl Iterator<Item = (EventId, &Event)> {
        self.events
            .iter()
            .enumerate()
            .map(|(i, e)| (i as EventId, e))
    }

    pub fn contains(&self, name: &str) -> bool {
        self.get(name).is_some()
    }
}

/// One outgoing transition: the event and the target state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Edge {
    pub event: EventId,
    pub target: StateId,
}

/// State names packed into one buffer: 4 bytes a state plus the text,
/// instead of a 24-byte `String` header and an allocation per state. Empty
/// means the states are anonymous.
///
/// The names may carry a *tag* a state: a `u64` that the layer which made
/// the automaton gives its states (a derived plant's: which region a state
/// is in) and reads back, through every composition, restriction and
/// single-member subset, without parsing a name. `des/` never interprets
/// it; 0 means no tag.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StateNames {
    buf: String,
    ends: Vec<u32>,
    /// One a state, or empty for none.
    tags: Vec<u64>,
}

impl StateNames {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn push(&mut self, name: &str) {
        self.buf.push_str(name);
        self.ends.push(self.buf.len() as u32);
    }

    /// Appends a name written by `f` straight into the buffer.
    pub fn push_with(&mut self, f: impl FnOnce(&mut String)) {
        f(&mut self.buf);
        self.ends.push(self.buf.len() as u32);
    }

    /// Empty names with room for `n` names of `bytes` bytes in all.
    pub fn with_capacity(n: usize, bytes: usize) -> Self {
        StateNames {
            buf: String::with_capacity(bytes),
            ends: Vec::with_capacity(n),
            tags: Vec::new(),
        }
    }

    /// Gives the states tags, one a state (see the type's header).
    pub fn set_tags(&mut self, tags: Vec<u64>) {
        assert_eq!(tags.len(), self.len(), "one tag a state");
        self.tags = tags;
    }

    /// The tag of state `i`, `None` for none (or 0).
    pub fn tag(&self, i: usize) -> Option<u64> {
        self.tags.get(i).copied().filter(|&t| t != 0)
    }

    /// Where name `i` lies in the buffer.
    #[inline]
    fn range(&self, i: usize) -> Option<std::ops::Range<usize>> {
        let end = *self.ends.get(i)? as usize;
        let start = i.checked_sub(1).map_or(0, |j| self.ends[j] as usize);
        Some(start..end)
    }

    pub fn get(&self, i: usize) -> Option<&str> {
        self.buf.get(self.range(i)?)
    }

    /// [`StateNames::get`] as bytes, without the check that the slice
    /// falls on character boundaries (a reader's lookups compare bytes).
    #[inline]
    pub fn get_bytes(&self, i: usize) -> Option<&[u8]> {
        self.buf.as_bytes().get(self.range(i)?)
    }

    pub fn len(&self) -> usize {
        self.ends.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    pub fn iter(&self) -> impl Iterator<Item = &str> {
        (0..self.len()).map(|i| self.get(i).unwrap_or_default())
    }
}

impl From<Vec<String>> for StateNames {
    fn from(v: Vec<String>) -> Self {
        let mut n = StateNames::new();
        for s in &v {
            n.push(s);
        }
        n
    }
}

/// How the states of an automaton are named. Names are data only where
/// they were given (a file, a `.sct` body); a composed state keeps the
/// states of its components, and its name `a|b|c` is built from theirs
/// only when shown or written. The names of a 20-component product were
/// 60 bytes a state and most of its memory; the tuple of a binary product
/// is 8. Cheap to clone: the parts are shared.
#[derive(Clone, Debug, Default)]
pub enum StateLabels {
    /// Named by the 1-based index.
    #[default]
    Anonymous,
    /// One given name a state.
    Names(Arc<StateNames>),
    /// Composed states: the states of the components, one tuple a state.
    Tuples(Arc<Tuples>),
    /// Sets of states of another automaton (a subset construction's, a
    /// minimisation's blocks), named from a few of their members.
    Subsets(Arc<Subsets>),
}

/// The states of a subset construction or a minimisation as sets of
/// states of another automaton: per state its first (up to) three members
/// in increasing order, its size and the index it was made with, 20 bytes. A state is named by its
/// member's name when it has one, `{a,b,c}` for up to three, and
/// `{a,b,c,...+N}#index` beyond (abbreviated so that a set of half a
/// million detection states does not make a megabyte-long name, suffixed
/// with its index because two abbreviations can coincide).
#[derive(Debug)]
pub struct Subsets {
    of: StateLabels,
    shown: Vec<[StateId; 5]>,
}

impl Subsets {
    pub fn new(of: StateLabels) -> Self {
        Subsets {
            of,
            shown: Vec::new(),
        }
    }

    /// Adds the next state, the set `members` (sorted, not empty).
    pub fn push(&mut self, members: &[StateId]) {
        let mut s = [StateId::MAX; 5];
        for (k, &m) in members.iter().take(3).enumerate() {
            s[k] = m;
        }
        s[3] = members.len().min(StateId::MAX as usize) as StateId;
        s[4] = self.shown.len() as StateId;
        self.shown.push(s);
    }

    /// [`Subsets::push`] by a fallible allocation.
    pub(crate) fn try_push(
        &mut self,
        members: &[StateId],
    ) -> Result<(), super::limits::AllocFailed> {
        if self.shown.len() == self.shown.capacity() {
            let more = self.shown.len().max(16);
            self.shown
                .try_reserve(more)
                .map_err(|_| super::limits::AllocFailed { bytes: 20 * more })?;
        }
        self.push(members);
        Ok(())
    }

    pub fn len(&self) -> usize {
        self.shown.len()
    }

    pub fn is_empty(&self) -> bool {
        self.shown.is_empty()
    }

    /// The labels of the automaton whose states the sets are made of.
    pub fn of(&self) -> &StateLabels {
        &self.of
    }

    /// The only member of set `x`, when it has one member.
    pub fn single(&self, x: StateId) -> Option<StateId> {
        let s = self.shown.get(x as usize)?;
        (s[3] == 1).then_some(s[0])
    }

    /// The first member of set `x` (its smallest state id), unless it is empty.
    pub fn first(&self, x: StateId) -> Option<StateId> {
        let s = self.shown.get(x as usize)?;
        (s[3] >= 1).then_some(s[0])
    }

    fn write(&self, x: StateId, buf: &mut String) {
        let [a, b, c, count, index] = self.shown[x as usize];
        if count == 1 {
            return self.of.write(a, buf);
        }
        buf.push('{');
        for (k, m) in [a, b, c].into_iter().take(count as usize).enumerate() {
            if k > 0 {
                buf.push(',');
            }
            self.of.write(m, buf);
        }
        if count > 3 {
            use std::fmt::Write as _;
            let _ = write!(buf, ",...+{}}}#{index}", count - 3);
        } else {
            buf.push('}');
        }
    }
}

/// The component states of composed states: state `x` is
/// `data[x·w .. (x+1)·w]` for `w` components, each indexing the labels in
/// `parts` (those of the component automata, shared, not copied).
#[derive(Debug)]
pub struct Tuples {
    parts: Vec<StateLabels>,
    data: Vec<StateId>,
}

impl Tuples {
    /// The tuples `data` (a multiple of `parts.len()` long) over `parts`.
    pub fn new(parts: Vec<StateLabels>, data: Vec<StateId>) -> Self {
        assert!(!parts.is_empty() && data.len().is_multiple_of(parts.len()));
        Tuples { parts, data }
    }

    /// The number of components.
    pub fn width(&self) -> usize {
        self.parts.len()
    }

    /// The labels of the components.
    pub fn parts(&self) -> &[StateLabels] {
        &self.parts
    }

    /// The component states of composed state `x`.
    #[inline]
    pub fn get(&self, x: StateId) -> &[StateId] {
        let w = self.parts.len();
        &self.data[x as usize * w..(x as usize + 1) * w]
    }

    /// The number of composed states.
    pub fn len(&self) -> usize {
        self.data.len() / self.parts.len()
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
}

impl StateLabels {
    /// Given names, or anonymous states when there are none.
    pub fn names(names: StateNames) -> Self {
        if names.is_empty() {
            StateLabels::Anonymous
        } else {
            StateLabels::Names(Arc::new(names))
        }
    }

    /// Composed states: `data` holds one tuple of `parts.len()` component
    /// states a state.
    pub fn tuples(parts: Vec<StateLabels>, data: Vec<StateId>) -> Self {
        StateLabels::Tuples(Arc::new(Tuples::new(parts, data)))
    }

    /// The tag of state `x` (see [`StateNames`]): its own, that of the
    /// first component of a composed state that has one, or that of the
    /// only member of a one-member subset.
    pub fn tag(&self, x: StateId) -> Option<u64> {
        match self {
            StateLabels::Names(n) => n.tag(x as usize),
            StateLabels::Tuples(t) if (x as usize) < t.len() => t
                .parts
                .iter()
                .zip(t.get(x))
                .find_map(|(part, &y)| part.tag(y)),
            StateLabels::Subsets(s) => s.single(x).and_then(|m| s.of.tag(m)),
            _ => None,
        }
    }

    /// Whether states have names of their own (given or composed).
    pub fn is_named(&self) -> bool {
        !matches!(self, StateLabels::Anonymous)
    }

    /// Appends the name of state `x` (its 1-based index when anonymous).
    pub fn write(&self, x: StateId, buf: &mut String) {
        match self {
            StateLabels::Names(n) if (x as usize) < n.len() => {
                buf.push_str(n.get(x as usize).unwrap_or_default())
            }
            StateLabels::Tuples(t) if (x as usize) < t.len() => {
                for (i, (part, &y)) in t.parts.iter().zip(t.get(x)).enumerate() {
                    if i > 0 {
                        buf.push('|');
                    }
                    part.write(y, buf);
                }
            }
            StateLabels::Subsets(s) if (x as usize) < s.len() => s.write(x, buf),
            _ => {
                use std::fmt::Write as _;
                let _ = write!(buf, "{}", x + 1);
            }
        }
    }

    /// The labels of the states in `keep`, renumbered in increasing order.
    fn restrict(&self, keep: &BitSet) -> StateLabels {
        match self {
            StateLabels::Anonymous => StateLabels::Anonymous,
            StateLabels::Names(n) => {
                let mut out = StateNames::new();
                for x in keep.iter() {
                    out.push(n.get(x).unwrap_or_default());
                }
                if !n.tags.is_empty() {
                    out.tags = keep.iter().map(|x| n.tags[x]).collect();
                }
                StateLabels::names(out)
            }
            StateLabels::Tuples(t) => {
                let mut data = Vec::with_capacity(keep.count() * t.width());
                for x in keep.iter() {
                    data.extend_from_slice(t.get(x as StateId));
                }
                StateLabels::tuples(t.parts.clone(), data)
            }
            // Each set keeps the index its abbreviated name carries.
            StateLabels::Subsets(s) => StateLabels::Subsets(Arc::new(Subsets {
                of: s.of.clone(),
                shown: keep.iter().map(|x| s.shown[x]).collect(),
            })),
        }
    }

    /// The heap bytes these labels hold themselves (not their parts').
    pub fn heap_bytes(&self) -> usize {
        match self {
            StateLabels::Anonymous => 0,
            StateLabels::Names(n) => {
                n.buf.capacity() + 4 * n.ends.capacity() + 8 * n.tags.capacity()
            }
            StateLabels::Tuples(t) => {
                4 * t.data.capacity() + t.parts.capacity() * size_of::<StateLabels>()
            }
            StateLabels::Subsets(s) => 20 * s.shown.capacity(),
        }
    }
}

/// A finite automaton over an [`Alphabet`], stored compactly (see the module
/// header). Build one with [`AutomatonBuilder`]. The alphabet is shared:
/// automata derived from one another (a supervisor from its plant, a
/// composition whose second operand adds no events) point at the same one,
/// which matters when there is an observation event per region.
///
/// Its tables are shared too, never changed once built: a clone (every use
/// of a declared automaton in a `.sct` file is one) copies no state or
/// transition, so a check on two automata of 10^6 states each does not copy
/// 10^8 bytes first; and a composition that has exactly one operand's
/// transitions (a supervisor with its plant, `compose`) shares that
/// operand's [`Rows`].
#[derive(Clone, Debug)]
pub struct Automaton {
    pub name: String,
    alphabet: Arc<Alphabet>,
    /// How states are named (see [`StateLabels`]).
    labels: StateLabels,
    marks: Arc<Marks>,
    rows: Arc<Rows>,
}

/// The initial and marked states of an automaton.
#[derive(Debug)]
struct Marks {
    initial: Vec<StateId>,
    marked: BitSet,
}

/// The transitions of an automaton in CSR form: the edges of state `x` are
/// `edges[offsets[x]..offsets[x + 1]]`, sorted by (event, target).
#[derive(Debug)]
pub(crate) struct Rows {
    offsets: Vec<u32>,
    edges: Vec<Edge>,
}

impl Automaton {
    pub fn alphabet(&self) -> &Alphabet {
        &self.alphabet
    }

    /// The shared alphabet, to build another automaton over the same events
    /// without copying them.
    pub fn alphabet_arc(&self) -> &Arc<Alphabet> {
        &self.alphabet
    }

    pub fn num_states(&self) -> usize {
        self.rows.offsets.len() - 1
    }

    /// The transitions of the states before `x`: where `x`'s row starts.
    pub(crate) fn edges_before(&self, x: StateId) -> usize {
        self.rows.offsets[x as usize] as usize
    }

    pub fn num_transitions(&self) -> usize {
        self.rows.edges.len()
    }

    /// Initial states, sorted and without duplicates.
    pub fn initial(&self) -> &[StateId] {
        &self.marks.initial
    }

    pub fn is_marked(&self, x: StateId) -> bool {
        self.marks.marked.contains(x as usize)
    }

    pub fn marked_states(&self) -> impl Iterator<Item = StateId> + '_ {
        (0..self.num_states() as StateId).filter(|&x| self.is_marked(x))
    }

    pub fn num_marked(&self) -> usize {
        self.marks.marked.count()
    }

    /// Outgoing edges of `x`, sorted by (event, target).
    #[inline]
    pub fn edges(&self, x: StateId) -> &[Edge] {
        let lo = self.rows.offsets[x as usize] as usize;
        let hi = self.rows.offsets[x as usize + 1] as usize;
        &self.rows.edges[lo..hi]
    }

    /// All transitions as (source, event, target), in storage order.
    pub fn transitions(&self) -> impl Iterator<Item = (StateId, EventId, StateId)> + '_ {
        (0..self.num_states() as StateId)
            .flat_map(move |x| self.edges(x).iter().map(move |e| (x, e.event, e.target)))
    }

    /// The targets of `x` under `event` (a slice of edges, all with that event).
    #[inline]
    pub fn targets(&self, x: StateId, event: EventId) -> &[Edge] {
        let row = self.edges(x);
        let lo = row.partition_point(|e| e.event < event);
        let hi = lo + row[lo..].partition_point(|e| e.event == event);
        &row[lo..hi]
    }

    /// The target of `x` under `event`, when there is one. For a
    /// nondeterministic automaton this is the smallest target.
    #[inline]
    pub fn successor(&self, x: StateId, event: EventId) -> Option<StateId> {
        let row = self.edges(x);
        // Short rows are the common case; a linear scan beats the branchy
        // binary search there.
        if row.len() <= 8 {
            return row.iter().find(|e| e.event == event).map(|e| e.target);
        }
        let i = row.partition_point(|e| e.event < event);
        row.get(i).filter(|e| e.event == event).map(|e| e.target)
    }

    pub fn has_state_names(&self) -> bool {
        self.labels.is_named()
    }

    /// How the states are named: given names, composed tuples, or none.
    pub fn labels(&self) -> &StateLabels {
        &self.labels
    }

    /// The component states of composed state `x` (a product's states keep
    /// their components as data; see [`StateLabels::Tuples`]), `None` when
    /// the states are not composed.
    pub fn state_tuple(&self, x: StateId) -> Option<&[StateId]> {
        match &self.labels {
            StateLabels::Tuples(t) => Some(t.get(x)),
            _ => None,
        }
    }

    /// The name of `x`: its given name, the names of its components joined
    /// by `|` for a composed state, or its 1-based index for anonymous
    /// states (libFAUDES numbers anonymous states from 1).
    pub fn state_name(&self, x: StateId) -> String {
        let mut s = String::new();
        self.labels.write(x, &mut s);
        s
    }

    /// The given name of `x`, without a copy; `None` for anonymous and
    /// composed states (whose names are built: [`Automaton::state_name`]).
    pub fn given_state_name(&self, x: StateId) -> Option<&str> {
        match &self.labels {
            StateLabels::Names(n) => n.get(x as usize),
            _ => None,
        }
    }

    /// Appends the name of `x` to `buf` without allocating.
    pub fn write_state_name(&self, x: StateId, buf: &mut String) {
        self.labels.write(x, buf);
    }

    /// The state named `name`. A scan (building each composed name): for
    /// a message or a test, not for a loop.
    pub fn find_state(&self, name: &str) -> Option<StateId> {
        match &self.labels {
            StateLabels::Anonymous => {
                let k: u32 = name.parse().ok()?;
                (k >= 1 && (k as usize) <= self.num_states()).then(|| k - 1)
            }
            StateLabels::Names(n) => n.iter().position(|m| m == name).map(|i| i as StateId),
            StateLabels::Tuples(_) | StateLabels::Subsets(_) => {
                let mut buf = String::new();
                (0..self.num_states() as StateId).find(|&x| {
                    buf.clear();
                    self.labels.write(x, &mut buf);
                    buf == name
                })
            }
        }
    }

    /// The heap bytes this automaton holds (its tables and own labels; a
    /// shared alphabet and the parts of composed labels not counted): what
    /// a construction that keeps it alive must budget for.
    pub fn heap_bytes(&self) -> usize {
        4 * self.rows.offsets.capacity()
            + size_of::<Edge>() * self.rows.edges.capacity()
            + 4 * self.marks.initial.capacity()
            + self.marks.marked.words.capacity() * 8
            + self.labels.heap_bytes()
    }

    /// The first (state, event) with two or more targets, if any.
    pub fn first_nondeterminism(&self) -> Option<(StateId, EventId)> {
        (0..self.num_states() as StateId).find_map(|x| {
            self.edges(x)
                .windows(2)
                .find(|w| w[0].event == w[1].event)
                .map(|w| (x, w[0].event))
        })
    }

    /// True when the transition relation is a function. Several initial
    /// states are allowed (the paper's convention); libFAUDES additionally
    /// demands one, see [`Automaton::is_language_deterministic`].
    pub fn is_deterministic(&self) -> bool {
        self.first_nondeterminism().is_none()
    }

    /// True when every string leads to at most one state: a deterministic
    /// transition function and at most one initial state.
    pub fn is_language_deterministic(&self) -> bool {
        self.marks.initial.len() <= 1 && self.is_deterministic()
    }

    /// Adds a self-loop at every state for each event of `extra` that this
    /// automaton's alphabet lacks. This is how a specification over a smaller
    /// alphabet is lifted to the plant's (libFAUDES and CIF do the same).
    pub fn selfloop_missing(&self, extra: &Alphabet) -> Automaton {
        let mut alphabet = Alphabet::clone(&self.alphabet);
        let mut added = Vec::new();
        for (_, e) in extra.iter() {
            if !alphabet.contains(&e.name) {
                added.push(alphabet.insert(&e.name, e.controllable));
            }
        }
        if added.is_empty() {
            return self.clone();
        }
        let mut b = AutomatonBuilder::from_parts(
            self.name.clone(),
            alphabet,
            Vec::new(),
            self.num_states(),
        );
        for (x, e, y) in self.transitions() {
            b.add_transition(x, e, y);
        }
        for x in 0..self.num_states() as StateId {
            for &e in &added {
                b.add_transition(x, e, x);
            }
        }
        for &x in &self.marks.initial {
            b.set_initial(x);
        }
        for x in self.marked_states() {
            b.set_marked(x);
        }
        let mut a = b.build();
        a.labels = self.labels.clone();
        a
    }
}

/// Collects states, events and transitions, then packs them into an
/// [`Automaton`]. Duplicate transitions are dropped; nondeterminism is kept
/// and can be queried with [`Automaton::first_nondeterminism`].
#[derive(Clone, Debug, Default)]
pub struct AutomatonBuilder {
    name: String,
    alphabet: Arc<Alphabet>,
    state_names: Vec<String>,
    name_index: FxHashMap<String, StateId>,
    num_states: usize,
    initial: Vec<StateId>,
    marked: Vec<StateId>,
    transitions: Vec<(StateId, Edge)>,
}

impl AutomatonBuilder {
    pub fn new(name: impl Into<String>) -> Self {
        AutomatonBuilder {
            name: name.into(),
            ..Default::default()
        }
    }

    /// A builder that already holds `num_states` states (named by `state_names`
    /// if that is non-empty) and the given alphabet.
    pub fn from_parts(
        name: String,
        alphabet: impl Into<Arc<Alphabet>>,
        state_names: Vec<String>,
        num_states: usize,
    ) -> Self {
        let alphabet = alphabet.into();
        let name_index = state_names
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), i as StateId))
            .collect();
        AutomatonBuilder {
            name,
            alphabet,
            state_names,
            name_index,
            num_states,
            ..Default::default()
        }
    }

    pub fn alphabet(&self) -> &Alphabet {
        &self.alphabet
    }

    pub fn alphabet_mut(&mut self) -> &mut Alphabet {
        Arc::make_mut(&mut self.alphabet)
    }

    pub fn add_event(&mut self, name: &str, controllable: bool) -> EventId {
        match self.alphabet.get(name) {
            Some(id) => id,
            None => Arc::make_mut(&mut self.alphabet).insert(name, controllable),
        }
    }

    /// Adds an anonymous state. Mixing named and anonymous states gives the
    /// anonymous ones their 1-based index as name.
    pub fn add_state(&mut self) -> StateId {
        let id = self.num_states as StateId;
        self.num_states += 1;
        if !self.state_names.is_empty() {
            let n = (id + 1).to_string();
            self.name_index.insert(n.clone(), id);
            self.state_names.push(n);
        }
        id
    }

    /// Returns the state called `name`, adding it if it is new.
    pub fn state(&mut self, name: &str) -> StateId {
        if let Some(&id) = self.name_index.get(name) {
            return id;
        }
        if self.state_names.is_empty() && self.num_states > 0 {
            self.state_names = (1..=self.num_states).map(|i| i.to_string()).collect();
            for (i, n) in self.state_names.iter().enumerate() {
                self.name_index.insert(n.clone(), i as StateId);
            }
            if let Some(&id) = self.name_index.get(name) {
                return id;
            }
        }
        let id = self.num_states as StateId;
        self.num_states += 1;
        self.state_names.push(name.to_string());
        self.name_index.insert(name.to_string(), id);
        id
    }

    pub fn find_state(&self, name: &str) -> Option<StateId> {
        self.name_index.get(name).copied()
    }

    pub fn num_states(&self) -> usize {
        self.num_states
    }

    pub fn add_transition(&mut self, source: StateId, event: EventId, target: StateId) {
        self.transitions.push((source, Edge { event, target }));
    }

    pub fn set_initial(&mut self, x: StateId) {
        self.initial.push(x);
    }

    pub fn set_marked(&mut self, x: StateId) {
        self.marked.push(x);
    }

    /// Packs the collected parts. Runs in O(n + m log d) for maximum out-degree d.
    pub fn build(self) -> Automaton {
        let n = self.num_states;
        let (new_offsets, edges) = csr_from_edges(n, self.transitions);
        let mut initial = self.initial;
        initial.sort_unstable();
        initial.dedup();
        let mut marked = BitSet::new(n);
        for x in self.marked {
            marked.insert(x as usize);
        }
        Automaton {
            name: self.name,
            alphabet: self.alphabet,
            labels: StateLabels::names(self.state_names.into()),
            marks: Arc::new(Marks { initial, marked }),
            rows: Arc::new(Rows {
                offsets: new_offsets,
                edges,
            }),
        }
    }
}

/// Groups `len` items by row with a counting sort: `items()` yields
/// (row, item) pairs, rows below `n`, and is called twice (count, then
/// fill). Returns the CSR offsets (`n + 1`) and the items, each row in
/// the order `items()` gave them. The one counting sort of the crate:
/// forward rows, reverse rows and minimisation's incoming lists use it.
pub(crate) fn bucket_by<T: Copy, I: Iterator<Item = (StateId, T)>>(
    n: usize,
    len: usize,
    blank: T,
    items: impl Fn() -> I,
) -> (Vec<u32>, Vec<T>) {
    let mut offsets = vec![0u32; n + 1];
    for (x, _) in items() {
        offsets[x as usize + 1] += 1;
    }
    for i in 0..n {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut out = vec![blank; len];
    for (x, t) in items() {
        let slot = &mut fill[x as usize];
        out[*slot as usize] = t;
        *slot += 1;
    }
    (offsets, out)
}

/// CSR rows from (source, edge) pairs, each row sorted by (event, target)
/// and free of duplicates. Pairs already in that order — as `.gen` writers
/// list transitions — are packed in one pass without a sort.
pub(crate) fn csr_from_edges(n: usize, pairs: Vec<(StateId, Edge)>) -> (Vec<u32>, Vec<Edge>) {
    let sorted = pairs.windows(2).all(|w| w[0] < w[1]);
    if sorted {
        let mut offsets = vec![0u32; n + 1];
        for (x, _) in &pairs {
            offsets[*x as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        return (offsets, pairs.into_iter().map(|(_, e)| e).collect());
    }
    let blank = Edge {
        event: 0,
        target: 0,
    };
    let (offsets, mut edges) = bucket_by(n, pairs.len(), blank, || pairs.iter().copied());
    drop(pairs);
    // Sort each row, then drop duplicates while compacting in place.
    let mut write = 0usize;
    let mut new_offsets = vec![0u32; n + 1];
    for x in 0..n {
        let (lo, hi) = (offsets[x] as usize, offsets[x + 1] as usize);
        edges[lo..hi].sort_unstable();
        let mut prev: Option<Edge> = None;
        for i in lo..hi {
            let e = edges[i];
            if prev != Some(e) {
                edges[write] = e;
                write += 1;
                prev = Some(e);
            }
        }
        new_offsets[x + 1] = write as u32;
    }
    edges.truncate(write);
    edges.shrink_to_fit();
    (new_offsets, edges)
}

/// Transitions pushed one by one straight into CSR rows. While they come
/// sorted by (source, event, target) — as `.gen` writers list them — each
/// costs 8 bytes and no sort; the first one out of order turns the rows
/// back into (source, edge) pairs for [`csr_from_edges`].
pub(crate) struct CsrBuilder {
    n: usize,
    offsets: Vec<u32>,
    edges: Vec<Edge>,
    /// The source and edge pushed last, while sorted (meaningless before
    /// the first push, which `edges.is_empty()` tells).
    last: (StateId, Edge),
    /// Set once the order breaks.
    pairs: Option<Vec<(StateId, Edge)>>,
}

impl CsrBuilder {
    pub(crate) fn new(n: usize) -> Self {
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        CsrBuilder {
            n,
            offsets,
            edges: Vec::new(),
            last: (
                0,
                Edge {
                    event: 0,
                    target: 0,
                },
            ),
            pairs: None,
        }
    }

    /// [`CsrBuilder::new`] with room for `edges` transitions.
    pub(crate) fn with_capacity(n: usize, edges: usize) -> Self {
        let mut b = CsrBuilder::new(n);
        b.edges.reserve_exact(edges);
        b
    }

    /// Adds a transition. The common case — in order, after the first —
    /// is one comparison and a push (a reader calls this per transition).
    #[inline]
    pub(crate) fn push(&mut self, x: StateId, e: Edge) {
        if (x, e) > self.last && self.pairs.is_none() && !self.edges.is_empty() {
            if x as usize >= self.offsets.len() {
                self.close_rows(x);
            }
            self.edges.push(e);
            self.last = (x, e);
        } else {
            self.push_slow(x, e);
        }
    }

    /// The first transition, or one out of order (or after that).
    #[cold]
    fn push_slow(&mut self, x: StateId, e: Edge) {
        if let Some(pairs) = &mut self.pairs {
            pairs.push((x, e));
        } else if self.edges.is_empty() {
            self.close_rows(x);
            self.edges.push(e);
            self.last = (x, e);
        } else {
            self.unsort((x, e));
        }
    }

    /// Closes the rows before `x`.
    fn close_rows(&mut self, x: StateId) {
        while self.offsets.len() <= x as usize {
            self.offsets.push(self.edges.len() as u32);
        }
    }

    #[cold]
    fn unsort(&mut self, next: (StateId, Edge)) {
        let mut pairs = Vec::with_capacity(self.edges.len() + 1);
        let rows = self.offsets.len();
        for x in 0..rows {
            let lo = self.offsets[x] as usize;
            let hi = self
                .offsets
                .get(x + 1)
                .map_or(self.edges.len(), |&h| h as usize);
            pairs.extend(self.edges[lo..hi].iter().map(|&e| (x as StateId, e)));
        }
        pairs.push(next);
        self.edges = Vec::new();
        self.pairs = Some(pairs);
    }

    /// The offsets (`n + 1`) and edges.
    pub(crate) fn finish(mut self) -> (Vec<u32>, Vec<Edge>) {
        if let Some(pairs) = self.pairs {
            return csr_from_edges(self.n, pairs);
        }
        while self.offsets.len() <= self.n {
            self.offsets.push(self.edges.len() as u32);
        }
        self.edges.shrink_to_fit();
        (self.offsets, self.edges)
    }
}

/// A fixed-size bit set; one bit a state keeps per-state flags at 1/8 byte.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct BitSet {
    words: Vec<u64>,
    len: usize,
}

impl BitSet {
    pub fn new(len: usize) -> Self {
        BitSet {
            words: vec![0; len.div_ceil(64)],
            len,
        }
    }

    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        i < self.len && self.words[i / 64] >> (i % 64) & 1 == 1
    }

    /// Sets bit `i`; returns true when it was not set before.
    #[inline]
    pub fn insert(&mut self, i: usize) -> bool {
        let w = &mut self.words[i / 64];
        let was = *w >> (i % 64) & 1 == 1;
        *w |= 1 << (i % 64);
        !was
    }

    #[inline]
    pub fn remove(&mut self, i: usize) {
        self.words[i / 64] &= !(1 << (i % 64));
    }

    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Clears bit `i`; returns true when it was set.
    #[inline]
    pub fn take(&mut self, i: usize) -> bool {
        let w = &mut self.words[i / 64];
        let bit = 1u64 << (i % 64);
        let was = *w & bit != 0;
        *w &= !bit;
        was
    }

    /// Unsets every bit, keeping the length.
    pub fn clear(&mut self) {
        self.words.fill(0);
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(wi, &w)| {
            let mut w = w;
            std::iter::from_fn(move || {
                if w == 0 {
                    return None;
                }
                let b = w.trailing_zeros() as usize;
                w &= w - 1;
                Some(wi * 64 + b)
            })
        })
    }
}

/// Keeps only the states in `keep` (which must contain the initial states
/// one wants to keep), renumbering them in increasing order. Transitions
/// into dropped states are dropped.
pub fn restrict(a: &Automaton, keep: &BitSet) -> Automaton {
    let n = a.num_states();
    // Keeping every state keeps the automaton (a supervisor that removes
    // nothing from its product): share it rather than copy it.
    if keep.count() == n {
        return a.clone();
    }
    let mut new_id = vec![u32::MAX; n];
    let mut count = 0u32;
    for x in keep.iter() {
        new_id[x] = count;
        count += 1;
    }
    let mut offsets = Vec::with_capacity(count as usize + 1);
    offsets.push(0u32);
    let mut edges = Vec::new();
    let mut marked = BitSet::new(count as usize);
    for x in keep.iter() {
        for e in a.edges(x as StateId) {
            let t = new_id[e.target as usize];
            if t != u32::MAX {
                edges.push(Edge {
                    event: e.event,
                    target: t,
                });
            }
        }
        offsets.push(edges.len() as u32);
        if a.is_marked(x as StateId) {
            marked.insert(new_id[x] as usize);
        }
    }
    let initial = a
        .marks
        .initial
        .iter()
        .filter_map(|&x| Some(new_id[x as usize]).filter(|&t| t != u32::MAX))
        .collect();
    Automaton {
        name: a.name.clone(),
        alphabet: a.alphabet.clone(),
        labels: a.labels.restrict(keep),
        marks: Arc::new(Marks { initial, marked }),
        rows: Arc::new(Rows { offsets, edges }),
    }
}

/// Reverse adjacency in CSR form: for each state, the (event, source) pairs
/// of its incoming edges. Backward searches (coaccessibility, supcon's
/// pruning) use it.
pub struct Reverse {
    offsets: Vec<u32>,
    edges: Vec<Edge>,
}

impl Reverse {
    pub fn new(a: &Automaton) -> Self {
        let blank = Edge {
            event: 0,
            target: 0,
        };
        let (offsets, edges) = bucket_by(a.num_states(), a.rows.edges.len(), blank, || {
            a.transitions().map(|(x, e, y)| {
                (
                    y,
                    Edge {
                        event: e,
                        target: x,
                    },
                )
            })
        });
        Reverse { offsets, edges }
    }

    /// Incoming edges of `y`; `target` holds the source state.
    #[inline]
    pub fn incoming(&self, y: StateId) -> &[Edge] {
        &self.edges[self.offsets[y as usize] as usize..self.offsets[y as usize + 1] as usize]
    }
}

/// Parts for algorithms in this module tree that build automata directly in
/// CSR form (composition emits rows in state order, so no sort of the whole
/// edge list is needed).
pub(crate) struct RawParts {
    pub name: String,
    pub alphabet: Arc<Alphabet>,
    pub labels: StateLabels,
    pub initial: Vec<StateId>,
    pub marked: BitSet,
    pub offsets: Vec<u32>,
    pub edges: Vec<Edge>,
}

impl RawParts {
    /// Packs the parts; every row of `edges` must already be sorted and free of duplicates.
    pub(crate) fn into_automaton(self) -> Automaton {
        debug_assert_eq!(self.marked.len(), self.offsets.len() - 1);
        let mut initial = self.initial;
        initial.sort_unstable();
        initial.dedup();
        Automaton {
            name: self.name,
            alphabet: self.alphabet,
            labels: self.labels,
            marks: Arc::new(Marks {
                initial,
                marked: self.marked,
            }),
            rows: Arc::new(Rows {
                offsets: self.offsets,
                edges: self.edges,
            }),
        }
    }
}

impl Automaton {
    /// Replaces the state names (one a state, or none for anonymous states).
    pub fn with_state_names(mut self, names: impl Into<StateNames>) -> Self {
        let names = names.into();
        assert!(names.is_empty() || names.len() == self.num_states());
        self.labels = StateLabels::names(names);
        self
    }

    /// Tags the states (one a state; see [`StateNames`]). The states must
    /// have given names.
    pub fn with_state_tags(mut self, tags: Vec<u64>) -> Self {
        let StateLabels::Names(n) = &mut self.labels else {
            panic!("only named states carry tags");
        };
        Arc::make_mut(n).set_tags(tags);
        self
    }

    /// Replaces the state labels (one a state: given names or tuples).
    pub fn with_labels(mut self, labels: StateLabels) -> Self {
        match &labels {
            StateLabels::Names(n) => assert_eq!(n.len(), self.num_states()),
            StateLabels::Tuples(t) => assert_eq!(t.len(), self.num_states()),
            StateLabels::Subsets(s) => assert_eq!(s.len(), self.num_states()),
            StateLabels::Anonymous => {}
        }
        self.labels = labels;
        self
    }

    /// Renames this automaton (builder style).
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// An automaton with the transitions of `rows_of` (shared, not copied)
    /// and its own name, events, labels and initial and marked states: one
    /// state per state of `rows_of`, and `alphabet` must number the events
    /// of the edges as `rows_of`'s does.
    pub(crate) fn with_rows_of(
        rows_of: &Automaton,
        name: String,
        alphabet: Arc<Alphabet>,
        labels: StateLabels,
        mut initial: Vec<StateId>,
        marked: BitSet,
    ) -> Automaton {
        debug_assert_eq!(marked.len(), rows_of.num_states());
        debug_assert_eq!(alphabet.len(), rows_of.alphabet.len());
        initial.sort_unstable();
        initial.dedup();
        Automaton {
            name,
            alphabet,
            labels,
            marks: Arc::new(Marks { initial, marked }),
            rows: rows_of.rows.clone(),
        }
    }
}
