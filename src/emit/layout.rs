//! A layered (Sugiyama-style) layout of a directed graph, left to right,
//! written for automata: sctc's own because the pure-Rust crate it replaces
//! (layout-rs) floated labels away from their edges, had no point shape and
//! emitted its styles in hash order, and Graphviz is a system dependency.
//!
//! Steps: layers are breadth-first depths from the initial states (so every
//! forward edge spans one layer and only back edges need routing points);
//! back edges longer than one layer get a dummy node per layer they cross;
//! the order inside each layer is improved by barycentre sweeps, keeping the
//! order with the fewest crossings; vertical positions minimise the squared
//! distance to the neighbours' mean under the minimum-separation
//! constraints (isotonic regression by pool-adjacent-violators, exact and
//! linear time). A layer that would make the drawing a tall sliver (a state
//! with hundreds of successors, as a formation's placements give) is
//! staggered into columns, chosen for a screen's aspect. Every step is
//! deterministic: ties break by index.

/// A node to place: its half height and half width (pixels).
#[derive(Clone, Copy, Debug)]
pub struct NodeBox {
    pub half_w: f64,
    /// Space needed above the centre (a self-loop and its label).
    pub above: f64,
    pub half_h: f64,
}

/// The placed graph: node centres and, per edge, the routing points
/// between its two ends (empty for an edge drawn directly).
#[derive(Clone, Debug)]
pub struct Layout {
    pub pos: Vec<[f64; 2]>,
    pub routes: Vec<Vec<[f64; 2]>>,
    /// Per edge: both ends in the same layer (drawn as an arc to the right).
    pub same_layer: Vec<bool>,
    pub width: f64,
    pub height: f64,
}

/// Routing points beyond this many are not made; longer back edges are
/// then drawn as arcs without them (a graph of 2 000 states stays fast).
const DUMMY_BUDGET: usize = 40_000;
const SWEEPS: usize = 8;
const NODE_GAP: f64 = 22.0;
/// Between the columns of a staggered layer.
const COLUMN_GAP: f64 = 24.0;
/// The aspect (width : height) a staggered drawing aims at: a screen's.
const ASPECT: f64 = 1.5;
/// A layer shorter than this is never staggered.
const SCREEN_HEIGHT: f64 = 1000.0;
const DUMMY_HALF: f64 = 12.0;

