//! From parsed CIF declarations to a [`System`]: scopes and names
//! (groups, automata, definitions and their instances, imports), events
//! with their absolute names (`R1.e01`), locations numbered in order of
//! declaration, and predicates over locations (`alg bool`, guards, marker
//! and initial predicates, requirements) resolved to [`Pred`]s.
//!
//! CIF lets a name be used before it is declared, so each file is read in
//! two passes: every name is declared first, then every body resolved.
//! Free names in a definition's body resolve in the scope where the
//! definition is written, its parameters to the instance's arguments.

use super::ast::*;
use crate::des::{Alphabet, AutomatonBuilder, StateId};
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use crate::system::{Component, Pred, Requirement, System};
use rustc_hash::FxHashMap;
use std::sync::Arc;

/// Reads the file an `import` names: `(importing file, path as written)`
/// → the file, or why not.
pub type Loader<'l> = dyn FnMut(&SourceFile, &str) -> Result<Arc<SourceFile>, String> + 'l;

/// How deep definitions may instantiate definitions (a group definition
/// that instantiates itself would never end).
const MAX_DEPTH: usize = 64;
/// The most automata a model may declare through instances.
const MAX_COMPONENTS: usize = 100_000;

#[derive(Clone, Debug)]
enum Entity {
    Event(String),
    Scope(usize),
    Def(usize),
    Alg(usize),
    Location(usize, StateId),
    Param(usize),
}

impl Entity {
    fn what(&self) -> &'static str {
        match self {
            Entity::Event(_) => "an event",
            Entity::Scope(_) => "an automaton or group",
            Entity::Def(_) => "a definition",
            Entity::Alg(_) => "an algebraic variable",
            Entity::Location(..) => "a location",
            Entity::Param(_) => "a parameter",
        }
    }
}

struct ScopeData {
    parent: Option<usize>,
    prefix: String,
    names: FxHashMap<String, (Entity, Span)>,
    depth: usize,
}

struct Def {
    kind: Option<Kind>,
    params: Vec<(String, Span)>,
    body: Vec<Item>,
    scope: usize,
}

/// An instance whose definition was not declared yet when it was read:
/// (scope, instance name, definition, arguments).
type PendingInstance = (usize, (String, Span), Name, Vec<Name>);

struct PendingAutomaton {
    comp: usize,
    scope: usize,
    body: Vec<Item>,
}

struct Resolver<'l, 'a> {
    scopes: Vec<ScopeData>,
    defs: Vec<Def>,
    algs: Vec<(Expr, usize)>,
    params: Vec<(Name, usize)>,
    automata: Vec<PendingAutomaton>,
    instances: Vec<PendingInstance>,
    preds: Vec<(usize, Item)>,
    system: System,
    load: &'l mut Loader<'a>,
    imported: Vec<String>,
    /// Algebraic variables being resolved (to refuse a definition through itself).
    alg_stack: Vec<usize>,
}

pub fn resolve(
    file: &Arc<SourceFile>,
    items: Vec<Item>,
    load: &mut Loader<'_>,
) -> Result<System, Diagnostic> {
    let mut r = Resolver {
        scopes: vec![ScopeData {
            parent: None,
            prefix: String::new(),
            names: FxHashMap::default(),
            depth: 0,
        }],
        defs: Vec::new(),
        algs: Vec::new(),
        params: Vec::new(),
        automata: Vec::new(),
        instances: Vec::new(),
        preds: Vec::new(),
        system: System {
            name: file_stem(&file.name),
            ..System::default()
        },
        load,
        imported: vec![file.name.clone()],
        alg_stack: Vec::new(),
    };
    r.declare(0, items)?;
    while !r.instances.is_empty() {
        let pending = std::mem::take(&mut r.instances);
        for (scope, name, def, args) in pending {
            r.instantiate(scope, name, &def, &args)?;
        }
    }
    let automata = std::mem::take(&mut r.automata);
    for a in automata {
        r.automaton_body(a)?;
    }
    let preds = std::mem::take(&mut r.preds);
    for (scope, item) in preds {
        r.component_pred(scope, item)?;
    }
    Ok(r.system)
}

