//! sctc's own SVG drawing of an automaton, used when Graphviz is not the
//! chosen renderer: the same conventions as the DOT output (see
//! [`crate::emit::dot`]) — the automaton's name on top, an arrow into each
//! initial state, marked states as double circles, uncontrollable events
//! dashed, parallel events of a family on one arrow with one label — and
//! every label drawn on its own edge.
//!
//! Two placements: the layered layout of [`crate::emit::layout`] for any
//! automaton, and, for an automaton derived from a partition (every state,
//! or a component of every composed state, a state of a derived plant, by
//! the tag its plant gave it), the partition itself: each state in its
//! region, a follower in transit on the boundary it crosses, states in no
//! region under the disc, arrows between them.
//!
//! The output is deterministic: numbers are printed with fixed precision,
//! elements in state and edge order.

use crate::des::{Automaton, StateId, StateLabels};
use crate::emit::dot::{compress_events, grouped_edges};
use crate::emit::layout::{self, NodeBox};
use crate::emit::palette::{COLOURS, MIXED, Palette, family_name};
use crate::hybrid::{Partition, PlantState, Region};
use std::fmt::Write as _;

const FONT: f64 = 14.0;
/// Average advance of a Helvetica character, as a fraction of the font size.
const CHAR_W: f64 = 0.58;

fn text_width(s: &str, font: f64) -> f64 {
    s.chars().count() as f64 * font * CHAR_W
}

/// XML-escapes text for an SVG element or attribute.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One arrow of the drawing: all events between two states with the same controllability.
struct Arrow {
    from: usize,
    to: usize,
    label: String,
    dashed: bool,
    /// Its events' family colour in the build's [`Palette`].
    colour: &'static str,
}

fn arrows(a: &Automaton, palette: &Palette) -> Vec<Arrow> {
    grouped_edges(a)
        .into_iter()
        .map(|((x, y, c), events)| Arrow {
            from: x as usize,
            to: y as usize,
            label: compress_events(&events),
            dashed: !c,
            colour: palette.edge_colour(&events),
        })
        .collect()
}

/// Where states and edges go.
struct Placement {
    pos: Vec<[f64; 2]>,
    radius: Vec<f64>,
    /// Shown inside each state's circle (the full name is its tooltip).
    shown: Vec<String>,
    routes: Vec<Vec<[f64; 2]>>,
    /// Per edge: bulge of a direct edge to the left of its direction (px).
    bend: Vec<f64>,
    /// Direction of each self-loop (radians, SVG frame: 0 = right, -π/2 = up).
    loop_dir: Vec<f64>,
    /// Direction the initial arrow comes from.
    init_dir: Vec<f64>,
    /// Per edge: drawn short at one end (see [`Stub`]).
    stubs: Vec<Option<Stub>>,
    /// No text label on the edges (a legend names the colours).
    legend_only: bool,
    font: f64,
    width: f64,
    height: f64,
    background: String,
}

/// The SVG of `a`, drawn by sctc itself (layered layout), each edge in its
/// events' colour in `palette`.
pub fn automaton_svg(a: &Automaton, palette: &Palette) -> String {
    let arrows = arrows(a, palette);
    let n = a.num_states();
    let shown: Vec<String> = (0..n).map(|x| a.state_name(x as u32)).collect();
    let radius: Vec<f64> = shown
        .iter()
        .map(|s| (text_width(s, FONT) / 2.0 + 8.0).max(18.0))
        .collect();
    let mut loop_label = vec![0.0f64; n];
    for ar in &arrows {
        if ar.from == ar.to {
            loop_label[ar.from] = loop_label[ar.from].max(text_width(&ar.label, FONT - 2.0));
        }
    }
    let boxes: Vec<NodeBox> = (0..n)
        .map(|x| {
            let r = radius[x] + if a.is_marked(x as u32) { 4.0 } else { 0.0 };
            let has_loop = arrows.iter().any(|ar| ar.from == x && ar.to == x);
            NodeBox {
                half_w: r.max(loop_label[x] / 2.0 + 4.0),
                above: if has_loop { r + 48.0 } else { r },
                half_h: r,
            }
        })
        .collect();
    let edges: Vec<(usize, usize, f64)> = arrows
        .iter()
        .map(|ar| (ar.from, ar.to, text_width(&ar.label, FONT - 2.0)))
        .collect();
    let roots: Vec<usize> = a.initial().iter().map(|&x| x as usize).collect();
    let l = layout::layered(&boxes, &edges, &roots);
    let bend = twin_bends(&arrows, &l.same_layer, 16.0);
    let mut p = Placement {
        pos: l.pos,
        radius,
        shown,
        routes: l.routes,
        bend,
        loop_dir: vec![-std::f64::consts::FRAC_PI_2; n],
        init_dir: vec![std::f64::consts::PI; n],
        stubs: vec![None; arrows.len()],
        legend_only: false,
        font: FONT,
        width: l.width,
        height: l.height,
        background: String::new(),
    };
    p.width = p.width.max(text_width(&title(a), FONT + 4.0) + 40.0);
    draw(a, &arrows, &p, &l.same_layer)
}

