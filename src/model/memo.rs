//! What one elaboration computes once for several statements: a
//! composition of declared automata written more than once (`S || G` in
//! `nonblocking(S || G)` and in `L(S || G) == ...`), a supervisor's closed
//! loop with a formation's plant (`safe(S, V)` and `reaches(S, V)`), and
//! the L and Lm inclusions of two automata (`L(A) == L(B)` and
//! `Lm(A) == Lm(B)` come from one search each way).
//!
//! Before the statements run, the file is scanned for the uses of each
//! (by the normalised text of the expressions, which names one automaton
//! for the whole elaboration: a name is declared once, and elaboration is
//! deterministic). A value is kept only while a later statement will still
//! use it, and dropped at its last use: a formation's products have 10^6
//! states, and keeping every one to the end of the file would cost more
//! memory than computing it again costs time.

use super::Elaborator;
use crate::des::language::Inclusions;
use crate::des::multi::Joint;
use crate::des::{Automaton, DesError, Lang, Relation};
use crate::syntax::ast::{self, AutExprKind, AutomatonDef, CheckKind, Statement};
use std::collections::{HashMap, HashSet};
use std::hash::Hash;
use std::sync::Arc;

/// Values by key, each kept while uses of it are still to come.
pub(crate) struct Counted<K, T> {
    entries: HashMap<K, (usize, Option<T>)>,
}

impl<K, T> Default for Counted<K, T> {
    fn default() -> Self {
        Counted {
            entries: HashMap::new(),
        }
    }
}

impl<K: Hash + Eq, T: Clone> Counted<K, T> {
    /// One more use of `key` to come (the scan).
    fn expect(&mut self, key: K) {
        self.entries.entry(key).or_insert((0, None)).0 += 1;
    }

    /// A use of `key`: its value when it was computed before. The value is
    /// dropped when this was its last use.
    pub(crate) fn take(&mut self, key: &K) -> Option<T> {
        let (left, value) = self.entries.get_mut(key)?;
        *left = left.saturating_sub(1);
        if *left == 0 {
            self.entries.remove(key).and_then(|(_, v)| v)
        } else {
            value.clone()
        }
    }

    /// The value of `key`, just computed by a use ([`Counted::take`] came
    /// first): kept when more uses are to come.
    pub(crate) fn put(&mut self, key: K, value: &T) {
        if let Some((left, slot)) = self.entries.get_mut(&key)
            && *left > 0
        {
            *slot = Some(value.clone());
        }
    }
}

/// The elaboration's shared results (module header).
#[derive(Default)]
pub(crate) struct Memo {
    /// Compositions of declared automata only (`A || B || ...`, every term
    /// a name), by their text.
    pub products: Counted<String, Automaton>,
    /// Closed loops by (formation, supervisor as written).
    pub closed_loops: Counted<(String, String), Arc<Joint>>,
    /// The inclusions of A in B by (A, B) as written; small, kept to the end.
    pub inclusions: HashMap<(String, String), Inclusions>,
    /// The relations of A and B by (A, B) as written, likewise.
    pub relations: HashMap<(String, String), Relations>,
    /// The same on the symbolic engine, with the states its search visited.
    pub symbolic_relations: HashMap<(String, String), (crate::des::LanguageRelation, f64)>,
}

/// L(A) against L(B) and Lm(A) against Lm(B)
/// (`des::language::relations_with`).
pub(crate) struct Relations {
    pub generated: Result<Relation, DesError>,
    pub marked: Result<Relation, DesError>,
}

impl Relations {
    pub fn of(&self, kind: Lang) -> &Result<Relation, DesError> {
        match kind {
            Lang::Generated => &self.generated,
            Lang::Marked => &self.marked,
        }
    }
}

impl Elaborator {
    /// Counts the uses of every shared result in `statements` (module
    /// header).
    pub(super) fn scan_uses(&mut self, statements: &[Statement]) {
        // The supervisors declared as a formation's `modular(V)`: their
        // `reaches` runs on the modules, without a closed loop.
        let modular: HashSet<(&str, &str)> = statements
            .iter()
            .filter_map(|st| match st {
                Statement::Automaton(ast::AutomatonDecl {
                    name,
                    def:
                        AutomatonDef::Expr(ast::AutExpr {
                            kind: AutExprKind::Modular { formation: v, .. },
                            ..
                        }),
                    ..
                }) => Some((name.name.as_str(), v.name.as_str())),
                _ => None,
            })
            .collect();
        for st in statements {
            match st {
                Statement::Automaton(ast::AutomatonDecl {
                    def: AutomatonDef::Expr(e),
                    ..
                }) => self.scan_expr(e),
                Statement::Check(c) => match &c.kind {
                    // A check on the symbolic engine composes its operands on
                    // decision diagrams: it uses no product.
                    CheckKind::Language {
                        engine: Some(e), ..
                    } if e.name == "symbolic" => {}
                    CheckKind::Language { left, right, .. } => {
                        self.scan_expr(&left.1);
                        self.scan_expr(&right.1);
                    }
                    CheckKind::Property {
                        engine: Some(e), ..
                    } if e.name == "symbolic" => {}
                    CheckKind::Property { name, args, .. } => {
                        for a in args {
                            self.scan_expr(a);
                        }
                        if let [
                            s,
                            ast::AutExpr {
                                kind: AutExprKind::Ref(v),
                                ..
                            },
                        ] = args.as_slice()
                        {
                            let sn = self.expr_text(s);
                            let implicit = name.name == "reaches"
                                && modular.contains(&(sn.as_str(), v.name.as_str()));
                            if (name.name == "safe" || name.name == "reaches") && !implicit {
                                self.memo.closed_loops.expect((v.name.clone(), sn));
                            }
                        }
                    }
                },
                _ => {}
            }
        }
    }

    fn scan_expr(&mut self, e: &ast::AutExpr) {
        match &e.kind {
            AutExprKind::Parallel(terms) => {
                if let Some(key) = product_key(self, e) {
                    self.memo.products.expect(key);
                }
                for t in terms {
                    self.scan_expr(t);
                }
            }
            AutExprKind::Supcon { plant, spec, .. } => {
                self.scan_expr(plant);
                if let Some(b) = spec {
                    self.scan_expr(b);
                }
            }
            AutExprKind::Trim(a) | AutExprKind::Minimize(a) | AutExprKind::Forbid(a, _) => {
                self.scan_expr(a)
            }
            AutExprKind::Ref(_)
            | AutExprKind::Derive { .. }
            | AutExprKind::Quotient { .. }
            | AutExprKind::FormationSafe(_)
            | AutExprKind::Modular { .. } => {}
        }
    }
}

/// The key of a composition whose terms are all names, the only ones
/// shared: evaluating anything else may record something (an empty
/// synthesis) that a second evaluation must record again.
pub(super) fn product_key(el: &Elaborator, e: &ast::AutExpr) -> Option<String> {
    match &e.kind {
        AutExprKind::Parallel(terms)
            if terms.iter().all(|t| matches!(t.kind, AutExprKind::Ref(_))) =>
        {
            Some(el.expr_text(e))
        }
        _ => None,
    }
}
