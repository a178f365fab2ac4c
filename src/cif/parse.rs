//! The CIF parser: tokens → [`ast::Item`]s, stopping at the first mistake
//! with one located error. Constructs of full CIF that sctc's subset does
//! not have (variables, data, updates, urgency, functions, channels, …)
//! are refused where they are written, naming the construct, so that a
//! model is never read as a different one.

use super::ast::*;
use super::lex::{Tok, Token, tokenize};
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use std::sync::Arc;

/// Keywords that start a construct outside the subset, and what it is.
const OUTSIDE: &[(&str, &str)] = &[
    ("disc", "discrete variables"),
    ("cont", "continuous variables"),
    ("input", "input variables"),
    ("const", "constants"),
    ("type", "type declarations"),
    ("enum", "enumerations"),
    ("func", "functions"),
    ("equation", "equations"),
    ("svgfile", "SVG visualisation"),
    ("svgout", "SVG visualisation"),
    ("svgin", "SVG visualisation"),
    ("svgcopy", "SVG visualisation"),
    ("svgmove", "SVG visualisation"),
    ("print", "print declarations"),
    ("printfile", "print declarations"),
    ("urgent", "urgent locations"),
    ("namespace", "namespaces"),
    ("der", "derivatives"),
    ("tau", "the `tau` event"),
];

/// Words that follow an event keyword when the event is a channel.
const TYPE_WORDS: &[&str] = &[
    "int", "real", "bool", "string", "list", "set", "dict", "tuple", "func", "dist", "void",
];

pub(super) fn parse(file: &Arc<SourceFile>) -> Result<Vec<Item>, Diagnostic> {
    let toks = tokenize(file)?;
    let mut p = Parser { file, toks, pos: 0 };
    let items = p.items(Scope::Top)?;
    if !matches!(p.peek().tok, Tok::Eof) {
        return Err(p.unexpected("a declaration"));
    }
    Ok(items)
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Scope {
    Top,
    Group,
    Automaton,
}

struct Parser<'f> {
    file: &'f Arc<SourceFile>,
    toks: Vec<Token>,
    pos: usize,
}

fn outside(word: &str) -> Option<&'static str> {
    OUTSIDE.iter().find(|(k, _)| *k == word).map(|(_, w)| *w)
}