/// Bends for direct edges that share their two ends with another edge
/// (either direction), so that they do not lie on top of each other;
/// same-layer edges bulge to the right of the layer.
fn twin_bends(arrows: &[Arrow], same_layer: &[bool], step: f64) -> Vec<f64> {
    // Edges by their unordered pair of ends, in edge order.
    let mut by_pair: std::collections::HashMap<(usize, usize), Vec<usize>> =
        std::collections::HashMap::new();
    for (k, ar) in arrows.iter().enumerate() {
        if ar.from != ar.to {
            by_pair
                .entry((ar.from.min(ar.to), ar.from.max(ar.to)))
                .or_default()
                .push(k);
        }
    }
    let mut bend = vec![0.0; arrows.len()];
    for (k, ar) in arrows.iter().enumerate() {
        if ar.from == ar.to {
            continue;
        }
        let twins = &by_pair[&(ar.from.min(ar.to), ar.from.max(ar.to))];
        if twins.len() > 1 || same_layer.get(k).copied().unwrap_or(false) {
            let rank = twins.iter().position(|&i| i == k).unwrap_or(0) as f64;
            bend[k] = step * (1.0 + rank);
        }
    }
    bend
}

fn title(a: &Automaton) -> String {
    format!(
        "{} — {} states, {} transitions",
        a.name,
        a.num_states(),
        a.num_transitions()
    )
}

/// Where a state of a partition-shaped automaton goes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Spot {
    /// In a region: a follower at rest there, or a detection or warning
    /// state of the region.
    In(Region),
    /// On the boundary between two regions: a follower in transit.
    Across(Region, Region),
    /// In no region: a follower not yet placed, or a set of plant states
    /// (a subset construction's) in several regions. Drawn in a row under
    /// the partition.
    Off,
}

/// A state of a partition-shaped automaton: where it goes and the text
/// shown in its circle.
struct OnPlane {
    spot: Spot,
    shown: String,
}

/// What the components of state `x` say: the plant states among them (by
/// the tags their plants gave them), whether one is a set of several plant
/// states, and the names of the other components, in order.
#[derive(Default, PartialEq)]
struct Components {
    plant: Vec<PlantState>,
    several: bool,
    others: Vec<String>,
}

fn components(labels: &StateLabels, x: StateId, out: &mut Components) {
    let name = |out: &mut Components| {
        let mut s = String::new();
        labels.write(x, &mut s);
        out.others.push(s);
    };
    match labels {
        StateLabels::Names(n) => match n.tag(x as usize).and_then(PlantState::from_tag) {
            Some(state) => out.plant.push(state),
            None => name(out),
        },
        StateLabels::Tuples(t) => {
            let parts: Vec<Components> = t
                .parts()
                .iter()
                .zip(t.get(x))
                .map(|(part, &y)| {
                    let mut c = Components::default();
                    components(part, y, &mut c);
                    c
                })
                .collect();
            // Equal halves (a supervisor's state: its plant's and its
            // specification's, a restriction of the plant) are said once.
            let same = parts.windows(2).all(|w| w[0] == w[1]);
            for c in parts.into_iter().take(if same { 1 } else { usize::MAX }) {
                out.plant.extend(c.plant);
                out.several |= c.several;
                out.others.extend(c.others);
            }
        }
        StateLabels::Subsets(s) => match s.single(x) {
            Some(m) => components(s.of(), m, out),
            None if s.first(x).is_some_and(|m| s.of().tag(m).is_some()) => out.several = true,
            None => name(out),
        },
        StateLabels::Anonymous => name(out),
    }
}

/// The most characters shown in the circle of a state in no region (its
/// tooltip has the whole name).
const OFF_CHARS: usize = 18;

