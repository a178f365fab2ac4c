//! State minimisation preserving both the generated and the marked
//! language, by the partition refinement of Valmari and Lehtinen
//! ("Efficient minimization of DFAs with partial transition functions",
//! STACS 2008): O(m log n), and it handles partial transition functions
//! without completing them, which matters when the alphabet has one
//! observation event per region.
//!
//! Unlike acceptor minimisation, non-coaccessible states are kept: they
//! carry strings of L(G). A missing transition and a transition into a dead
//! state are different in L(G), and the refinement tells them apart because
//! the first split by each label separates states with and without it.

use super::automaton::{Automaton, BitSet, Edge, RawParts, StateId, StateLabels, Subsets};
use super::control::DesError;
use super::determinize::determinize_with;
use super::limits::Limits;
use super::reach::accessible;
use std::sync::Arc;

/// A refinable partition of 0..n (Valmari–Lehtinen's data structure).
struct Partition {
    /// Number of sets.
    z: usize,
    /// Elements, grouped by set.
    elems: Vec<u32>,
    /// Position of each element in `elems`.
    loc: Vec<u32>,
    /// Set of each element.
    set_of: Vec<u32>,
    /// First and past-the-end positions of each set.
    first: Vec<u32>,
    past: Vec<u32>,
    /// Number of marked elements of each set (at its front).
    marked: Vec<u32>,
    touched: Vec<u32>,
}

impl Partition {
    fn new(n: usize) -> Self {
        let mut p = Partition {
            z: usize::from(n > 0),
            elems: (0..n as u32).collect(),
            loc: (0..n as u32).collect(),
            set_of: vec![0; n],
            first: vec![0; n.max(1)],
            past: vec![0; n.max(1)],
            marked: vec![0; n.max(1) + 1],
            touched: Vec::new(),
        };
        if n > 0 {
            p.past[0] = n as u32;
        }
        p
    }

    fn mark(&mut self, e: u32) {
        let s = self.set_of[e as usize] as usize;
        let i = self.loc[e as usize] as usize;
        let j = (self.first[s] + self.marked[s]) as usize;
        if i < j {
            return; // already marked
        }
        self.elems[i] = self.elems[j];
        self.loc[self.elems[i] as usize] = i as u32;
        self.elems[j] = e;
        self.loc[e as usize] = j as u32;
        if self.marked[s] == 0 {
            self.touched.push(s as u32);
        }
        self.marked[s] += 1;
    }

    /// Splits every touched set into its marked and unmarked part; the
    /// smaller part becomes the new set.
    fn split(&mut self) {
        while let Some(s) = self.touched.pop() {
            let s = s as usize;
            let j = self.first[s] + self.marked[s];
            if j == self.past[s] {
                self.marked[s] = 0;
                continue;
            }
            let z = self.z;
            if self.marked[s] <= self.past[s] - j {
                self.first[z] = self.first[s];
                self.past[z] = j;
                self.first[s] = j;
            } else {
                self.past[z] = self.past[s];
                self.first[z] = j;
                self.past[s] = j;
            }
            for i in self.first[z]..self.past[z] {
                self.set_of[self.elems[i as usize] as usize] = z as u32;
            }
            self.marked[s] = 0;
            self.marked[z] = 0;
            self.z += 1;
        }
    }
}

/// The minimal deterministic automaton with the same L and Lm. The input is
/// determinised first if needed; the result is accessible, and its states
/// are numbered by their smallest member.
pub fn minimize(a: &Automaton) -> Automaton {
    minimize_with(a, &Limits::NONE).expect(super::compose::UNLIMITED)
}

/// [`minimize`] within `limits` (the determinisation counts; the
/// refinement needs a few words per state and transition of its result).
pub fn minimize_with(a: &Automaton, limits: &Limits) -> Result<Automaton, DesError> {
    Ok(minimize_det(&determinize_with(a, limits)?))
}

