//! Automata of the model: explicit automata (families expanded, names
//! resolved, determinism and initial states checked) and automaton
//! expressions (references, `||`, `supcon`, `trim`, `minimize`, and the
//! hybrid-layer forms `derive` and `quotient`).

use super::expr::{self, Env};
use super::{Elaborator, Res, hybrid_bridge};
use crate::des::{self, Automaton, AutomatonBuilder, StateId};
use crate::diagnostics::{Diagnostic, Span};
use crate::syntax::ast::{self, AutExpr, AutExprKind, AutStmt, AutomatonDef, Binding, Name};
// Fx hashing for the per-member tables of a body: a family of 10⁵ members
// hashes every name several times, and these keys are not attacker-chosen.
use rustc_hash::FxHashMap;
use std::collections::HashMap;

/// How many loop iterations one automaton body (all its loops together)
/// or one event declaration may run; a typo such as `1..100000000` then
/// fails fast instead of hanging.
pub(crate) const EXPANSION_LIMIT: usize = 1_000_000;

/// What is left of the loop iterations of one automaton body or event
/// declaration ([`EXPANSION_LIMIT`] in all), and what to call it in a
/// message.
pub(crate) struct Expansion {
    pub left: usize,
    /// `automaton `G``, or `this event declaration`.
    pub scope: String,
}

impl Expansion {
    pub(crate) fn new(scope: String) -> Self {
        Expansion {
            left: EXPANSION_LIMIT,
            scope,
        }
    }

    fn used(&self) -> usize {
        EXPANSION_LIMIT - self.left
    }

    /// The error for loops that would run `more` times with what is left.
    fn too_many(&self, more: u128) -> Diagnostic {
        let used = self.used();
        let scope = &self.scope;
        let message = if used == 0 {
            format!(
                "these loops would run {more} times; sctc runs at most {EXPANSION_LIMIT} loop iterations in {scope}"
            )
        } else {
            format!(
                "these loops would run {more} times after the {used} iterations of the loops before them in {scope}: {} in all, and sctc runs at most {EXPANSION_LIMIT} loop iterations in one automaton or event declaration",
                more.saturating_add(used as u128)
            )
        };
        Diagnostic::error(message)
            .with_label(format!("{more} iterations"))
            .with_hint("check the loop ranges; a family this large is usually a typo in a bound")
    }
}

/// Runs `f` once per assignment of the loop variables in `bindings`
/// (outermost first, each range inclusive), counting the iterations
/// against `budget`.
pub(crate) fn for_each_binding(
    bindings: &[Binding],
    env: &mut Env,
    budget: &mut Expansion,
    f: &mut dyn FnMut(&Env) -> Result<(), Diagnostic>,
) -> Result<(), Diagnostic> {
    // Reject a family that is too large before expanding any of it: the
    // product of the range sizes that are known here (a range whose bounds
    // use a loop variable is only known inside its loop), with the caret on
    // the range at which the product passes what is left of the budget.
    let mut members: u128 = 1;
    for b in bindings {
        let (Ok(lo), Ok(hi)) = (
            expr::eval_int(&b.range.lo, env),
            expr::eval_int(&b.range.hi, env),
        ) else {
            break;
        };
        // In i128: `i64::MIN..i64::MAX` must not overflow.
        let values = (i128::from(hi) - i128::from(lo) + 1).max(0) as u128;
        members = members.saturating_mul(values);
        if members > budget.left as u128 {
            return Err(budget.too_many(members).at(b.range.span.clone()));
        }
    }
    check_head_ranges(bindings, env)?;
    let Some((b, rest)) = bindings.split_first() else {
        if budget.left == 0 {
            return Err(budget.too_many(1));
        }
        budget.left -= 1;
        return f(env);
    };
    let lo = expr::eval_int(&b.range.lo, env)?;
    let hi = expr::eval_int(&b.range.hi, env)?;
    if lo > hi {
        return Err(Diagnostic::error(format!("the range {lo}..{hi} is empty"))
            .at(b.range.span.clone())
            .with_label("the lower bound is greater than the upper bound")
            .with_hint("ranges are inclusive and count upwards, e.g. `1..4`"));
    }
    if i128::from(hi) - i128::from(lo) >= EXPANSION_LIMIT as i128 {
        return Err(Diagnostic::error(format!(
            "the range {lo}..{hi} has more than {EXPANSION_LIMIT} values"
        ))
        .at(b.range.span.clone())
        .with_label("too large a range"));
    }
    let excluded = match &b.except {
        Some(x) => left_out(x, b, lo, hi, env)?,
        None => Vec::new(),
    };
    for v in lo..=hi {
        if !excluded.is_empty() {
            // The header's other variables are the last ones bound.
            let arity = b.except.as_ref().map_or(1, |x| x.arity);
            let at = env.vars.len() + 1 - arity;
            let skip = excluded.iter().any(|t| {
                t[..arity - 1]
                    .iter()
                    .zip(&env.vars[at..])
                    .all(|(a, (_, b))| a == b)
                    && t[arity - 1] == v
            });
            if skip {
                continue;
            }
        }
        env.vars.push((b.var.name.clone(), v));
        let r = for_each_binding(rest, env, budget, f);
        env.vars.pop();
        r.map_err(|d| {
            if d.span.is_none() {
                d.at(b.range.span.clone())
            } else {
                d
            }
        })?;
    }
    Ok(())
}

