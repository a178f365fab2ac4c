//! A petgraph view of an [`Automaton`]: `&Automaton` implements petgraph's
//! visit traits over the CSR storage, so petgraph's graph algorithms
//! (strongly connected components, path queries, dominators, …) run on an
//! automaton without copying it into a petgraph graph first. Nodes are
//! states; neighbours are the targets of a state's transitions (a target
//! reached by several events is listed once per edge, which the algorithms
//! tolerate).

use super::automaton::{Automaton, StateId};
use fixedbitset::FixedBitSet;
use petgraph::Directed;
use petgraph::visit::{
    GraphBase, GraphProp, IntoNeighbors, IntoNodeIdentifiers, NodeCompactIndexable, NodeCount,
    NodeIndexable, Visitable,
};

impl GraphBase for Automaton {
    type NodeId = StateId;
    /// Edges are identified by (source, position in the source's row).
    type EdgeId = (StateId, u32);
}

impl GraphProp for &Automaton {
    type EdgeType = Directed;
}

impl NodeCount for &Automaton {
    fn node_count(&self) -> usize {
        self.num_states()
    }
}

impl NodeIndexable for &Automaton {
    fn node_bound(&self) -> usize {
        self.num_states()
    }
    fn to_index(&self, x: StateId) -> usize {
        x as usize
    }
    fn from_index(&self, i: usize) -> StateId {
        i as StateId
    }
}

impl NodeCompactIndexable for &Automaton {}

impl<'a> IntoNeighbors for &'a Automaton {
    type Neighbors = std::iter::Map<std::slice::Iter<'a, super::Edge>, fn(&super::Edge) -> StateId>;
    fn neighbors(self, x: StateId) -> Self::Neighbors {
        self.edges(x).iter().map(|e| e.target)
    }
}

impl IntoNodeIdentifiers for &Automaton {
    type NodeIdentifiers = std::ops::Range<StateId>;
    fn node_identifiers(self) -> Self::NodeIdentifiers {
        0..self.num_states() as StateId
    }
}

impl Visitable for &Automaton {
    type Map = FixedBitSet;
    fn visit_map(&self) -> FixedBitSet {
        FixedBitSet::with_capacity(self.num_states())
    }
    fn reset_map(&self, map: &mut FixedBitSet) {
        map.clear();
        map.grow(self.num_states());
    }
}

/// The strongly connected components of `a` (petgraph's Tarjan), each
/// sorted, in reverse topological order as petgraph returns them.
pub fn strongly_connected_components(a: &Automaton) -> Vec<Vec<StateId>> {
    let mut sccs = petgraph::algo::tarjan_scc(a);
    for c in &mut sccs {
        c.sort_unstable();
    }
    sccs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::tests::aut;

    #[test]
    fn petgraph_algorithms_run_on_the_csr_storage() {
        // 0 → 1 ⇄ 2, 2 → 3, 3 self-loop, 4 unreachable.
        let g = aut(
            "g",
            &[
                ("0", "a", "1"),
                ("1", "a", "2"),
                ("2", "b", "1"),
                ("2", "a", "3"),
                ("3", "a", "3"),
                ("4", "a", "0"),
            ],
            &["0"],
            &["3"],
        );
        let mut sccs = strongly_connected_components(&g);
        sccs.sort();
        assert_eq!(sccs, vec![vec![0], vec![1, 2], vec![3], vec![4]]);
        assert!(petgraph::algo::has_path_connecting(&g, 0, 3, None));
        assert!(!petgraph::algo::has_path_connecting(&g, 0, 4, None));
        let order: Vec<StateId> = {
            let mut dfs = petgraph::visit::Dfs::new(&g, 0);
            std::iter::from_fn(|| dfs.next(&g)).collect()
        };
        assert_eq!(order.len(), 4);
    }
}