fn file_stem(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    base.strip_suffix(".cif").unwrap_or(base).to_string()
}

fn err(span: &Span, message: String, label: &str) -> Diagnostic {
    Diagnostic::error(message)
        .at(span.clone())
        .with_label(label.to_string())
}

impl Resolver<'_, '_> {
    fn bind(
        &mut self,
        scope: usize,
        name: &(String, Span),
        entity: Entity,
    ) -> Result<(), Diagnostic> {
        if let Some((_, first)) = self.scopes[scope].names.get(&name.0) {
            return Err(err(
                &name.1,
                format!("`{}` is declared twice", name.0),
                "declared again here",
            )
            .with_secondary(first.clone(), "first declared here"));
        }
        self.scopes[scope]
            .names
            .insert(name.0.clone(), (entity, name.1.clone()));
        Ok(())
    }

    fn new_scope(&mut self, parent: usize, name: &str, depth: usize) -> usize {
        let prefix = format!("{}{name}.", self.scopes[parent].prefix);
        self.scopes.push(ScopeData {
            parent: Some(parent),
            prefix,
            names: FxHashMap::default(),
            depth,
        });
        self.scopes.len() - 1
    }

    fn absolute(&self, scope: usize, name: &str) -> String {
        format!("{}{name}", self.scopes[scope].prefix)
    }