impl Parser<'_> {
    fn peek(&self) -> &Token {
        &self.toks[self.pos]
    }

    fn peek_at(&self, k: usize) -> &Token {
        &self.toks[(self.pos + k).min(self.toks.len() - 1)]
    }

    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }

    fn span(&self, t: &Token) -> Span {
        Span::new(self.file, t.start, t.end)
    }

    fn is_word(&self, w: &str) -> bool {
        self.peek().word() == Some(w)
    }

    fn is_punct(&self, p: &str) -> bool {
        matches!(&self.peek().tok, Tok::Punct(q) if *q == p)
    }

    fn eat_word(&mut self, w: &str) -> bool {
        if self.is_word(w) {
            self.bump();
            true
        } else {
            false
        }
    }

    fn eat_punct(&mut self, p: &str) -> bool {
        if self.is_punct(p) {
            self.bump();
            true
        } else {
            false
        }
    }

    fn unexpected(&self, expected: &str) -> Diagnostic {
        let t = self.peek();
        if let Some(w) = t.word()
            && let Some(what) = outside(w)
        {
            return self.refuse(t, what);
        }
        Diagnostic::error(format!("expected {expected}, found {}", t.describe()))
            .at(self.span(t))
            .with_label(format!("expected {expected}"))
    }

    /// The error of a construct outside the subset, at token `t`.
    fn refuse(&self, t: &Token, what: &str) -> Diagnostic {
        Diagnostic::error(format!("{what} are outside sctc's CIF subset"))
            .at(self.span(t))
            .with_label(format!("{what} are not supported"))
            .with_hint("sctc reads CIF's automata with events, locations, edges and predicates over locations (docs/language.md, \"CIF models\")")
    }

    fn expect_punct(&mut self, p: &str, what: &str) -> Result<Token, Diagnostic> {
        if self.is_punct(p) {
            Ok(self.bump())
        } else {
            Err(self.unexpected(what))
        }
    }

    fn expect_word(&mut self, w: &str) -> Result<Token, Diagnostic> {
        if self.is_word(w) {
            Ok(self.bump())
        } else {
            Err(self.unexpected(&format!("`{w}`")))
        }
    }

    /// A name: an identifier that is not a keyword (or any `$`-escaped one).
    fn ident(&mut self, what: &str) -> Result<(String, Span), Diagnostic> {
        let t = self.peek().clone();
        match &t.tok {
            Tok::Ident { text, escaped } if *escaped || !is_keyword(text) => {
                self.bump();
                Ok((text.clone(), self.span(&t)))
            }
            _ => Err(self.unexpected(what)),
        }
    }

    fn is_ident(&self) -> bool {
        matches!(&self.peek().tok, Tok::Ident { text, escaped } if *escaped || !is_keyword(text))
    }

    fn name(&mut self, what: &str) -> Result<Name, Diagnostic> {
        let mut parts = vec![self.ident(what)?];
        while self.is_punct(".") {
            self.bump();
            parts.push(self.ident("a name after `.`")?);
        }
        Ok(Name { parts })
    }

    fn names(&mut self, what: &str) -> Result<Vec<Name>, Diagnostic> {
        let mut v = vec![self.name(what)?];
        while self.eat_punct(",") {
            v.push(self.name(what)?);
        }
        Ok(v)
    }

    /// Skips annotations (`@state(p: "s0")`, `@doc("…")`): they carry no
    /// behaviour.
    fn annotations(&mut self) -> Result<(), Diagnostic> {
        while self.is_punct("@") {
            self.bump();
            self.name("an annotation name")?;
            if self.is_punct("(") {
                let open = self.bump();
                let mut depth = 1;
                while depth > 0 {
                    match &self.peek().tok {
                        Tok::Eof => {
                            return Err(Diagnostic::error("this annotation is never closed")
                                .at(self.span(&open))
                                .with_label("`(` without `)`"));
                        }
                        Tok::Punct("(") => depth += 1,
                        Tok::Punct(")") => depth -= 1,
                        _ => {}
                    }
                    self.bump();
                }
            }
        }
        Ok(())
    }

    fn items(&mut self, scope: Scope) -> Result<Vec<Item>, Diagnostic> {
        let mut items = Vec::new();
        loop {
            self.annotations()?;
            if matches!(self.peek().tok, Tok::Eof) || self.is_word("end") {
                return Ok(items);
            }
            items.push(self.item(scope)?);
        }
    }

    fn item(&mut self, scope: Scope) -> Result<Item, Diagnostic> {
        let t = self.peek().clone();
        let start = t.start;
        let word = t.word().map(str::to_string);
        match word.as_deref() {
            Some(k @ ("controllable" | "uncontrollable" | "event")) => {
                self.bump();
                let mut kind = match k {
                    "controllable" => EventKind::Controllable,
                    "uncontrollable" => EventKind::Uncontrollable,
                    _ => EventKind::Plain,
                };
                // The older form `event controllable e;`.
                if kind == EventKind::Plain {
                    if self.eat_word("controllable") {
                        kind = EventKind::Controllable;
                    } else if self.eat_word("uncontrollable") {
                        kind = EventKind::Uncontrollable;
                    }
                }
                if let Some(w) = self.peek().word()
                    && TYPE_WORDS.contains(&w)
                {
                    let t = self.peek().clone();
                    return Err(self.refuse(&t, "channels (events that carry data)"));
                }
                let mut names = vec![self.ident("an event name")?];
                while self.eat_punct(",") {
                    names.push(self.ident("an event name")?);
                }
                self.expect_punct(";", "`;` or `,`")?;
                Ok(Item::Events { kind, names })
            }
            Some("plant" | "requirement" | "supervisor" | "automaton") => self.kinded(scope),
            Some("group") => {
                self.bump();
                if self.eat_word("def") {
                    return self.def(None);
                }
                let name = self.ident("a group name")?;
                self.expect_punct(":", "`:`")?;
                let body = self.items(Scope::Group)?;
                self.expect_word("end")?;
                Ok(Item::Group { name, body })
            }
            Some("import") => {
                self.bump();
                let mut files = Vec::new();
                loop {
                    let t = self.peek().clone();
                    match &t.tok {
                        Tok::Str(s) => {
                            self.bump();
                            files.push((s.clone(), self.span(&t)));
                        }
                        _ => return Err(self.unexpected("a file name in quotes")),
                    }
                    if !self.eat_punct(",") {
                        break;
                    }
                }
                self.expect_punct(";", "`;`")?;
                Ok(Item::Import(files))
            }
            Some("alg") => {
                self.bump();
                let ty = self.peek().clone();
                if ty.word() != Some("bool") {
                    return Err(if ty.word().is_some_and(|w| TYPE_WORDS.contains(&w)) {
                        self.refuse(&ty, "algebraic variables of a type other than `bool`")
                    } else {
                        self.unexpected("`bool`")
                    });
                }
                self.bump();
                let name = self.ident("a name")?;
                if !self.is_punct("=") {
                    let t = self.peek().clone();
                    if t.tok == Tok::Punct(";") {
                        return Err(Diagnostic::error("an `alg bool` needs its value here")
                            .at(self.span(&t))
                            .with_label("expected `= PREDICATE`"));
                    }
                    return Err(self.unexpected("`=`"));
                }
                self.bump();
                let value = self.expr()?;
                self.expect_punct(";", "`;`")?;
                Ok(Item::Alg { name, value })
            }
            Some("marked") => {
                let kw = self.bump();
                let preds = self.preds()?;
                Ok(Item::Marked(preds, self.span(&kw)))
            }
            Some("initial") => {
                let kw = self.bump();
                let preds = self.preds()?;
                Ok(Item::Initial(preds, self.span(&kw)))
            }
            Some("alphabet") if scope == Scope::Automaton => {
                let kw = self.bump();
                let names = if self.is_punct(";") {
                    Vec::new()
                } else {
                    self.names("an event name")?
                };
                self.expect_punct(";", "`;` or `,`")?;
                Ok(Item::Alphabet(names, self.span(&kw)))
            }
            Some("monitor") if scope == Scope::Automaton => {
                let kw = self.bump();
                let names = if self.is_punct(";") {
                    None
                } else {
                    Some(self.names("an event name")?)
                };
                self.expect_punct(";", "`;` or `,`")?;
                Ok(Item::Monitor(names, self.span(&kw)))
            }
            Some("location") if scope == Scope::Automaton => self.location(),
            Some("invariant") => Err(Diagnostic::error(
                "an invariant without `requirement` is outside sctc's CIF subset",
            )
            .at(self.span(&t))
            .with_label("write `requirement invariant …;` for a state requirement")),
            Some(w) if outside(w).is_some() => Err(self.refuse(&t, outside(w).unwrap_or(w))),
            _ if self.is_ident() && self.peek_at(1).tok == Tok::Punct(":") => {
                let name = self.ident("a name")?;
                self.bump();
                let def = self.name("the name of a definition")?;
                self.expect_punct("(", "`(`")?;
                let args = if self.is_punct(")") {
                    Vec::new()
                } else {
                    self.names("an event")?
                };
                self.expect_punct(")", "`)` or `,`")?;
                self.expect_punct(";", "`;`")?;
                Ok(Item::Instance { name, def, args })
            }
            _ => {
                let _ = start;
                Err(self.unexpected(match scope {
                    Scope::Automaton => "a location, an event, `alphabet` or `end`",
                    _ => "a declaration",
                }))
            }
        }
    }

    /// `plant …`, `requirement …`, `supervisor …` or `automaton …`.
    fn kinded(&mut self, _scope: Scope) -> Result<Item, Diagnostic> {
        let kw = self.bump();
        let kind = match kw.word() {
            Some("plant") => Kind::Plant,
            Some("requirement") => Kind::Requirement,
            Some("supervisor") => Kind::Supervisor,
            _ => Kind::None,
        };
        if kind != Kind::None {
            self.eat_word("automaton");
        }
        if self.eat_word("def") {
            return self.def(Some(kind));
        }
        let automaton = kw.word() == Some("automaton")
            || self.toks[self.pos - 1].word() == Some("automaton")
            || (self.is_ident() && self.peek_at(1).tok == Tok::Punct(":"));
        if automaton {
            let name = self.ident("an automaton name")?;
            self.expect_punct(":", "`:`")?;
            let body = self.items(Scope::Automaton)?;
            self.expect_word("end")?;
            return Ok(Item::Automaton { kind, name, body });
        }
        // An invariant: `requirement [invariant] [NAME:] …;`.
        let explicit = self.eat_word("invariant");
        let _ = explicit;
        if kind != Kind::Requirement {
            return Err(Diagnostic::error(format!(
                "{} invariants are outside sctc's CIF subset",
                kind.keyword()
            ))
            .at(self.span(&kw))
            .with_label("only requirement invariants are read")
            .with_hint("a requirement invariant is a state or state-event requirement"));
        }
        if self.is_ident() && self.peek_at(1).tok == Tok::Punct(":") {
            self.bump();
            self.bump();
        }
        let start = self.peek().start;
        // `requirement {e1, e2} needs P;`: the same condition on several events.
        if self.eat_punct("{") {
            let events = self.names("an event name")?;
            self.expect_punct("}", "`}` or `,`")?;
            self.expect_word("needs")?;
            let inv = Invariant::Needs(events, self.expr()?);
            self.expect_punct(";", "`;`")?;
            let span = Span::new(self.file, kw.start, self.toks[self.pos - 1].end);
            return Ok(Item::Invariant { kind, inv, span });
        }
        let first = self.expr()?;
        let inv = if self.eat_word("needs") {
            let Expr::Ref(event) = first else {
                return Err(Diagnostic::error("`needs` follows one event")
                    .at(Span::new(self.file, start, self.toks[self.pos - 1].end))
                    .with_label("expected an event name before `needs`"));
            };
            Invariant::Needs(vec![event], self.expr()?)
        } else if self.eat_word("disables") {
            let events = if self.eat_punct("{") {
                let v = self.names("an event name")?;
                self.expect_punct("}", "`}` or `,`")?;
                v
            } else {
                vec![self.name("an event name")?]
            };
            Invariant::Disables(first, events)
        } else {
            Invariant::State(first)
        };
        self.expect_punct(";", "`;`")?;
        let span = Span::new(self.file, kw.start, self.toks[self.pos - 1].end);
        Ok(Item::Invariant { kind, inv, span })
    }

    fn def(&mut self, kind: Option<Kind>) -> Result<Item, Diagnostic> {
        let name = self.ident("the definition's name")?;
        self.expect_punct("(", "`(`")?;
        let mut params = Vec::new();
        while !self.is_punct(")") {
            let t = self.peek().clone();
            match t.word() {
                Some("event" | "controllable" | "uncontrollable") => {
                    self.bump();
                    self.eat_word("controllable");
                    self.eat_word("uncontrollable");
                    params.push(self.ident("a parameter name")?);
                    while self.eat_punct(",") {
                        params.push(self.ident("a parameter name")?);
                    }
                }
                Some("location" | "alg" | "automaton" | "plant" | "requirement" | "supervisor") => {
                    return Err(self.refuse(&t, "parameters other than events"));
                }
                _ => return Err(self.unexpected("`event` or `)`")),
            }
            if !self.eat_punct(";") && !self.is_punct(")") {
                return Err(self.unexpected("`;` or `)`"));
            }
        }
        self.bump();
        self.expect_punct(":", "`:`")?;
        let body = self.items(if kind.is_some() {
            Scope::Automaton
        } else {
            Scope::Group
        })?;
        self.expect_word("end")?;
        Ok(Item::Def {
            kind,
            name,
            params,
            body,
        })
    }

    fn location(&mut self) -> Result<Item, Diagnostic> {
        let kw = self.bump();
        let name = if self.is_ident() {
            Some(self.ident("a location name")?)
        } else {
            None
        };
        let end_of_head = self.toks[self.pos - 1].end;
        let mut loc = Location {
            name,
            span: Span::new(self.file, kw.start, end_of_head),
            initial: Vec::new(),
            marked: Vec::new(),
            edges: Vec::new(),
        };
        if self.eat_punct(";") {
            return Ok(Item::Location(loc));
        }
        self.expect_punct(":", "`:` or `;`")?;
        loop {
            self.annotations()?;
            let t = self.peek().clone();
            match t.word() {
                Some("initial") => {
                    self.bump();
                    loc.initial.extend(self.preds()?);
                }
                Some("marked") => {
                    self.bump();
                    loc.marked.extend(self.preds()?);
                }
                Some("edge") => {
                    self.bump();
                    loc.edges.push(self.edge(&t)?);
                }
                Some("plant" | "requirement" | "supervisor" | "invariant") => {
                    return Err(self.refuse(&t, "location invariants"));
                }
                Some(w) if outside(w).is_some() => {
                    return Err(self.refuse(&t, outside(w).unwrap_or(w)));
                }
                _ => return Ok(Item::Location(loc)),
            }
        }
    }

    /// `initial;` / `marked;` (true) or a comma-separated list of predicates.
    fn preds(&mut self) -> Result<Vec<Expr>, Diagnostic> {
        let mut v = Vec::new();
        if !self.is_punct(";") {
            v.push(self.expr()?);
            while self.eat_punct(",") {
                v.push(self.expr()?);
            }
        } else {
            let t = self.peek().clone();
            v.push(Expr::Bool(true, self.span(&t)));
        }
        self.expect_punct(";", "`;` or `,`")?;
        Ok(v)
    }

    fn edge(&mut self, kw: &Token) -> Result<Edge, Diagnostic> {
        let mut edge = Edge {
            events: Vec::new(),
            guards: Vec::new(),
            target: None,
            span: self.span(kw),
        };
        if self.is_ident() {
            edge.events = self.names("an event name")?;
            if self.is_punct("!") || self.is_punct("?") {
                let t = self.peek().clone();
                return Err(self.refuse(&t, "channels (send and receive)"));
            }
        } else if let Some(w) = self.peek().word()
            && w == "tau"
        {
            let t = self.peek().clone();
            return Err(self.refuse(&t, "`tau` edges"));
        } else {
            return Err(Diagnostic::error(
                "an edge without an event (an implicit `tau`) is outside sctc's CIF subset",
            )
            .at(self.span(kw))
            .with_label("expected the edge's events after `edge`"));
        }
        loop {
            let t = self.peek().clone();
            match t.word() {
                Some("when") => {
                    self.bump();
                    edge.guards.push(self.expr()?);
                    while self.eat_punct(",") {
                        edge.guards.push(self.expr()?);
                    }
                }
                Some("goto") => {
                    self.bump();
                    edge.target = Some(self.ident("a location name")?);
                }
                Some("do") => return Err(self.refuse(&t, "updates")),
                Some("now") => return Err(self.refuse(&t, "urgent edges")),
                _ => break,
            }
        }
        self.expect_punct(";", "`;`, `when` or `goto`")?;
        let end = self.toks[self.pos - 1].end;
        edge.span = Span::new(self.file, kw.start, end);
        Ok(edge)
    }

    fn expr(&mut self) -> Result<Expr, Diagnostic> {
        let mut left = self.or_expr()?;
        loop {
            if self.eat_punct("=>") {
                let right = self.or_expr()?;
                left = Expr::Implies(Box::new(left), Box::new(right));
            } else if self.eat_punct("<=>") {
                let right = self.or_expr()?;
                left = Expr::Equiv(Box::new(left), Box::new(right));
            } else {
                return Ok(left);
            }
        }
    }

    fn or_expr(&mut self) -> Result<Expr, Diagnostic> {
        let mut left = self.and_expr()?;
        while self.eat_word("or") {
            let right = self.and_expr()?;
            left = Expr::Or(Box::new(left), Box::new(right));
        }
        Ok(left)
    }

    fn and_expr(&mut self) -> Result<Expr, Diagnostic> {
        let mut left = self.unary()?;
        while self.eat_word("and") {
            let right = self.unary()?;
            left = Expr::And(Box::new(left), Box::new(right));
        }
        Ok(left)
    }

    fn unary(&mut self) -> Result<Expr, Diagnostic> {
        let t = self.peek().clone();
        if t.word() == Some("not") {
            self.bump();
            let e = self.unary()?;
            return Ok(Expr::Not(Box::new(e), self.span(&t)));
        }
        let e = self.primary()?;
        // Data: comparisons and arithmetic on the predicate's value.
        let t = self.peek().clone();
        if let Tok::Punct(p @ ("=" | "!=" | "<" | "<=" | ">" | ">=" | "+" | "-" | "*" | "/")) =
            t.tok
        {
            return Err(self.refuse(
                &t,
                if matches!(p, "+" | "-" | "*" | "/") {
                    "arithmetic"
                } else {
                    "comparisons (data expressions)"
                },
            ));
        }
        if let Some(w @ ("div" | "mod" | "in" | "sub")) = t.word() {
            let _ = w;
            return Err(self.refuse(&t, "data expressions"));
        }
        Ok(e)
    }

    fn primary(&mut self) -> Result<Expr, Diagnostic> {
        let t = self.peek().clone();
        match &t.tok {
            Tok::Ident {
                text,
                escaped: false,
            } if text == "true" || text == "false" => {
                self.bump();
                Ok(Expr::Bool(text == "true", self.span(&t)))
            }
            Tok::Punct("(") => {
                self.bump();
                let e = self.expr()?;
                self.expect_punct(")", "`)`")?;
                Ok(e)
            }
            Tok::Number(_) | Tok::Str(_) => {
                Err(self.refuse(&t, "data expressions (numbers and strings)"))
            }
            Tok::Ident {
                text,
                escaped: false,
            } if matches!(text.as_str(), "if" | "switch" | "time") => {
                Err(self.refuse(&t, "data expressions"))
            }
            _ if self.is_ident() => {
                let n = self.name("a predicate")?;
                if self.is_punct("(") {
                    let t = self.peek().clone();
                    return Err(self.refuse(&t, "function calls"));
                }
                Ok(Expr::Ref(n))
            }
            _ => Err(self.unexpected("a predicate")),
        }
    }
}

