//! The `check` statements: controllability, nonblocking, determinism,
//! language inclusion and equality, and collision freedom with a leader.
//! Each check becomes a [`CheckOutcome`] with a counterexample when it
//! fails (event ids with the alphabet they index, [`des::Counterexample`],
//! rendered only by the emitters); malformed checks (wrong arguments) are
//! diagnostics.

use super::{CheckOutcome, Elaborator, Res, hybrid_bridge};
use crate::des::{self, Lang};
use crate::diagnostics::Diagnostic;
use crate::syntax::ast::{self, AutExprKind, CheckKind, LangKind, Relation};

/// A check's verdict, counterexample and one-sentence detail.
type Verdict = (bool, Option<des::Counterexample>, String);

/// A string of events for reports: space-separated, `ε` when empty.
pub use crate::des::show_string;

/// Why a specification is not controllable, in one sentence: the one
/// wording of `check controllable(H, G)` and `sctc controllable`.
pub fn not_controllable_because(ce: &des::Counterexample, plant: &str, spec: &str) -> String {
    format!(
        "after `{}`, the plant `{plant}` can take the uncontrollable event `{}` but `{spec}` forbids it",
        show_string(&ce.names()),
        ce.uncontrollable_name().unwrap_or_default()
    )
}

/// The checks that take `engine = E`.
const ENGINE_CHECKS: &[&str] = &["controllable", "nonblocking", "nonconflicting"];

const PROPERTIES: &str = "controllable(H, G), nonblocking(A), deterministic(A), empty(A), collision_free(S, leader = L), safe(S, V), reaches(S, V), nonconflicting(A, B, ...)";

impl Elaborator {
    pub(super) fn check(&mut self, c: &ast::CheckDecl) -> Res<()> {
        let line = self.file.line_col(c.span.start).0;
        let (passed, counterexample, detail) = match &c.kind {
            CheckKind::Language {
                left,
                relation,
                right,
                engine,
            } => self.language_check(left, *relation, right, engine.as_ref())?,
            CheckKind::Property {
                name,
                args,
                leader,
                engine,
            } => self.property_check(name, args, leader.as_ref(), engine.as_ref(), c)?,
        };
        // The automaton a passing `controllable(H, G)` shows controllable,
        // when H is a name: a scenario may then run H as its supervisor.
        let shown_controllable = match &c.kind {
            CheckKind::Property { name, args, .. } if passed && name.name == "controllable" => {
                match args.first().map(|a| &a.kind) {
                    Some(AutExprKind::Ref(id)) => self.automaton_index(&id.name),
                    _ => None,
                }
            }
            _ => None,
        };
        self.checks.push(CheckOutcome {
            name: c.text.clone(),
            passed,
            counterexample,
            detail,
            line,
            shown_controllable,
        });
        Ok(())
    }

    fn language_check(
        &mut self,
        left: &(LangKind, ast::AutExpr),
        relation: Relation,
        right: &(LangKind, ast::AutExpr),
        engine: Option<&ast::Ident>,
    ) -> Res<Verdict> {
        if left.0 != right.0 {
            let d =
                Diagnostic::error("a language relation must compare languages of the same kind")
                    .at(right.1.span.clone())
                    .with_label("this side is the other kind")
                    .with_hint("compare `L(A)` with `L(B)`, or `Lm(A)` with `Lm(B)`");
            return self.error(d);
        }
        let named = match engine {
            Some(e) => Some(self.engine(Some(e))?),
            None => None,
        };
        if let Some(v) = self.symbolic_language_check(left, relation, right) {
            if let (Some(crate::engine::Engine::Explicit), Some(e)) = (named, engine) {
                return self.explicit_on_symbolic_supervisor(e);
            }
            return v;
        }
        let engine = match named {
            Some(e) => e,
            None => self.engine(None)?,
        };
        let (kind, lname) = match left.0 {
            LangKind::Generated => (Lang::Generated, "L"),
            LangKind::Marked => (Lang::Marked, "Lm"),
        };
        let an = self.expr_text(&left.1);
        let bn = self.expr_text(&right.1);
        let in_a_only = |w: des::Counterexample| {
            (
                false,
                Some(w),
                format!("this string is in {lname}({an}) but not in {lname}({bn})"),
            )
        };
        // The verdict of `==`, or of `<=` from both directions.
        let of_relation = |r: des::Relation| match (r, relation) {
            (des::Relation::Equal, Relation::Equal) => {
                (true, None, format!("{lname}({an}) = {lname}({bn})"))
            }
            (des::Relation::Equal | des::Relation::Subset { .. }, Relation::Included) => {
                (true, None, format!("{lname}({an}) ⊆ {lname}({bn})"))
            }
            (
                des::Relation::Superset { witness: w }
                | des::Relation::Incomparable { only_in_a: w, .. },
                _,
            ) => in_a_only(w),
            (des::Relation::Subset { witness: w }, Relation::Equal) => (
                false,
                Some(w),
                format!(
                    "{lname}({an}) ⊂ {lname}({bn}): this string is in {lname}({bn}) but not in {lname}({an})"
                ),
            ),
        };
        let span = crate::diagnostics::Span::new(&self.file, left.1.span.start, right.1.span.end);
        let symbolic = engine == crate::engine::Engine::Symbolic
            || (engine == crate::engine::Engine::Auto
                && self.auto_goes_symbolic(&[&left.1, &right.1])?);
        if symbolic {
            let (r, searched) = self.symbolic_language_relation(&left.1, &right.1, &span)?;
            let (passed, w, detail) = of_relation(match kind {
                Lang::Generated => r.generated,
                Lang::Marked => r.marked,
            });
            // Which engine decided it, since its sentence is the explicit one.
            let detail = format!(
                "{detail} (on decision diagrams: {} states searched)",
                super::symbolic::count(searched)
            );
            return Ok((passed, w, detail));
        }
        let a = self.aut_expr(&left.1, None);
        let b = self.aut_expr(&right.1, None);
        let (a, b) = (a?, b?);
        match relation {
            Relation::Included => Ok(match self.inclusions(&an, &a, &bn, &b).of(kind).clone() {
                Ok(None) => (true, None, format!("{lname}({an}) ⊆ {lname}({bn})")),
                Ok(Some(w)) => in_a_only(w),
                Err(e) => return self.des_failed(e, &span, "in this check"),
            }),
            Relation::Equal => match self.relations(&an, &a, &bn, &b).of(kind).clone() {
                Err(e) => self.des_failed(e, &span, "in this check"),
                Ok(r) => Ok(of_relation(r)),
            },
        }
    }

