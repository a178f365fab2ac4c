//! The engine of a synthesis in `.sct` (docs/language.md, "Engines"):
//! `supcon(G, H, engine = explicit|symbolic|auto)` and a formation's
//! monolithic supervisor `supcon(V, engine = ...)`, `auto` by the rule of
//! `crate::engine` (the explicit construction within
//! [`crate::engine::AUTO_LIMIT`] states, the symbolic engine past it).
//!
//! `supcon(G, H)` on the symbolic engine gives the explicit automaton of
//! its result (`symbolic::Supervisor::to_automaton`), so it is used as any
//! other. A formation's supervisor on the symbolic engine,
//! `supervisor S = supcon(V, engine = symbolic);`, is never made explicit:
//! neither the joint plant nor the closed loop is built. It is kept as a
//! [`SymbolicSupervisor`] (its states and the move rule's ranks as decision
//! diagrams, `formation::symbolic_team`), flown by team scenarios, and
//! checked symbolically by the checks written as for the explicit one:
//! `controllable(S, derive(V))`, `nonblocking(S || derive(V))`,
//! `safe(S, V)` and `reaches(S, V)`, with the explicit checks' sentences.

use std::collections::BTreeMap;
use std::sync::Arc;

use super::{Elaborator, Res};
use crate::des::{self, Automaton, DesError};
use crate::diagnostics::{Diagnostic, Span};
use crate::engine::Engine;
use crate::formation::SymbolicTeam;
use crate::formation::symbolic_team::Live;
use crate::symbolic::{Options, Problem, SymbolicError, System, Verification};
use crate::syntax::ast::{self, AutExpr, AutExprKind};

type Verdict = (bool, Option<des::Counterexample>, String);

/// A formation's monolithic supervisor synthesised on the symbolic engine.
#[derive(Clone)]
pub struct SymbolicSupervisor {
    pub name: String,
    /// The formation it supervises.
    pub formation: String,
    pub team: Arc<SymbolicTeam>,
    /// The synthesis as written.
    pub origin: String,
    pub span: Span,
}

impl std::fmt::Debug for SymbolicSupervisor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SymbolicSupervisor")
            .field("name", &self.name)
            .field("formation", &self.formation)
            .finish()
    }
}

/// What the elaboration keeps of a symbolic supervisor while it runs: the
/// live manager, for the checks (dropped with the elaborator).
pub(crate) struct LiveSupervisor {
    pub(super) live: Live,
    team: Arc<SymbolicTeam>,
    /// The closed loop's checks, computed by the first check that needs them.
    verification: Option<Verification>,
}

/// The elaborator's symbolic supervisors.
#[derive(Default)]
pub(crate) struct Symbolic {
    pub public: BTreeMap<String, SymbolicSupervisor>,
    pub(super) live: BTreeMap<String, LiveSupervisor>,
    /// Modular supervisors checked on the symbolic engine
    /// (`super::symbolic_modular`).
    pub(super) modular: BTreeMap<String, super::symbolic_modular::LiveModular>,
}

/// A count of states as text.
pub(super) fn count(n: f64) -> String {
    format!("{n:.0}")
}

impl Elaborator {
    /// The engine a synthesis or check names; the file's default (`auto`,
    /// or the command line's `--engine`) when it names none.
    pub(super) fn engine(&mut self, engine: Option<&ast::Ident>) -> Res<Engine> {
        let Some(id) = engine else {
            return Ok(self.default_engine);
        };
        match id.name.as_str() {
            "explicit" => Ok(Engine::Explicit),
            "symbolic" => Ok(Engine::Symbolic),
            "auto" => Ok(Engine::Auto),
            other => {
                let d = Diagnostic::error(format!("unknown engine `{other}`"))
                    .at(id.span.clone())
                    .with_label("expected `explicit`, `symbolic` or `auto`")
                    .with_hint("`auto` (the default) builds explicitly within 10^7 states and switches to the symbolic engine past that");
                self.error(d)
            }
        }
    }

