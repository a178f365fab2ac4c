//! The `.wmod` writer: a [`System`] of plain automata as a Waters module
//! that Supremica opens. Every automaton's alphabet is kept (events on no
//! edge go into the graph's own `LabelBlock`, where Waters reads them as
//! blocked); marked states carry `:accepting`, which is always declared
//! and always used, so "no marked state" stays no marked state; edges
//! between the same two nodes share one `LabelBlock`. Deterministic: the
//! events in declaration order, nodes in state order, edges sorted.

use super::{ACCEPTING, BASE_NS, MODULE_NS};
use crate::des::StateId;
use crate::diagnostics::Diagnostic;
use crate::system::{Kind, System};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

type W = Writer<Vec<u8>>;

fn start(w: &mut W, name: &str, attrs: &[(&str, &str)]) {
    let e = BytesStart::new(name).with_attributes(attrs.iter().copied());
    let _ = w.write_event(Event::Start(e));
}

fn empty(w: &mut W, name: &str, attrs: &[(&str, &str)]) {
    let e = BytesStart::new(name).with_attributes(attrs.iter().copied());
    let _ = w.write_event(Event::Empty(e));
}

fn end(w: &mut W, name: &str) {
    let _ = w.write_event(Event::End(BytesEnd::new(name)));
}

/// The system as a `.wmod` file. Guards, predicates and state
/// requirements have no place in a plain module and are an error.
pub fn write_wmod(sys: &System) -> Result<String, Diagnostic> {
    if !sys.is_plain() {
        return Err(Diagnostic::error(format!(
            "`{}` has guards, predicates or state requirements, which a plain .wmod cannot hold",
            sys.name
        ))
        .with_hint(
            "write it as .cif, or synthesise first (`sctc supcon`) and write the supervisor",
        ));
    }
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let _ = w.write_event(Event::Decl(BytesDecl::new(
        "1.0",
        Some("UTF-8"),
        Some("yes"),
    )));
    start(
        &mut w,
        "Module",
        &[
            ("Name", &sys.name),
            ("xmlns", MODULE_NS),
            ("xmlns:B", BASE_NS),
        ],
    );
    start(&mut w, "EventDeclList", &[]);
    empty(
        &mut w,
        "EventDecl",
        &[("Kind", "PROPOSITION"), ("Name", ACCEPTING)],
    );
    let mut events: Vec<(String, bool, bool)> = sys
        .events
        .iter()
        .map(|(_, e)| (e.name.clone(), e.controllable, e.observable))
        .collect();
    for c in &sys.components {
        for (_, e) in c.automaton.alphabet().iter() {
            if !events.iter().any(|(n, ..)| *n == e.name) {
                events.push((e.name.clone(), e.controllable, e.observable));
            }
        }
    }
    for (name, controllable, observable) in &events {
        let kind = if *controllable {
            "CONTROLLABLE"
        } else {
            "UNCONTROLLABLE"
        };
        if *observable {
            empty(&mut w, "EventDecl", &[("Kind", kind), ("Name", name)]);
        } else {
            empty(
                &mut w,
                "EventDecl",
                &[("Kind", kind), ("Name", name), ("Observable", "false")],
            );
        }
    }
    end(&mut w, "EventDeclList");
    start(&mut w, "ComponentList", &[]);
    for c in &sys.components {
        let a = &c.automaton;
        let kind = match c.kind {
            Kind::Plant | Kind::None => "PLANT",
            Kind::Requirement => "SPEC",
            Kind::Supervisor => "SUPERVISOR",
        };
        start(
            &mut w,
            "SimpleComponent",
            &[("Kind", kind), ("Name", &a.name)],
        );
        start(&mut w, "Graph", &[]);
        let on_edges: Vec<bool> = {
            let mut v = vec![false; a.alphabet().len()];
            for (_, e, _) in a.transitions() {
                v[e as usize] = true;
            }
            v
        };
        let blocked: Vec<&str> = a
            .alphabet()
            .iter()
            .filter(|(id, _)| !on_edges[*id as usize])
            .map(|(_, e)| e.name.as_str())
            .collect();
        if !blocked.is_empty() {
            start(&mut w, "LabelBlock", &[]);
            for e in blocked {
                empty(&mut w, "SimpleIdentifier", &[("Name", e)]);
            }
            end(&mut w, "LabelBlock");
        }
        let names = node_names(a);
        if a.num_states() > 0 {
            start(&mut w, "NodeList", &[]);
            for x in 0..a.num_states() as StateId {
                let name = names[x as usize].as_str();
                let mut attrs = vec![("Name", name)];
                if a.initial().contains(&x) {
                    attrs.push(("Initial", "true"));
                }
                if a.is_marked(x) {
                    start(&mut w, "SimpleNode", &attrs);
                    start(&mut w, "EventList", &[]);
                    empty(&mut w, "SimpleIdentifier", &[("Name", ACCEPTING)]);
                    end(&mut w, "EventList");
                    end(&mut w, "SimpleNode");
                } else {
                    empty(&mut w, "SimpleNode", &attrs);
                }
            }
            end(&mut w, "NodeList");
        }
        let mut edges: Vec<(StateId, StateId, Vec<&str>)> = Vec::new();
        for (x, e, y) in a.transitions() {
            let ev = a.alphabet().name(e);
            match edges.iter_mut().find(|(s, t, _)| *s == x && *t == y) {
                Some((_, _, v)) => v.push(ev),
                None => edges.push((x, y, vec![ev])),
            }
        }
        if !edges.is_empty() {
            start(&mut w, "EdgeList", &[]);
            for (x, y, evs) in edges {
                start(
                    &mut w,
                    "Edge",
                    &[
                        ("Source", &names[x as usize]),
                        ("Target", &names[y as usize]),
                    ],
                );
                start(&mut w, "LabelBlock", &[]);
                for e in evs {
                    empty(&mut w, "SimpleIdentifier", &[("Name", e)]);
                }
                end(&mut w, "LabelBlock");
                end(&mut w, "Edge");
            }
            end(&mut w, "EdgeList");
        }
        end(&mut w, "Graph");
        end(&mut w, "SimpleComponent");
    }
    end(&mut w, "ComponentList");
    end(&mut w, "Module");
    let mut out = String::from_utf8(w.into_inner()).unwrap_or_default();
    out.push('\n');
    Ok(out)
}

/// Node names: the state names where they are given and unique, else
/// `S` and the state's number.
fn node_names(a: &crate::des::Automaton) -> Vec<String> {
    let mut seen = std::collections::HashSet::new();
    let mut names: Vec<Option<String>> = (0..a.num_states() as StateId)
        .map(|x| {
            a.given_state_name(x)
                .filter(|s| !s.is_empty())
                .map(str::to_string)
        })
        .collect();
    for n in names.iter_mut() {
        if let Some(s) = n
            && !seen.insert(s.clone())
        {
            *n = None;
        }
    }
    let mut k = 0;
    names
        .into_iter()
        .map(|n| {
            n.unwrap_or_else(|| {
                loop {
                    k += 1;
                    let c = format!("S{k}");
                    if seen.insert(c.clone()) {
                        break c;
                    }
                }
            })
        })
        .collect()
}
