//! A compact binary form of an [`Automaton`], for caches: the structure
//! as it is in memory (alphabet, CSR rows, marking, and the state labels
//! with their tuples and subsets kept as data, not rendered names), so
//! writing and reading are copies, not parsing.
//!
//! The reader trusts nothing: every length is checked against the bytes
//! left before anything is allocated, and every invariant the rest of the
//! crate relies on (rows sorted by event and target without duplicates,
//! ids in range, names on character boundaries) is checked, so a truncated
//! or corrupted file is an error, never a panic or a wrong automaton. A
//! cache that meets an error simply computes again.

use super::{
    Alphabet, Automaton, BitSet, Edge, RawParts, StateId, StateLabels, StateNames, Subsets, Tuples,
};
use std::sync::Arc;

/// The first bytes of every encoding, with the format's version: a change
/// of layout changes them, so an old cache entry is refused, not misread.
const MAGIC: &[u8; 8] = b"SCTCAUT2";

/// How deep labels may nest (a composition of compositions ...), a bound
/// on the reader's recursion against a crafted input.
const MAX_DEPTH: usize = 64;

/// Why bytes are not an automaton.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("not an encoded automaton: {0}")]
pub struct DecodeError(pub String);

fn bad(what: impl Into<String>) -> DecodeError {
    DecodeError(what.into())
}

/// Appends the encoding of `a` to `out`.
pub fn encode_into(a: &Automaton, out: &mut Vec<u8>) {
    out.extend_from_slice(MAGIC);
    put_str(out, &a.name);
    put_u32(out, a.alphabet.len() as u32);
    for (_, e) in a.alphabet.iter() {
        put_str(out, &e.name);
        out.push(u8::from(e.controllable) | u8::from(e.observable) << 1);
    }
    put_u32(out, a.num_states() as u32);
    put_labels(out, &a.labels);
    put_u32s(out, a.initial());
    let marked: Vec<StateId> = a.marked_states().collect();
    put_u32s(out, &marked);
    put_u32s(out, &a.rows.offsets);
    put_u32(out, a.rows.edges.len() as u32);
    out.reserve(8 * a.rows.edges.len());
    for e in &a.rows.edges {
        put_u32(out, e.event);
        put_u32(out, e.target);
    }
}

/// The encoding of `a`.
pub fn encode(a: &Automaton) -> Vec<u8> {
    let mut out = Vec::new();
    encode_into(a, &mut out);
    out
}

/// The automaton `bytes` encode, and the bytes after it.
pub fn decode_prefix(bytes: &[u8]) -> Result<(Automaton, &[u8]), DecodeError> {
    let mut r = Reader { rest: bytes };
    let a = read_automaton(&mut r)?;
    Ok((a, r.rest))
}

/// The automaton `bytes` encode (nothing may follow it).
pub fn decode(bytes: &[u8]) -> Result<Automaton, DecodeError> {
    let (a, rest) = decode_prefix(bytes)?;
    if !rest.is_empty() {
        return Err(bad(format!("{} bytes after the automaton", rest.len())));
    }
    Ok(a)
}

fn read_automaton(r: &mut Reader<'_>) -> Result<Automaton, DecodeError> {
    if r.take(MAGIC.len())? != MAGIC {
        return Err(bad("wrong header (another format or version)"));
    }
    let name = r.string()?;
    let events = r.count(2)?;
    let mut alphabet = Alphabet::with_capacity(events);
    for k in 0..events {
        let name = r.string()?;
        let flags = r.u8()?;
        if flags > 3 {
            return Err(bad(format!("event {k} has unknown flags {flags}")));
        }
        if alphabet.contains(&name) {
            return Err(bad(format!("event `{name}` twice")));
        }
        let id = alphabet.insert(&name, flags & 1 != 0);
        alphabet.set_attributes(id, flags & 1 != 0, flags & 2 != 0);
    }
    let n = r.u32()? as usize;
    let labels = read_labels(r, Some(n), 0)?;
    let initial = r.u32s()?;
    if initial.iter().any(|&x| x as usize >= n) || !strictly_increasing(&initial) {
        return Err(bad("initial states out of range or unsorted"));
    }
    let mut marked = BitSet::new(n);
    for x in r.u32s()? {
        if x as usize >= n || !marked.insert(x as usize) {
            return Err(bad("a marked state out of range or twice"));
        }
    }
    let offsets = r.u32s()?;
    let m = r.count(8)?;
    if offsets.len() != n + 1
        || offsets[0] != 0
        || offsets.windows(2).any(|w| w[0] > w[1])
        || offsets[n] as usize != m
    {
        return Err(bad("transition rows do not add up"));
    }
    let mut edges = Vec::with_capacity(m);
    for _ in 0..m {
        let event = r.u32()?;
        let target = r.u32()?;
        if event as usize >= events || target as usize >= n {
            return Err(bad("a transition's event or target is out of range"));
        }
        edges.push(Edge { event, target });
    }
    for w in offsets.windows(2) {
        let row = &edges[w[0] as usize..w[1] as usize];
        if row.windows(2).any(|p| p[0] >= p[1]) {
            return Err(bad("a row is not sorted by event and target"));
        }
    }
    Ok(RawParts {
        name,
        alphabet: Arc::new(alphabet),
        labels,
        initial,
        marked,
        offsets,
        edges,
    }
    .into_automaton())
}