    /// `supcon(G, H)` on the engine `engine` names.
    pub(super) fn supcon_expr(
        &mut self,
        e: &AutExpr,
        g: &Automaton,
        h: &Automaton,
        engine: Option<&ast::Ident>,
        result_name: &str,
    ) -> Res<Automaton> {
        let engine = self.engine(engine)?;
        let limits = self.limits();
        let explicit = crate::engine::explicit_or_cut(
            engine,
            &limits,
            |l| des::supcon_with(g, h, l),
            |e| matches!(e, DesError::StateLimit { .. }),
        );
        let (supervisor, empty_reason) = match explicit {
            Some(Ok(s)) => (s.supervisor, s.empty_reason),
            Some(Err(err)) => return self.des_failed(err, &e.span, "in this synthesis"),
            None => {
                let r =
                    System::new(&Problem::new(&[g], &[h]), Options::default()).and_then(|sys| {
                        let sup = sys.supcon()?;
                        Ok((
                            sup.to_automaton(limits.max_states)?,
                            sup.empty_reason.clone(),
                        ))
                    });
                match r {
                    Ok(x) => x,
                    Err(err) => return self.symbolic_failed(err, &e.span, "synthesis"),
                }
            }
        };
        if let Some(reason) = empty_reason {
            self.empty_results.push(super::EmptyResult {
                name: result_name.to_string(),
                synthesis: self.expr_text(e),
                reason,
                line: self.file.line_col(e.span.start).0,
            });
        }
        Ok(supervisor.named(result_name))
    }

    /// A failure of the symbolic engine in a `place` ("synthesis" or
    /// "check"): the explicit engine's located error when it is one of
    /// those (alphabets, limits), else the engine's own.
    pub(super) fn symbolic_failed<T>(
        &mut self,
        e: SymbolicError,
        span: &Span,
        place: &str,
    ) -> Res<T> {
        match e {
            SymbolicError::Des(d) => self.des_failed(d, span, &format!("in this {place}")),
            other => {
                let d = Diagnostic::error(other.to_string())
                    .at(span.clone())
                    .with_label(format!("in this {place} on the symbolic engine"));
                self.error(d)
            }
        }
    }

    /// The engine of a formation's monolithic synthesis, `auto` resolved:
    /// the joint plant's size is known in advance (`des::multi::check_bound`
    /// is exact on it), so the explicit construction's stop at the cut is
    /// decided before anything is built.
    fn formation_engine(
        &mut self,
        spec: &super::formation::FormationSpec,
        engine: Option<&ast::Ident>,
        span: &Span,
    ) -> Res<Engine> {
        // The default engine does not apply here: the engine decides what
        // the declared name is (an automaton, or decision diagrams).
        let engine = match engine {
            Some(_) => self.engine(engine)?,
            None => Engine::Auto,
        };
        let all: Vec<usize> = (0..spec.model.len()).collect();
        let comps = spec.model.joint_components(&all);
        let refs: Vec<&Automaton> = comps.iter().collect();
        let what = format!("the joint plant of `{}`", spec.name);
        match crate::engine::explicit_or_cut(
            engine,
            &self.limits(),
            |l| des::multi::check_bound(&refs, &what, l),
            |e| matches!(e, DesError::TooLarge { .. }),
        ) {
            None => Ok(Engine::Symbolic),
            Some(Ok(())) => Ok(Engine::Explicit),
            Some(Err(e)) => self.des_failed(e, span, "in this synthesis"),
        }
    }