/// A partition-shaped automaton: for each state, where its plant
/// component is — a derived plant's states carry it as their tag
/// (`hybrid::PlantState::tag`), and a composed, restricted or
/// single-member-subset state carries its components' — and the text
/// shown: the kind of that state (`R`, `d`, `b`, `T`, `U`) and the names of
/// the other components. A composed state may hold several copies of one
/// plant state (a supervisor synthesised against a restriction of its
/// plant holds the plant's state and the specification's, which agree);
/// they are one place. `None` when some state has no plant component, is
/// in two places at once (a module of two followers: each has its own
/// region), or is outside `p`.
fn regions_of(a: &Automaton, p: &Partition) -> Option<Vec<OnPlane>> {
    let inside = |r: Region| (1..=p.rings()).contains(&r.i) && (1..=p.sectors()).contains(&r.j);
    (0..a.num_states() as StateId)
        .map(|x| {
            let mut c = Components::default();
            components(a.labels(), x, &mut c);
            if c.several {
                let name = a.state_name(x);
                let shown = if name.chars().count() > OFF_CHARS {
                    let cut: String = name.chars().take(OFF_CHARS - 1).collect();
                    format!("{cut}…")
                } else {
                    name
                };
                return Some(OnPlane {
                    spot: Spot::Off,
                    shown,
                });
            }
            let &state = c.plant.first()?;
            if c.plant.iter().any(|&s| s != state) {
                return None;
            }
            let (spot, kind) = match state {
                PlantState::Rest(r) => (Spot::In(r), "R"),
                PlantState::Detect(r) => (Spot::In(r), "d"),
                PlantState::LeaderAhead(r) => (Spot::In(r), "b"),
                PlantState::Transit { from, to } => (Spot::Across(from, to), "T"),
                PlantState::Unplaced => (Spot::Off, "U"),
            };
            match spot {
                Spot::In(r) if !inside(r) => return None,
                Spot::Across(r, t) if !inside(r) || !inside(t) => return None,
                _ => {}
            }
            let mut shown = vec![kind.to_string()];
            shown.extend(c.others);
            Some(OnPlane {
                spot,
                shown: shown.join("|"),
            })
        })
        .collect()
}

