//! Graphviz DOT for an automaton, built with graphviz-rust's syntax tree so
//! quoting is done in one place.
//!
//! Conventions: marked states are double circles, an initial state has an
//! arrow from an invisible point, uncontrollable events are dashed, and
//! parallel edges between the same two states share one arrow with all
//! their events in the label. The DOT text always holds the whole graph
//! (a user may lay it out with other tools); only a picture of an
//! automaton larger than [`SUMMARY_LIMIT`] states is a summary box
//! ([`summary`], drawn by `emit::svg`).

use crate::des::Automaton;
use crate::emit::palette::Palette;
use graphviz_rust::dot_structures::{
    Attribute, Edge, EdgeTy, Graph, GraphAttributes, Id, Node, NodeId, Stmt, Vertex,
};
use graphviz_rust::printer::{DotPrinter, PrinterContext};
use std::collections::BTreeMap;

/// Automata with more states than this are summarised rather than drawn
/// (in pictures; their DOT text is whole).
pub const SUMMARY_LIMIT: usize = 2000;

fn quoted(s: &str) -> Id {
    let escaped = s
        .replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n");
    Id::Escaped(format!("\"{escaped}\""))
}

fn attr(k: &str, v: &str) -> Attribute {
    Attribute(Id::Plain(k.to_string()), quoted(v))
}

fn node_id(k: usize) -> NodeId {
    NodeId(Id::Plain(format!("s{k}")), None)
}

/// The DOT text of `a`, deterministic (states in index order, edges sorted),
/// coloured by its own events; a build uses [`to_dot_with`] and its palette.
pub fn to_dot(a: &Automaton) -> String {
    to_dot_with(a, &Palette::new([a.alphabet()]))
}

/// [`to_dot`] with each edge (line, arrowhead and label) in its events'
/// colour in `palette`.
pub fn to_dot_with(a: &Automaton, palette: &Palette) -> String {
    let mut stmts: Vec<Stmt> = vec![
        Stmt::Attribute(attr("rankdir", "LR")),
        Stmt::Attribute(attr("label", &a.name)),
        Stmt::Attribute(attr("labelloc", "t")),
        Stmt::GAttribute(GraphAttributes::Node(vec![
            attr("shape", "circle"),
            attr("fontname", "Helvetica"),
        ])),
        Stmt::GAttribute(GraphAttributes::Edge(vec![attr("fontname", "Helvetica")])),
    ];
    for x in 0..a.num_states() {
        let shape = if a.is_marked(x as u32) {
            "doublecircle"
        } else {
            "circle"
        };
        stmts.push(Stmt::Node(Node::new(
            node_id(x),
            vec![attr("label", &a.state_name(x as u32)), attr("shape", shape)],
        )));
    }
    for (k, &x) in a.initial().iter().enumerate() {
        let start = NodeId(Id::Plain(format!("init{k}")), None);
        stmts.push(Stmt::Node(Node::new(
            start.clone(),
            vec![attr("shape", "point"), attr("label", "")],
        )));
        stmts.push(Stmt::Edge(Edge {
            ty: EdgeTy::Pair(Vertex::N(start), Vertex::N(node_id(x as usize))),
            attributes: vec![],
        }));
    }
    for ((x, y, c), events) in grouped_edges(a) {
        let colour = palette.edge_colour(&events);
        let mut attributes = vec![
            attr("label", &compress_events(&events)),
            attr("color", colour),
            attr("fontcolor", colour),
        ];
        if !c {
            attributes.push(attr("style", "dashed"));
        }
        stmts.push(Stmt::Edge(Edge {
            ty: EdgeTy::Pair(
                Vertex::N(node_id(x as usize)),
                Vertex::N(node_id(y as usize)),
            ),
            attributes,
        }));
    }
    print(a, stmts)
}

/// One arrow per (source, target, controllability), with all its events
/// in transition order: the edges of every drawing.
pub fn grouped_edges(a: &Automaton) -> BTreeMap<(u32, u32, bool), Vec<String>> {
    let mut grouped: BTreeMap<(u32, u32, bool), Vec<String>> = BTreeMap::new();
    for (x, e, y) in a.transitions() {
        let c = a.alphabet().is_controllable(e);
        grouped
            .entry((x, y, c))
            .or_default()
            .push(a.alphabet().name(e).to_string());
    }
    grouped
}

fn print(a: &Automaton, stmts: Vec<Stmt>) -> String {
    let g = Graph::DiGraph {
        id: quoted(&a.name),
        strict: false,
        stmts,
    };
    let mut out = g.print(&mut PrinterContext::default());
    out.push('\n');
    out
}

/// The text of the summary box for a large automaton.
pub fn summary(a: &Automaton) -> String {
    let controllable = a.alphabet().iter().filter(|(_, e)| e.controllable).count();
    format!(
        "{}\n{} states, {} transitions\n{} events ({} controllable)\n{} initial, {} marked\n(too large to draw; report.html and `sctc show` list every transition)",
        a.name,
        a.num_states(),
        a.num_transitions(),
        a.alphabet().len(),
        controllable,
        a.initial().len(),
        a.num_marked()
    )
}

/// A family of indexed event names: base name and number of indices.
type FamilyKey = (String, usize);

/// Shortens a list of event names for an edge label: an indexed family whose
/// members form a full box of contiguous ranges is written as one name with
/// ranges (`O[2..4,1..12]`), so 36 parallel observation edges read as one.
pub fn compress_events(names: &[String]) -> String {
    let mut plain: Vec<String> = Vec::new();
    // Families by (base, arity), in order of first appearance.
    let mut families: Vec<(FamilyKey, Vec<Vec<i64>>)> = Vec::new();
    for n in names {
        match parse_indexed(n) {
            Some((base, idx)) => {
                let key = (base, idx.len());
                match families.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, members)) => members.push(idx),
                    None => families.push((key, vec![idx])),
                }
            }
            None => plain.push(n.clone()),
        }
    }
    let mut parts = plain;
    for ((base, arity), members) in families {
        let ranges: Vec<(i64, i64)> = (0..arity)
            .map(|k| {
                let vals = members.iter().map(|m| m[k]);
                (vals.clone().min().unwrap_or(0), vals.max().unwrap_or(0))
            })
            .collect();
        let box_size: i64 = ranges.iter().map(|(lo, hi)| hi - lo + 1).product();
        let mut distinct = members.clone();
        distinct.sort();
        distinct.dedup();
        if members.len() > 1 && box_size == distinct.len() as i64 {
            let shown: Vec<String> = ranges
                .iter()
                .map(|(lo, hi)| {
                    if lo == hi {
                        lo.to_string()
                    } else {
                        format!("{lo}..{hi}")
                    }
                })
                .collect();
            parts.push(format!("{base}[{}]", shown.join(",")));
        } else {
            for m in members {
                let shown: Vec<String> = m.iter().map(|v| v.to_string()).collect();
                parts.push(format!("{base}[{}]", shown.join(",")));
            }
        }
    }
    parts.join(", ")
}

/// `O[2,11]` → ("O", [2, 11]); names without a numeric index list → None.
fn parse_indexed(name: &str) -> Option<(String, Vec<i64>)> {
    let open = name.find('[')?;
    let inner = name[open + 1..].strip_suffix(']')?;
    let idx: Option<Vec<i64>> = inner.split(',').map(|s| s.trim().parse().ok()).collect();
    Some((name[..open].to_string(), idx?))
}