    /// `supcon(V)` inside an expression: the explicit monolithic
    /// supervisor, supcon(derive(V), safe(V)). A symbolic one is only made
    /// by a declaration of its own ([`Elaborator::symbolic_decl`]).
    pub(super) fn formation_supcon_expr(
        &mut self,
        e: &AutExpr,
        id: &ast::Ident,
        engine: Option<&ast::Ident>,
        result_name: &str,
    ) -> Res<Automaton> {
        let spec = self.formation_spec_of(id)?;
        if self.formation_engine(&spec, engine, &e.span)? == Engine::Symbolic {
            let d = Diagnostic::error(
                "a formation's supervisor on the symbolic engine is declared by itself",
            )
            .at(e.span.clone())
            .with_label("synthesised on the symbolic engine here")
            .with_hint(format!(
                "declare it, `supervisor S = supcon({}, engine = symbolic);`, and use `S` in scenarios and checks; or write `engine = explicit`",
                id.name
            ));
            return self.error(d);
        }
        let g = self.formation_derive(id, None, &e.span)?;
        let h = self.formation_safe(id, &e.span)?;
        let r = des::supcon_with(&g, &h, &self.limits());
        match r {
            Ok(s) => {
                if let Some(reason) = s.empty_reason {
                    self.empty_results.push(super::EmptyResult {
                        name: result_name.to_string(),
                        synthesis: self.expr_text(e),
                        reason,
                        line: self.file.line_col(e.span.start).0,
                    });
                }
                Ok(s.supervisor.named(result_name))
            }
            Err(err) => self.des_failed(err, &e.span, "in this synthesis"),
        }
    }

    /// `supervisor S = supcon(V, engine = ...);` when the engine is (or
    /// `auto` chooses) the symbolic one: synthesises, ranks and declares
    /// `S`. `None` when the declaration is not one (it is elaborated as any
    /// other).
    pub(super) fn symbolic_decl(&mut self, decl: &ast::AutomatonDecl) -> Option<Res<()>> {
        let ast::AutomatonDef::Expr(e) = &decl.def else {
            return None;
        };
        let AutExprKind::Supcon {
            plant,
            spec: None,
            engine,
        } = &e.kind
        else {
            return None;
        };
        let AutExprKind::Ref(id) = &plant.kind else {
            return None;
        };
        if !self.is_formation(&id.name) {
            return None;
        }
        let spec = match self.formation_spec_of(id) {
            Ok(s) => s,
            Err(r) => return Some(Err(r)),
        };
        match self.formation_engine(&spec, engine.as_ref(), &e.span) {
            Ok(Engine::Symbolic) => {}
            Ok(_) => return None,
            Err(r) => return Some(Err(r)),
        }
        if let Some(kind) = decl.kind
            && kind != ast::AutomatonKind::Supervisor
        {
            let d = Diagnostic::error("a formation's symbolic supervisor is a supervisor")
                .at(decl.name.span.clone())
                .with_label("declared as another kind of automaton")
                .with_hint(format!(
                    "write `supervisor {} = supcon({}, ...);`",
                    decl.name.name, id.name
                ));
            return Some(self.error(d));
        }
        let r = Live::synthesise(&spec.model, Options::default()).and_then(|live| {
            let team = SymbolicTeam::new(&spec.model, &live)?;
            Ok((live, team))
        });
        let (live, team) = match r {
            Ok(x) => x,
            Err(err) => return Some(self.symbolic_failed(err, &e.span, "synthesis")),
        };
        let f = &team.figures;
        if let Some(reason) = &f.empty_reason {
            self.empty_results.push(super::EmptyResult {
                name: decl.name.name.clone(),
                synthesis: self.expr_text(e),
                reason: reason.clone(),
                line: self.file.line_col(e.span.start).0,
            });
        }
        self.notes.push(format!(
            "{} = supcon({}) [symbolic]: {} states (predicate {} states, {} fixpoint rounds, {} BDD nodes), {} admitted placements; move rule: {} rank layers over {} of the {} states after placement",
            decl.name.name,
            id.name,
            count(f.stats.supervisor_states),
            count(f.stats.predicate_states),
            f.stats.rounds,
            f.stats.supervisor_nodes,
            count(f.admitted),
            team.layers(),
            count(f.ranked),
            count(f.placed),
        ));
        let origin = self.file.text[e.span.start..e.span.end]
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ");
        let team = Arc::new(team);
        let name = decl.name.name.clone();
        self.symbolic.public.insert(
            name.clone(),
            SymbolicSupervisor {
                name: name.clone(),
                formation: spec.name.clone(),
                team: team.clone(),
                origin,
                span: decl.name.span.clone(),
            },
        );
        self.symbolic.live.insert(
            name,
            LiveSupervisor {
                live,
                team,
                verification: None,
            },
        );
        Some(Ok(()))
    }

