//! A formation's modular supervisor checked on the symbolic engine
//! (docs/language.md, "Engines"): `supervisor S = modular(V, engine =
//! symbolic);`, or `auto` past the explicit cut. Its modules are
//! synthesised and declared as for the explicit `modular(V)` (`S_A`,
//! `S_AB`, …, small automata a user can `show` and build writes), but
//! neither their product nor the closed loop with the joint plant is built:
//! the closed loop G ‖ Seq ‖ modules is encoded on decision diagrams, the
//! modules as feedback (`formation::symbolic::modular_problem`), and the
//! checks written as for the explicit one are computed there:
//! `controllable(S, derive(V))`, `nonconflicting(S, derive(V))` (or
//! `nonblocking(S || derive(V))`), `safe(S, V)`, and `L(S || derive(V)) ==
//! L(M || derive(V))` and `Lm(...)` against the formation's monolithic
//! supervisor `M` on the symbolic engine.

use std::collections::BTreeMap;

use super::symbolic::count;
use super::{Elaborator, Res};
use crate::des;
use crate::diagnostics::{Diagnostic, Span};
use crate::formation::symbolic as fsym;
use crate::symbolic::{
    Controllability, LoopRelation, Nonblocking, Options, Safety, SymbolicError, System,
};
use crate::syntax::ast::{self, AutExpr, AutExprKind, LangKind, Relation};

type Verdict = (bool, Option<des::Counterexample>, String);

/// What the elaboration keeps of a modular supervisor on the symbolic
/// engine: its formation, and the closed loop's encoding and answers,
/// each computed by the first check that needs it.
pub(crate) struct LiveModular {
    pub formation: String,
    pub span: Span,
    followers: usize,
    /// The formation's d_min, for the sentence of `safe`.
    d_min: f64,
    system: Option<System>,
    controllable: Option<Controllability>,
    nonblocking: Option<Nonblocking>,
    /// Safety, with the reachable states and the placements admitted.
    safety: Option<(Safety, f64, f64)>,
    /// L and Lm against a monolithic supervisor, by its name.
    relations: BTreeMap<String, LoopRelation>,
}

impl Elaborator {
    /// `supervisor S = modular(V, engine = ...);` when the engine is (or
    /// `auto` chooses) the symbolic one: the modules, declared; the closed
    /// loop left to the checks. `None` when the declaration is not one.
    pub(super) fn symbolic_modular_decl(&mut self, decl: &ast::AutomatonDecl) -> Option<Res<()>> {
        let ast::AutomatonDef::Expr(e) = &decl.def else {
            return None;
        };
        let AutExprKind::Modular { formation, engine } = &e.kind else {
            return None;
        };
        if !self.is_formation(&formation.name) {
            return None;
        }
        let spec = match self.formation_spec(formation) {
            Ok(s) => s,
            Err(r) => return Some(Err(r)),
        };
        // `auto` by the joint plant's size alone: the explicit modular
        // supervisor never builds the joint plant, so a `--max-states`
        // below it is no reason for the symbolic engine.
        let chosen = match engine {
            Some(_) => match self.engine(engine.as_ref()) {
                Ok(e) => e,
                Err(r) => return Some(Err(r)),
            },
            None => crate::engine::Engine::Auto,
        };
        let symbolic = match chosen {
            crate::engine::Engine::Symbolic => true,
            crate::engine::Engine::Explicit => false,
            crate::engine::Engine::Auto => {
                let all: Vec<usize> = (0..spec.model.len()).collect();
                let comps = spec.model.joint_components(&all);
                let refs: Vec<&des::Automaton> = comps.iter().collect();
                des::multi::product_bound(&refs)
                    .is_some_and(|b| b > crate::engine::AUTO_LIMIT as u128)
            }
        };
        // Only a supervisor is kept symbolically: another kind of automaton
        // is `auto`'s explicit product, as before; asked for by name, the
        // symbolic engine is one error.
        let kind = decl.kind.filter(|&k| k != ast::AutomatonKind::Supervisor);
        if !symbolic || (kind.is_some() && engine.is_none()) {
            return None;
        }
        if kind.is_some() {
            let d = Diagnostic::error("a formation's modular supervisor is a supervisor")
                .at(decl.name.span.clone())
                .with_label("declared as another kind of automaton")
                .with_hint(format!(
                    "write `supervisor {} = modular({}, ...);`",
                    decl.name.name, formation.name
                ));
            return Some(self.error(d));
        }
        let name = decl.name.name.clone();
        if let Err(r) = self.formation_modules(formation, Some(&name), &e.span) {
            return Some(Err(r));
        }
        if let Some(note) = self.notes.last_mut() {
            note.push_str(&format!(
                "; their closed loop with derive({}) is checked on the symbolic engine, never built",
                formation.name
            ));
        }
        self.symbolic.modular.insert(
            name,
            LiveModular {
                formation: spec.name.clone(),
                span: decl.name.span.clone(),
                followers: spec.model.len(),
                d_min: spec.model.formation.d_min,
                system: None,
                controllable: None,
                nonblocking: None,
                safety: None,
                relations: BTreeMap::new(),
            },
        );
        Some(Ok(()))
    }