    /// Both inclusions (L and Lm) of `a`, written `an`, in `b`, written
    /// `bn`, from one search, once per elaboration: `L(A) == L(B)` and
    /// `Lm(A) == Lm(B)` share them (`super::memo`).
    fn inclusions(
        &mut self,
        an: &str,
        a: &des::Automaton,
        bn: &str,
        b: &des::Automaton,
    ) -> &des::language::Inclusions {
        let key = (an.to_string(), bn.to_string());
        let limits = self.limits();
        self.memo
            .inclusions
            .entry(key)
            .or_insert_with(|| des::language::inclusions_with(a, b, &limits))
    }

    /// Both relations (L and Lm) of `a`, written `an`, and `b`, written
    /// `bn`, from one search each way, once per elaboration: `L(A) == L(B)`
    /// and `Lm(A) == Lm(B)` share them (`super::memo`).
    fn relations(
        &mut self,
        an: &str,
        a: &des::Automaton,
        bn: &str,
        b: &des::Automaton,
    ) -> &super::memo::Relations {
        let key = (an.to_string(), bn.to_string());
        let limits = self.limits();
        self.memo.relations.entry(key).or_insert_with(|| {
            let (generated, marked) = des::language::relations_with(a, b, &limits);
            super::memo::Relations { generated, marked }
        })
    }

    pub(super) fn arity(
        &mut self,
        name: &ast::Ident,
        args: &[ast::AutExpr],
        n: usize,
        usage: &str,
    ) -> Res<()> {
        if args.len() == n {
            return Ok(());
        }
        let d = Diagnostic::error(format!(
            "`{}` takes {n} automaton argument{}, but {} were given",
            name.name,
            if n == 1 { "" } else { "s" },
            args.len()
        ))
        .at(name.span.clone())
        .with_label(format!("expected {usage}"));
        self.error(d)
    }

    /// `engine = explicit` on a check of a supervisor that has no explicit
    /// automaton.
    fn explicit_on_symbolic_supervisor<T>(&mut self, at: &ast::Ident) -> Res<T> {
        let d = Diagnostic::error("this check is of a supervisor on the symbolic engine")
            .at(at.span.clone())
            .with_label("computed on decision diagrams")
            .with_hint("write `engine = symbolic`, or no engine");
        self.error(d)
    }

    /// A check's `engine = E`: only on the checks that have two engines.
    fn check_engine(&mut self, name: &ast::Ident, e: &ast::Ident) -> Res<crate::engine::Engine> {
        if !ENGINE_CHECKS.contains(&name.name.as_str()) {
            let d = Diagnostic::error(format!("`{}` has one engine", name.name))
                .at(e.span.clone())
                .with_label("no engine to choose here")
                .with_hint(
                    "`engine = ...` applies to `controllable`, `nonblocking` and `nonconflicting`",
                );
            return self.error(d);
        }
        self.engine(Some(e))
    }