    /// A use of a symbolic supervisor where an explicit automaton is
    /// needed: the one error.
    pub(super) fn symbolic_used_as_automaton(&mut self, id: &ast::Ident) -> Res<Automaton> {
        let s = &self.symbolic.public[&id.name];
        let d = Diagnostic::error(format!(
            "`{}` is synthesised on the symbolic engine: it has no explicit automaton",
            id.name
        ))
        .at(id.span.clone())
        .with_label("used as an automaton here")
        .with_secondary(s.span.clone(), "declared here")
        .with_hint(format!(
            "a symbolic supervisor drives team scenarios and takes the checks `controllable({0}, derive({1}))`, `nonblocking({0} || derive({1}))`, `safe({0}, {1})` and `reaches({0}, {1})`; `engine = explicit` makes it an automaton",
            id.name, s.formation
        ));
        self.error(d)
    }

    /// A check on a supervisor on the symbolic engine (monolithic or
    /// modular), or `None` when the check names none (it is elaborated as
    /// any other).
    pub(super) fn symbolic_check(
        &mut self,
        name: &ast::Ident,
        args: &[AutExpr],
    ) -> Option<Res<Verdict>> {
        let sid = super::symbolic_modular::first_ref(args.first()?)?;
        if self.symbolic.public.contains_key(&sid.name) {
            Some(self.symbolic_check_of(name, &sid, args))
        } else if self.symbolic.modular.contains_key(&sid.name) {
            Some(self.symbolic_modular_check_of(name, &sid, args))
        } else {
            None
        }
    }

    fn symbolic_check_of(
        &mut self,
        name: &ast::Ident,
        sid: &ast::Ident,
        args: &[AutExpr],
    ) -> Res<Verdict> {
        let formation = self.symbolic.public[&sid.name].formation.clone();
        let sn = sid.name.clone();
        let is_derive = |a: &AutExpr| super::symbolic_modular::is_derive_of(a, &formation);
        let is_formation =
            |a: &AutExpr| matches!(&a.kind, AutExprKind::Ref(id) if id.name == formation);
        let shape_ok = match (name.name.as_str(), args) {
            (
                "controllable",
                [
                    AutExpr {
                        kind: AutExprKind::Ref(_),
                        ..
                    },
                    g,
                ],
            ) => is_derive(g),
            (
                "nonblocking",
                [
                    AutExpr {
                        kind: AutExprKind::Parallel(t),
                        ..
                    },
                ],
            ) => {
                matches!(t.as_slice(), [_, g] if is_derive(g))
            }
            (
                "safe" | "reaches",
                [
                    AutExpr {
                        kind: AutExprKind::Ref(_),
                        ..
                    },
                    v,
                ],
            ) => is_formation(v),
            _ => false,
        };
        if !shape_ok {
            let d = Diagnostic::error(format!(
                "`{sn}` is a symbolic supervisor of `{formation}`: this check does not apply to it"
            ))
            .at(name.span.clone())
            .with_label("a check of the symbolic supervisor")
            .with_hint(format!(
                "its checks: `controllable({sn}, derive({formation}))`, `nonblocking({sn} || derive({formation}))`, `safe({sn}, {formation})`, `reaches({sn}, {formation})`"
            ));
            return self.error(d);
        }
        let spec = self
            .formations
            .specs
            .iter()
            .find(|s| s.name == formation)
            .cloned()
            .expect("a symbolic supervisor's formation is declared");
        let texts: Vec<String> = args.iter().map(|a| self.expr_text(a)).collect();
        if name.name == "reaches" {
            let team = self.symbolic.live[&sn].team.clone();
            return Ok(reaches_verdict(&spec, &sn, &team));
        }
        let live = self.symbolic.live.get_mut(&sn).expect("declared with it");
        if live.verification.is_none() {
            match live.live.supervisor().verify() {
                Ok(v) => live.verification = Some(v),
                Err(e) => return self.symbolic_failed(e, &name.span, "check"),
            }
        }
        let live = &self.symbolic.live[&sn];
        let v = live.verification.as_ref().expect("computed above");
        let ce = |which: &str| {
            v.counterexamples
                .iter()
                .find(|(n, _)| n == which)
                .map(|(_, c)| c.clone())
        };
        Ok(match name.name.as_str() {
            "controllable" => {
                controllable_verdict(v.controllable, ce("controllable"), &texts[0], &texts[1])
            }
            "nonblocking" => {
                let an = &texts[0];
                if v.nonblocking {
                    (
                        true,
                        None,
                        format!("every reachable state of `{an}` can reach a marked state"),
                    )
                } else {
                    let c = ce("nonblocking");
                    let st = c.as_ref().and_then(|c| c.state.clone());
                    (
                        false,
                        c,
                        format!(
                            "state `{}` is reachable but cannot reach a marked state",
                            st.unwrap_or_default()
                        ),
                    )
                }
            }
            _ => {
                // safe(S, V)
                let f = &live.team.figures;
                if v.safe {
                    let (safe_count, total) = spec.model.count_safe_placements();
                    let refused = safe_count as f64 - f.admitted;
                    let refused_text = if refused > 0.0 {
                        format!(
                            "; it refuses {} safe placement{}",
                            count(refused),
                            if refused == 1.0 { "" } else { "s" }
                        )
                    } else {
                        String::new()
                    };
                    (
                        true,
                        None,
                        format!(
                            "no reachable state of `{sn}` with `{formation}`'s plant ({} states) has two followers in conflicting regions, a follower within d_min = {} m of the leader or one leaving ring 1; it admits {} of the {safe_count} safe placements (of {total}){refused_text}",
                            count(f.stats.supervisor_states),
                            spec.model.formation.d_min,
                            count(f.admitted),
                        ),
                    )
                } else {
                    let c = ce("safe");
                    let st = c.as_ref().and_then(|c| c.state.clone());
                    (
                        false,
                        c,
                        format!(
                            "`{sn}` lets the team reach the unsafe state {}",
                            st.unwrap_or_default()
                        ),
                    )
                }
            }
        })
    }