/// Lays out `boxes.len()` nodes with edges `(from, to, label_width)`,
/// starting from `roots` (in order). `label_width` widens the gap between
/// the layers the edge's label sits in.
pub fn layered(boxes: &[NodeBox], edges: &[(usize, usize, f64)], roots: &[usize]) -> Layout {
    let n = boxes.len();
    let layer = bfs_layers(n, edges, roots);
    let depth = layer.iter().copied().max().map_or(0, |d| d + 1);
    // Virtual nodes: 0..n are real, the rest dummies with their layer.
    let mut vlayer: Vec<usize> = layer.clone();
    let mut chains: Vec<Vec<usize>> = Vec::with_capacity(edges.len());
    let mut same_layer = Vec::with_capacity(edges.len());
    // (upper-layer node, lower-layer node) segments between adjacent layers.
    let mut segments: Vec<(usize, usize)> = Vec::new();
    let mut budget = DUMMY_BUDGET;
    for &(u, v, _) in edges {
        let (lu, lv) = (layer[u], layer[v]);
        same_layer.push(u != v && lu == lv);
        let mut chain = vec![u];
        if u != v && lu.abs_diff(lv) >= 1 {
            let span = lu.abs_diff(lv);
            if span == 1 || span - 1 <= budget {
                budget -= span - 1;
                let step = |l: usize| if lv > lu { l + 1 } else { l - 1 };
                let mut l = step(lu);
                while l != lv {
                    vlayer.push(l);
                    chain.push(vlayer.len() - 1);
                    l = step(l);
                }
                chain.push(v);
                for w in chain.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    segments.push(if vlayer[a] < vlayer[b] {
                        (a, b)
                    } else {
                        (b, a)
                    });
                }
            } else {
                chain.push(v);
            }
        } else {
            chain.push(v);
        }
        chains.push(chain);
    }
    let nv = vlayer.len();
    let mut layers: Vec<Vec<usize>> = vec![Vec::new(); depth];
    for (x, &l) in vlayer.iter().enumerate() {
        layers[l].push(x);
    }
    // Neighbours in the previous and next layer.
    let mut up: Vec<Vec<usize>> = vec![Vec::new(); nv];
    let mut down: Vec<Vec<usize>> = vec![Vec::new(); nv];
    for &(a, b) in &segments {
        down[a].push(b);
        up[b].push(a);
    }
    order_layers(&mut layers, &up, &down, &segments, &vlayer);
    let half = |x: usize| {
        if x < n {
            boxes[x]
        } else {
            NodeBox {
                half_w: DUMMY_HALF,
                above: DUMMY_HALF,
                half_h: DUMMY_HALF,
            }
        }
    };
    // Horizontal: each layer as wide as its widest node, each gap as wide
    // as its widest label.
    let mut gap_label = vec![0.0f64; depth + 1];
    for (k, &(u, v, w)) in edges.iter().enumerate() {
        let chain = &chains[k];
        let mid = chain.len() / 2;
        let l = if same_layer[k] || u == v {
            layer[u] + 1
        } else {
            vlayer[chain[mid - 1]].max(vlayer[chain[mid]])
        };
        let l = l.min(depth);
        gap_label[l] = gap_label[l].max(w);
    }
    let sep = |a: usize, b: usize| half(a).half_h + half(b).above + NODE_GAP;
    let hw: Vec<f64> = layers
        .iter()
        .map(|ly| ly.iter().map(|&v| half(v).half_w).fold(0.0, f64::max))
        .collect();
    // A layer far taller than the drawing is wide (a state with hundreds
    // of successors) is staggered into columns: its k-th node goes to
    // column k mod c, and consecutive nodes need only 1/c of the
    // separation, since nodes c apart are a full separation apart and
    // neighbours sit side by side.
    let gaps: Vec<f64> = (0..=depth)
        .map(|l| 50.0f64.max(gap_label[l] + 30.0))
        .collect();
    let full_sep: Vec<f64> = layers
        .iter()
        .map(|ly| {
            let h = ly.iter().map(|&v| half(v).half_h).fold(0.0, f64::max);
            let a = ly.iter().map(|&v| half(v).above).fold(0.0, f64::max);
            h + a + NODE_GAP
        })
        .collect();
    let cols = stagger(&layers, &hw, &gaps, &full_sep);
    let col_w = |l: usize| 2.0 * hw[l] + COLUMN_GAP;
    let mut x_of = vec![0.0; depth];
    let mut x = 40.0;
    for l in 0..depth {
        if l > 0 {
            let prev_right = (cols[l - 1] - 1) as f64 * col_w(l - 1) + hw[l - 1];
            x += prev_right + gaps[l] + hw[l];
        } else {
            x += hw[l];
        }
        x_of[l] = x;
    }
    let last_right = depth
        .checked_sub(1)
        .map_or(0.0, |l| (cols[l] - 1) as f64 * col_w(l) + hw[l]);
    let width = x + last_right + 30.0f64.max(gap_label[depth] + 20.0) + 20.0;
    // The column of each node within its layer.
    let mut column = vec![0usize; nv];
    for (l, ly) in layers.iter().enumerate() {
        for (k, &v) in ly.iter().enumerate() {
            column[v] = k % cols[l];
        }
    }
    // Vertical: stacked, then pulled towards the neighbours.
    let seps_of = |l: usize, ly: &[usize]| -> Vec<f64> {
        (0..ly.len())
            .map(|k| match k {
                0 => 0.0,
                _ if cols[l] > 1 => full_sep[l] / cols[l] as f64,
                _ => sep(ly[k - 1], ly[k]),
            })
            .collect()
    };
    let mut y = vec![0.0; nv];
    for (l, ly) in layers.iter().enumerate() {
        let seps = seps_of(l, ly);
        let mut acc = 0.0;
        for (k, &v) in ly.iter().enumerate() {
            acc += seps[k];
            y[v] = acc;
        }
        let mid = acc / 2.0;
        for &v in ly {
            y[v] -= mid;
        }
    }
    for _ in 0..6 {
        for (l, ly) in layers.iter().enumerate() {
            let desired: Vec<f64> = ly
                .iter()
                .map(|&v| {
                    let nb: Vec<f64> = up[v].iter().chain(&down[v]).map(|&w| y[w]).collect();
                    if nb.is_empty() {
                        y[v]
                    } else {
                        nb.iter().sum::<f64>() / nb.len() as f64
                    }
                })
                .collect();
            let seps = seps_of(l, ly);
            for (v, yy) in ly.iter().zip(constrained_fit(&desired, &seps)) {
                y[*v] = yy;
            }
        }
    }
    let top = (0..nv)
        .map(|v| y[v] - half(v).above)
        .fold(f64::INFINITY, f64::min);
    let bottom = (0..nv)
        .map(|v| y[v] + half(v).half_h)
        .fold(f64::NEG_INFINITY, f64::max);
    let (top, bottom) = if nv == 0 { (0.0, 0.0) } else { (top, bottom) };
    let shift = 70.0 - top;
    let pos_of = |v: usize| {
        let l = vlayer[v];
        [x_of[l] + column[v] as f64 * col_w(l), y[v] + shift]
    };
    Layout {
        pos: (0..n).map(pos_of).collect(),
        routes: chains
            .iter()
            .map(|c| c[1..c.len() - 1].iter().map(|&v| pos_of(v)).collect())
            .collect(),
        same_layer,
        width,
        height: bottom - top + 110.0,
    }
}