    fn property_check(
        &mut self,
        name: &ast::Ident,
        args: &[ast::AutExpr],
        leader: Option<&ast::Ident>,
        engine: Option<&ast::Ident>,
        c: &ast::CheckDecl,
    ) -> Res<Verdict> {
        if leader.is_some() && name.name != "collision_free" {
            let d = Diagnostic::error(format!("`{}` takes no leader", name.name))
                .at(c.span.clone())
                .with_label("`leader = ...` only applies to `collision_free`");
            return self.error(d);
        }
        let engine = match engine {
            Some(e) => Some(self.check_engine(name, e)?),
            None => None,
        };
        if let Some(v) = self.symbolic_check(name, args) {
            if engine == Some(crate::engine::Engine::Explicit) {
                return self.explicit_on_symbolic_supervisor(name);
            }
            return v;
        }
        let engine = match engine {
            Some(e) => e,
            None if ENGINE_CHECKS.contains(&name.name.as_str()) => self.engine(None)?,
            None => crate::engine::Engine::Auto,
        };
        let engine_check = ENGINE_CHECKS.contains(&name.name.as_str());
        if engine == crate::engine::Engine::Symbolic
            || (engine_check
                && engine == crate::engine::Engine::Auto
                && self.auto_goes_symbolic(&args.iter().collect::<Vec<_>>())?)
        {
            return self.symbolic_automata_check(name, args);
        }
        match name.name.as_str() {
            "controllable" => {
                self.arity(name, args, 2, "`controllable(SPEC, PLANT)`")?;
                let h = self.aut_expr(&args[0], None);
                let g = self.aut_expr(&args[1], None);
                let (h, g) = (h?, g?);
                self.spec_events_in_plant(&h, &args[0], &g, &args[1])?;
                let hn = self.expr_text(&args[0]);
                let gn = self.expr_text(&args[1]);
                match des::is_controllable_with(&g, &h, &self.limits()) {
                    Ok(r) if r.controllable => Ok((
                        true,
                        None,
                        format!("L({hn}) is controllable with respect to L({gn})"),
                    )),
                    Ok(r) => {
                        let (cx, detail) = match &r.counterexample {
                            Some(ce) => (
                                Some(ce.clone()),
                                format!(
                                    "{} ({} offending state pair{})",
                                    not_controllable_because(ce, &gn, &hn),
                                    r.offenders.len(),
                                    if r.offenders.len() == 1 { "" } else { "s" }
                                ),
                            ),
                            None => (None, "not controllable".to_string()),
                        };
                        Ok((false, cx, detail))
                    }
                    Err(e) => self.des_failed(e, &c.span, "in this check"),
                }
            }
            "nonblocking" => {
                self.arity(name, args, 1, "`nonblocking(A)`")?;
                let a = self.aut_expr(&args[0], None)?;
                let an = self.expr_text(&args[0]);
                let r = des::is_nonblocking(&a);
                if r.nonblocking {
                    Ok((
                        true,
                        None,
                        format!("every reachable state of `{an}` can reach a marked state"),
                    ))
                } else {
                    Ok((
                        false,
                        r.counterexample.clone(),
                        format!(
                            "state `{}` is reachable but cannot reach a marked state ({} blocking state{})",
                            r.counterexample.and_then(|c| c.state).unwrap_or_default(),
                            r.blocking_states,
                            if r.blocking_states == 1 { "" } else { "s" }
                        ),
                    ))
                }
            }
            "deterministic" => {
                self.arity(name, args, 1, "`deterministic(A)`")?;
                let a = self.aut_expr(&args[0], None)?;
                let an = self.expr_text(&args[0]);
                if let Some((x, e)) = a.first_nondeterminism() {
                    Ok((
                        false,
                        None,
                        format!(
                            "state `{}` of `{an}` has several `{}` transitions",
                            a.state_name(x),
                            a.alphabet().name(e)
                        ),
                    ))
                } else if a.initial().len() > 1 {
                    Ok((
                        false,
                        None,
                        format!("`{an}` has {} initial states", a.initial().len()),
                    ))
                } else {
                    Ok((true, None, format!("`{an}` is deterministic")))
                }
            }
            "empty" => {
                self.arity(name, args, 1, "`empty(A)`")?;
                let an = self.expr_text(&args[0]);
                // Recorded before the automaton is evaluated, so that the
                // synthesis inside `empty(supcon(G, H))` is expected too.
                self.expected_empty.insert(an.clone());
                let a = self.aut_expr(&args[0], None)?;
                let empty = des::trim(&a).num_states() == 0;
                Ok(if empty {
                    (true, None, format!("`{an}` has an empty marked language"))
                } else {
                    let tree = des::reach::BfsTree::new(&a);
                    let w = tree
                        .order
                        .iter()
                        .find(|&&x| a.is_marked(x))
                        .map(|&x| des::Counterexample::of(&a, tree.events_to(x)));
                    (
                        false,
                        w,
                        format!("`{an}` accepts this string, so its marked language is not empty"),
                    )
                })
            }
            "safe" | "reaches" | "nonconflicting" => self.formation_check(name, args),
            "collision_free" => {
                self.arity(name, args, 1, "`collision_free(SUPERVISOR, leader = L)`")?;
                let s = self.aut_expr(&args[0], None)?;
                let region = self.leader_region(leader)?;
                let certified = self.certified(&c.span)?;
                let r = hybrid_bridge::collision_free(&certified, &s, region);
                let v = self.lift(r.map_err(|d| d.at(c.span.clone())))?;
                Ok(v)
            }
            other => {
                let d = Diagnostic::error(format!("unknown property `{other}`"))
                    .at(name.span.clone())
                    .with_label("not a property sctc can check")
                    .with_hint(format!("properties: {PROPERTIES}"));
                self.error(d)
            }
        }
    }
}