    /// `controllable(H, G, engine = symbolic)`, `nonblocking(A, engine =
    /// symbolic)` and `nonconflicting(A, B, ..., engine = symbolic)` of
    /// automata: each operand of a composition elaborated alone and the
    /// composition encoded on decision diagrams (G's operands as plants,
    /// H's as requirements), so no product is built; the explicit checks'
    /// sentences.
    pub(super) fn symbolic_automata_check(
        &mut self,
        name: &ast::Ident,
        args: &[AutExpr],
    ) -> Res<Verdict> {
        match name.name.as_str() {
            "controllable" => self.arity(
                name,
                args,
                2,
                "`controllable(SPEC, PLANT, engine = symbolic)`",
            )?,
            "nonblocking" => self.arity(name, args, 1, "`nonblocking(A, engine = symbolic)`")?,
            _ if args.len() < 2 => {
                let d = Diagnostic::error("`nonconflicting` takes at least two automata")
                    .at(name.span.clone())
                    .with_label("expected `nonconflicting(A, B, ..., engine = symbolic)`");
                return self.error(d);
            }
            _ => {}
        }
        // The operands of each argument's composition.
        let mut groups: Vec<Vec<Automaton>> = Vec::new();
        for a in args {
            groups.push(self.operands_of(a)?);
        }
        let texts: Vec<String> = args.iter().map(|a| self.expr_text(a)).collect();
        let (plants, requirements): (Vec<&Automaton>, Vec<&Automaton>) = match name.name.as_str() {
            "controllable" => (groups[1].iter().collect(), groups[0].iter().collect()),
            _ => (groups.iter().flatten().collect(), Vec::new()),
        };
        let system = match System::new(&Problem::new(&plants, &requirements), Options::default()) {
            Ok(s) => s,
            Err(e) => return self.symbolic_failed(e, &name.span, "check"),
        };
        let r = match name.name.as_str() {
            "controllable" => system.is_controllable().map(|c| {
                let (hn, gn) = (&texts[0], &texts[1]);
                match &c.counterexample {
                    None => (
                        true,
                        None,
                        format!("L({hn}) is controllable with respect to L({gn})"),
                    ),
                    Some(ce) => (
                        false,
                        Some(ce.clone()),
                        format!(
                            "{} ({} offending (state, event) pair{})",
                            super::not_controllable_because(ce, gn, hn),
                            count(c.offending_pairs),
                            if c.offending_pairs == 1.0 { "" } else { "s" }
                        ),
                    ),
                }
            }),
            which => system.is_nonblocking().map(|nb| {
                let an = if which == "nonblocking" {
                    format!("`{}`", texts[0])
                } else {
                    format!("`{}`", texts.join(" || "))
                };
                let blocking = || {
                    format!(
                        "state `{}` of {an} is reachable but cannot reach a marked state ({} blocking state{})",
                        nb.counterexample
                            .as_ref()
                            .and_then(|c| c.state.clone())
                            .unwrap_or_default(),
                        count(nb.blocking_states),
                        if nb.blocking_states == 1.0 { "" } else { "s" }
                    )
                };
                match (which, nb.nonblocking) {
                    ("nonblocking", true) => (
                        true,
                        None,
                        format!("every reachable state of {an} can reach a marked state"),
                    ),
                    (_, true) => (
                        true,
                        None,
                        format!(
                            "{} are nonconflicting: every reachable state of {an} ({} states) can reach a state where all are marked",
                            texts.join(", "),
                            count(nb.reachable_states)
                        ),
                    ),
                    (_, false) => (false, nb.counterexample.clone(), blocking()),
                }
            }),
        };
        match r {
            Ok((passed, mut ce, mut detail)) => {
                // The state named as the explicit product names it.
                if let Some(c) = &mut ce
                    && let Some(n) = product_name(&system, &c.string)
                    && let Some(old) = c.state.replace(n.clone())
                {
                    detail = detail.replace(&format!("`{old}`"), &format!("`{n}`"));
                }
                Ok((passed, ce, detail))
            }
            Err(e) => self.symbolic_failed(e, &name.span, "check"),
        }
    }

