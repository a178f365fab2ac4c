//! The CIF writer: a [`System`] (or one automaton) as CIF text that ESCET
//! reads. Dotted event and automaton names become groups (an event whose
//! prefix is an automaton is declared inside it); every automaton lists
//! its alphabet, so an event without edges stays disabled; edges to one
//! target are written as one `edge e1, e2 goto t;`; guards and predicates
//! are written back over `automaton.location` names. States without a
//! name that is a CIF identifier (and unique) are called `s1, s2, …` by
//! their number. Names are escaped with `$` where they are keywords; a
//! name that is no CIF identifier at all is an error, listed. Output is
//! deterministic: events and automata in their order, edges sorted.

use super::parse::is_keyword;
use crate::des::{Automaton, StateId};
use crate::diagnostics::Diagnostic;
use crate::system::{Component, Kind, Pred, Requirement, System};
use std::collections::BTreeMap;
use std::fmt::Write as _;

fn is_identifier(s: &str) -> bool {
    let mut cs = s.chars();
    matches!(cs.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && cs.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn escape(s: &str) -> String {
    if is_keyword(s) {
        format!("${s}")
    } else {
        s.to_string()
    }
}

fn escape_path(s: &str) -> String {
    s.split('.').map(escape).collect::<Vec<_>>().join(".")
}

/// One automaton as a CIF file of one automaton of `kind`.
pub fn write_automaton(a: &Automaton, kind: Kind) -> Result<String, Diagnostic> {
    let mut s = System::single(a.clone());
    s.components[0].kind = kind;
    write_system(&s)
}

#[derive(Default)]
struct Node {
    events: Vec<(String, bool, bool)>,
    children: BTreeMap<String, Node>,
    order: Vec<String>,
    automaton: Option<usize>,
}

impl Node {
    fn child(&mut self, name: &str) -> &mut Node {
        if !self.children.contains_key(name) {
            self.order.push(name.to_string());
        }
        self.children.entry(name.to_string()).or_default()
    }
}

/// The system as CIF text.
pub fn write_system(sys: &System) -> Result<String, Diagnostic> {
    let mut bad: Vec<String> = Vec::new();
    let check = |name: &str, bad: &mut Vec<String>| {
        if !name.split('.').all(is_identifier) && !bad.iter().any(|b| b == name) {
            bad.push(name.to_string());
        }
    };
    for (_, e) in sys.events.iter() {
        check(&e.name, &mut bad);
    }
    for c in &sys.components {
        check(&c.automaton.name, &mut bad);
        for (_, e) in c.automaton.alphabet().iter() {
            check(&e.name, &mut bad);
        }
    }
    if !bad.is_empty() {
        let shown: Vec<String> = bad.iter().take(5).map(|b| format!("`{b}`")).collect();
        return Err(Diagnostic::error(format!(
            "{} cannot be written as CIF: {}{}",
            if bad.len() == 1 { "this name" } else { "these names" },
            shown.join(", "),
            if bad.len() > 5 { format!(" and {} more", bad.len() - 5) } else { String::new() }
        ))
        .with_hint("CIF names are letters, digits and `_` (dots separate groups); write .gen or .wmod instead"));
    }
    // The tree of groups, automata and events.
    let mut root = Node::default();
    for (ci, c) in sys.components.iter().enumerate() {
        let mut node = &mut root;
        for part in c.automaton.name.split('.') {
            node = node.child(part);
        }
        if node.automaton.is_some() {
            return Err(Diagnostic::error(format!(
                "two automata are called `{}`",
                c.automaton.name
            )));
        }
        node.automaton = Some(ci);
    }
    let mut all: Vec<(String, bool)> = sys
        .events
        .iter()
        .map(|(_, e)| (e.name.clone(), e.controllable))
        .collect();
    for c in &sys.components {
        for (_, e) in c.automaton.alphabet().iter() {
            if !all.iter().any(|(n, _)| *n == e.name) {
                all.push((e.name.clone(), e.controllable));
            }
        }
    }
    for (name, controllable) in &all {
        let parts: Vec<&str> = name.split('.').collect();
        let mut node = &mut root;
        for part in &parts[..parts.len() - 1] {
            node = node.child(part);
        }
        let plain = sys.plain_events.contains(name);
        node.events
            .push((parts[parts.len() - 1].to_string(), *controllable, plain));
    }
    let mut out = String::new();
    write_node(sys, &root, 0, &mut out)?;
    for r in &sys.requirements {
        match r {
            Requirement::Invariant(p, _) => {
                let _ = writeln!(out, "requirement invariant {};", pred(sys, p));
            }
            Requirement::Needs(e, p, _) => {
                let _ = writeln!(
                    out,
                    "requirement {} needs {};",
                    escape_path(e),
                    pred(sys, p)
                );
            }
        }
    }
    for p in &sys.marked {
        let _ = writeln!(out, "marked {};", pred(sys, p));
    }
    for p in &sys.initial {
        let _ = writeln!(out, "initial {};", pred(sys, p));
    }
    Ok(out)
}

fn write_node(sys: &System, node: &Node, depth: usize, out: &mut String) -> Result<(), Diagnostic> {
    let pad = "  ".repeat(depth);
    for (name, controllable, plain) in &node.events {
        let kw = if *plain {
            "event"
        } else if *controllable {
            "controllable"
        } else {
            "uncontrollable"
        };
        let _ = writeln!(out, "{pad}{kw} {};", escape(name));
    }
    for name in &node.order {
        let child = &node.children[name];
        match child.automaton {
            Some(ci) => {
                if !child.children.is_empty() {
                    return Err(Diagnostic::error(format!(
                        "automaton `{}` would have to contain groups, which CIF does not allow",
                        sys.components[ci].automaton.name
                    )));
                }
                write_component(sys, ci, &child.events, name, depth, out);
            }
            None => {
                let _ = writeln!(out, "{pad}group {}:", escape(name));
                write_node(sys, child, depth + 1, out)?;
                let _ = writeln!(out, "{pad}end");
            }
        }
    }
    Ok(())
}

/// The location names of an automaton: its state names where they are
/// unique CIF identifiers that hide no event or automaton, else `s` and a
/// number.
/// Names a location must not take: inside an automaton a location named
/// like an event or an automaton would hide it (`edge s1` would mean the
/// location), so the first part of every event and automaton name.
fn reserved(sys: &System) -> std::collections::HashSet<String> {
    let first = |n: &str| n.split('.').next().unwrap_or(n).to_string();
    let mut r: std::collections::HashSet<String> =
        sys.events.iter().map(|(_, e)| first(&e.name)).collect();
    for c in &sys.components {
        r.insert(first(&c.automaton.name));
        r.extend(c.automaton.alphabet().iter().map(|(_, e)| first(&e.name)));
    }
    r
}

pub(crate) fn location_names(
    a: &Automaton,
    reserved: &std::collections::HashSet<String>,
) -> Vec<String> {
    let n = a.num_states();
    let mut names: Vec<Option<String>> = (0..n as StateId)
        .map(|x| {
            a.given_state_name(x)
                .filter(|s| is_identifier(s) && !reserved.contains(*s))
                .map(str::to_string)
        })
        .collect();
    let mut seen: std::collections::HashSet<String> = reserved.clone();
    for name in names.iter_mut() {
        if let Some(s) = name
            && !seen.insert(s.clone())
        {
            *name = None;
        }
    }
    let mut k = 0usize;
    names
        .into_iter()
        .map(|s| {
            s.unwrap_or_else(|| {
                loop {
                    k += 1;
                    let cand = format!("s{k}");
                    if !seen.contains(&cand) {
                        seen.insert(cand.clone());
                        break cand;
                    }
                }
            })
        })
        .collect()
}

fn write_component(
    sys: &System,
    ci: usize,
    events: &[(String, bool, bool)],
    name: &str,
    depth: usize,
    out: &mut String,
) {
    let c: &Component = &sys.components[ci];
    let a = &c.automaton;
    let pad = "  ".repeat(depth);
    let kw = match c.kind {
        Kind::None => "automaton".to_string(),
        k => format!("{} automaton", k.keyword()),
    };
    let _ = writeln!(out, "{pad}{kw} {}:", escape(name));
    for (e, controllable, plain) in events {
        let kw = if *plain {
            "event"
        } else if *controllable {
            "controllable"
        } else {
            "uncontrollable"
        };
        let _ = writeln!(out, "{pad}  {kw} {};", escape(e));
    }
    let alphabet: Vec<String> = a
        .alphabet()
        .iter()
        .map(|(_, e)| escape_path(&e.name))
        .collect();
    if alphabet.is_empty() {
        let _ = writeln!(out, "{pad}  alphabet;");
    } else {
        let _ = writeln!(out, "{pad}  alphabet {};", alphabet.join(", "));
    }
    if a.num_states() == 0 {
        // CIF has no automaton without locations: one that is never
        // entered has the same (empty) language.
        let _ = writeln!(out, "{pad}  location;");
    }
    let names = location_names(a, &reserved(sys));
    for x in 0..a.num_states() as StateId {
        let _ = writeln!(out, "{pad}  location {}:", escape(&names[x as usize]));
        if a.initial().contains(&x) {
            let _ = writeln!(out, "{pad}    initial;");
        }
        if a.is_marked(x) {
            let _ = writeln!(out, "{pad}    marked;");
        }
        // Edges to one target (and with one guard) share a line.
        let mut lines: Vec<(StateId, Option<String>, Vec<String>)> = Vec::new();
        for e in a.edges(x) {
            let guard = c.guards.get(&(x, e.event, e.target)).map(|g| pred(sys, g));
            let ev = escape_path(a.alphabet().name(e.event));
            match lines
                .iter_mut()
                .find(|(t, g, _)| *t == e.target && *g == guard)
            {
                Some((_, _, v)) => v.push(ev),
                None => lines.push((e.target, guard, vec![ev])),
            }
        }
        for (t, guard, evs) in lines {
            let guard = guard.map_or(String::new(), |g| format!(" when {g}"));
            if t == x {
                let _ = writeln!(out, "{pad}    edge {}{guard};", evs.join(", "));
            } else {
                let _ = writeln!(
                    out,
                    "{pad}    edge {}{guard} goto {};",
                    evs.join(", "),
                    escape(&names[t as usize])
                );
            }
        }
    }
    let _ = writeln!(out, "{pad}end");
}

fn pred(sys: &System, p: &Pred) -> String {
    match p {
        Pred::Const(b) => b.to_string(),
        Pred::At { comp, state } => {
            let a = &sys.components[*comp].automaton;
            let names = location_names(a, &reserved(sys));
            format!(
                "{}.{}",
                escape_path(&a.name),
                escape(&names[*state as usize])
            )
        }
        Pred::Not(q) => format!("not {}", atom(sys, q)),
        Pred::And(qs) => qs
            .iter()
            .map(|q| atom(sys, q))
            .collect::<Vec<_>>()
            .join(" and "),
        Pred::Or(qs) => qs
            .iter()
            .map(|q| atom(sys, q))
            .collect::<Vec<_>>()
            .join(" or "),
    }
}

fn atom(sys: &System, p: &Pred) -> String {
    match p {
        Pred::And(_) | Pred::Or(_) => format!("({})", pred(sys, p)),
        _ => pred(sys, p),
    }
}