/// The SVG of an automaton derived from `p` drawn on the partition (a
/// plant, a closed loop with it, a supervisor synthesised on it, a
/// formation follower's module): rings of equal width around a hole wide
/// enough for the innermost sector's states, each state inside its region
/// (`R` for a region state, `d` for a detection state, `b` for a leader
/// warning, followed by the other components' names), a follower in transit
/// (`T`) on the boundary it crosses, states in no region (`U`, a follower
/// not yet placed) in a row under the partition, with their arrows drawn
/// short at the region end (a line across the plane to each would hide
/// it). Transitions are arrows coloured by event family, named in a
/// legend. `None` when the states are not all places of `p` (see
/// [`regions_of`]) or none is in a region.
pub fn partition_svg(a: &Automaton, p: &Partition, palette: &Palette) -> Option<String> {
    let places = regions_of(a, p)?;
    if places.iter().all(|s| s.spot == Spot::Off) {
        return None;
    }
    let n = a.num_states();
    let (rings, sectors) = (p.rings(), p.sectors());
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); rings * sectors];
    for (x, r) in places.iter().enumerate() {
        if let Spot::In(r) = r.spot {
            members[(r.i - 1) * sectors + (r.j - 1)].push(x);
        }
    }
    let across = places.iter().any(|s| matches!(s.spot, Spot::Across(..)));
    // States of a region stack radially first (sectors are narrow near
    // the centre), in a grid of at least as many rows as columns.
    let most = members.iter().map(Vec::len).max().unwrap_or(1).max(1);
    let cols = (most as f64).sqrt().floor().max(1.0) as usize;
    let rows = most.div_ceil(cols);
    let font = 12.0;
    let on_plane = |s: &OnPlane| s.spot != Spot::Off;
    let r_node = places
        .iter()
        .filter(|s| on_plane(s))
        .map(|s| text_width(&s.shown, font) / 2.0 + 4.0)
        .fold(12.0, f64::max);
    let step = 2.0 * r_node + 34.0;
    // A state in transit sits on the boundary it crosses: each ring then
    // has room for one on either side of its grid, and beside the region's
    // name on the boundary between two rings (`gap` from the middle).
    let gap = r_node + 30.0;
    let mut ring_w = (rows as f64 * step + 24.0).max(90.0);
    if across {
        ring_w = ring_w.max(rows as f64 * step + 2.0 * r_node + 12.0);
    }
    let mid = if across { 0.5 } else { 0.55 };
    let angles = p.angles();
    let min_sector = angles
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(f64::INFINITY, f64::min);
    let mut hole = (ring_w * 0.6).max((cols as f64 * step + 24.0) / min_sector - ring_w / 2.0);
    if across {
        // Ring 1: its grid between two transits on its rays, and two
        // transits with the region's name between them on its outer circle.
        let inner = ring_w * mid - (r_node + 6.0);
        hole = hole
            .max(((cols - 1) as f64 * step + 4.0 * r_node + 24.0) / min_sector - inner)
            .max((2.0 * (gap + r_node) + 24.0) / min_sector - ring_w);
    }
    let outer = hole + rings as f64 * ring_w;
    let margin = 60.0;
    let c = outer + margin;
    let width = (2.0 * c).max(text_width(&title(a), FONT + 4.0) + 40.0);
    let mut height = 2.0 * c + 50.0;
    let cy = c + 40.0;
    // Plane angle θ (counter-clockwise) at radius ρ → SVG point.
    let at = |rho: f64, theta: f64| [c + rho * theta.cos(), cy - rho * theta.sin()];
    let mut bg = String::new();
    // Regions: ring circles and sector rays, region names at the outer edge.
    // The drawing keeps room (`hole`) inside ring 1 for its states; a
    // partition that starts at radius 0 has no inner circle, so ring 1 is
    // drawn as the sectors of a disc, from the centre.
    let from_origin = p.radii()[0] == 0.0;
    let first = if from_origin { 1 } else { 0 };
    for k in first..=rings {
        let rho = hole + k as f64 * ring_w;
        let _ = writeln!(
            bg,
            "<circle cx=\"{c:.1}\" cy=\"{cy:.1}\" r=\"{rho:.1}\" fill=\"none\" stroke=\"#9aa5b1\" stroke-width=\"1\"/>"
        );
    }
    for &t in &angles[..angles.len() - 1] {
        let (a0, a1) = (at(if from_origin { 0.0 } else { hole }, t), at(outer, t));
        let _ = writeln!(
            bg,
            "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#9aa5b1\" stroke-width=\"1\"/>",
            a0[0], a0[1], a1[0], a1[1]
        );
    }
    for i in 1..=rings {
        for j in 1..=sectors {
            let rho = hole + (i as f64 - 0.08) * ring_w;
            let t = (angles[j - 1] + angles[j]) / 2.0;
            let q = at(rho, t);
            let _ = writeln!(
                bg,
                "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" fill=\"#52606d\" text-anchor=\"middle\" dominant-baseline=\"middle\">R[{i},{j}]</text>",
                q[0], q[1]
            );
        }
    }
    // States: a grid in each region, in (radial, tangential) coordinates.
    let mut pos = vec![[0.0; 2]; n];
    let mut outward = vec![-std::f64::consts::FRAC_PI_2; n];
    let mut radius = vec![r_node; n];
    let t_mid = |j: usize| (angles[j - 1] + angles[j]) / 2.0;
    let rho_mid = |i: usize| hole + (i as f64 - 1.0 + mid) * ring_w;
    for i in 1..=rings {
        for j in 1..=sectors {
            let m = &members[(i - 1) * sectors + (j - 1)];
            let cols_here = cols.min(m.len()).max(1);
            let rows_here = m.len().div_ceil(cols_here);
            for (k, &x) in m.iter().enumerate() {
                let (row, col) = (k / cols_here, k % cols_here);
                let dr = (row as f64 - (rows_here as f64 - 1.0) / 2.0) * step;
                let ds = (col as f64 - (cols_here as f64 - 1.0) / 2.0) * step;
                let rho = rho_mid(i) + dr;
                pos[x] = at(rho, t_mid(j) - ds / rho);
                outward[x] = -(t_mid(j) - ds / rho);
            }
        }
    }
    // Transits: on the shared boundary, the two directions side by side.
    for (x, s) in places.iter().enumerate() {
        let Spot::Across(from, to) = s.spot else {
            continue;
        };
        let (theta, rho) = if from.j == to.j && from.i.abs_diff(to.i) == 1 {
            let rho = hole + from.i.max(to.i) as f64 * ring_w - ring_w;
            let side = if to.i > from.i { -1.0 } else { 1.0 };
            (t_mid(from.j) + side * gap / rho, rho)
        } else if from.i == to.i && (from.j % sectors + 1 == to.j || to.j % sectors + 1 == from.j) {
            // The ray between them: angles[j] after sector j (the last
            // sector's is the first ray, once round).
            let counter = from.j % sectors + 1 == to.j;
            let ray = if counter { from.j } else { to.j } % sectors;
            let side = if counter { 1.0 } else { -1.0 };
            (angles[ray], rho_mid(from.i) + side * (r_node + 6.0))
        } else {
            // Not neighbours: half-way between the two regions' middles.
            let (a0, a1) = (
                at(rho_mid(from.i), t_mid(from.j)),
                at(rho_mid(to.i), t_mid(to.j)),
            );
            let q = scale(add(a0, a1), 0.5);
            let (dx, dy) = (q[0] - c, cy - q[1]);
            (dy.atan2(dx), dx.hypot(dy))
        };
        pos[x] = at(rho, theta);
        outward[x] = -theta;
    }
    // States in no region: rows under the partition, each circle as wide
    // as its own text.
    let off: Vec<usize> = (0..n).filter(|&x| !on_plane(&places[x])).collect();
    let shown: Vec<String> = places.into_iter().map(|r| r.shown).collect();
    if !off.is_empty() {
        let r_off = off
            .iter()
            .map(|&x| text_width(&shown[x], font) / 2.0 + 4.0)
            .fold(12.0, f64::max);
        let _ = writeln!(
            bg,
            "<text x=\"30\" y=\"{:.1}\" font-size=\"14\" fill=\"#1f2933\">In no region (their arrows are drawn short, from ○, at the region end):</text>",
            height + 6.0
        );
        let (mut x0, mut y0) = (30.0, height + 34.0 + r_off);
        for &x in &off {
            let w = 2.0 * radius_of(&shown[x], font) + 40.0;
            if x0 + w > width - 20.0 && x0 > 30.0 {
                x0 = 30.0;
                y0 += 2.0 * r_off + 40.0;
            }
            radius[x] = radius_of(&shown[x], font);
            pos[x] = [x0 + radius[x] + 10.0, y0];
            x0 += w;
        }
        height = y0 + r_off + 30.0;
    }
    let arrows = arrows(a, palette);
    let same = vec![false; arrows.len()];
    let bend = twin_bends(&arrows, &same, 10.0);
    // An arrow between a state in no region and one on the plane is drawn
    // short at the plane end, turned away from the state's other arrows.
    let mut stubs_at = vec![0usize; n];
    let stubs: Vec<Option<Stub>> = arrows
        .iter()
        .map(|ar| {
            let (f, t) = (on_plane_at(&off, ar.from), on_plane_at(&off, ar.to));
            let (at, incoming) = match (f, t) {
                (false, true) => (ar.to, true),
                (true, false) => (ar.from, false),
                _ => return None,
            };
            let k = stubs_at[at];
            stubs_at[at] += 1;
            Some(Stub {
                at,
                dir: outward[at] - 0.75 - 0.35 * k as f64,
                incoming,
            })
        })
        .collect();
    // Arrows are coloured by event family (the build's palette, so a
    // family looks the same in every picture), named in a legend: a text
    // label on each of hundreds of short arrows would hide the plane. The
    // legend lists the families drawn here in palette order.
    let mut families: Vec<(usize, String, bool, &'static str)> = Vec::new();
    for ar in &arrows {
        let f = family_name(&ar.label);
        let rank = palette.rank(&f).unwrap_or(usize::MAX);
        if !families
            .iter()
            .any(|(_, g, d, _)| *g == f && *d == ar.dashed)
        {
            families.push((rank, f, ar.dashed, ar.colour));
        }
    }
    families.sort();
    let legend_y = height;
    height += 30.0 + 22.0 * families.len() as f64;
    for (k, (_, f, dashed, colour)) in families.iter().enumerate() {
        let y = legend_y + 16.0 + 22.0 * k as f64;
        let _ = writeln!(
            bg,
            "<g class=\"legend\"><line x1=\"30\" y1=\"{y:.1}\" x2=\"80\" y2=\"{y:.1}\" stroke=\"{colour}\" stroke-width=\"2.5\"{}/><text x=\"90\" y=\"{y:.1}\" font-size=\"14\" dominant-baseline=\"central\">{}{}</text></g>",
            if *dashed {
                " stroke-dasharray=\"6,4\""
            } else {
                ""
            },
            esc(f),
            if *dashed { " (uncontrollable)" } else { "" }
        );
    }
    let p = Placement {
        pos,
        radius,
        shown,
        routes: vec![Vec::new(); arrows.len()],
        bend,
        loop_dir: outward.clone(),
        init_dir: outward.iter().map(|t| t + 0.6).collect(),
        stubs,
        legend_only: true,
        font,
        width,
        height,
        background: bg,
    };
    Some(draw(a, &arrows, &p, &same))
}