    /// A use of a symbolic modular supervisor where an explicit automaton
    /// is needed: the one error.
    pub(super) fn symbolic_modular_used_as_automaton(
        &mut self,
        id: &ast::Ident,
    ) -> Res<des::Automaton> {
        let m = &self.symbolic.modular[&id.name];
        let d = Diagnostic::error(format!(
            "`{}` is checked on the symbolic engine: its modules' product is never built",
            id.name
        ))
        .at(id.span.clone())
        .with_label("used as an automaton here")
        .with_secondary(m.span.clone(), "declared here")
        .with_hint(format!(
            "it takes the checks `controllable({0}, derive({1}))`, `nonconflicting({0}, derive({1}))`, `safe({0}, {1})` and `L({0} || derive({1})) == L(S || derive({1}))` with `S = supcon({1}, engine = symbolic)`; its modules `{0}_...` are automata; `engine = explicit` builds it",
            id.name, m.formation
        ));
        self.error(d)
    }

    /// The encoded closed loop of `sn`, made once.
    fn modular_system(&mut self, sn: &str, span: &Span) -> Res<()> {
        if self.symbolic.modular[sn].system.is_some() {
            return Ok(());
        }
        let formation = self.symbolic.modular[sn].formation.clone();
        let spec = self
            .formations
            .specs
            .iter()
            .find(|s| s.name == formation)
            .cloned()
            .expect("a modular supervisor's formation is declared");
        let modules = match spec.modules() {
            Ok(m) => m,
            Err(e) => {
                let d = Diagnostic::error(e.to_string())
                    .at(span.clone())
                    .with_label("in this check");
                return self.error(d);
            }
        };
        let (problem, _) = fsym::modular_problem(&spec.model, modules);
        match System::new(&problem, Options::default()) {
            Ok(sys) => {
                self.symbolic.modular.get_mut(sn).expect("declared").system = Some(sys);
                Ok(())
            }
            Err(e) => self.symbolic_failed(e, span, "check"),
        }
    }