fn strictly_increasing(xs: &[u32]) -> bool {
    xs.windows(2).all(|w| w[0] < w[1])
}

const ANONYMOUS: u8 = 0;
const NAMES: u8 = 1;
const TUPLES: u8 = 2;
const SUBSETS: u8 = 3;

fn put_labels(out: &mut Vec<u8>, l: &StateLabels) {
    match l {
        StateLabels::Anonymous => out.push(ANONYMOUS),
        StateLabels::Names(n) => {
            out.push(NAMES);
            put_str(out, &n.buf);
            put_u32s(out, &n.ends);
            put_u64s(out, &n.tags);
        }
        StateLabels::Tuples(t) => {
            out.push(TUPLES);
            put_u32(out, t.parts.len() as u32);
            for p in &t.parts {
                put_labels(out, p);
            }
            put_u32s(out, &t.data);
        }
        StateLabels::Subsets(s) => {
            out.push(SUBSETS);
            put_labels(out, &s.of);
            put_u32(out, s.shown.len() as u32);
            for row in &s.shown {
                for &x in row {
                    put_u32(out, x);
                }
            }
        }
    }
}

/// How many states labels name, when they say (anonymous labels name any).
fn labels_len(l: &StateLabels) -> Option<usize> {
    match l {
        StateLabels::Anonymous => None,
        StateLabels::Names(n) => Some(n.len()),
        StateLabels::Tuples(t) => Some(t.len()),
        StateLabels::Subsets(s) => Some(s.len()),
    }
}

/// Labels for `n` states (`None`: a part, whatever its length).
fn read_labels(
    r: &mut Reader<'_>,
    n: Option<usize>,
    depth: usize,
) -> Result<StateLabels, DecodeError> {
    if depth > MAX_DEPTH {
        return Err(bad("labels nest too deep"));
    }
    let labels = match r.u8()? {
        ANONYMOUS => StateLabels::Anonymous,
        NAMES => {
            let buf = r.string()?;
            let ends = r.u32s()?;
            let tags = r.u64s()?;
            let mut start = 0usize;
            for &e in &ends {
                let e = e as usize;
                if e < start || e > buf.len() || !buf.is_char_boundary(e) {
                    return Err(bad("a state name is out of its buffer"));
                }
                start = e;
            }
            if !tags.is_empty() && tags.len() != ends.len() {
                return Err(bad("tags do not match the names"));
            }
            StateLabels::Names(Arc::new(StateNames { buf, ends, tags }))
        }
        TUPLES => {
            let w = r.count(1)?;
            if w == 0 {
                return Err(bad("a tuple of no components"));
            }
            let mut parts = Vec::with_capacity(w);
            for _ in 0..w {
                parts.push(read_labels(r, None, depth + 1)?);
            }
            let data = r.u32s()?;
            if !data.len().is_multiple_of(w) {
                return Err(bad("tuple data is not whole tuples"));
            }
            for (k, p) in parts.iter().enumerate() {
                if let Some(len) = labels_len(p)
                    && data.iter().skip(k).step_by(w).any(|&y| y as usize >= len)
                {
                    return Err(bad("a tuple's component is out of range"));
                }
            }
            StateLabels::Tuples(Arc::new(Tuples { parts, data }))
        }
        SUBSETS => {
            let of = read_labels(r, None, depth + 1)?;
            let len = r.count(20)?;
            let mut shown = Vec::with_capacity(len);
            for _ in 0..len {
                let mut row = [0; 5];
                for x in &mut row {
                    *x = r.u32()?;
                }
                let count = row[3];
                if count == 0 {
                    return Err(bad("an empty subset"));
                }
                if let Some(members) = labels_len(&of)
                    && row[..count.min(3) as usize]
                        .iter()
                        .any(|&m| m as usize >= members)
                {
                    return Err(bad("a subset's member is out of range"));
                }
                shown.push(row);
            }
            StateLabels::Subsets(Arc::new(Subsets { of, shown }))
        }
        k => return Err(bad(format!("unknown label kind {k}"))),
    };
    if let (Some(n), Some(len)) = (n, labels_len(&labels))
        && len != n
        // Given names may be absent (empty), which is anonymous.
        && !(len == 0 && matches!(labels, StateLabels::Names(_)))
    {
        return Err(bad(format!("{len} labels for {n} states")));
    }
    Ok(match labels {
        StateLabels::Names(ref names) if names.is_empty() => StateLabels::Anonymous,
        l => l,
    })
}