/// The radius of a circle around `text`.
fn radius_of(text: &str, font: f64) -> f64 {
    (text_width(text, font) / 2.0 + 4.0).max(12.0)
}

/// Whether state `x` is on the plane (not in the sorted list `off`).
fn on_plane_at(off: &[usize], x: usize) -> bool {
    off.binary_search(&x).is_err()
}

/// An arrow drawn short at one end: between a state in no region and
/// state `at` on the plane.
#[derive(Clone, Copy, Debug)]
struct Stub {
    at: usize,
    /// Its direction away from `at` (radians, SVG frame).
    dir: f64,
    /// Into `at` (else out of it).
    incoming: bool,
}

fn pt(p: [f64; 2]) -> String {
    format!("{:.1},{:.1}", p[0], p[1])
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

fn scale(a: [f64; 2], k: f64) -> [f64; 2] {
    [a[0] * k, a[1] * k]
}

fn unit(a: [f64; 2]) -> [f64; 2] {
    let l = a[0].hypot(a[1]);
    if l < 1e-9 {
        [1.0, 0.0]
    } else {
        scale(a, 1.0 / l)
    }
}

fn quad(p0: [f64; 2], c: [f64; 2], p1: [f64; 2], t: f64) -> [f64; 2] {
    let u = 1.0 - t;
    add(
        add(scale(p0, u * u), scale(c, 2.0 * u * t)),
        scale(p1, t * t),
    )
}

/// The arrowhead marker of an edge colour.
fn marker_id(colour: &str) -> String {
    if colour == MIXED {
        "arrow".to_string()
    } else {
        format!("arrow{}", &colour[1..])
    }
}

/// Draws a placed automaton.
fn draw(a: &Automaton, arrows: &[Arrow], p: &Placement, same_layer: &[bool]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{:.0}\" viewBox=\"0 0 {:.0} {:.0}\" font-family=\"Helvetica, Arial, sans-serif\">",
        p.width, p.height, p.width, p.height
    );
    let _ = writeln!(out, "<title>{}</title>", esc(&a.name));
    out.push_str("<defs>");
    let colours = std::iter::once(MIXED).chain(COLOURS);
    for c in colours {
        let id = marker_id(c);
        let _ = write!(
            out,
            "<marker id=\"{id}\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" markerWidth=\"8\" markerHeight=\"8\" orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"{c}\"/></marker>"
        );
    }
    out.push_str("</defs>\n");
    let _ = writeln!(
        out,
        "<rect x=\"0\" y=\"0\" width=\"{:.0}\" height=\"{:.0}\" fill=\"white\"/>",
        p.width, p.height
    );
    let _ = writeln!(
        out,
        "<text class=\"title\" x=\"20\" y=\"30\" font-size=\"{:.0}\" font-weight=\"bold\" fill=\"#1f2933\">{}</text>",
        FONT + 4.0,
        esc(&title(a))
    );
    out.push_str(&p.background);
    let outer_r = |x: usize| p.radius[x] + if a.is_marked(x as u32) { 4.0 } else { 0.0 };
    let lf = p.font - 1.0;
    let mut labels = String::new();
    let mut placed: Vec<[f64; 4]> = Vec::new();
    // Self-loops drawn so far per state: a second loop (the same state, the
    // other controllability) turns away from the first.
    let mut loops = vec![0usize; a.num_states()];
    for (k, ar) in arrows.iter().enumerate() {
        let dash = if ar.dashed {
            " stroke-dasharray=\"6,4\""
        } else {
            ""
        };
        if let Some(st) = p.stubs[k] {
            // A short arrow at `st.at`, from (or to) a small circle.
            let c = p.pos[st.at];
            let d = [st.dir.cos(), st.dir.sin()];
            let r = outer_r(st.at);
            let near = add(c, scale(d, r + 1.0));
            let far = add(c, scale(d, r + 30.0));
            let (s0, e0) = if st.incoming {
                (far, near)
            } else {
                (near, far)
            };
            let _ = writeln!(
                out,
                "<g class=\"edge stub\"><title>{} → {}: {}</title><circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"white\" stroke=\"{}\" stroke-width=\"1.3\"/><path d=\"M{} L{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.3\"{dash} marker-end=\"url(#{})\"/></g>",
                esc(&a.state_name(ar.from as u32)),
                esc(&a.state_name(ar.to as u32)),
                esc(&ar.label),
                far[0],
                far[1],
                ar.colour,
                pt(s0),
                pt(e0),
                ar.colour,
                marker_id(ar.colour)
            );
            continue;
        }
        let (path, anchors) = if ar.from == ar.to {
            let c = p.pos[ar.from];
            let r = outer_r(ar.from);
            let nth = loops[ar.from];
            loops[ar.from] += 1;
            let turn = [0.0, 1.0, -1.0, 2.0, -2.0][nth % 5];
            let d = p.loop_dir[ar.from] + turn;
            let dir = |t: f64| [t.cos(), t.sin()];
            let s = add(c, scale(dir(d - 0.45), r));
            let e = add(c, scale(dir(d + 0.45), r));
            let c1 = add(c, scale(dir(d - 0.5), r + 38.0));
            let c2 = add(c, scale(dir(d + 0.5), r + 38.0));
            let top = add(c, scale(dir(d), r + 30.0 + lf * 0.6));
            (
                format!("M{} C{} {} {}", pt(s), pt(c1), pt(c2), pt(e)),
                vec![top],
            )
        } else {
            let mut pts = vec![p.pos[ar.from]];
            pts.extend(p.routes[k].iter().copied());
            pts.push(p.pos[ar.to]);
            let first = unit(sub(pts[1], pts[0]));
            let last = unit(sub(pts[pts.len() - 1], pts[pts.len() - 2]));
            let bend = p.bend[k];
            if pts.len() == 2 && bend != 0.0 {
                let (p0, p1) = (pts[0], pts[1]);
                let d = sub(p1, p0);
                let normal = unit([d[1], -d[0]]);
                let bulge = if same_layer.get(k).copied().unwrap_or(false) {
                    // Same layer: bulge to the right, more for far-apart states.
                    let side = if d[1] >= 0.0 { -1.0 } else { 1.0 };
                    scale(normal, side * (d[0].hypot(d[1]) * 0.35 + bend))
                } else {
                    scale(normal, 2.0 * bend)
                };
                let ctrl = add(scale(add(p0, p1), 0.5), bulge);
                let s = add(p0, scale(unit(sub(ctrl, p0)), outer_r(ar.from)));
                let e = add(p1, scale(unit(sub(ctrl, p1)), outer_r(ar.to) + 1.0));
                let anchors = [0.5, 0.35, 0.65, 0.25, 0.75]
                    .iter()
                    .map(|&t| quad(s, ctrl, e, t))
                    .collect();
                (format!("M{} Q{} {}", pt(s), pt(ctrl), pt(e)), anchors)
            } else {
                let n = pts.len();
                pts[0] = add(pts[0], scale(first, outer_r(ar.from)));
                pts[n - 1] = sub(pts[n - 1], scale(last, outer_r(ar.to) + 1.0));
                // Smooth through the routing points: lines to the middle of
                // each segment, quadratic turns at the points.
                let mut d = format!("M{}", pt(pts[0]));
                for w in 1..n - 1 {
                    let m0 = scale(add(pts[w - 1], pts[w]), 0.5);
                    let m1 = scale(add(pts[w], pts[w + 1]), 0.5);
                    let _ = write!(d, " L{} Q{} {}", pt(m0), pt(pts[w]), pt(m1));
                }
                let _ = write!(d, " L{}", pt(pts[n - 1]));
                let mid = (n - 1) / 2;
                let (s0, s1) = (pts[mid], pts[mid + 1]);
                let anchors = [0.5, 0.35, 0.65, 0.25, 0.75]
                    .iter()
                    .map(|&t| add(s0, scale(sub(s1, s0), t)))
                    .collect();
                (d, anchors)
            }
        };
        let stroke = ar.colour;
        // One marker per colour keeps the arrowhead the edge's colour.
        let marker = marker_id(stroke);
        let _ = writeln!(
            out,
            "<path class=\"edge\" d=\"{path}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"1.3\"{dash} marker-end=\"url(#{marker})\"><title>{} → {}: {}</title></path>",
            esc(&a.state_name(ar.from as u32)),
            esc(&a.state_name(ar.to as u32)),
            esc(&ar.label)
        );
        if p.legend_only {
            continue;
        }
        // The label sits on its edge: the first anchor whose box is free.
        let w = text_width(&ar.label, lf) + 4.0;
        let h = lf + 3.0;
        let boxed = |c: [f64; 2]| {
            [
                c[0] - w / 2.0,
                c[1] - h / 2.0,
                c[0] + w / 2.0,
                c[1] + h / 2.0,
            ]
        };
        let overlaps = |b: &[f64; 4]| {
            placed
                .iter()
                .any(|o| b[0] < o[2] && o[0] < b[2] && b[1] < o[3] && o[1] < b[3])
        };
        let c = anchors
            .iter()
            .copied()
            .find(|&c| !overlaps(&boxed(c)))
            .unwrap_or(anchors[0]);
        let b = boxed(c);
        placed.push(b);
        let _ = writeln!(
            labels,
            "<g class=\"edge-label\"><rect x=\"{:.1}\" y=\"{:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" fill=\"white\" fill-opacity=\"0.85\"/><text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{lf:.0}\" text-anchor=\"middle\" dominant-baseline=\"central\" fill=\"#1f2933\">{}</text></g>",
            b[0],
            b[1],
            c[0],
            c[1],
            esc(&ar.label)
        );
    }
    // Initial arrows.
    for &x in a.initial() {
        let x = x as usize;
        let c = p.pos[x];
        let d = [p.init_dir[x].cos(), p.init_dir[x].sin()];
        let r = outer_r(x);
        let s = add(c, scale(d, r + 28.0));
        let e = add(c, scale(d, r + 1.0));
        let _ = writeln!(
            out,
            "<path class=\"initial\" d=\"M{} L{}\" stroke=\"#1f2933\" stroke-width=\"1.5\" marker-end=\"url(#arrow)\"/>",
            pt(s),
            pt(e)
        );
    }
    // States over the edges, labels over everything.
    for x in 0..a.num_states() {
        let c = p.pos[x];
        let r = p.radius[x];
        let marked = a.is_marked(x as u32);
        let _ = write!(
            out,
            "<g class=\"state{}\"><title>{}</title><circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{r:.1}\" fill=\"#f5f7fa\" stroke=\"#1f2933\" stroke-width=\"1.3\"/>",
            if marked { " marked" } else { "" },
            esc(&a.state_name(x as u32)),
            c[0],
            c[1]
        );
        if marked {
            let _ = write!(
                out,
                "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#1f2933\" stroke-width=\"1.3\"/>",
                c[0],
                c[1],
                r + 4.0
            );
        }
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{:.0}\" text-anchor=\"middle\" dominant-baseline=\"central\" fill=\"#1f2933\">{}</text></g>",
            c[0],
            c[1],
            p.font,
            esc(&p.shown[x])
        );
    }
    out.push_str(&labels);
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::des::AutomatonBuilder;

    #[test]
    fn empty_and_single_state_automata_are_drawn() {
        let empty = AutomatonBuilder::new("E").build();
        let s = automaton_svg(&empty, &Palette::default());
        assert!(s.contains(">E — 0 states, 0 transitions<") && s.ends_with("</svg>\n"));
        let mut b = AutomatonBuilder::new("One");
        let a = b.add_event("a", true);
        let u = b.add_event("u", false);
        let x = b.state("x");
        b.add_transition(x, a, x);
        b.add_transition(x, u, x);
        b.set_initial(x);
        b.set_marked(x);
        let one = b.build();
        let s = automaton_svg(&one, &Palette::new([one.alphabet()]));
        // Two self-loops (controllable and not), one dashed, both labelled.
        assert_eq!(s.matches("<path class=\"edge\"").count(), 2);
        assert_eq!(s.matches("stroke-dasharray").count(), 1);
        assert!(s.contains(">a</text>") && s.contains(">u</text>"));
        assert!(!s.contains("NaN") && !s.contains("inf"));
    }
}
