//! Reachability: accessible, coaccessible and trim parts, and shortest
//! strings to states (breadth-first search with parent pointers).

use super::automaton::{Automaton, BitSet, EventId, StateId, restrict};
use std::collections::VecDeque;

/// States reachable from an initial state.
pub fn accessible_set(a: &Automaton) -> BitSet {
    closure(a.num_states(), a.initial().iter().copied(), |x| a.edges(x))
}

/// States from which a marked state can be reached. The search needs the
/// sources of each state's incoming edges, not their events: 4 bytes a
/// transition, half of a [`Reverse`](super::automaton::Reverse) (on a 77-million-transition product
/// that was 300 MB of the command's peak).
pub fn coaccessible_set(a: &Automaton) -> BitSet {
    let n = a.num_states();
    let (offsets, sources) = super::automaton::bucket_by(n, a.num_transitions(), 0, || {
        a.transitions().map(|(x, _, y)| (y, x))
    });
    let mut seen = BitSet::new(n);
    let mut stack: Vec<StateId> = Vec::new();
    for x in a.marked_states() {
        if seen.insert(x as usize) {
            stack.push(x);
        }
    }
    while let Some(y) = stack.pop() {
        for &x in &sources[offsets[y as usize] as usize..offsets[y as usize + 1] as usize] {
            if seen.insert(x as usize) {
                stack.push(x);
            }
        }
    }
    seen
}

/// The states of `0..n` reachable from `seeds` along the edges `next`
/// gives (forward rows for accessibility, reverse rows for
/// coaccessibility): one depth-first search for both.
fn closure<'e>(
    n: usize,
    seeds: impl Iterator<Item = StateId>,
    next: impl Fn(StateId) -> &'e [super::Edge],
) -> BitSet {
    let mut seen = BitSet::new(n);
    let mut stack: Vec<StateId> = Vec::new();
    for x in seeds {
        if seen.insert(x as usize) {
            stack.push(x);
        }
    }
    while let Some(x) = stack.pop() {
        for e in next(x) {
            if seen.insert(e.target as usize) {
                stack.push(e.target);
            }
        }
    }
    seen
}

/// The accessible part Ac(G).
pub fn accessible(a: &Automaton) -> Automaton {
    restrict(a, &accessible_set(a))
}

/// The coaccessible part CoAc(G).
pub fn coaccessible(a: &Automaton) -> Automaton {
    restrict(a, &coaccessible_set(a))
}

/// The trim part: accessible and coaccessible.
pub fn trim(a: &Automaton) -> Automaton {
    let acc = accessible(a);
    coaccessible(&acc)
}

/// Breadth-first search tree from the initial states: for every reached
/// state, the state and event it was first reached by.
pub struct BfsTree {
    parent: Vec<(StateId, u32)>,
    /// States in the order they were reached (nondecreasing distance).
    pub order: Vec<StateId>,
}

const UNSEEN: StateId = u32::MAX;
const ROOT: StateId = u32::MAX - 1;

impl BfsTree {
    pub fn new(a: &Automaton) -> Self {
        let mut parent = vec![(UNSEEN, 0u32); a.num_states()];
        let mut order = Vec::new();
        let mut queue = VecDeque::new();
        for &x in a.initial() {
            if parent[x as usize].0 == UNSEEN {
                parent[x as usize] = (ROOT, 0);
                order.push(x);
                queue.push_back(x);
            }
        }
        while let Some(x) = queue.pop_front() {
            for e in a.edges(x) {
                if parent[e.target as usize].0 == UNSEEN {
                    parent[e.target as usize] = (x, e.event);
                    order.push(e.target);
                    queue.push_back(e.target);
                }
            }
        }
        BfsTree { parent, order }
    }

    /// A shortest string from an initial state to `x`, as event ids of `a`.
    pub fn events_to(&self, x: StateId) -> Vec<EventId> {
        let mut s = Vec::new();
        let mut cur = x;
        while let Some(&(p, e)) = self.parent.get(cur as usize) {
            if p == ROOT || p == UNSEEN {
                break;
            }
            s.push(e);
            cur = p;
        }
        s.reverse();
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::AutomatonBuilder;

    #[test]
    fn trim_drops_unreachable_and_blocking_states() {
        let mut b = AutomatonBuilder::new("g");
        let a = b.add_event("a", true);
        let (s0, s1, s2, s3) = (b.state("0"), b.state("1"), b.state("2"), b.state("3"));
        b.add_transition(s0, a, s1);
        b.add_transition(s0, a, s2); // s2 is a dead end
        b.add_transition(s3, a, s1); // s3 is unreachable
        b.set_initial(s0);
        b.set_marked(s1);
        let g = b.build();
        let t = trim(&g);
        assert_eq!(t.num_states(), 2);
        assert_eq!(t.state_name(0), "0");
        assert_eq!(t.state_name(1), "1");
        assert_eq!(t.num_transitions(), 1);
    }
}