/// The minimisation of the deterministic `d`.
fn minimize_det(d: &Automaton) -> Automaton {
    let a = d;
    let d = accessible(d);
    let n = d.num_states();
    let m = d.num_transitions();
    // Transitions as arrays (tail, label, head), in storage order.
    let mut tail = Vec::with_capacity(m);
    let mut label = Vec::with_capacity(m);
    let mut head = Vec::with_capacity(m);
    for (x, e, y) in d.transitions() {
        tail.push(x);
        label.push(e);
        head.push(y);
    }

    let mut blocks = Partition::new(n);
    // Initial partition: marked versus unmarked.
    for x in d.marked_states() {
        blocks.mark(x);
    }
    blocks.split();

    // Cords: transitions grouped by label.
    let mut cords = Partition::new(m);
    if m > 0 {
        cords.elems.sort_by_key(|&t| label[t as usize]);
        cords.z = 0;
        let mut current = label[cords.elems[0] as usize];
        cords.first[0] = 0;
        for i in 0..m {
            let t = cords.elems[i] as usize;
            if label[t] != current {
                current = label[t];
                cords.past[cords.z] = i as u32;
                cords.z += 1;
                cords.first[cords.z] = i as u32;
            }
            cords.set_of[t] = cords.z as u32;
            cords.loc[t] = i as u32;
        }
        cords.past[cords.z] = m as u32;
        cords.z += 1;
    }

    // Incoming transitions of each state.
    let (in_off, incoming) = super::automaton::bucket_by(n, m, 0u32, || {
        head.iter().enumerate().map(|(t, &y)| (y, t as u32))
    });

    let mut b = 1usize;
    let mut c = 0usize;
    while c < cords.z {
        for i in cords.first[c]..cords.past[c] {
            let t = cords.elems[i as usize] as usize;
            blocks.mark(tail[t]);
        }
        blocks.split();
        c += 1;
        while b < blocks.z {
            for i in blocks.first[b]..blocks.past[b] {
                let y = blocks.elems[i as usize] as usize;
                for &t in &incoming[in_off[y] as usize..in_off[y + 1] as usize] {
                    cords.mark(t);
                }
            }
            cords.split();
            b += 1;
        }
    }

    // Number blocks by their smallest member, for a stable output.
    let z = blocks.z;
    let mut smallest = vec![u32::MAX; z];
    for x in 0..n {
        let s = blocks.set_of[x] as usize;
        smallest[s] = smallest[s].min(x as u32);
    }
    let mut order: Vec<usize> = (0..z).collect();
    order.sort_by_key(|&s| smallest[s]);
    let mut new_id = vec![0u32; z];
    for (k, &s) in order.iter().enumerate() {
        new_id[s] = k as u32;
    }
    let mut offsets = vec![0u32];
    let mut edges = Vec::new();
    let mut marked = BitSet::new(z);
    let mut names = Subsets::new(d.labels().clone());
    for &s in &order {
        let rep = smallest[s];
        let start = edges.len();
        edges.extend(d.edges(rep).iter().map(|e| Edge {
            event: e.event,
            target: new_id[blocks.set_of[e.target as usize] as usize],
        }));
        edges[start..].sort_unstable();
        offsets.push(edges.len() as u32);
        if d.is_marked(rep) {
            marked.insert(new_id[s] as usize);
        }
        let mut members: Vec<StateId> = (blocks.first[s]..blocks.past[s])
            .map(|i| blocks.elems[i as usize])
            .collect();
        members.sort_unstable();
        names.push(&members);
    }
    let initial = d
        .initial()
        .iter()
        .map(|&x| new_id[blocks.set_of[x as usize] as usize])
        .collect();
    RawParts {
        name: a.name.clone(),
        alphabet: d.alphabet_arc().clone(),
        labels: StateLabels::Subsets(Arc::new(names)),
        initial,
        marked,
        offsets,
        edges,
    }
    .into_automaton()
}