    /// A property check on the symbolic modular supervisor `sid`.
    pub(super) fn symbolic_modular_check_of(
        &mut self,
        name: &ast::Ident,
        sid: &ast::Ident,
        args: &[AutExpr],
    ) -> Res<Verdict> {
        let sn = sid.name.clone();
        let formation = self.symbolic.modular[&sn].formation.clone();
        let is_derive = |a: &AutExpr| is_derive_of(a, &formation);
        let is_ref = |a: &AutExpr| matches!(&a.kind, AutExprKind::Ref(_));
        let which = match (name.name.as_str(), args) {
            ("controllable", [s, g]) if is_ref(s) && is_derive(g) => "controllable",
            ("nonconflicting", [s, g]) if is_ref(s) && is_derive(g) => "nonconflicting",
            (
                "nonblocking",
                [
                    AutExpr {
                        kind: AutExprKind::Parallel(t),
                        ..
                    },
                ],
            ) if matches!(t.as_slice(), [s, g] if is_ref(s) && is_derive(g)) => "nonconflicting",
            ("safe", [s, v])
                if is_ref(s) && matches!(&v.kind, AutExprKind::Ref(id) if id.name == formation) =>
            {
                "safe"
            }
            _ => {
                let d = Diagnostic::error(format!(
                    "`{sn}` is a modular supervisor of `{formation}` checked on the symbolic engine: this check does not apply to it"
                ))
                .at(name.span.clone())
                .with_label("a check of the symbolic modular supervisor")
                .with_hint(format!(
                    "its checks: `controllable({sn}, derive({formation}))`, `nonconflicting({sn}, derive({formation}))`, `safe({sn}, {formation})`, and `L({sn} || derive({formation})) == L(S || derive({formation}))` (and `Lm`) against the monolithic `S = supcon({formation}, engine = symbolic)`"
                ));
                return self.error(d);
            }
        };
        self.modular_system(&sn, &name.span)?;
        let texts: Vec<String> = args.iter().map(|a| self.expr_text(a)).collect();
        let LiveModular {
            followers,
            d_min,
            system,
            controllable,
            nonblocking,
            safety,
            ..
        } = self.symbolic.modular.get_mut(&sn).expect("declared");
        let sys = system.as_ref().expect("encoded above");
        let r: Result<Verdict, SymbolicError> = (|| {
            Ok(match which {
                "controllable" => {
                    if controllable.is_none() {
                        *controllable = Some(sys.is_controllable()?);
                    }
                    let c = controllable.as_ref().expect("computed");
                    super::symbolic::controllable_verdict(
                        c.controllable,
                        c.counterexample.clone(),
                        &texts[0],
                        &texts[1],
                    )
                }
                "nonconflicting" => {
                    if nonblocking.is_none() {
                        *nonblocking = Some(sys.is_nonblocking()?);
                    }
                    let nb = nonblocking.as_ref().expect("computed");
                    let both = format!("{sn} || derive({formation})");
                    if nb.nonblocking {
                        (
                            true,
                            None,
                            format!(
                                "the modules of `{sn}` and derive({formation}) are nonconflicting: every reachable state of {both} ({} states) can reach a state where all are marked",
                                count(nb.reachable_states)
                            ),
                        )
                    } else {
                        let ce = nb.counterexample.clone();
                        let st = ce.as_ref().and_then(|c| c.state.clone());
                        (
                            false,
                            ce,
                            format!(
                                "the modules of `{sn}` and derive({formation}) conflict: state `{}` of {both} is reachable but cannot reach a state where all are marked ({} blocking states)",
                                st.unwrap_or_default(),
                                count(nb.blocking_states)
                            ),
                        )
                    }
                }
                _ => {
                    if safety.is_none() {
                        let safe = sys.is_safe()?;
                        let reach = sys.reachable_set()?;
                        let admitted = sys.count(&sys.forward_layer(&reach, *followers)?);
                        *safety = Some((safe, sys.count(&reach), admitted));
                    }
                    let (s, states, admitted) = safety.as_ref().expect("computed");
                    if s.safe {
                        (
                            true,
                            None,
                            format!(
                                "no reachable state of `{sn}` with `{formation}`'s plant ({} states) has two followers in conflicting regions, a follower within d_min = {d_min} m of the leader or one leaving ring 1; it admits {} placements",
                                count(*states),
                                count(*admitted)
                            ),
                        )
                    } else {
                        let ce = s.counterexample.clone();
                        let st = ce.as_ref().and_then(|c| c.state.clone());
                        (
                            false,
                            ce,
                            format!(
                                "`{sn}` lets the team reach the unsafe state {}",
                                st.unwrap_or_default()
                            ),
                        )
                    }
                }
            })
        })();
        match r {
            Ok(v) => Ok(v),
            Err(e) => self.symbolic_failed(e, &name.span, "check"),
        }
    }

    /// A language check with a symbolic supervisor on either side, or
    /// `None` when it names none: only the modular closed loop against the
    /// monolithic one, `L(S_mod || derive(V)) == L(S || derive(V))` (either
    /// side first, `L` or `Lm`).
    pub(super) fn symbolic_language_check(
        &mut self,
        left: &(LangKind, AutExpr),
        relation: Relation,
        right: &(LangKind, AutExpr),
    ) -> Option<Res<Verdict>> {
        let l = first_ref(&left.1);
        let r = first_ref(&right.1);
        let symbolic = |id: &Option<ast::Ident>| {
            id.as_ref().is_some_and(|id| {
                self.symbolic.modular.contains_key(&id.name)
                    || self.symbolic.public.contains_key(&id.name)
            })
        };
        if !symbolic(&l) && !symbolic(&r) {
            return None;
        }
        Some(self.symbolic_language_check_of(left, relation, right))
    }

