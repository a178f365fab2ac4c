//! The static variable order: which component's location bits come first.
//!
//! A BDD of a relation between components is small when related
//! components sit close together in the order. The relations here are the
//! events (an event ties the components that share it) and the state
//! requirements (a predicate ties the components it mentions): hyperedges
//! over components, each component as wide as its location bits.
//!
//! FORCE (Aloul, Markov and Sakallah, 2003) moves each component to the mean
//! of the centres of gravity of its hyperedges, sorts, and repeats while the
//! total span of the hyperedges (in bits) falls. It is run from the
//! declaration order and from its reverse, and the order with the smaller
//! span wins, the declaration order included: a heuristic is kept only when
//! it measures better.
//!
//! One refinement, measured on the formation instances: a component that
//! takes part in every shared event (the formation's interlock, which every
//! command and observation moves) is put first. FORCE would centre it
//! (that minimises the span) but every relational product then starts in
//! the middle of the order; put first, it is the top of every relation,
//! and the four-follower synthesis ran 1.4× faster.

/// Chooses an order of the components: `widths[c]` bits for component c,
/// `events` the sets of components each event ties, `predicates` those each
/// state requirement ties. Returns the components in order, first to last.
pub fn choose(widths: &[u32], events: &[Vec<usize>], predicates: &[Vec<usize>]) -> Vec<usize> {
    let n = widths.len();
    let edges: Vec<Vec<usize>> = events.iter().chain(predicates).cloned().collect();
    let edges = &edges[..];
    let declared: Vec<usize> = (0..n).collect();
    let mut best = declared.clone();
    let mut best_span = span(widths, edges, &declared);
    let bfs = breadth_first(n, edges);
    let starts = [
        declared.clone(),
        declared.iter().rev().copied().collect(),
        bfs.clone(),
    ];
    for o in starts
        .into_iter()
        .map(|s| force(widths, edges, s))
        .chain([bfs])
    {
        let s = span(widths, edges, &o);
        if s < best_span {
            best = o;
            best_span = s;
        }
    }
    hubs_first(events, best)
}