    /// `auto` on a check of automata (`controllable`, `nonblocking`,
    /// `nonconflicting`, a language relation), by `crate::engine`'s rule:
    /// explicit while each composition of names among `exprs` stays within
    /// [`crate::engine::AUTO_LIMIT`] states, symbolic when one passes it
    /// (and the user's `--max-states` is above the cut: below it, the
    /// explicit engine's limit is the user's, and its error the answer).
    /// A composition that fits is kept for the explicit check
    /// (`super::memo`), so the probe costs nothing then. Only compositions
    /// of names are probed: any other term would be evaluated twice (and an
    /// empty synthesis inside recorded twice).
    pub(super) fn auto_goes_symbolic(&mut self, exprs: &[&AutExpr]) -> Res<bool> {
        let limits = self.limits();
        if limits.max_states <= crate::engine::AUTO_LIMIT {
            return Ok(false);
        }
        for e in exprs {
            let (AutExprKind::Parallel(terms), Some(key)) =
                (&e.kind, super::memo::product_key(self, e))
            else {
                continue;
            };
            // With the explicit composition's rule: a product kept here
            // skips it there.
            let parts = self.operands(terms, e)?;
            let bound: f64 = parts.iter().map(|a| a.num_states() as f64).product();
            if bound <= crate::engine::AUTO_LIMIT as f64 {
                continue;
            }
            let refs: Vec<&Automaton> = parts.iter().collect();
            let within = des::Limits {
                max_states: crate::engine::AUTO_LIMIT,
                ..limits
            };
            match des::parallel_all_with(&refs, &within) {
                Err(DesError::StateLimit { .. }) => return Ok(true),
                Ok(a) => self.memo.products.put(key, &a.named(self.expr_text(e))),
                // The explicit check reports it.
                Err(_) => {}
            }
        }
        Ok(false)
    }