/// The number of columns of each layer: 1 unless the drawing would be
/// more than twice as tall as wide and taller than a screen, else the
/// staggering, chosen over every
/// height the tallest layer can be cut to, whose aspect comes closest to
/// [`ASPECT`]. `hw` is each layer's widest half node, `gaps[l]` the gap
/// before layer `l`, `full_sep` a layer's separation of two nodes.
fn stagger(layers: &[Vec<usize>], hw: &[f64], gaps: &[f64], full_sep: &[f64]) -> Vec<usize> {
    let depth = layers.len();
    let mut cols = vec![1usize; depth];
    let height = |l: usize, c: usize| layers[l].len().div_ceil(c) as f64 * full_sep[l];
    let tallest = (0..depth).map(|l| height(l, 1)).fold(0.0, f64::max);
    let base_width: f64 = (0..depth).map(|l| 2.0 * hw[l] + gaps[l]).sum();
    // A drawing a screen shows whole stays as it is.
    if tallest <= (2.0 * base_width).max(SCREEN_HEIGHT) {
        return cols;
    }
    let most = layers.iter().map(Vec::len).max().unwrap_or(1);
    let mut best = (f64::INFINITY, 1usize);
    for c in 1..=most {
        // Every layer cut to at most the tallest one's height in c columns.
        let target = tallest / c as f64;
        let (mut w, mut h) = (base_width, 0.0f64);
        for l in 0..depth {
            let need = ((layers[l].len() as f64 * full_sep[l]) / target).ceil() as usize;
            let k = need.clamp(1, layers[l].len().max(1));
            w += (k - 1) as f64 * (2.0 * hw[l] + COLUMN_GAP);
            h = h.max(height(l, k));
        }
        let score = ((w / h) / ASPECT).ln().abs();
        if score < best.0 {
            best = (score, c);
        }
    }
    let target = tallest / best.1 as f64;
    for l in 0..depth {
        let need = ((layers[l].len() as f64 * full_sep[l]) / target).ceil() as usize;
        cols[l] = need.clamp(1, layers[l].len().max(1));
    }
    cols
}

/// Breadth-first depth from `roots`, then from each unreached node in index order.
fn bfs_layers(n: usize, edges: &[(usize, usize, f64)], roots: &[usize]) -> Vec<usize> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(u, v, _) in edges {
        out[u].push(v);
    }
    let mut layer = vec![usize::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    let starts = roots.iter().copied().chain(0..n);
    for s in starts {
        if layer[s] != usize::MAX {
            continue;
        }
        layer[s] = 0;
        queue.push_back(s);
        // Several roots share layer 0: seed them all before searching.
        if roots.contains(&s) {
            for &r in roots {
                if layer[r] == usize::MAX {
                    layer[r] = 0;
                    queue.push_back(r);
                }
            }
        }
        while let Some(u) = queue.pop_front() {
            for &v in &out[u] {
                if layer[v] == usize::MAX {
                    layer[v] = layer[u] + 1;
                    queue.push_back(v);
                }
            }
        }
    }
    layer
}

