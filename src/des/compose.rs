//! Parallel composition (Def. 5 of the paper) and product, built on the fly
//! over the reachable part only.
//!
//! The state space is explored breadth-first from the product of the
//! initial sets; a pair gets its index when first seen, so the numbering is
//! deterministic and rows are emitted in index order straight into CSR form.

use super::automaton::{Alphabet, Automaton, BitSet, Edge, EventId, RawParts, StateId};
use rustc_hash::FxHashMap;

const NONE: u32 = u32::MAX;

/// Which events may occur in the composition.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Sync {
    /// Shared events synchronise, private events interleave (‖).
    Parallel,
    /// Only shared events, and only when both can take them (×, the meet).
    Product,
}

/// A composed automaton together with the component state of every product state.
pub(crate) struct Composed {
    pub parts: RawParts,
    pub pairs: Vec<(StateId, StateId)>,
}

/// The union alphabet (events of `a` first, in order, then the new ones of
/// `b`) and, for each event of `b`, its index in the union. Attributes of an
/// event present in both come from `a`.
pub(crate) fn union_alphabet(a: &Alphabet, b: &Alphabet) -> (Alphabet, Vec<EventId>) {
    let mut u = a.clone();
    let map_b = b
        .iter()
        .map(|(_, e)| u.insert(&e.name, e.controllable))
        .collect();
    (u, map_b)
}

pub(crate) fn compose_raw(a: &Automaton, b: &Automaton, mode: Sync) -> Composed {
    let (alphabet, map_b) = union_alphabet(a.alphabet(), b.alphabet());
    // For each event of `a`: the same event's id in `b`, or NONE when private to `a`.
    let shared_a: Vec<EventId> = a
        .alphabet()
        .iter()
        .map(|(_, e)| b.alphabet().get(&e.name).unwrap_or(NONE))
        .collect();
    let shared_b: Vec<bool> = b
        .alphabet()
        .iter()
        .map(|(_, e)| a.alphabet().contains(&e.name))
        .collect();

    let mut index: FxHashMap<u64, StateId> = FxHashMap::default();
    let mut pairs: Vec<(StateId, StateId)> = Vec::new();
    let mut intern = |x: StateId, y: StateId, pairs: &mut Vec<(StateId, StateId)>| -> StateId {
        let key = (x as u64) << 32 | y as u64;
        *index.entry(key).or_insert_with(|| {
            pairs.push((x, y));
            (pairs.len() - 1) as StateId
        })
    };
    let mut initial = Vec::new();
    for &x in a.initial() {
        for &y in b.initial() {
            initial.push(intern(x, y, &mut pairs));
        }
    }

    let mut offsets: Vec<u32> = vec![0];
    let mut edges: Vec<Edge> = Vec::new();
    let mut row: Vec<Edge> = Vec::new();
    let mut k = 0usize;
    while k < pairs.len() {
        let (x, y) = pairs[k];
        row.clear();
        let ea = a.edges(x);
        let mut i = 0;
        while i < ea.len() {
            let ev = ea[i].event;
            let mut j = i + 1;
            while j < ea.len() && ea[j].event == ev {
                j += 1;
            }
            let eb = shared_a[ev as usize];
            if eb != NONE {
                for ta in &ea[i..j] {
                    for tb in b.targets(y, eb) {
                        let t = intern(ta.target, tb.target, &mut pairs);
                        row.push(Edge {
                            event: ev,
                            target: t,
                        });
                    }
                }
            } else if mode == Sync::Parallel {
                for ta in &ea[i..j] {
                    let t = intern(ta.target, y, &mut pairs);
                    row.push(Edge {
                        event: ev,
                        target: t,
                    });
                }
            }
            i = j;
        }
        if mode == Sync::Parallel {
            for e in b.edges(y) {
                if !shared_b[e.event as usize] {
                    let t = intern(x, e.target, &mut pairs);
                    row.push(Edge {
                        event: map_b[e.event as usize],
                        target: t,
                    });
                }
            }
        }
        row.sort_unstable();
        edges.extend_from_slice(&row);
        offsets.push(edges.len() as u32);
        k += 1;
    }
    let n = pairs.len();
    let mut marked = BitSet::new(n);
    for (k, &(x, y)) in pairs.iter().enumerate() {
        if a.is_marked(x) && b.is_marked(y) {
            marked.insert(k);
        }
    }
    edges.shrink_to_fit();
    Composed {
        parts: RawParts {
            name: format!("{}||{}", a.name, b.name),
            alphabet,
            state_names: Vec::new(),
            initial,
            marked,
            offsets,
            edges,
        },
        pairs,
    }
}

/// Names product states "x|y" from the component names.
pub(crate) fn pair_names(
    a: &Automaton,
    b: &Automaton,
    pairs: &[(StateId, StateId)],
) -> Vec<String> {
    pairs
        .iter()
        .map(|&(x, y)| format!("{}|{}", a.state_name(x), b.state_name(y)))
        .collect()
}

/// G1 ‖ G2 per Def. 5: shared events synchronise, private ones interleave,
/// the initial set is the product of the initial sets, a state is marked
/// when both components are. Only the reachable part is built.
pub fn parallel(a: &Automaton, b: &Automaton) -> Automaton {
    let mut c = compose_raw(a, b, Sync::Parallel);
    c.parts.state_names = pair_names(a, b, &c.pairs);
    c.parts.into_automaton()
}

/// G1 ‖ G2 ‖ … folded left to right. An empty list is an error of the caller.
pub fn parallel_all(components: &[&Automaton]) -> Automaton {
    let (first, rest) = components
        .split_first()
        .expect("parallel_all needs at least one automaton");
    let mut acc = (*first).clone();
    for c in rest {
        acc = parallel(&acc, c);
    }
    acc
}

/// G1 × G2: only events both can take at once; L(G1 × G2) = L(G1) ∩ L(G2)
/// and likewise for the marked languages.
pub fn product(a: &Automaton, b: &Automaton) -> Automaton {
    let mut c = compose_raw(a, b, Sync::Product);
    c.parts.state_names = pair_names(a, b, &c.pairs);
    c.parts.name = format!("{}x{}", a.name, b.name);
    c.parts.into_automaton()
}