/// A breadth-first order of the components over the relations (Cuthill and
/// McKee's idea: start from a least-connected component, visit neighbours
/// by increasing degree), each connected part after the previous one. It
/// gives FORCE a start that symmetric instances cannot trap.
fn breadth_first(n: usize, edges: &[Vec<usize>]) -> Vec<usize> {
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for e in edges {
        for &a in e {
            for &b in e {
                if a != b {
                    adj[a].push(b);
                }
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    let mut seen = vec![false; n];
    let mut out = Vec::with_capacity(n);
    let mut by_degree: Vec<usize> = (0..n).collect();
    by_degree.sort_by_key(|&c| adj[c].len());
    for &root in &by_degree {
        if seen[root] {
            continue;
        }
        seen[root] = true;
        let mut queue = std::collections::VecDeque::from([root]);
        while let Some(c) = queue.pop_front() {
            out.push(c);
            let mut next: Vec<usize> = adj[c].iter().copied().filter(|&d| !seen[d]).collect();
            next.sort_by_key(|&d| adj[d].len());
            for d in next {
                seen[d] = true;
                queue.push_back(d);
            }
        }
    }
    out
}

/// Moves the components that are in every event shared by two or more
/// components to the front, keeping the others' relative order, when such
/// a hub ties at least three others (a star; in a chain of three the
/// middle one is best left in the middle).
fn hubs_first(edges: &[Vec<usize>], order: Vec<usize>) -> Vec<usize> {
    let shared: Vec<&Vec<usize>> = edges.iter().filter(|e| e.len() >= 2).collect();
    if shared.is_empty() {
        return order;
    }
    let others = |c: usize| {
        let mut v: Vec<usize> = shared
            .iter()
            .flat_map(|e| e.iter().copied())
            .filter(|&d| d != c)
            .collect();
        v.sort_unstable();
        v.dedup();
        v.len()
    };
    let is_hub = |c: usize| shared.iter().all(|e| e.contains(&c)) && others(c) >= 3;
    let (mut hubs, rest): (Vec<usize>, Vec<usize>) = order.into_iter().partition(|&c| is_hub(c));
    hubs.extend(rest);
    hubs
}

/// Each component's centre in bits, for `order`.
fn centres(widths: &[u32], order: &[usize]) -> Vec<f64> {
    let mut pos = vec![0.0; widths.len()];
    let mut at = 0.0;
    for &c in order {
        let w = f64::from(widths[c].max(1));
        pos[c] = at + w / 2.0;
        at += w;
    }
    pos
}

/// The total span of the hyperedges in bits (first bit to last bit of
/// each), the quantity FORCE lowers.
pub fn span(widths: &[u32], edges: &[Vec<usize>], order: &[usize]) -> f64 {
    let mut first = vec![0.0; widths.len()];
    let mut at = 0.0;
    for &c in order {
        first[c] = at;
        at += f64::from(widths[c].max(1));
    }
    edges
        .iter()
        .filter(|e| e.len() >= 2)
        .map(|e| {
            let lo = e.iter().map(|&c| first[c]).fold(f64::INFINITY, f64::min);
            let hi = e
                .iter()
                .map(|&c| first[c] + f64::from(widths[c].max(1)))
                .fold(0.0, f64::max);
            hi - lo
        })
        .sum()
}

fn force(widths: &[u32], edges: &[Vec<usize>], start: Vec<usize>) -> Vec<usize> {
    let n = widths.len();
    let mut order = start;
    let mut best = order.clone();
    let mut best_span = span(widths, edges, &order);
    // FORCE converges in a few dozen rounds; 50 bounds the work on
    // hundreds of components.
    for _ in 0..50 {
        let pos = centres(widths, &order);
        let mut sum = vec![0.0; n];
        let mut cnt = vec![0usize; n];
        for e in edges.iter().filter(|e| e.len() >= 2) {
            let cog = e.iter().map(|&c| pos[c]).sum::<f64>() / e.len() as f64;
            for &c in e {
                sum[c] += cog;
                cnt[c] += 1;
            }
        }
        let target: Vec<f64> = (0..n)
            .map(|c| {
                if cnt[c] == 0 {
                    pos[c]
                } else {
                    sum[c] / cnt[c] as f64
                }
            })
            .collect();
        let mut next = order.clone();
        // Stable: ties keep the current order, so the result is deterministic.
        next.sort_by(|&a, &b| target[a].total_cmp(&target[b]));
        if next == order {
            break;
        }
        order = next;
        let s = span(widths, edges, &order);
        if s < best_span {
            best_span = s;
            best = order.clone();
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_brings_related_components_together() {
        // 0-3 and 1-2 are related; the declaration order 0 1 2 3 spans 4 + 2.
        let widths = [1, 1, 1, 1];
        let edges = vec![vec![0, 3], vec![1, 2]];
        let o = choose(&widths, &edges, &[]);
        assert!(span(&widths, &edges, &o) < span(&widths, &edges, &[0, 1, 2, 3]));
        let p = |c: usize| o.iter().position(|&x| x == c).unwrap();
        assert_eq!(p(0).abs_diff(p(3)), 1, "{o:?}");
        assert_eq!(p(1).abs_diff(p(2)), 1, "{o:?}");
    }

    #[test]
    fn a_component_in_every_relation_goes_first() {
        let widths = [2, 2, 2, 1];
        let edges = vec![vec![0, 3], vec![1, 3], vec![2, 3]];
        assert_eq!(choose(&widths, &edges, &[vec![0, 1]])[0], 3);
        // A chain of three keeps its middle in the middle.
        let chain = vec![vec![0, 1], vec![1, 2]];
        assert_eq!(choose(&[1, 1, 1], &chain, &[])[1], 1);
    }

    #[test]
    fn the_declaration_order_is_kept_when_nothing_beats_it() {
        let widths = [1, 1, 1];
        let edges = vec![vec![0, 1], vec![1, 2]];
        assert_eq!(choose(&widths, &edges, &[]), vec![0, 1, 2]);
    }
}