fn put_u32(out: &mut Vec<u8>, x: u32) {
    out.extend_from_slice(&x.to_le_bytes());
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    put_u32(out, s.len() as u32);
    out.extend_from_slice(s.as_bytes());
}

fn put_u32s(out: &mut Vec<u8>, xs: &[u32]) {
    put_u32(out, xs.len() as u32);
    out.reserve(4 * xs.len());
    for &x in xs {
        put_u32(out, x);
    }
}

fn put_u64s(out: &mut Vec<u8>, xs: &[u64]) {
    put_u32(out, xs.len() as u32);
    out.reserve(8 * xs.len());
    for &x in xs {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

/// Bytes being read, front to back.
pub(crate) struct Reader<'a> {
    pub rest: &'a [u8],
}

impl<'a> Reader<'a> {
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        if n > self.rest.len() {
            return Err(bad("truncated"));
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head)
    }

    pub fn u8(&mut self) -> Result<u8, DecodeError> {
        Ok(self.take(1)?[0])
    }

    pub fn u32(&mut self) -> Result<u32, DecodeError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        let b = self.take(8)?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }

    /// A count of items of at least `unit` bytes each, refused when the
    /// bytes left cannot hold them (before anything is allocated).
    pub fn count(&mut self, unit: usize) -> Result<usize, DecodeError> {
        let n = self.u32()? as usize;
        if n.saturating_mul(unit) > self.rest.len() {
            return Err(bad("truncated"));
        }
        Ok(n)
    }

    pub fn string(&mut self) -> Result<String, DecodeError> {
        let n = self.count(1)?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| bad("a name is not UTF-8"))
    }

    pub fn u64s(&mut self) -> Result<Vec<u64>, DecodeError> {
        let n = self.count(8)?;
        let b = self.take(8 * n)?;
        Ok(b.chunks_exact(8)
            .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect())
    }

    pub fn u32s(&mut self) -> Result<Vec<u32>, DecodeError> {
        let n = self.count(4)?;
        let b = self.take(4 * n)?;
        Ok(b.chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::{AutomatonBuilder, parallel as compose};

    fn sample() -> Automaton {
        let mut b = AutomatonBuilder::new("G");
        let a = b.add_event("a", true);
        let u = b.add_event("u", false);
        let x = b.state("x");
        let y = b.state("y");
        b.add_transition(x, a, y);
        b.add_transition(y, u, x);
        b.add_transition(y, a, y);
        b.set_initial(x);
        b.set_marked(y);
        b.build()
    }

    fn same(a: &Automaton, b: &Automaton) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.num_states(), b.num_states());
        assert_eq!(a.initial(), b.initial());
        assert_eq!(
            a.marked_states().collect::<Vec<_>>(),
            b.marked_states().collect::<Vec<_>>()
        );
        assert_eq!(
            a.transitions().collect::<Vec<_>>(),
            b.transitions().collect::<Vec<_>>()
        );
        for x in 0..a.num_states() as StateId {
            assert_eq!(a.state_name(x), b.state_name(x));
            assert_eq!(a.labels().tag(x), b.labels().tag(x));
        }
        for (id, e) in a.alphabet().iter() {
            assert_eq!(e, b.alphabet().event(id));
        }
    }

    #[test]
    fn round_trip_names_and_tuples() {
        let g = sample();
        same(&g, &decode(&encode(&g)).unwrap());
        let p = compose(&g, &g.clone().named("H"));
        assert!(matches!(p.labels(), StateLabels::Tuples(_)));
        same(&p, &decode(&encode(&p)).unwrap());
    }

    #[test]
    fn every_truncation_and_every_flipped_byte_is_refused_or_valid() {
        let bytes = encode(&compose(&sample(), &sample()));
        for n in 0..bytes.len() {
            assert!(decode(&bytes[..n]).is_err(), "prefix of {n} bytes");
        }
        // A flipped byte gives an error or an automaton that keeps the
        // invariants (a name's letter, say); it never panics.
        for i in 0..bytes.len() {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            if let Ok(a) = decode(&b) {
                for x in 0..a.num_states() as StateId {
                    let _ = a.state_name(x);
                    for e in a.edges(x) {
                        assert!((e.target as usize) < a.num_states());
                    }
                }
            }
        }
    }
}