/// Barycentre sweeps down and up; keeps the ordering with the fewest crossings.
fn order_layers(
    layers: &mut [Vec<usize>],
    up: &[Vec<usize>],
    down: &[Vec<usize>],
    segments: &[(usize, usize)],
    vlayer: &[usize],
) {
    let nv = vlayer.len();
    let mut index = vec![0usize; nv];
    let reindex = |layers: &[Vec<usize>], index: &mut Vec<usize>| {
        for ly in layers {
            for (k, &v) in ly.iter().enumerate() {
                index[v] = k;
            }
        }
    };
    reindex(layers, &mut index);
    let mut best = layers.to_vec();
    let mut best_crossings = crossings(layers, segments, vlayer, &index);
    for sweep in 0..SWEEPS {
        let downward = sweep % 2 == 0;
        let order: Vec<usize> = if downward {
            (1..layers.len()).collect()
        } else {
            (0..layers.len().saturating_sub(1)).rev().collect()
        };
        for l in order {
            let nb = if downward { up } else { down };
            let mut keyed: Vec<(f64, usize, usize)> = layers[l]
                .iter()
                .map(|&v| {
                    let b = if nb[v].is_empty() {
                        index[v] as f64
                    } else {
                        nb[v].iter().map(|&w| index[w] as f64).sum::<f64>() / nb[v].len() as f64
                    };
                    (b, index[v], v)
                })
                .collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            layers[l] = keyed.into_iter().map(|(_, _, v)| v).collect();
            for (k, &v) in layers[l].iter().enumerate() {
                index[v] = k;
            }
        }
        let c = crossings(layers, segments, vlayer, &index);
        if c < best_crossings {
            best_crossings = c;
            best = layers.to_vec();
        }
    }
    layers.clone_from_slice(&best);
}

/// The number of pairwise segment crossings, layer gap by layer gap
/// (inversions counted with a Fenwick tree).
fn crossings(
    layers: &[Vec<usize>],
    segments: &[(usize, usize)],
    vlayer: &[usize],
    index: &[usize],
) -> usize {
    let mut by_gap: Vec<Vec<(usize, usize)>> = vec![Vec::new(); layers.len()];
    for &(a, b) in segments {
        by_gap[vlayer[a]].push((index[a], index[b]));
    }
    let mut total = 0;
    for (l, segs) in by_gap.iter_mut().enumerate() {
        if segs.len() < 2 || l + 1 >= layers.len() {
            continue;
        }
        segs.sort_unstable();
        let size = layers[l + 1].len() + 1;
        let mut tree = vec![0usize; size + 1];
        for (seen, &(_, b)) in segs.iter().enumerate() {
            // Earlier segments ending strictly after b cross this one.
            let mut k = b + 1;
            let mut at_most = 0;
            while k > 0 {
                at_most += tree[k];
                k &= k - 1;
            }
            total += seen - at_most;
            let mut k = b + 1;
            while k <= size {
                tree[k] += 1;
                k += k & k.wrapping_neg();
            }
        }
    }
    total
}