/// CIF's keywords, which are names only when written with `$`.
pub fn is_keyword(w: &str) -> bool {
    KEYWORDS.binary_search(&w).is_ok()
}

/// Sorted for the binary search.
pub(super) const KEYWORDS: &[&str] = &[
    "acos",
    "acosh",
    "alg",
    "alphabet",
    "and",
    "asin",
    "asinh",
    "atan",
    "atanh",
    "automaton",
    "bernoulli",
    "beta",
    "binomial",
    "bool",
    "cbrt",
    "ceil",
    "code",
    "const",
    "constant",
    "cont",
    "controllable",
    "cos",
    "cosh",
    "def",
    "del",
    "der",
    "disables",
    "disc",
    "dist",
    "div",
    "do",
    "edge",
    "elif",
    "else",
    "empty",
    "end",
    "enum",
    "equation",
    "erlang",
    "event",
    "exp",
    "exponential",
    "false",
    "file",
    "final",
    "floor",
    "fmt",
    "for",
    "func",
    "gamma",
    "geometric",
    "goto",
    "group",
    "if",
    "import",
    "in",
    "initial",
    "input",
    "int",
    "invariant",
    "list",
    "ln",
    "location",
    "log",
    "lognormal",
    "marked",
    "max",
    "min",
    "mod",
    "monitor",
    "namespace",
    "needs",
    "normal",
    "not",
    "now",
    "or",
    "plant",
    "poisson",
    "pop",
    "post",
    "pow",
    "pre",
    "print",
    "printfile",
    "random",
    "real",
    "requirement",
    "return",
    "round",
    "scale",
    "sign",
    "sin",
    "sinh",
    "size",
    "sqrt",
    "string",
    "sub",
    "supervisor",
    "svgcopy",
    "svgfile",
    "svgin",
    "svgmove",
    "svgout",
    "switch",
    "tan",
    "tanh",
    "tau",
    "text",
    "time",
    "triangle",
    "true",
    "tuple",
    "type",
    "uncontrollable",
    "uniform",
    "urgent",
    "value",
    "void",
    "weibull",
    "when",
    "while",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_are_sorted() {
        assert!(KEYWORDS.windows(2).all(|w| w[0] < w[1]));
    }

    fn err(src: &str) -> String {
        let f = SourceFile::new("m.cif", src);
        let d = parse(&f).unwrap_err();
        format!("{}: {}", d.location().unwrap_or_default(), d.message)
    }

    #[test]
    fn outside_constructs_are_refused_where_written() {
        assert_eq!(
            err("plant p:\n  disc int x;\nend"),
            "m.cif:2:3: discrete variables are outside sctc's CIF subset"
        );
        assert_eq!(
            err("controllable e;\nplant p:\n location: initial; edge e do x := 1;\nend"),
            "m.cif:3:28: updates are outside sctc's CIF subset"
        );
        assert_eq!(
            err("plant p:\n location: initial; edge e when x = 1;\nend"),
            "m.cif:2:35: comparisons (data expressions) are outside sctc's CIF subset"
        );
        assert_eq!(
            err("controllable int e;"),
            "m.cif:1:14: channels (events that carry data) are outside sctc's CIF subset"
        );
    }

    #[test]
    fn the_subset_parses() {
        let f = SourceFile::new(
            "m.cif",
            "controllable a, b; @doc(\"x\") plant def P(event x; event y): location l0: initial; marked; edge x goto l1; location l1: edge y goto l0; end\n\
             P1: P(a, b); alg bool q = P1.l0 or not P1.l1 => true;\n\
             requirement invariant q; requirement a needs P1.l1; requirement P1.l0 disables {a, b};\n\
             group g: uncontrollable u; end marked P1.l0; import \"x.cif\";",
        );
        let items = parse(&f).unwrap();
        assert_eq!(items.len(), 10);
    }
}