    fn declare(&mut self, scope: usize, items: Vec<Item>) -> Result<(), Diagnostic> {
        // Definitions first, so that instances are made in the order they
        // are written (and the automata numbered in that order).
        let (defs, items): (Vec<Item>, Vec<Item>) = items
            .into_iter()
            .partition(|i| matches!(i, Item::Def { .. }));
        for item in defs.into_iter().chain(items) {
            match item {
                Item::Events { kind, names } => {
                    for n in names {
                        let abs = self.absolute(scope, &n.0);
                        self.system
                            .events
                            .insert(&abs, kind == EventKind::Controllable);
                        if kind == EventKind::Plain {
                            self.system.plain_events.push(abs.clone());
                        }
                        self.system.event_spans.insert(abs.clone(), n.1.clone());
                        self.bind(scope, &n, Entity::Event(abs))?;
                    }
                }
                Item::Automaton { kind, name, body } => {
                    let depth = self.scopes[scope].depth;
                    let s = self.new_scope(scope, &name.0, depth);
                    self.bind(scope, &name, Entity::Scope(s))?;
                    self.new_automaton(kind, &name, s, body)?;
                }
                Item::Group { name, body } => {
                    let depth = self.scopes[scope].depth;
                    let s = self.new_scope(scope, &name.0, depth);
                    self.bind(scope, &name, Entity::Scope(s))?;
                    self.declare(s, body)?;
                }
                Item::Def {
                    kind,
                    name,
                    params,
                    body,
                } => {
                    self.defs.push(Def {
                        kind,
                        params,
                        body,
                        scope,
                    });
                    let id = self.defs.len() - 1;
                    self.bind(scope, &name, Entity::Def(id))?;
                }
                Item::Instance { name, def, args } => {
                    // A definition declared further on (in a group not yet
                    // read) is instantiated once everything is declared.
                    if self.lookup(scope, &def).is_ok() {
                        self.instantiate(scope, name, &def, &args)?;
                    } else {
                        self.instances.push((scope, name, def, args));
                    }
                }
                Item::Import(files) => {
                    for (path, span) in files {
                        let from = span.file.clone();
                        let file = (self.load)(&from, &path).map_err(|why| {
                            err(
                                &span,
                                format!("cannot import `{path}`: {why}"),
                                "imported here",
                            )
                        })?;
                        if self.imported.contains(&file.name) {
                            continue;
                        }
                        self.imported.push(file.name.clone());
                        let items = super::parse::parse(&file)?;
                        self.declare(scope, items)?;
                    }
                }
                Item::Alg { name, value } => {
                    self.algs.push((value, scope));
                    let id = self.algs.len() - 1;
                    self.bind(scope, &name, Entity::Alg(id))?;
                }
                item @ (Item::Marked(..) | Item::Initial(..) | Item::Invariant { .. }) => {
                    self.preds.push((scope, item));
                }
                Item::Alphabet(_, span) | Item::Monitor(_, span) => {
                    return Err(err(
                        &span,
                        "`alphabet` and `monitor` belong in an automaton".into(),
                        "outside an automaton",
                    ));
                }
                Item::Location(l) => {
                    return Err(err(
                        &l.span,
                        "a location belongs in an automaton".into(),
                        "outside an automaton",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Declares an automaton's events, algebraic variables and locations
    /// in scope `s`; its body is resolved once every name is known.
    fn new_automaton(
        &mut self,
        kind: Kind,
        name: &(String, Span),
        s: usize,
        body: Vec<Item>,
    ) -> Result<(), Diagnostic> {
        if self.system.components.len() >= MAX_COMPONENTS {
            return Err(err(
                &name.1,
                format!("more than {MAX_COMPONENTS} automata"),
                "one too many",
            ));
        }
        let comp = self.system.components.len();
        let abs = self.scopes[s].prefix.trim_end_matches('.').to_string();
        self.system.components.push(Component {
            kind,
            automaton: AutomatonBuilder::new(abs).build(),
            guards: FxHashMap::default(),
            span: Some(name.1.clone()),
        });
        let mut rest = Vec::new();
        let mut nameless: Option<Span> = None;
        let mut locations = 0u32;
        for item in body {
            match item {
                Item::Location(l) => {
                    match &l.name {
                        Some(n) => self.bind(s, n, Entity::Location(comp, locations))?,
                        None => {
                            if let Some(first) = &nameless {
                                return Err(err(
                                    &l.span,
                                    "an automaton has at most one nameless location".into(),
                                    "a second one",
                                )
                                .with_secondary(first.clone(), "the first"));
                            }
                            nameless = Some(l.span.clone());
                        }
                    }
                    locations += 1;
                    rest.push(Item::Location(l));
                }
                Item::Automaton { name, .. } | Item::Group { name, .. } => {
                    return Err(err(
                        &name.1,
                        "an automaton cannot contain automata or groups".into(),
                        "inside an automaton",
                    ));
                }
                Item::Def { name, .. } | Item::Instance { name, .. } => {
                    return Err(err(
                        &name.1,
                        "an automaton cannot contain definitions or instances".into(),
                        "inside an automaton",
                    ));
                }
                Item::Import(files) => {
                    return Err(err(
                        &files[0].1,
                        "`import` belongs at the top of a file or in a group".into(),
                        "inside an automaton",
                    ));
                }
                item @ (Item::Events { .. } | Item::Alg { .. }) => self.declare(s, vec![item])?,
                other => rest.push(other),
            }
        }
        if nameless.is_some() && locations > 1 {
            let span = nameless.unwrap_or_else(|| name.1.clone());
            return Err(err(
                &span,
                "a nameless location must be the automaton's only one".into(),
                "give it a name",
            ));
        }
        self.automata.push(PendingAutomaton {
            comp,
            scope: s,
            body: rest,
        });
        Ok(())
    }

    fn instantiate(
        &mut self,
        scope: usize,
        name: (String, Span),
        def: &Name,
        args: &[Name],
    ) -> Result<(), Diagnostic> {
        let id = match self.lookup(scope, def)? {
            Entity::Def(id) => id,
            other => {
                return Err(err(
                    &def.span(),
                    format!("`{}` is {}, not a definition", def.text(), other.what()),
                    "instantiated here",
                ));
            }
        };
        let depth = self.scopes[scope].depth + 1;
        if depth > MAX_DEPTH {
            return Err(err(
                &name.1,
                format!("definitions instantiate each other more than {MAX_DEPTH} levels deep"),
                "here",
            )
            .with_hint("a definition that instantiates itself never ends"));
        }
        let (kind, params, body, def_scope) = {
            let d = &self.defs[id];
            (d.kind, d.params.clone(), d.body.clone(), d.scope)
        };
        if params.len() != args.len() {
            let span = args.last().map_or(def.span(), Name::span);
            return Err(err(
                &span,
                format!(
                    "`{}` takes {} arguments, {} given",
                    def.text(),
                    params.len(),
                    args.len()
                ),
                "here",
            ));
        }
        // The instance's names are its own, but free names in the body
        // resolve where the definition is written.
        let prefix = format!("{}{}.", self.scopes[scope].prefix, name.0);
        self.scopes.push(ScopeData {
            parent: Some(def_scope),
            prefix,
            names: FxHashMap::default(),
            depth,
        });
        let s = self.scopes.len() - 1;
        self.bind(scope, &name, Entity::Scope(s))?;
        for (p, a) in params.iter().zip(args) {
            self.params.push((a.clone(), scope));
            let pid = self.params.len() - 1;
            self.bind(s, p, Entity::Param(pid))?;
        }
        match kind {
            Some(k) => self.new_automaton(k, &name, s, body),
            None => self.declare(s, body),
        }
    }

    fn lookup(&self, scope: usize, name: &Name) -> Result<Entity, Diagnostic> {
        let (first, first_span) = &name.parts[0];
        let mut s = Some(scope);
        let mut found = None;
        while let Some(k) = s {
            if let Some((e, _)) = self.scopes[k].names.get(first) {
                found = Some(e.clone());
                break;
            }
            s = self.scopes[k].parent;
        }
        let Some(mut entity) = found else {
            return Err(err(
                first_span,
                format!("`{first}` is not declared"),
                "unknown name",
            ));
        };
        entity = self.through_params(entity)?;
        for (part, span) in &name.parts[1..] {
            let Entity::Scope(k) = entity else {
                return Err(err(
                    span,
                    format!("{} has no member `{part}`", entity.what()),
                    "no such member",
                ));
            };
            entity = match self.scopes[k].names.get(part) {
                Some((e, _)) => self.through_params(e.clone())?,
                None => {
                    let owner = self.scopes[k].prefix.trim_end_matches('.');
                    return Err(err(
                        span,
                        format!("`{owner}` has no `{part}`"),
                        "not declared there",
                    ));
                }
            };
        }
        Ok(entity)
    }

    fn through_params(&self, mut e: Entity) -> Result<Entity, Diagnostic> {
        let mut hops = 0;
        while let Entity::Param(p) = e {
            let (arg, scope) = &self.params[p];
            e = self.lookup(*scope, arg)?;
            hops += 1;
            if hops > MAX_DEPTH {
                return Err(err(
                    &arg.span(),
                    "this argument refers to itself".into(),
                    "here",
                ));
            }
        }
        Ok(e)
    }

    fn event(&self, scope: usize, name: &Name) -> Result<String, Diagnostic> {
        match self.lookup(scope, name)? {
            Entity::Event(abs) => Ok(abs),
            other => Err(err(
                &name.span(),
                format!("`{}` is {}, not an event", name.text(), other.what()),
                "expected an event",
            )),
        }
    }

    fn pred(&mut self, scope: usize, e: &Expr) -> Result<Pred, Diagnostic> {
        Ok(match e {
            Expr::Bool(b, _) => Pred::Const(*b),
            Expr::Not(p, _) => not(self.pred(scope, p)?),
            Expr::And(a, b) => and(vec![self.pred(scope, a)?, self.pred(scope, b)?]),
            Expr::Or(a, b) => or(vec![self.pred(scope, a)?, self.pred(scope, b)?]),
            Expr::Implies(a, b) => or(vec![not(self.pred(scope, a)?), self.pred(scope, b)?]),
            Expr::Equiv(a, b) => {
                let (a, b) = (self.pred(scope, a)?, self.pred(scope, b)?);
                or(vec![
                    and(vec![a.clone(), b.clone()]),
                    and(vec![not(a), not(b)]),
                ])
            }
            Expr::Ref(name) => match self.lookup(scope, name)? {
                Entity::Location(comp, state) => Pred::At { comp, state },
                Entity::Alg(id) => {
                    if self.alg_stack.contains(&id) {
                        return Err(err(
                            &name.span(),
                            format!("`{}` is defined through itself", name.text()),
                            "a cycle of definitions",
                        ));
                    }
                    self.alg_stack.push(id);
                    let (value, s) = self.algs[id].clone();
                    let p = self.pred(s, &value);
                    self.alg_stack.pop();
                    p?
                }
                other => {
                    return Err(err(
                        &name.span(),
                        format!("`{}` is {}, not a predicate", name.text(), other.what()),
                        "expected a location or a predicate",
                    ));
                }
            },
        })
    }

    fn preds(&mut self, scope: usize, es: &[Expr]) -> Result<Pred, Diagnostic> {
        let mut v = Vec::new();
        for e in es {
            v.push(self.pred(scope, e)?);
        }
        Ok(and(v))
    }

    fn automaton_body(&mut self, a: PendingAutomaton) -> Result<(), Diagnostic> {
        let PendingAutomaton { comp, scope, body } = a;
        let mut explicit: Option<Vec<(String, Span)>> = None;
        let mut monitors: Option<Option<Vec<(String, Span)>>> = None;
        let mut locations: Vec<Location> = Vec::new();
        for item in body {
            match item {
                Item::Alphabet(names, span) => {
                    if explicit.is_some() {
                        return Err(err(
                            &span,
                            "an automaton has one `alphabet`".into(),
                            "a second one",
                        ));
                    }
                    let mut v = Vec::new();
                    for n in &names {
                        v.push((self.event(scope, n)?, n.span()));
                    }
                    explicit = Some(v);
                }
                Item::Monitor(names, span) => {
                    if monitors.is_some() {
                        return Err(err(
                            &span,
                            "an automaton has one `monitor`".into(),
                            "a second one",
                        ));
                    }
                    monitors = Some(match names {
                        None => None,
                        Some(ns) => {
                            let mut v = Vec::new();
                            for n in &ns {
                                v.push((self.event(scope, n)?, n.span()));
                            }
                            Some(v)
                        }
                    });
                }
                Item::Location(l) => locations.push(l),
                item @ (Item::Marked(..) | Item::Initial(..) | Item::Invariant { .. }) => {
                    self.preds.push((scope, item));
                }
                _ => {}
            }
        }
        // The alphabet: the declared one, or the events on the edges in
        // order of first use.
        let mut alphabet = Alphabet::new();
        let mut order: Vec<String> = Vec::new();
        if let Some(ev) = &explicit {
            for (e, _) in ev {
                if !order.contains(e) {
                    order.push(e.clone());
                }
            }
        }
        let mut edges: Vec<(StateId, String, Span, Option<StateId>, Pred)> = Vec::new();
        let mut initial: Vec<(StateId, Pred)> = Vec::new();
        let mut marked: Vec<(StateId, Pred)> = Vec::new();
        let mut names: Vec<String> = Vec::new();
        for (i, l) in locations.iter().enumerate() {
            let x = i as StateId;
            names.push(l.name.as_ref().map_or("*".to_string(), |n| n.0.clone()));
            if !l.initial.is_empty() {
                initial.push((x, self.preds(scope, &l.initial)?));
            }
            if !l.marked.is_empty() {
                marked.push((x, self.preds(scope, &l.marked)?));
            }
            for edge in &l.edges {
                let guard = self.preds(scope, &edge.guards)?;
                let target = match &edge.target {
                    None => None,
                    Some((t, span)) => match self.scopes[scope].names.get(t) {
                        Some((Entity::Location(c, y), _)) if *c == comp => Some(*y),
                        _ => {
                            let owner = &self.system.components[comp].automaton.name;
                            return Err(err(
                                span,
                                format!("`{owner}` has no location `{t}`"),
                                "not a location of this automaton",
                            ));
                        }
                    },
                };
                for n in &edge.events {
                    let e = self.event(scope, n)?;
                    if let Some(ev) = &explicit {
                        if !ev.iter().any(|(a, _)| *a == e) {
                            let owner = &self.system.components[comp].automaton.name;
                            return Err(err(
                                &n.span(),
                                format!("event `{e}` is not in the alphabet of `{owner}`"),
                                "not in the declared alphabet",
                            )
                            .with_secondary(
                                ev.first().map_or(n.span(), |(_, s)| s.clone()),
                                "the alphabet",
                            ));
                        }
                    } else if !order.contains(&e) {
                        order.push(e.clone());
                    }
                    edges.push((x, e, n.span(), target, guard.clone()));
                }
            }
        }
        let monitored: Vec<String> = match &monitors {
            None => Vec::new(),
            Some(None) => order.clone(),
            Some(Some(v)) => {
                for (e, span) in v {
                    if !order.contains(e) {
                        let owner = &self.system.components[comp].automaton.name;
                        return Err(err(
                            span,
                            format!("monitored event `{e}` is not in the alphabet of `{owner}`"),
                            "not in the alphabet",
                        ));
                    }
                }
                v.iter().map(|(e, _)| e.clone()).collect()
            }
        };
        for e in &order {
            let c = self
                .system
                .events
                .get(e)
                .is_some_and(|id| self.system.events.is_controllable(id));
            alphabet.insert(e, c);
        }
        // Two edges of one location with one event: sctc keeps both (the
        // automaton is nondeterministic, or has a duplicate edge), and
        // says so, as ESCET refuses such automata.
        let owner = self.system.components[comp].automaton.name.clone();
        let mut first_edge: FxHashMap<(StateId, &str), &Span> = FxHashMap::default();
        for (x, e, span, _, guard) in &edges {
            if guard.constant() == Some(false) {
                continue;
            }
            if let Some(first) = first_edge.insert((*x, e.as_str()), span) {
                let loc = &locations[*x as usize]
                    .name
                    .as_ref()
                    .map_or("*".to_string(), |n| n.0.clone());
                let mut d = err(span, format!("automaton `{owner}` is nondeterministic: location `{loc}` has two edges with `{e}`"), "a second edge with this event")
                    .with_secondary(first.clone(), "the first")
                    .with_hint("sctc gives it its language meaning; ESCET's event-based tools refuse it");
                d.severity = crate::diagnostics::Severity::Warning;
                self.system.warnings.push(d);
                break;
            }
        }
        let initial_locations: Vec<StateId> = initial
            .iter()
            .filter(|(_, p)| p.constant() != Some(false))
            .map(|(x, _)| *x)
            .collect();
        if initial_locations.len() > 1 {
            let span = locations[initial_locations[1] as usize].span.clone();
            let mut d = err(&span, format!("automaton `{owner}` has {} initial locations", initial_locations.len()), "another initial location")
                .with_hint("sctc starts from each (the language is the union); ESCET's event-based tools refuse it");
            d.severity = crate::diagnostics::Severity::Warning;
            self.system.warnings.push(d);
        }
        let n = locations.len();
        let name = self.system.components[comp].automaton.name.clone();
        let mut b = AutomatonBuilder::from_parts(name, alphabet.clone(), names, n);
        let mut guards: FxHashMap<(StateId, u32, StateId), Pred> = FxHashMap::default();
        let mut unguarded: rustc_hash::FxHashSet<(StateId, u32, StateId)> = Default::default();
        for (x, e, _, target, guard) in &edges {
            if guard.constant() == Some(false) {
                continue;
            }
            let id = alphabet.get(e).unwrap_or(0);
            let y = target.unwrap_or(*x);
            b.add_transition(*x, id, y);
            let key = (*x, id, y);
            if guard.constant() == Some(true) || unguarded.contains(&key) {
                unguarded.insert(key);
                guards.remove(&key);
            } else {
                let g = match guards.remove(&key) {
                    Some(old) => or(vec![old, guard.clone()]),
                    None => guard.clone(),
                };
                guards.insert(key, g);
            }
        }
        // A monitored event is enabled wherever no edge of it is.
        for e in &monitored {
            let id = alphabet.get(e).unwrap_or(0);
            for x in 0..n as StateId {
                let here: Vec<&(StateId, String, Span, Option<StateId>, Pred)> = edges
                    .iter()
                    .filter(|(s, ev, ..)| *s == x && ev == e)
                    .collect();
                let enabling = or(here.iter().map(|(.., g)| g.clone()).collect());
                match enabling.constant() {
                    Some(true) => {}
                    Some(false) => b.add_transition(x, id, x),
                    None => {
                        b.add_transition(x, id, x);
                        let key = (x, id, x);
                        if !unguarded.contains(&key) {
                            let g = match guards.remove(&key) {
                                Some(old) => or(vec![old, not(enabling)]),
                                None => not(enabling),
                            };
                            guards.insert(key, g);
                        }
                    }
                }
            }
        }
        // Initial and marked locations; predicates that look at other
        // automata become the system's (see `System::initial`).
        let lift =
            |b: &mut AutomatonBuilder, set: &[(StateId, Pred)], initial: bool| -> Option<Pred> {
                let mut terms = Vec::new();
                let mut general = false;
                for (x, p) in set {
                    match p.constant() {
                        Some(false) => {}
                        c => {
                            if initial {
                                b.set_initial(*x);
                            } else {
                                b.set_marked(*x);
                            }
                            general |= c.is_none();
                            terms.push(and(vec![Pred::At { comp, state: *x }, p.clone()]));
                        }
                    }
                }
                general.then(|| or(terms))
            };
        if let Some(p) = lift(&mut b, &initial, true) {
            self.system.initial.push(p);
        }
        if let Some(p) = lift(&mut b, &marked, false) {
            self.system.marked.push(p);
        }
        let c = &mut self.system.components[comp];
        c.automaton = b.build();
        c.guards = guards;
        Ok(())
    }

    fn component_pred(&mut self, scope: usize, item: Item) -> Result<(), Diagnostic> {
        match item {
            Item::Marked(ps, _) => {
                let p = self.preds(scope, &ps)?;
                self.system.marked.push(p);
            }
            Item::Initial(ps, _) => {
                let p = self.preds(scope, &ps)?;
                self.system.initial.push(p);
            }
            Item::Invariant { inv, span, .. } => match inv {
                Invariant::State(e) => {
                    let p = self.pred(scope, &e)?;
                    self.system
                        .requirements
                        .push(Requirement::Invariant(p, Some(span)));
                }
                Invariant::Needs(events, e) => {
                    let p = self.pred(scope, &e)?;
                    for n in &events {
                        let ev = self.event(scope, n)?;
                        self.system.requirements.push(Requirement::Needs(
                            ev,
                            p.clone(),
                            Some(span.clone()),
                        ));
                    }
                }
                Invariant::Disables(e, events) => {
                    let p = not(self.pred(scope, &e)?);
                    for n in &events {
                        let ev = self.event(scope, n)?;
                        self.system.requirements.push(Requirement::Needs(
                            ev,
                            p.clone(),
                            Some(span.clone()),
                        ));
                    }
                }
            },
            _ => {}
        }
        Ok(())
    }
}

fn not(p: Pred) -> Pred {
    match p {
        Pred::Const(b) => Pred::Const(!b),
        Pred::Not(q) => *q,
        q => Pred::Not(Box::new(q)),
    }
}

fn and(ps: Vec<Pred>) -> Pred {
    let mut v = Vec::new();
    for p in ps {
        match p {
            Pred::Const(true) => {}
            Pred::Const(false) => return Pred::Const(false),
            Pred::And(qs) => v.extend(qs),
            q => v.push(q),
        }
    }
    match v.len() {
        0 => Pred::Const(true),
        1 => v.pop().unwrap_or(Pred::Const(true)),
        _ => Pred::And(v),
    }
}

fn or(ps: Vec<Pred>) -> Pred {
    let mut v = Vec::new();
    for p in ps {
        match p {
            Pred::Const(false) => {}
            Pred::Const(true) => return Pred::Const(true),
            Pred::Or(qs) => v.extend(qs),
            q => v.push(q),
        }
    }
    match v.len() {
        0 => Pred::Const(false),
        1 => v.pop().unwrap_or(Pred::Const(false)),
        _ => Pred::Or(v),
    }
}
