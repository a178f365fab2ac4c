//! The CIF subset as written: declarations with spans, before names are
//! resolved (`resolve.rs` turns them into automata and predicates).

use crate::diagnostics::Span;

/// A possibly dotted name as written (`R1.e01`), each part with its span.
#[derive(Clone, Debug)]
pub struct Name {
    pub parts: Vec<(String, Span)>,
}

impl Name {
    pub fn span(&self) -> Span {
        let first = &self.parts[0].1;
        let last = &self.parts[self.parts.len() - 1].1;
        Span::new(&first.file, first.start, last.end)
    }

    pub fn text(&self) -> String {
        let parts: Vec<&str> = self.parts.iter().map(|(p, _)| p.as_str()).collect();
        parts.join(".")
    }
}

/// `plant`, `requirement`, `supervisor`, or none (`automaton`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Plant,
    Requirement,
    Supervisor,
    /// `automaton X:` without a supervisory kind.
    None,
}

impl Kind {
    pub fn keyword(self) -> &'static str {
        match self {
            Kind::Plant => "plant",
            Kind::Requirement => "requirement",
            Kind::Supervisor => "supervisor",
            Kind::None => "automaton",
        }
    }
}

/// How an event was declared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    Controllable,
    Uncontrollable,
    /// `event e;`: neither, which synthesis refuses.
    Plain,
}

/// A predicate over locations.
#[derive(Clone, Debug)]
pub enum Expr {
    Bool(bool, Span),
    Ref(Name),
    Not(Box<Expr>, Span),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
    Implies(Box<Expr>, Box<Expr>),
    Equiv(Box<Expr>, Box<Expr>),
}

/// A state-event or state requirement.
#[derive(Clone, Debug)]
pub enum Invariant {
    /// `requirement invariant P;`: the states where P is false are forbidden.
    State(Expr),
    /// `requirement e needs P;`: e only where P holds.
    Needs(Vec<Name>, Expr),
    /// `requirement P disables e;`: e never where P holds.
    Disables(Expr, Vec<Name>),
}

#[derive(Clone, Debug)]
pub struct Edge {
    pub events: Vec<Name>,
    pub guards: Vec<Expr>,
    pub target: Option<(String, Span)>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Location {
    /// `None` for the one nameless location (`location:` or `location;`).
    pub name: Option<(String, Span)>,
    pub span: Span,
    pub initial: Vec<Expr>,
    pub marked: Vec<Expr>,
    pub edges: Vec<Edge>,
}

/// One declaration, in a file, a group or an automaton body.
#[derive(Clone, Debug)]
pub enum Item {
    Events {
        kind: EventKind,
        names: Vec<(String, Span)>,
    },
    Automaton {
        kind: Kind,
        name: (String, Span),
        body: Vec<Item>,
    },
    Group {
        name: (String, Span),
        body: Vec<Item>,
    },
    /// `plant def NAME(event a, b): … end` (`group: None` for automata) or `group def`.
    Def {
        kind: Option<Kind>,
        name: (String, Span),
        params: Vec<(String, Span)>,
        body: Vec<Item>,
    },
    /// `X: Def(args);`
    Instance {
        name: (String, Span),
        def: Name,
        args: Vec<Name>,
    },
    Import(Vec<(String, Span)>),
    Alg {
        name: (String, Span),
        value: Expr,
    },
    Marked(Vec<Expr>, Span),
    Initial(Vec<Expr>, Span),
    Invariant {
        kind: Kind,
        inv: Invariant,
        span: Span,
    },
    /// Automaton bodies only.
    Alphabet(Vec<Name>, Span),
    Monitor(Option<Vec<Name>>, Span),
    Location(Location),
}