    /// L and Lm of two automata expressions on the symbolic engine: each
    /// side's composition operands elaborated alone and compared by
    /// `symbolic::language::compare`, so neither product is built; once per
    /// pair of sides as written (`super::memo`). With the states the
    /// search visited.
    pub(super) fn symbolic_language_relation(
        &mut self,
        left: &AutExpr,
        right: &AutExpr,
        span: &Span,
    ) -> Res<(des::LanguageRelation, f64)> {
        let key = (self.expr_text(left), self.expr_text(right));
        if let Some(r) = self.memo.symbolic_relations.get(&key) {
            return Ok(r.clone());
        }
        let mut sides: Vec<Vec<Automaton>> = Vec::with_capacity(2);
        for e in [left, right] {
            sides.push(self.operands_of(e)?);
        }
        let a: Vec<&Automaton> = sides[0].iter().collect();
        let b: Vec<&Automaton> = sides[1].iter().collect();
        match crate::symbolic::language::compare(&a, &b, Options::default(), &self.limits()) {
            Ok(c) => {
                let r = (c.relation, c.searched_states);
                self.memo.symbolic_relations.insert(key, r.clone());
                Ok(r)
            }
            Err(e) => self.symbolic_failed(e, span, "check"),
        }
    }

    /// The operands of `e` if it is a composition (`Elaborator::operands`),
    /// else `e` itself, elaborated.
    fn operands_of(&mut self, e: &AutExpr) -> Res<Vec<Automaton>> {
        match &e.kind {
            AutExprKind::Parallel(terms) => self.operands(terms, e),
            _ => Ok(vec![self.aut_expr(e, None)?]),
        }
    }

    /// The formation `id` names (an error when it names none).
    fn formation_spec_of(&mut self, id: &ast::Ident) -> Res<Arc<super::formation::FormationSpec>> {
        self.formation_spec(id)
    }
}

/// `controllable(S, derive(V))` of a supervisor on the symbolic engine
/// (monolithic or modular), from its verdict and counterexample.
pub(super) fn controllable_verdict(
    holds: bool,
    ce: Option<des::Counterexample>,
    hn: &str,
    gn: &str,
) -> Verdict {
    if holds {
        return (
            true,
            None,
            format!("L({hn}) is controllable with respect to L({gn})"),
        );
    }
    let s = ce.as_ref().map(|c| des::show_string(&c.names()));
    (
        false,
        ce,
        format!(
            "after `{}`, the plant `{gn}` can take an uncontrollable event that `{hn}` forbids",
            s.unwrap_or_default()
        ),
    )
}

/// `reaches(S, V)` on the symbolic supervisor: every admitted placement has
/// a rank (module header of `formation::symbolic_team`: then every run
/// under the rule lowers the rank at each event and ends at the formation).
fn reaches_verdict(
    spec: &super::formation::FormationSpec,
    sn: &str,
    team: &SymbolicTeam,
) -> Verdict {
    let f = &team.figures;
    match &f.first_unranked {
        None => (
            true,
            None,
            format!(
                "from each of the {} placements `{sn}` admits, the team under sctc's move rule reaches its formation in at most {} events ({} of the {} joint states after placement ranked, the plant choosing the order of crossings)",
                count(f.admitted),
                f.longest,
                count(f.ranked),
                count(f.placed)
            ),
        ),
        Some(locals) => {
            let placement = spec
                .model
                .formation
                .followers
                .iter()
                .zip(locals)
                .enumerate()
                .map(|(k, (g, &s))| format!("{} in {}", g.name, spec.model.plants[k].state(s)))
                .collect::<Vec<_>>()
                .join(", ");
            (
                false,
                None,
                format!(
                    "the move rule fails from {} of the {} placements `{sn}` admits; first from {placement}: it has no rank, so no run under the rule need reach the formation",
                    count(f.unranked_admitted),
                    count(f.admitted)
                ),
            )
        }
    }
}

/// The state of `system` that `string` (ids of its alphabet) reaches,
/// named as `des::parallel` names a product's states: `(a, b, ...)`, or a
/// single component's own name.
fn product_name(system: &System, string: &[des::EventId]) -> Option<String> {
    let mut t = system.initial_tuple()?;
    for &e in string {
        t = system.successor(&t, e)?;
    }
    let names: Vec<String> = system
        .components()
        .iter()
        .zip(&t)
        .map(|((_, a), &x)| a.state_name(x))
        .collect();
    Some(match names.as_slice() {
        [one] => one.clone(),
        _ => format!("({})", names.join(", ")),
    })
}
