//! The `.wmod` reader (see the module header for the subset).

use super::{ACCEPTING, MODULE_NS};
use crate::des::{Alphabet, AutomatonBuilder, StateId};
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use crate::system::{Component, Kind, System};
use roxmltree::{Node, ParsingOptions};
use rustc_hash::FxHashMap;
use std::sync::Arc;

/// Elements that carry no behaviour: drawing and comments.
const IGNORED: &[&str] = &[
    "PointGeometry",
    "LabelGeometry",
    "SplineGeometry",
    "StartPointGeometry",
    "EndPointGeometry",
    "InitialArrowGeometry",
    "BoxGeometry",
    "ColorGeometry",
    "Color",
    "Point",
    "Comment",
    "LayoutGeometry",
];

/// The most events an `EventDecl` array may declare.
const MAX_ARRAY: i64 = 1_000_000;

struct Reader<'f> {
    file: &'f Arc<SourceFile>,
    max_states: usize,
}

/// Reads a Waters module. Every error is located at the element or
/// attribute it is about; `max_states` bounds the nodes of a component.
pub fn parse_wmod(file: &Arc<SourceFile>, max_states: usize) -> Result<System, Diagnostic> {
    let options = ParsingOptions {
        allow_dtd: false,
        nodes_limit: u32::MAX,
        ..ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(&file.text, options).map_err(|e| {
        let pos = e.pos();
        let at = offset_of(&file.text, pos.row as usize, pos.col as usize);
        // roxmltree ends its message with the position, which the
        // diagnostic already shows.
        let text = e.to_string();
        let text = text
            .rsplit_once(" at ")
            .filter(|(_, pos)| pos.split(':').all(|p| p.parse::<u32>().is_ok()))
            .map_or(text.as_str(), |(m, _)| m);
        Diagnostic::error(format!("not well-formed XML: {text}"))
            .at(Span::new(file, at, at + 1))
            .with_label("the XML breaks here")
    })?;
    let r = Reader { file, max_states };
    r.module(doc.root_element())
}

/// The byte offset of 1-based `row` and `col` (in characters).
fn offset_of(text: &str, row: usize, col: usize) -> usize {
    let line_start: usize = text
        .split_inclusive('\n')
        .take(row.saturating_sub(1))
        .map(str::len)
        .sum();
    let line = &text[line_start.min(text.len())..];
    line_start
        + line.char_indices().nth(col.saturating_sub(1)).map_or(
            line.len().min(line.find('\n').unwrap_or(line.len())),
            |(i, _)| i,
        )
}

impl Reader<'_> {
    /// The span of an element's start tag name.
    fn at(&self, n: Node) -> Span {
        let start = n.range().start;
        let len = n.tag_name().name().len() + 1;
        Span::new(self.file, start, (start + len).min(n.range().end))
    }

    fn attr_span(&self, n: Node, name: &str) -> Span {
        match n.attribute_node(name) {
            Some(a) => {
                let r = a.range_value();
                Span::new(self.file, r.start, r.end)
            }
            None => self.at(n),
        }
    }

    fn error(&self, n: Node, msg: String, label: &str) -> Diagnostic {
        Diagnostic::error(msg)
            .at(self.at(n))
            .with_label(label.to_string())
    }

    /// The element children in the module namespace, refusing others
    /// that carry behaviour and skipping drawing and comments.
    fn children<'a, 'i>(&self, n: Node<'a, 'i>) -> Result<Vec<Node<'a, 'i>>, Diagnostic> {
        let mut v = Vec::new();
        for c in n.children().filter(Node::is_element) {
            let name = c.tag_name().name();
            if IGNORED.contains(&name) {
                continue;
            }
            if c.tag_name().namespace() != Some(MODULE_NS) {
                if c.tag_name().namespace() == Some(super::BASE_NS) {
                    continue;
                }
                return Err(self.error(
                    c,
                    format!("`{name}` is not an element of a Waters module"),
                    "unknown element",
                ));
            }
            v.push(c);
        }
        Ok(v)
    }

    fn refuse(&self, n: Node, what: &str) -> Diagnostic {
        Diagnostic::error(format!("{what} are outside sctc's .wmod subset"))
            .at(self.at(n))
            .with_label(format!("`{}`", n.tag_name().name()))
            .with_hint("sctc reads plain automata: events, nodes, edges and `:accepting` (docs/language.md, \"Waters models\")")
    }

    fn required<'a>(&self, n: Node<'a, '_>, attr: &str) -> Result<&'a str, Diagnostic> {
        n.attribute(attr).ok_or_else(|| {
            self.error(
                n,
                format!("`{}` needs the attribute `{attr}`", n.tag_name().name()),
                "attribute missing",
            )
        })
    }

    fn module(&self, root: Node) -> Result<System, Diagnostic> {
        if root.tag_name().name() != "Module" || root.tag_name().namespace() != Some(MODULE_NS) {
            return Err(self
                .error(
                    root,
                    "this is not a Waters module".into(),
                    "expected `Module`",
                )
                .with_hint(format!(
                    "a .wmod file's root is `<Module xmlns=\"{MODULE_NS}\">`"
                )));
        }
        let mut sys = System {
            name: root.attribute("Name").unwrap_or("module").to_string(),
            ..System::default()
        };
        let mut decls: FxHashMap<String, (bool, Span)> = FxHashMap::default();
        let mut components = None;
        for c in self.children(root)? {
            match c.tag_name().name() {
                "EventDeclList" => {
                    for d in self.children(c)? {
                        if d.tag_name().name() != "EventDecl" {
                            return Err(self.error(
                                d,
                                format!("expected `EventDecl`, found `{}`", d.tag_name().name()),
                                "in EventDeclList",
                            ));
                        }
                        self.event_decl(d, &mut sys, &mut decls)?;
                    }
                }
                "ComponentList" => components = Some(c),
                "ConstantAliasList" => return Err(self.refuse(c, "constants")),
                "EventAliasList" => return Err(self.refuse(c, "event aliases")),
                "ParameterList" => return Err(self.refuse(c, "module parameters")),
                other => {
                    return Err(self.error(
                        c,
                        format!("`{other}` is outside sctc's .wmod subset"),
                        "not read",
                    ));
                }
            }
        }
        if let Some(list) = components {
            for c in self.children(list)? {
                match c.tag_name().name() {
                    "SimpleComponent" => {
                        let comp = self.component(c, &decls)?;
                        if sys
                            .components
                            .iter()
                            .any(|o| o.automaton.name == comp.automaton.name)
                        {
                            return Err(self.error(
                                c,
                                format!("two components are called `{}`", comp.automaton.name),
                                "the second",
                            ));
                        }
                        sys.components.push(comp);
                    }
                    "VariableComponent" => {
                        return Err(self.refuse(c, "variables (extended finite automata)"));
                    }
                    "ForeachComponent" => return Err(self.refuse(c, "`foreach` blocks")),
                    "Instance" => return Err(self.refuse(c, "module instances")),
                    other => {
                        return Err(self.error(
                            c,
                            format!("`{other}` is outside sctc's .wmod subset"),
                            "not read",
                        ));
                    }
                }
            }
        }
        Ok(sys)
    }

    fn event_decl(
        &self,
        d: Node,
        sys: &mut System,
        decls: &mut FxHashMap<String, (bool, Span)>,
    ) -> Result<(), Diagnostic> {
        let name = self.required(d, "Name")?;
        let kind = self.required(d, "Kind")?;
        let controllable = match kind {
            "CONTROLLABLE" => true,
            "UNCONTROLLABLE" => false,
            "PROPOSITION" => {
                if name != ACCEPTING {
                    return Err(Diagnostic::error(format!("the proposition `{name}` is outside sctc's .wmod subset"))
                        .at(self.attr_span(d, "Name"))
                        .with_label("only `:accepting` is read")
                        .with_hint("`:accepting` marks a node; other propositions (`:forbidden`, …) have no meaning here"));
                }
                return Ok(());
            }
            other => {
                return Err(Diagnostic::error(format!("unknown event kind `{other}`"))
                    .at(self.attr_span(d, "Kind"))
                    .with_label("expected CONTROLLABLE, UNCONTROLLABLE or PROPOSITION"));
            }
        };
        let observable = d.attribute("Observable") != Some("false");
        // An array `EventDecl Name="M"` with ranges declares M[1], M[2], ….
        let mut names = vec![name.to_string()];
        for c in self.children(d)? {
            if c.tag_name().name() != "RangeList" {
                return Err(self.error(
                    c,
                    format!(
                        "`{}` in an event declaration is outside sctc's .wmod subset",
                        c.tag_name().name()
                    ),
                    "not read",
                ));
            }
            for range in self.children(c)? {
                let (lo, hi) = self.int_range(range)?;
                let mut next = Vec::new();
                for n in &names {
                    for i in lo..=hi {
                        next.push(format!("{n}[{i}]"));
                    }
                }
                if next.len() as i64 > MAX_ARRAY {
                    return Err(self.error(
                        range,
                        format!("this array declares more than {MAX_ARRAY} events"),
                        "too many",
                    ));
                }
                names = next;
            }
        }
        let span = self.attr_span(d, "Name");
        for n in names {
            if decls.contains_key(&n) {
                return Err(Diagnostic::error(format!("event `{n}` is declared twice"))
                    .at(span.clone())
                    .with_label("declared again here"));
            }
            let id = sys.events.insert(&n, controllable);
            sys.events.set_attributes(id, controllable, observable);
            sys.event_spans.insert(n.clone(), span.clone());
            decls.insert(n, (controllable, span.clone()));
        }
        Ok(())
    }

    fn int(&self, n: Node) -> Result<i64, Diagnostic> {
        match n.tag_name().name() {
            "IntConstant" => {
                let v = self.required(n, "Value")?;
                v.parse().map_err(|_| {
                    Diagnostic::error(format!("`{v}` is not an integer"))
                        .at(self.attr_span(n, "Value"))
                        .with_label("expected an integer")
                })
            }
            "UnaryExpression" if n.attribute("Operator") == Some("-") => {
                let inner = self.children(n)?;
                match inner.as_slice() {
                    [x] => Ok(-self.int(*x)?),
                    _ => Err(self.refuse(n, "expressions other than integers")),
                }
            }
            _ => Err(self.refuse(
                n,
                "expressions other than integer constants (named constants, arithmetic)",
            )),
        }
    }

    fn int_range(&self, n: Node) -> Result<(i64, i64), Diagnostic> {
        if n.tag_name().name() == "BinaryExpression" && n.attribute("Operator") == Some("..") {
            let parts = self.children(n)?;
            if let [a, b] = parts.as_slice() {
                return Ok((self.int(*a)?, self.int(*b)?));
            }
        }
        Err(self.refuse(n, "ranges other than `lo..hi` of integers"))
    }

    /// A name: `SimpleIdentifier Name="x"` or `IndexedIdentifier Name="M"`
    /// with integer indices, read as `M[1][2]`.
    fn identifier(&self, n: Node) -> Result<String, Diagnostic> {
        match n.tag_name().name() {
            "SimpleIdentifier" => Ok(self.required(n, "Name")?.to_string()),
            "IndexedIdentifier" => {
                let mut s = self.required(n, "Name")?.to_string();
                for i in self.children(n)? {
                    s.push_str(&format!("[{}]", self.int(i)?));
                }
                Ok(s)
            }
            "QualifiedIdentifier" => Err(self.refuse(n, "qualified names (of module instances)")),
            other => Err(self.error(
                n,
                format!("expected an identifier, found `{other}`"),
                "expected `SimpleIdentifier`",
            )),
        }
    }

    fn component(
        &self,
        c: Node,
        decls: &FxHashMap<String, (bool, Span)>,
    ) -> Result<Component, Diagnostic> {
        let kind = match self.required(c, "Kind")? {
            "PLANT" => Kind::Plant,
            "SPEC" => Kind::Requirement,
            "SUPERVISOR" => Kind::Supervisor,
            "PROPERTY" => return Err(self.refuse(c, "property components")),
            other => {
                return Err(
                    Diagnostic::error(format!("unknown component kind `{other}`"))
                        .at(self.attr_span(c, "Kind"))
                        .with_label("expected PLANT, SPEC or SUPERVISOR"),
                );
            }
        };
        let mut name = c.attribute("Name").map(str::to_string);
        let mut graph = None;
        for ch in self.children(c)? {
            match ch.tag_name().name() {
                "Graph" => graph = Some(ch),
                "SimpleIdentifier" | "IndexedIdentifier" | "QualifiedIdentifier" => {
                    name = Some(self.identifier(ch)?)
                }
                other => {
                    return Err(self.error(
                        ch,
                        format!("`{other}` in a component is outside sctc's .wmod subset"),
                        "not read",
                    ));
                }
            }
        }
        let name = name
            .ok_or_else(|| self.error(c, "this component has no name".into(), "expected `Name`"))?;
        let Some(graph) = graph else {
            return Err(self.error(
                c,
                format!("component `{name}` has no `Graph`"),
                "expected a graph",
            ));
        };
        let mut alphabet = Alphabet::new();
        let mut uses_accepting = false;
        let event = |ident: Node,
                     alphabet: &mut Alphabet,
                     uses_accepting: &mut bool|
         -> Result<Option<u32>, Diagnostic> {
            let e = self.identifier(ident)?;
            if e == ACCEPTING {
                *uses_accepting = true;
                return Ok(None);
            }
            match decls.get(&e) {
                Some((controllable, _)) => Ok(Some(alphabet.insert(&e, *controllable))),
                None => Err(Diagnostic::error(format!("event `{e}` is not declared"))
                    .at(self.attr_span(ident, "Name"))
                    .with_label("not in the module's EventDeclList")),
            }
        };
        let mut nodes: Vec<Node> = Vec::new();
        let mut edges: Vec<Node> = Vec::new();
        for g in self.children(graph)? {
            match g.tag_name().name() {
                "LabelBlock" => {
                    for ident in self.children(g)? {
                        event(ident, &mut alphabet, &mut uses_accepting)?;
                    }
                }
                "NodeList" => nodes.extend(self.children(g)?),
                "EdgeList" => edges.extend(self.children(g)?),
                other => {
                    return Err(self.error(
                        g,
                        format!("`{other}` in a graph is outside sctc's .wmod subset"),
                        "not read",
                    ));
                }
            }
        }
        if nodes.len() > self.max_states {
            return Err(self
                .error(
                    graph,
                    format!(
                        "component `{name}` has more than {} states",
                        self.max_states
                    ),
                    "this graph",
                )
                .with_hint("raise the limit with `--max-states N`"));
        }
        let mut index: FxHashMap<&str, StateId> = FxHashMap::default();
        let mut state_names = Vec::new();
        let mut initial = Vec::new();
        let mut marked_nodes = Vec::new();
        for n in &nodes {
            match n.tag_name().name() {
                "SimpleNode" => {}
                "GroupNode" => return Err(self.refuse(*n, "group nodes")),
                other => {
                    return Err(self.error(
                        *n,
                        format!("expected `SimpleNode`, found `{other}`"),
                        "in NodeList",
                    ));
                }
            }
            let nn = self.required(*n, "Name")?;
            let x = state_names.len() as StateId;
            if index.insert(nn, x).is_some() {
                return Err(Diagnostic::error(format!(
                    "component `{name}` has two nodes called `{nn}`"
                ))
                .at(self.attr_span(*n, "Name"))
                .with_label("the second"));
            }
            state_names.push(nn.to_string());
            match n.attribute("Initial") {
                None | Some("false") => {}
                Some("true") => initial.push(x),
                Some(v) => {
                    return Err(Diagnostic::error(format!(
                        "`Initial` is `true` or `false`, not `{v}`"
                    ))
                    .at(self.attr_span(*n, "Initial"))
                    .with_label("expected true or false"));
                }
            }
            for ch in self.children(*n)? {
                if ch.tag_name().name() != "EventList" {
                    return Err(self.error(
                        ch,
                        format!(
                            "`{}` in a node is outside sctc's .wmod subset",
                            ch.tag_name().name()
                        ),
                        "not read",
                    ));
                }
                for ident in self.children(ch)? {
                    let p = self.identifier(ident)?;
                    if p != ACCEPTING {
                        return Err(self.error(
                            ident,
                            format!("the proposition `{p}` is outside sctc's .wmod subset"),
                            "only `:accepting` is read",
                        ));
                    }
                    uses_accepting = true;
                    marked_nodes.push(x);
                }
            }
        }
        let mut transitions = Vec::new();
        for e in &edges {
            if e.tag_name().name() != "Edge" {
                return Err(self.error(
                    *e,
                    format!("expected `Edge`, found `{}`", e.tag_name().name()),
                    "in EdgeList",
                ));
            }
            let node = |attr: &str| -> Result<StateId, Diagnostic> {
                let v = self.required(*e, attr)?;
                index.get(v).copied().ok_or_else(|| {
                    Diagnostic::error(format!("component `{name}` has no node `{v}`"))
                        .at(self.attr_span(*e, attr))
                        .with_label("not in the NodeList")
                })
            };
            let (x, y) = (node("Source")?, node("Target")?);
            let mut labelled = false;
            for ch in self.children(*e)? {
                match ch.tag_name().name() {
                    "LabelBlock" => {
                        for ident in self.children(ch)? {
                            if let Some(ev) = event(ident, &mut alphabet, &mut uses_accepting)? {
                                transitions.push((x, ev, y));
                                labelled = true;
                            }
                        }
                    }
                    "GuardActionBlock" => {
                        return Err(
                            self.refuse(ch, "guards and actions (extended finite automata)")
                        );
                    }
                    other => {
                        return Err(self.error(
                            ch,
                            format!("`{other}` in an edge is outside sctc's .wmod subset"),
                            "not read",
                        ));
                    }
                }
            }
            if !labelled {
                return Err(self.error(
                    *e,
                    "this edge has no event".into(),
                    "expected a `LabelBlock` with an event",
                ));
            }
        }
        let n = state_names.len();
        let mut b = AutomatonBuilder::from_parts(name, alphabet, state_names, n);
        for (x, ev, y) in transitions {
            b.add_transition(x, ev, y);
        }
        for x in initial {
            b.set_initial(x);
        }
        if uses_accepting {
            for x in marked_nodes {
                b.set_marked(x);
            }
        } else {
            for x in 0..n as StateId {
                b.set_marked(x);
            }
        }
        Ok(Component {
            kind,
            automaton: b.build(),
            guards: FxHashMap::default(),
            span: Some(self.at(c)),
        })
    }
}