/// Positions closest (least squares) to `desired` with `y[k] - y[k-1] >=
/// seps[k]`: substitute z = y - cumulative separation, then z must be
/// non-decreasing — isotonic regression, solved by pool-adjacent-violators.
fn constrained_fit(desired: &[f64], seps: &[f64]) -> Vec<f64> {
    let mut offset = Vec::with_capacity(desired.len());
    let mut acc = 0.0;
    for &s in seps {
        acc += s;
        offset.push(acc);
    }
    // Blocks of (mean, count).
    let mut blocks: Vec<(f64, usize)> = Vec::new();
    for (d, o) in desired.iter().zip(&offset) {
        blocks.push((d - o, 1));
        while blocks.len() >= 2 {
            let (m2, c2) = blocks[blocks.len() - 1];
            let (m1, c1) = blocks[blocks.len() - 2];
            if m1 <= m2 {
                break;
            }
            blocks.pop();
            let last = blocks.len() - 1;
            blocks[last] = (
                (m1 * c1 as f64 + m2 * c2 as f64) / (c1 + c2) as f64,
                c1 + c2,
            );
        }
    }
    let mut out = Vec::with_capacity(desired.len());
    for (m, c) in blocks {
        for _ in 0..c {
            out.push(m + offset[out.len()]);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> NodeBox {
        NodeBox {
            half_w: 20.0,
            above: 20.0,
            half_h: 20.0,
        }
    }

    #[test]
    fn fit_keeps_separation_and_order() {
        let y = constrained_fit(&[0.0, 0.0, 0.0], &[0.0, 10.0, 10.0]);
        assert_eq!(y, vec![-10.0, 0.0, 10.0]);
        let y = constrained_fit(&[0.0, 100.0], &[0.0, 10.0]);
        assert_eq!(y, vec![0.0, 100.0]);
    }

    #[test]
    fn crossings_of_a_swapped_pair() {
        // a0->b1, a1->b0 cross once.
        let layers = vec![vec![0, 1], vec![2, 3]];
        let vlayer = vec![0, 0, 1, 1];
        let index = vec![0, 1, 0, 1];
        assert_eq!(crossings(&layers, &[(0, 3), (1, 2)], &vlayer, &index), 1);
        assert_eq!(crossings(&layers, &[(0, 2), (1, 3)], &vlayer, &index), 0);
    }

    #[test]
    fn back_edges_get_routing_points_and_layers_go_right() {
        // 0 -> 1 -> 2 -> 3 -> 0: the back edge crosses layers 2 and 1.
        let edges = [(0, 1, 10.0), (1, 2, 10.0), (2, 3, 10.0), (3, 0, 10.0)];
        let l = layered(&[unit(); 4], &edges, &[0]);
        assert!(l.pos[0][0] < l.pos[1][0] && l.pos[1][0] < l.pos[2][0]);
        assert_eq!(l.routes[3].len(), 2);
        assert!(l.routes[..3].iter().all(Vec::is_empty));
    }

    #[test]
    fn nodes_of_a_layer_never_overlap() {
        // A star: 0 -> 1..=20, all in layer 1.
        let edges: Vec<_> = (1..=20).map(|k| (0, k, 5.0)).collect();
        let l = layered(&[unit(); 21], &edges, &[0]);
        // 20 nodes stack to 1 240 px, taller than a screen: staggered, no
        // two boxes overlapping.
        for a in 1..=20 {
            for b in a + 1..=20 {
                let (p, q) = (l.pos[a], l.pos[b]);
                assert!((p[0] - q[0]).abs() >= 40.0 || (p[1] - q[1]).abs() >= 40.0);
            }
        }
        // 12 stack to 744 px: one column, a full separation apart.
        let edges: Vec<_> = (1..=12).map(|k| (0, k, 5.0)).collect();
        let l = layered(&[unit(); 13], &edges, &[0]);
        let mut ys: Vec<f64> = (1..=12).map(|k| l.pos[k][1]).collect();
        ys.sort_by(f64::total_cmp);
        assert!(ys.windows(2).all(|w| w[1] - w[0] >= 40.0 + NODE_GAP - 1e-9));
    }

    #[test]
    fn a_wide_layer_is_staggered_to_a_readable_aspect_without_overlaps() {
        // One state with 400 successors: a column 25 000 px tall, unwrapped.
        let n = 401;
        let edges: Vec<_> = (1..n).map(|k| (0, k, 30.0)).collect();
        let l = layered(&vec![unit(); n], &edges, &[0]);
        let aspect = l.width / l.height;
        assert!(aspect > 0.75 && aspect < 3.0, "{} × {}", l.width, l.height);
        for a in 0..n {
            for b in a + 1..n {
                let (p, q) = (l.pos[a], l.pos[b]);
                let apart = (p[0] - q[0]).abs() >= 40.0 || (p[1] - q[1]).abs() >= 40.0;
                assert!(apart, "{a} at {p:?} and {b} at {q:?} overlap");
            }
        }
        // A layer that fits stays one column: the chain's nodes share a y.
        let chain: Vec<_> = (0..5).map(|k| (k, k + 1, 10.0)).collect();
        let l = layered(&[unit(); 6], &chain, &[0]);
        assert!(l.pos.windows(2).all(|w| w[0][0] < w[1][0]));
    }
}