    fn symbolic_language_check_of(
        &mut self,
        left: &(LangKind, AutExpr),
        relation: Relation,
        right: &(LangKind, AutExpr),
    ) -> Res<Verdict> {
        let span = Span::new(&self.file, left.1.span.start, right.1.span.end);
        // (modular, monolithic) names, when the shape is right.
        let shape = || -> Option<(String, String)> {
            let side = |e: &AutExpr| -> Option<(String, String)> {
                let AutExprKind::Parallel(t) = &e.kind else {
                    return None;
                };
                let [s, g] = t.as_slice() else { return None };
                let AutExprKind::Ref(id) = &s.kind else {
                    return None;
                };
                let AutExprKind::Derive {
                    partition,
                    leader: None,
                } = &g.kind
                else {
                    return None;
                };
                Some((id.name.clone(), partition.name.clone()))
            };
            let (a, fa) = side(&left.1)?;
            let (b, fb) = side(&right.1)?;
            if left.0 != right.0 || relation != Relation::Equal || fa != fb {
                return None;
            }
            let modular_of = |n: &str| {
                self.symbolic
                    .modular
                    .get(n)
                    .is_some_and(|m| m.formation == fa)
            };
            let mono_of = |n: &str| {
                self.symbolic
                    .public
                    .get(n)
                    .is_some_and(|m| m.formation == fa)
            };
            if modular_of(&a) && mono_of(&b) {
                Some((a, b))
            } else if modular_of(&b) && mono_of(&a) {
                Some((b, a))
            } else {
                None
            }
        };
        let Some((md, mono)) = shape() else {
            let d = Diagnostic::error(
                "a language check on symbolic supervisors compares a formation's modular closed loop with its monolithic one",
            )
            .at(span)
            .with_label("not that comparison")
            .with_hint(
                "write `L(S_mod || derive(V)) == L(S || derive(V))` (or `Lm`), with `S_mod = modular(V, engine = symbolic)` and `S = supcon(V, engine = symbolic)`",
            );
            return self.error(d);
        };
        self.modular_system(&md, &span)?;
        if !self.symbolic.modular[&md].relations.contains_key(&mono) {
            let live = &self.symbolic.live[&mono];
            let sup = live.live.supervisor();
            let sys = self.symbolic.modular[&md]
                .system
                .as_ref()
                .expect("encoded above");
            match fsym::compare_with_monolithic(sys, &sup) {
                Ok(r) => {
                    self.symbolic
                        .modular
                        .get_mut(&md)
                        .expect("declared")
                        .relations
                        .insert(mono.clone(), r);
                }
                Err(e) => return self.symbolic_failed(e, &span, "check"),
            }
        }
        let r = &self.symbolic.modular[&md].relations[&mono];
        let (an, bn) = (self.expr_text(&left.1), self.expr_text(&right.1));
        let lname = match left.0 {
            LangKind::Generated => "L",
            LangKind::Marked => "Lm",
        };
        let equal = match left.0 {
            LangKind::Generated => r.generated_equal,
            LangKind::Marked => r.marked_equal,
        };
        if equal {
            return Ok((
                true,
                None,
                format!(
                    "{lname}({an}) = {lname}({bn}) ({} states reached by both)",
                    count(r.joint_states)
                ),
            ));
        }
        // The counterexample is of the first difference: of L when L
        // differs, else of the marking.
        let ce = (left.0 == LangKind::Generated || r.generated_equal)
            .then(|| r.counterexample.clone())
            .flatten();
        let detail = match (&ce, left.0) {
            (Some(c), LangKind::Generated) => format!(
                "after `{}`, one of {lname}({an}) and {lname}({bn}) continues with `{}` and the other does not",
                des::show_string(&c.names()),
                c.uncontrollable_name().unwrap_or_default()
            ),
            (Some(c), LangKind::Marked) => format!(
                "the string `{}` is in one of {lname}({an}) and {lname}({bn}) only: they generate it, one marks it",
                des::show_string(&c.names())
            ),
            (None, _) => format!(
                "{lname}({an}) ≠ {lname}({bn}): their trim parts differ (L differs too: the check of L gives the string)"
            ),
        };
        Ok((false, ce, detail))
    }
}

/// `derive(V)` of the formation `formation`, without a leader.
pub(super) fn is_derive_of(a: &AutExpr, formation: &str) -> bool {
    matches!(&a.kind, AutExprKind::Derive { partition, leader: None } if partition.name == formation)
}

/// The name a check's argument starts with: `S` in `S` and `S || G`.
pub(super) fn first_ref(a: &AutExpr) -> Option<ast::Ident> {
    match &a.kind {
        AutExprKind::Ref(id) => Some(id.clone()),
        AutExprKind::Parallel(t) => match t.first().map(|x| &x.kind) {
            Some(AutExprKind::Ref(id)) => Some(id.clone()),
            _ => None,
        },
        _ => None,
    }
}