/// The tuples an `except` clause leaves out, evaluated where the header's
/// last variable `last` is about to run over `lo..hi` (the header's other
/// variables bound in `env`): each must have one value per variable and
/// lie in the ranges, else the error is at that value.
fn left_out(
    x: &ast::Except,
    last: &Binding,
    lo: i64,
    hi: i64,
    env: &Env,
) -> Result<Vec<Vec<i64>>, Diagnostic> {
    let plural = |n: usize| if n == 1 { "value" } else { "values" };
    let mut out = Vec::new();
    for t in &x.values {
        if t.values.len() != x.arity {
            let example = if x.arity == 1 {
                "`except 3`".to_string()
            } else {
                format!(
                    "`except ({})`",
                    (1..=x.arity)
                        .map(|k| k.to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            };
            return Err(Diagnostic::error(format!(
                "the loop binds {} variable{}, but this left-out value has {} {}",
                x.arity,
                if x.arity == 1 { "" } else { "s" },
                t.values.len(),
                plural(t.values.len())
            ))
            .at(t.span.clone())
            .with_label(format!("expected {} {}", x.arity, plural(x.arity)))
            .with_hint(format!("give one value per loop variable, e.g. {example}")));
        }
        let vals = t
            .values
            .iter()
            .map(|e| expr::eval_int(e, env))
            .collect::<Result<Vec<_>, _>>()?;
        // The ranges of the header's variables: the earlier ones are bound
        // (their values are the current ones), the last one is `lo..hi`.
        let k = vals.len() - 1;
        let (v, e) = (vals[k], &t.values[k]);
        if v < lo || v > hi {
            return Err(Diagnostic::error(format!(
                "`except` leaves out {v}, which `{}` never takes",
                last.var.name
            ))
            .at(e.span.clone())
            .with_label(format!("`{}` runs over {lo}..{hi}", last.var.name))
            .with_hint("a left-out value must lie in its variable's range"));
        }
        out.push(vals);
    }
    Ok(out)
}

/// Checks the earlier components of `except` tuples against their own
/// ranges, where the header is entered: `(5, 2)` for `i in 1..4` is an
/// error even though no iteration would ever test it.
fn check_head_ranges(bindings: &[Binding], env: &Env) -> Result<(), Diagnostic> {
    for (last, b) in bindings.iter().enumerate() {
        let Some(x) = &b.except else { continue };
        if x.arity < 2 || last + 1 < x.arity {
            continue;
        }
        let head = &bindings[last + 1 - x.arity..last];
        for t in x.values.iter().filter(|t| t.values.len() == x.arity) {
            for (b, e) in head.iter().zip(&t.values) {
                // A range or value that depends on a variable is only
                // known inside the loop; it is checked there.
                let (Ok(lo), Ok(hi), Ok(v)) = (
                    expr::eval_int(&b.range.lo, env),
                    expr::eval_int(&b.range.hi, env),
                    expr::eval_int(e, env),
                ) else {
                    continue;
                };
                if v < lo || v > hi {
                    return Err(Diagnostic::error(format!(
                        "`except` leaves out {v} for `{}`, which never takes it",
                        b.var.name
                    ))
                    .at(e.span.clone())
                    .with_label(format!("`{}` runs over {lo}..{hi}", b.var.name))
                    .with_hint("a left-out value must lie in its variable's range"));
                }
            }
        }
    }
    Ok(())
}

/// Evaluates a name's indices: `R[i, j-1]` with i = 2, j = 1 is `R[2,0]`.
pub(crate) fn resolve_name(n: &Name, env: &Env) -> Result<(String, Vec<i64>), Diagnostic> {
    if n.indices.is_empty() {
        return Ok((n.base.name.clone(), Vec::new()));
    }
    let idx = n
        .indices
        .iter()
        .map(|e| expr::eval_int(e, env))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((format_name(&n.base.name, &idx), idx))
}

pub(crate) fn format_name(base: &str, idx: &[i64]) -> String {
    use std::fmt::Write as _;
    // One allocation: this runs for every name of every family member (a
    // String per index and a join were a sixth of a large `check`).
    let mut s = String::with_capacity(base.len() + 2 + 4 * idx.len());
    s.push_str(base);
    s.push('[');
    for (k, i) in idx.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        let _ = write!(s, "{i}");
    }
    s.push(']');
    s
}

/// Everything an explicit automaton body declares, after expansion.
#[derive(Default)]
struct Body {
    /// States in order of first appearance, with that appearance's span.
    states: Vec<(String, Span)>,
    state_index: FxHashMap<String, usize>,
    /// States that appear in `states` or in a transition.
    known: FxHashMap<String, Span>,
    initial: Vec<(String, Span)>,
    marked: Vec<(String, Span)>,
    marked_all: bool,
    events: Vec<(String, Span)>,
    event_index: FxHashMap<String, usize>,
    /// (source, event, target, span of the transition)
    transitions: Vec<(usize, usize, usize, Span)>,
    first_target: FxHashMap<(usize, usize), (usize, Span)>,
}

impl Body {
    fn state(&mut self, name: &str, span: &Span) -> usize {
        if let Some(&i) = self.state_index.get(name) {
            return i;
        }
        self.states.push((name.to_string(), span.clone()));
        self.state_index
            .insert(name.to_string(), self.states.len() - 1);
        self.states.len() - 1
    }

    fn event(&mut self, name: &str, span: &Span) -> usize {
        if let Some(&i) = self.event_index.get(name) {
            return i;
        }
        self.events.push((name.to_string(), span.clone()));
        self.event_index
            .insert(name.to_string(), self.events.len() - 1);
        self.events.len() - 1
    }
}

impl Elaborator {
    /// Elaborates an automaton declaration; returns the automaton and a
    /// short description of where it came from.
    pub(super) fn automaton_decl(&mut self, decl: &ast::AutomatonDecl) -> Res<(Automaton, String)> {
        match &decl.def {
            AutomatonDef::Explicit(stmts) => {
                let a = self.explicit(&decl.name, stmts)?;
                Ok((a, "explicit".to_string()))
            }
            AutomatonDef::Expr(e) => {
                self.forbidden.clear();
                let a = self.aut_expr(e, Some(&decl.name.name))?;
                let mut origin = self.file.text[e.span.start..e.span.end]
                    .split_whitespace()
                    .collect::<Vec<_>>()
                    .join(" ");
                // What a state requirement removed is part of how the
                // automaton was obtained (check, build and show print it).
                for f in std::mem::take(&mut self.forbidden) {
                    origin.push_str("; ");
                    origin.push_str(&f);
                }
                Ok((a, origin))
            }
        }
    }

    fn explicit(&mut self, name: &ast::Ident, stmts: &[AutStmt]) -> Res<Automaton> {
        let mut body = Body::default();
        let consts = self.consts.clone();
        let mut env = Env::new(&consts);
        let mut budget = Expansion::new(format!("automaton `{}`", name.name));
        let errors_before = self.diags.len();
        let mut failed = false;
        for s in stmts {
            // Keep collecting after an error to report more than one (a
            // silent failure, a use of a poisoned name, counts too).
            failed |= self.body_stmt(s, &mut env, &mut body, &mut budget).is_err();
        }
        if failed {
            return Err(super::Reported);
        }
        // Initial and marked states must be states the automaton has.
        for (list, what) in [(&body.initial, "initial"), (&body.marked, "marked")] {
            for (s, span) in list.iter() {
                if !body.known.contains_key(s) {
                    let known: Vec<&str> = body.states.iter().map(|(n, _)| n.as_str()).collect();
                    let mut d = Diagnostic::error(format!(
                        "{what} state `{s}` is not a state of `{}`",
                        name.name
                    ))
                    .at(span.clone())
                    .with_label("no transition or `states` declaration mentions this state");
                    d = match super::closest(s, &known) {
                        Some(c) => d.with_hint(format!("did you mean `{c}`?")),
                        None => d.with_hint(format!("declare isolated states with `states {s};`")),
                    };
                    self.diags.push(d);
                }
            }
        }
        if body.initial.is_empty() {
            let d = Diagnostic::error(format!("automaton `{}` has no initial state", name.name))
                .at(name.span.clone())
                .with_label("declared here without `initial`")
                .with_hint("add `initial STATE;` to its body");
            self.diags.push(d);
        }
        if self.diags.len() > errors_before {
            return Err(super::Reported);
        }
        let mut b = AutomatonBuilder::new(name.name.clone());
        let mut ev_ids = Vec::new();
        let mut uses = HashMap::new();
        for (e, span) in &body.events {
            let c = self.events.get(e).map(|i| i.controllable).unwrap_or(false);
            ev_ids.push(b.add_event(e, c));
            uses.insert(e.clone(), span.clone());
        }
        self.event_uses.insert(name.name.clone(), uses);
        let ids: Vec<u32> = body.states.iter().map(|(s, _)| b.state(s)).collect();
        for (x, e, y, _) in &body.transitions {
            b.add_transition(ids[*x], ev_ids[*e], ids[*y]);
        }
        for (s, _) in &body.initial {
            b.set_initial(ids[body.state_index[s]]);
        }
        if body.marked_all {
            for &x in &ids {
                b.set_marked(x);
            }
        }
        for (s, _) in &body.marked {
            b.set_marked(ids[body.state_index[s]]);
        }
        Ok(b.build())
    }

    fn body_stmt(
        &mut self,
        s: &AutStmt,
        env: &mut Env,
        body: &mut Body,
        budget: &mut Expansion,
    ) -> Res<()> {
        match s {
            AutStmt::For(bindings, stmts, _) => {
                // Expand the loop into concrete environments first, then
                // run the inner statements in each.
                let mut envs: Vec<Vec<(String, i64)>> = Vec::new();
                let r = for_each_binding(bindings, env, budget, &mut |e| {
                    envs.push(e.vars.clone());
                    Ok(())
                });
                self.lift(r)?;
                let saved = std::mem::take(&mut env.vars);
                let mut result = Ok(());
                'outer: for vars in envs {
                    env.vars = vars;
                    for st in stmts {
                        if let Err(r) = self.body_stmt(st, env, body, budget) {
                            result = Err(r);
                            break 'outer;
                        }
                    }
                }
                env.vars = saved;
                result
            }
            AutStmt::States(names, _) => {
                for n in names {
                    let (s, _) = self.lift(resolve_name(n, env))?;
                    body.state(&s, &n.span);
                    body.known.entry(s).or_insert(n.span.clone());
                }
                Ok(())
            }
            AutStmt::Initial(names, _) => {
                for n in names {
                    let (s, _) = self.lift(resolve_name(n, env))?;
                    body.state(&s, &n.span);
                    body.initial.push((s, n.span.clone()));
                }
                Ok(())
            }
            AutStmt::Marked(set, _) => {
                match set {
                    ast::MarkedSet::All(_) => body.marked_all = true,
                    ast::MarkedSet::Names(names) => {
                        for n in names {
                            let (s, _) = self.lift(resolve_name(n, env))?;
                            body.state(&s, &n.span);
                            body.marked.push((s, n.span.clone()));
                        }
                    }
                }
                Ok(())
            }
            AutStmt::Alphabet(src, _) => {
                match src {
                    ast::AlphabetSource::Of(g) => {
                        let a = self.lookup_automaton(g)?;
                        for (_, e) in a.alphabet().iter() {
                            body.event(&e.name, &g.span);
                        }
                    }
                    ast::AlphabetSource::Names(names) => {
                        for n in names {
                            let (e, _) = self.lift(resolve_name(n, env))?;
                            if !self.events.contains_key(&e) {
                                return self.unknown_event(&e, &n.span);
                            }
                            body.event(&e, &n.span);
                        }
                    }
                }
                Ok(())
            }
            AutStmt::Transition(t) => {
                let (src, _) = self.lift(resolve_name(&t.source, env))?;
                let (tgt, _) = self.lift(resolve_name(&t.target, env))?;
                let x = body.state(&src, &t.source.span);
                if !body.known.contains_key(&src) {
                    body.known.insert(src.clone(), t.source.span.clone());
                }
                let y = body.state(&tgt, &t.target.span);
                if !body.known.contains_key(&tgt) {
                    body.known.insert(tgt.clone(), t.target.span.clone());
                }
                for en in &t.events {
                    let (ev, _) = self.lift(resolve_name(en, env))?;
                    if !self.events.contains_key(&ev) {
                        return self.unknown_event(&ev, &en.span);
                    }
                    let e = body.event(&ev, &en.span);
                    match body.first_target.get(&(x, e)) {
                        Some((y0, _)) if *y0 == y => {}
                        Some((y0, first_span)) => {
                            let d = Diagnostic::error(format!(
                                "nondeterministic transition: state `{src}` has two `{ev}` transitions, to `{}` and to `{tgt}`",
                                body.states[*y0].0
                            ))
                            .at(t.span.clone())
                            .with_label(format!("`{src}` -{ev}-> `{tgt}`"))
                            .with_secondary(
                                first_span.clone(),
                                format!("first `{ev}` transition from `{src}`, to `{}`", body.states[*y0].0),
                            )
                            .with_hint("an automaton has at most one successor per state and event; use distinct events or merge the targets");
                            return self.error(d);
                        }
                        None => {
                            body.first_target.insert((x, e), (y, t.span.clone()));
                            body.transitions.push((x, e, y, t.span.clone()));
                        }
                    }
                }
                Ok(())
            }
        }
    }

    /// Evaluates an automaton expression; `name` names the result when it is
    /// the right-hand side of a declaration.
    pub(super) fn aut_expr(&mut self, e: &AutExpr, name: Option<&str>) -> Res<Automaton> {
        let result_name = name
            .map(str::to_string)
            .unwrap_or_else(|| self.expr_text(e));
        match &e.kind {
            AutExprKind::Ref(id) => Ok(self.lookup_automaton(id)?.named(result_name)),
            AutExprKind::Parallel(terms) => {
                let key = super::memo::product_key(self, e);
                if let Some(a) = key.as_ref().and_then(|k| self.memo.products.take(k)) {
                    return Ok(a.named(result_name));
                }
                let parts = self.operands(terms, e)?;
                let refs: Vec<&Automaton> = parts.iter().collect();
                match des::parallel_all_with(&refs, &self.limits()) {
                    Ok(a) => {
                        if let Some(k) = key {
                            self.memo.products.put(k, &a);
                        }
                        Ok(a.named(result_name))
                    }
                    Err(err) => self.des_failed(err, &e.span, "in this composition"),
                }
            }
            AutExprKind::Supcon {
                plant,
                spec: Some(spec),
                engine,
            } => {
                let g = self.aut_expr(plant, None);
                let h = self.aut_expr(spec, None);
                let (g, h) = (g?, h?);
                self.spec_events_in_plant(&h, spec, &g, plant)?;
                self.supcon_expr(e, &g, &h, engine.as_ref(), &result_name)
            }
            AutExprKind::Supcon {
                plant,
                spec: None,
                engine,
            } => match &plant.kind {
                AutExprKind::Ref(id) if self.is_formation(&id.name) => {
                    self.formation_supcon_expr(e, id, engine.as_ref(), &result_name)
                }
                _ if self.poisoned.iter().any(|p| self.is_formation(p)) => Err(super::Reported),
                _ => {
                    let d = Diagnostic::error("`supcon` of one argument takes a formation")
                        .at(plant.span.clone())
                        .with_label("not a formation")
                        .with_hint("write `supcon(G, H)` for a plant and a specification, or `supcon(V)` for a formation's monolithic supervisor");
                    self.error(d)
                }
            },
            AutExprKind::Trim(x) => Ok(des::trim(&self.aut_expr(x, None)?).named(result_name)),
            AutExprKind::Forbid(x, patterns) => {
                let a = self.aut_expr(x, None)?;
                Ok(self.forbid(&a, x, patterns)?.named(result_name))
            }
            AutExprKind::Minimize(x) => {
                let a = self.aut_expr(x, None)?;
                match des::minimize_with(&a, &self.limits()) {
                    Ok(m) => Ok(m.named(result_name)),
                    Err(err) => self.des_failed(err, &e.span, "in this minimisation"),
                }
            }
            AutExprKind::Derive { partition, leader } if self.is_formation(&partition.name) => {
                let a = self.formation_derive(partition, leader.as_ref(), &e.span)?;
                Ok(a.named(result_name))
            }
            AutExprKind::FormationSafe(id) => {
                Ok(self.formation_safe(id, &e.span)?.named(result_name))
            }
            AutExprKind::Modular {
                formation: id,
                engine,
            } => Ok(self
                .formation_modular(id, engine.as_ref(), name, &e.span)?
                .named(result_name)),
            AutExprKind::Derive { partition, leader } => {
                match self.derive(partition, leader.as_ref(), &e.span) {
                    Ok(a) => {
                        self.adopt_events(a.alphabet(), &e.span)?;
                        Ok(a.named(result_name))
                    }
                    Err(r) => {
                        // The plant's events are fixed by the partition, not
                        // by whether certification succeeded: declare them
                        // anyway so their uses do not cascade into errors.
                        if let Some((_, radii, angles, _)) = &self.design.partition {
                            let events = hybrid_bridge::plant_events(
                                radii.len() - 1,
                                angles.len() - 1,
                                leader.is_some(),
                            );
                            let mut alphabet = des::Alphabet::new();
                            for (name, c) in events {
                                alphabet.insert(&name, c);
                            }
                            let _ = self.adopt_events(&alphabet, &e.span);
                        } else {
                            self.derive_events_unknown = true;
                        }
                        Err(r)
                    }
                }
            }
            AutExprKind::Quotient { of, classes } => {
                let g = self.lookup_automaton(of)?;
                let classes = self.expand_classes(&g, of, classes)?;
                let r = hybrid_bridge::quotient(&g, &classes);
                let a = self.lift(r.map_err(|d| d.at(e.span.clone())))?;
                // A quotient over-approximates in general (PAPER-NOTES on
                // G_ref); say which relation actually holds.
                let rel = match des::compare_with(&g, &a, &self.limits()) {
                    Ok(r) => r,
                    Err(err) => return self.des_failed(err, &e.span, "comparing the quotient"),
                };
                let (gn, qn) = (of.name.as_str(), result_name.as_str());
                let show = |l: &str, r: &des::Relation| match r {
                    des::Relation::Equal => format!("{l}({gn}) = {l}({qn})"),
                    des::Relation::Subset { witness } => format!(
                        "{l}({gn}) ⊂ {l}({qn}), e.g. `{}` is only in {l}({qn})",
                        witness
                    ),
                    des::Relation::Superset { witness } => format!(
                        "{l}({gn}) ⊃ {l}({qn}), e.g. `{}` is only in {l}({gn})",
                        witness
                    ),
                    des::Relation::Incomparable {
                        only_in_a,
                        only_in_b,
                    } => format!(
                        "{l}({gn}) and {l}({qn}) are incomparable (`{}` is only in the first, `{}` only in the second)",
                        only_in_a, only_in_b
                    ),
                };
                self.notes.push(format!(
                    "{}; {}",
                    show("L", &rel.generated),
                    show("Lm", &rel.marked)
                ));
                Ok(a.named(result_name))
            }
        }
    }

    pub(super) fn expr_text(&self, e: &AutExpr) -> String {
        self.file.text[e.span.start..e.span.end]
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Components of a composition must agree on whether shared events are controllable.
    /// The operands `terms` of the composition `e`, each elaborated (every
    /// error reported, not only the first), under the composition's rule
    /// that an event has one controllability: what the explicit product is
    /// built from, and what the symbolic engine encodes instead.
    pub(super) fn operands(&mut self, terms: &[AutExpr], e: &AutExpr) -> Res<Vec<Automaton>> {
        let mut parts = Vec::with_capacity(terms.len());
        let mut failed = false;
        for t in terms {
            match self.aut_expr(t, None) {
                Ok(a) => parts.push(a),
                Err(_) => failed = true,
            }
        }
        if failed {
            return Err(super::Reported);
        }
        self.check_shared_controllability(&parts, e)?;
        Ok(parts)
    }

    fn check_shared_controllability(&mut self, parts: &[Automaton], e: &AutExpr) -> Res<()> {
        let mut seen: HashMap<&str, (bool, &str)> = HashMap::new();
        for a in parts {
            for (_, ev) in a.alphabet().iter() {
                match seen.get(ev.name.as_str()) {
                    Some((c, other)) if *c != ev.controllable => {
                        let d = Diagnostic::error(format!(
                            "event `{}` is controllable in one of `{other}` and `{}` but not in the other",
                            ev.name, a.name
                        ))
                        .at(e.span.clone())
                        .with_label("in this composition");
                        return self.error(d);
                    }
                    Some(_) => {}
                    None => {
                        seen.insert(&ev.name, (ev.controllable, &a.name));
                    }
                }
            }
        }
        Ok(())
    }

    /// A specification may only use events the plant has (the synthesis
    /// would otherwise silently ignore the spec's constraint on them), with
    /// the same controllability: decided by `des::control::check_alphabets`,
    /// the rule `supcon` and `is_controllable` apply, and pointed at here
    /// (the spec's first use of the event, when it is a named automaton).
    pub(super) fn spec_events_in_plant(
        &mut self,
        spec: &Automaton,
        spec_expr: &AutExpr,
        plant: &Automaton,
        plant_expr: &AutExpr,
    ) -> Res<()> {
        let Err(err) = des::control::check_alphabets(plant, spec) else {
            return Ok(());
        };
        let event = match &err {
            des::DesError::SpecEventNotInPlant { event, .. }
            | des::DesError::ControllabilityMismatch { event, .. } => event,
            // `check_alphabets` builds nothing, so it never meets a limit.
            des::DesError::StateLimit { .. }
            | des::DesError::TooLarge { .. }
            | des::DesError::MemoryLimit { .. }
            | des::DesError::OutOfMemory { .. } => return self.error(Diagnostic::from(err)),
        };
        let use_span = match &spec_expr.kind {
            AutExprKind::Ref(id) => self
                .event_uses
                .get(&id.name)
                .and_then(|m| m.get(event))
                .cloned(),
            _ => None,
        };
        let hint = crate::diagnostics::Diagnostic::from(err.clone()).hint;
        let mut d = Diagnostic::error(err.to_string());
        d = match use_span {
            Some(s) => d.at(s).with_label("used here"),
            None => d
                .at(spec_expr.span.clone())
                .with_label("this specification"),
        };
        d = d.with_secondary(plant_expr.span.clone(), "the plant");
        if let Some(h) = hint {
            d = d.with_hint(h);
        }
        self.error(d)
    }

    /// `forbid(A, patterns)`: A without the states the patterns match (a
    /// composed state `a|b` also by its components) and the transitions
    /// into them, accessible part. As a specification of `supcon(A, ...)`
    /// it is the forbidden-state requirement of `system::synthesis_input`:
    /// the synthesis then removes every state from which an uncontrollable
    /// string reaches a forbidden one.
    fn forbid(&mut self, a: &Automaton, of: &AutExpr, patterns: &[ast::Pattern]) -> Res<Automaton> {
        let consts = self.consts.clone();
        let env = Env::new(&consts);
        let n = a.num_states();
        let mut bad = des::BitSet::new(n);
        let mut failed = false;
        for p in patterns {
            let matcher = match pattern_matcher(p, &env) {
                Ok(m) => m,
                Err(d) => {
                    self.diags.push(d);
                    failed = true;
                    continue;
                }
            };
            let mut found = 0;
            for x in 0..n {
                let name = a.state_name(x as StateId);
                if matcher.matches(&name) || name.split('|').any(|c| matcher.matches(c)) {
                    bad.insert(x);
                    found += 1;
                }
            }
            if found == 0 {
                let names: Vec<String> = (0..n.min(4))
                    .map(|x| format!("`{}`", a.state_name(x as StateId)))
                    .collect();
                let d = Diagnostic::error(format!(
                    "the pattern matches no state of `{}`",
                    self.expr_text(of)
                ))
                .at(p.span.clone())
                .with_label("no state has a name of this form")
                .with_hint(if names.is_empty() {
                    "the automaton has no states".to_string()
                } else {
                    format!("it has states such as {}", names.join(", "))
                });
                self.diags.push(d);
                failed = true;
            }
        }
        if failed {
            return Err(super::Reported);
        }
        let forbidden: Vec<String> = bad.iter().map(|x| a.state_name(x as StateId)).collect();
        let mut keep = des::BitSet::new(n);
        for x in 0..n {
            if !bad.contains(x) {
                keep.insert(x);
            }
        }
        let result = des::accessible(&des::restrict(a, &keep));
        let shown = if forbidden.len() <= 8 {
            forbidden.join(", ")
        } else {
            format!(
                "{}, … ({} more)",
                forbidden[..8].join(", "),
                forbidden.len() - 8
            )
        };
        self.forbidden.push(format!(
            "forbids {} state{} of {} ({shown}); {} of {} states remain reachable",
            forbidden.len(),
            if forbidden.len() == 1 { "" } else { "s" },
            self.expr_text(of),
            result.num_states(),
            n
        ));
        Ok(result)
    }

    /// Expands quotient class patterns into state names of `g`.
    fn expand_classes(
        &mut self,
        g: &Automaton,
        of: &ast::Ident,
        classes: &[ast::ClassDef],
    ) -> Res<Vec<(String, Vec<String>)>> {
        let consts = self.consts.clone();
        let env = Env::new(&consts);
        let mut out: Vec<(String, Vec<String>)> = Vec::new();
        let mut owner: HashMap<String, (String, Span)> = HashMap::new();
        let mut seen_class: HashMap<String, Span> = HashMap::new();
        let names: Vec<String> = (0..g.num_states() as u32)
            .map(|x| g.state_name(x))
            .collect();
        for c in classes {
            if let Some(first) = seen_class.get(&c.name.name) {
                let d = Diagnostic::error(format!("class `{}` is defined twice", c.name.name))
                    .at(c.name.span.clone())
                    .with_label("second definition")
                    .with_secondary(first.clone(), "first defined here");
                return self.error(d);
            }
            seen_class.insert(c.name.name.clone(), c.name.span.clone());
            let mut members = Vec::new();
            for p in &c.patterns {
                let matcher = self.lift(pattern_matcher(p, &env))?;
                let mut found = 0;
                for n in &names {
                    if matcher.matches(n) {
                        found += 1;
                        if let Some((other, span)) = owner.get(n) {
                            let d = Diagnostic::error(format!(
                                "state `{n}` is in two classes, `{other}` and `{}`",
                                c.name.name
                            ))
                            .at(p.span.clone())
                            .with_label(format!("this pattern matches `{n}`"))
                            .with_secondary(
                                span.clone(),
                                format!("`{n}` is already in `{other}` here"),
                            )
                            .with_hint("the classes of a quotient must not overlap");
                            return self.error(d);
                        }
                        owner.insert(n.clone(), (c.name.name.clone(), p.span.clone()));
                        members.push(n.clone());
                    }
                }
                if found == 0 {
                    let d =
                        Diagnostic::error(format!("the pattern matches no state of `{}`", of.name))
                            .at(p.span.clone())
                            .with_label("no state has a name of this form")
                            .with_hint(format!(
                                "`{}` has states such as {}",
                                of.name,
                                names
                                    .iter()
                                    .take(4)
                                    .map(|n| format!("`{n}`"))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ));
                    return self.error(d);
                }
            }
            out.push((c.name.name.clone(), members));
        }
        Ok(out)
    }
}

/// A compiled state pattern: the base name and, per index, a set of values.
struct Matcher {
    base: String,
    indices: Vec<Option<(i64, i64)>>,
}

impl Matcher {
    fn matches(&self, name: &str) -> bool {
        if self.indices.is_empty() {
            return name == self.base;
        }
        let Some(rest) = name.strip_prefix(self.base.as_str()) else {
            return false;
        };
        let Some(inner) = rest.strip_prefix('[').and_then(|r| r.strip_suffix(']')) else {
            return false;
        };
        let parts: Vec<&str> = inner.split(',').collect();
        if parts.len() != self.indices.len() {
            return false;
        }
        parts.iter().zip(&self.indices).all(|(p, r)| match r {
            None => true,
            Some((lo, hi)) => p.trim().parse::<i64>().is_ok_and(|v| *lo <= v && v <= *hi),
        })
    }
}

fn pattern_matcher(p: &ast::Pattern, env: &Env) -> Result<Matcher, Diagnostic> {
    let mut indices = Vec::new();
    for ix in &p.indices {
        indices.push(match ix {
            ast::PatternIndex::Any(_) => None,
            ast::PatternIndex::Value(e) => {
                let v = expr::eval_int(e, env)?;
                Some((v, v))
            }
            ast::PatternIndex::Range(r) => {
                let lo = expr::eval_int(&r.lo, env)?;
                let hi = expr::eval_int(&r.hi, env)?;
                if lo > hi {
                    return Err(Diagnostic::error(format!("the range {lo}..{hi} is empty"))
                        .at(r.span.clone())
                        .with_label("the lower bound is greater than the upper bound"));
                }
                Some((lo, hi))
            }
        });
    }
    Ok(Matcher {
        base: p.base.name.clone(),
        indices,
    })
}
