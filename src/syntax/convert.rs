//! Conversion of pest's parse tree into the [`ast`](super::ast), with spans
//! taken from pest's byte offsets and attached to our own source file.
//!
//! The grammar guarantees the shape of each pair, so a shape this code does
//! not expect is a bug in the grammar/converter pair; it is reported as an
//! internal-error diagnostic rather than a panic.

use super::Rule;
use super::ast::*;
use crate::diagnostics::{Diagnostic, SourceFile, Span};
use pest::iterators::{Pair, Pairs};
use pest::pratt_parser::{Assoc, Op, PrattParser};
use std::sync::{Arc, LazyLock};

type R<T> = Result<T, Diagnostic>;

/// Operator precedence: `+ -` bind weaker than `* / %`, which bind weaker than unary minus.
static PRATT: LazyLock<PrattParser<Rule>> = LazyLock::new(|| {
    PrattParser::new()
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left)
            | Op::infix(Rule::div, Assoc::Left)
            | Op::infix(Rule::rem, Assoc::Left))
        .op(Op::prefix(Rule::neg))
});

/// How deep expressions, loops and parenthesised automata may nest (counted
/// in operators along one path of the tree). Later stages recurse over the
/// AST, so a bound here keeps them off the end of the stack.
const MAX_DEPTH: usize = 1000;

struct Ctx<'a> {
    file: &'a Arc<SourceFile>,
    depth: std::cell::Cell<usize>,
}

impl Ctx<'_> {
    /// The pair's span without trailing whitespace (pest includes the
    /// whitespace it skipped before an optional part that was absent).
    fn span(&self, p: &Pair<Rule>) -> Span {
        let s = p.as_span();
        let trimmed = s.as_str().trim_end().len();
        Span::new(self.file, s.start(), s.start() + trimmed)
    }

    fn bug(&self, p: &Pair<Rule>, what: &str) -> Diagnostic {
        Diagnostic::error(format!(
            "internal error: unexpected {:?} while reading {what}",
            p.as_rule()
        ))
        .at(self.span(p))
    }

    /// Runs `f` one nesting level (of weight `cost`) deeper, or fails when
    /// the input nests beyond [`MAX_DEPTH`].
    fn nested<T>(&self, cost: usize, p: &Pair<Rule>, f: impl FnOnce() -> R<T>) -> R<T> {
        let d = self.depth.get() + cost;
        if d > MAX_DEPTH {
            return Err(
                Diagnostic::error(format!("this nests more than {MAX_DEPTH} levels deep"))
                    .at(self.span(p))
                    .with_label("too deeply nested")
                    .with_hint(
                        "split long expressions, or reduce the nesting of parentheses and loops",
                    ),
            );
        }
        self.depth.set(d);
        let r = f();
        self.depth.set(d - cost);
        r
    }

    fn ident(&self, p: Pair<Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span(&p),
        }
    }
}

/// Takes the next child, or reports an internal error naming what was expected.
fn next<'i>(it: &mut Pairs<'i, Rule>, parent: &Span, what: &str) -> R<Pair<'i, Rule>> {
    it.next().ok_or_else(|| {
        Diagnostic::error(format!("internal error: missing {what}")).at(parent.clone())
    })
}

/// The AST of a source parsed as one point (rule `point`).
pub(super) fn point_of(file: &Arc<SourceFile>, mut pairs: Pairs<Rule>) -> R<Point> {
    let cx = Ctx {
        file,
        depth: std::cell::Cell::new(0),
    };
    let span = Span::new(file, 0, file.text.len());
    point(&cx, next(&mut pairs, &span, "a point")?)
}

pub(super) fn file(file: &Arc<SourceFile>, mut pairs: Pairs<Rule>) -> R<File> {
    let cx = Ctx {
        file,
        depth: std::cell::Cell::new(0),
    };
    let mut statements = Vec::new();
    let Some(top) = pairs.next() else {
        return Ok(File { statements });
    };
    for p in top.into_inner() {
        match p.as_rule() {
            Rule::EOI => {}
            Rule::top_for => top_for(&cx, p, &mut Vec::new(), &mut statements)?,
            _ => statements.push(statement(&cx, p)?),
        }
    }
    Ok(File { statements })
}

fn statement(cx: &Ctx, p: Pair<Rule>) -> R<Statement> {
    let span = cx.span(&p);
    let rule = p.as_rule();
    let mut it = p.clone().into_inner();
    Ok(match rule {
        Rule::system_decl => Statement::System(cx.ident(next(&mut it, &span, "name")?)),
        Rule::import_decl => {
            // The first pair is the `import` word.
            next(&mut it, &span, "import")?;
            let s = next(&mut it, &span, "path")?;
            let path_span = cx.span(&s);
            let text = s.as_str();
            Statement::Import(ImportDecl {
                path: text[1..text.len() - 1].to_string(),
                path_span,
                span,
            })
        }
        Rule::const_decl => {
            let name = cx.ident(next(&mut it, &span, "name")?);
            let value = expr(cx, next(&mut it, &span, "value")?)?;
            Statement::Const { name, value }
        }
        Rule::partition_decl => {
            let name = cx.ident(next(&mut it, &span, "name")?);
            let mut fields = Vec::new();
            for f in it {
                let fspan = cx.span(&f);
                let mut fi = f.into_inner();
                let key = cx.ident(next(&mut fi, &fspan, "field name")?);
                let v = next(&mut fi, &fspan, "field value")?;
                let value = if v.as_rule() == Rule::expr_list {
                    let lspan = cx.span(&v);
                    FieldValue::List(
                        v.into_inner().map(|e| expr(cx, e)).collect::<R<_>>()?,
                        lspan,
                    )
                } else {
                    FieldValue::Scalar(expr(cx, v)?)
                };
                fields.push(PartitionField {
                    key,
                    value,
                    span: fspan,
                });
            }
            Statement::Partition(PartitionDecl { name, fields, span })
        }
        Rule::bound_decl => Statement::Bound(bound_decl(cx, p)?),
        Rule::controller_decl => Statement::Controller(controller_decl(cx, p)?),
        Rule::event_decl => Statement::Events(event_decl(cx, p, Vec::new())?),
        Rule::automaton_decl => {
            let mut first = next(&mut it, &span, "kind or name")?;
            let kind = if first.as_rule() == Rule::aut_kind {
                let k = aut_kind(first.as_str());
                first = next(&mut it, &span, "name")?;
                Some(k)
            } else {
                None
            };
            let name = cx.ident(first);
            let d = next(&mut it, &span, "definition")?;
            let def = match d.as_rule() {
                Rule::aut_body => AutomatonDef::Explicit(
                    d.into_inner().map(|s| aut_stmt(cx, s)).collect::<R<_>>()?,
                ),
                Rule::aut_expr => AutomatonDef::Expr(aut_expr(cx, d)?),
                Rule::quotient => AutomatonDef::Expr(aut_term(cx, d)?),
                _ => return Err(cx.bug(&d, "an automaton")),
            };
            Statement::Automaton(AutomatonDecl {
                kind,
                name,
                def,
                span,
            })
        }
        Rule::leader_decl => {
            let name = cx.ident(next(&mut it, &span, "name")?);
            let v = next(&mut it, &span, "position")?;
            let position = match v.as_rule() {
                Rule::point => LeaderPos::Point(point(cx, v)?),
                Rule::name => LeaderPos::Region(name_(cx, v)?),
                _ => return Err(cx.bug(&v, "a leader")),
            };
            Statement::Leader(LeaderDecl {
                name,
                position,
                span,
            })
        }
        Rule::check_decl => {
            let c = next(&mut it, &span, "check")?;
            let text = normalise(c.as_str());
            let kind = match c.as_rule() {
                Rule::lang_relation => {
                    let cspan = cx.span(&c);
                    let mut ci = c.into_inner();
                    let left = language(cx, next(&mut ci, &cspan, "language")?)?;
                    let relation = match next(&mut ci, &cspan, "relation")?.as_str() {
                        "==" => Relation::Equal,
                        _ => Relation::Included,
                    };
                    let right = language(cx, next(&mut ci, &cspan, "language")?)?;
                    let engine = ci.next().map(|e| engine_name(cx, e));
                    CheckKind::Language {
                        left,
                        relation,
                        right,
                        engine,
                    }
                }
                Rule::property => {
                    let cspan = cx.span(&c);
                    let mut ci = c.into_inner();
                    let name = cx.ident(next(&mut ci, &cspan, "property")?);
                    let mut args = Vec::new();
                    let mut leader = None;
                    let mut engine = None;
                    for a in ci {
                        match a.as_rule() {
                            Rule::aut_expr => args.push(aut_expr(cx, a)?),
                            Rule::ident => leader = Some(cx.ident(a)),
                            Rule::engine_arg => engine = Some(engine_name(cx, a)),
                            _ => return Err(cx.bug(&a, "a property")),
                        }
                    }
                    CheckKind::Property {
                        name,
                        args,
                        leader,
                        engine,
                    }
                }
                _ => return Err(cx.bug(&c, "a check")),
            };
            Statement::Check(CheckDecl { kind, text, span })
        }
        Rule::simulate_decl => {
            let name = cx.ident(next(&mut it, &span, "name")?);
            let mut fields = Vec::new();
            for f in it {
                let fspan = cx.span(&f);
                let mut fi = f.into_inner();
                let key = cx.ident(next(&mut fi, &fspan, "field name")?);
                let mut v = next(&mut fi, &fspan, "field value")?;
                let mut follower = None;
                if v.as_rule() == Rule::field_follower {
                    let f = next(&mut v.clone().into_inner(), &fspan, "follower")?;
                    follower = Some(cx.ident(f));
                    v = next(&mut fi, &fspan, "field value")?;
                }
                let value = match v.as_rule() {
                    Rule::no_leader => ScenarioValue::NoLeader(cx.span(&v)),
                    Rule::point => ScenarioValue::Point(point(cx, v)?),
                    Rule::expr => ScenarioValue::Expr(expr(cx, v)?),
                    _ => return Err(cx.bug(&v, "a scenario field")),
                };
                fields.push(ScenarioField {
                    key,
                    follower,
                    value,
                    span: fspan,
                });
            }
            Statement::Simulate(ScenarioDecl { name, fields, span })
        }
        Rule::formation_decl => {
            // The first pair is the `formation` word.
            next(&mut it, &span, "formation")?;
            let name = cx.ident(next(&mut it, &span, "name")?);
            let mut followers = Vec::new();
            let mut fields = Vec::new();
            for item in it {
                let ispan = cx.span(&item);
                let rule = item.as_rule();
                let mut ii = item.into_inner();
                match rule {
                    Rule::follower_decl => {
                        next(&mut ii, &ispan, "follower")?;
                        let fname = cx.ident(next(&mut ii, &ispan, "follower name")?);
                        let offset = point(cx, next(&mut ii, &ispan, "offset")?)?;
                        let design = match ii.next() {
                            Some(d) => Some(follower_design(cx, d)?),
                            None => None,
                        };
                        followers.push(FollowerDecl {
                            name: fname,
                            offset,
                            design,
                            span: ispan,
                        });
                    }
                    Rule::formation_field => {
                        let key = cx.ident(next(&mut ii, &ispan, "setting")?);
                        let value = expr(cx, next(&mut ii, &ispan, "value")?)?;
                        fields.push((key, value));
                    }
                    _ => return Err(cx.bug(&p, "a formation item")),
                }
            }
            Statement::Formation(FormationDecl {
                name,
                followers,
                fields,
                span,
            })
        }
        _ => return Err(cx.bug(&p, "a statement")),
    })
}

fn normalise(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn aut_kind(s: &str) -> AutomatonKind {
    match s {
        "plant" => AutomatonKind::Plant,
        "spec" => AutomatonKind::Spec,
        "supervisor" => AutomatonKind::Supervisor,
        _ => AutomatonKind::Automaton,
    }
}

fn language(cx: &Ctx, p: Pair<Rule>) -> R<(LangKind, AutExpr)> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let kind = match next(&mut it, &span, "L or Lm")?.as_str() {
        "Lm" => LangKind::Marked,
        _ => LangKind::Generated,
    };
    Ok((kind, aut_expr(cx, next(&mut it, &span, "automaton")?)?))
}

fn named_arg(cx: &Ctx, p: Pair<Rule>) -> R<(Ident, Expr)> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let k = cx.ident(next(&mut it, &span, "argument name")?);
    let v = expr(cx, next(&mut it, &span, "argument value")?)?;
    Ok((k, v))
}

/// Flattens `for` headers around event declarations into each declaration's `loops`.
fn top_for(
    cx: &Ctx,
    p: Pair<Rule>,
    loops: &mut Vec<Vec<Binding>>,
    out: &mut Vec<Statement>,
) -> R<()> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let head = for_head(cx, next(&mut it, &span, "loop header")?)?;
    loops.push(head);
    for d in it {
        out.push(Statement::Events(event_decl(cx, d, loops.clone())?));
    }
    loops.pop();
    Ok(())
}

fn event_decl(cx: &Ctx, p: Pair<Rule>, mut loops: Vec<Vec<Binding>>) -> R<EventDecl> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let controllable = next(&mut it, &span, "event kind")?.as_str() == "controllable";
    let names = name_list(cx, next(&mut it, &span, "event names")?)?;
    // A trailing `for` is the innermost loop.
    if let Some(head) = it.next() {
        loops.push(for_head(cx, head)?);
    }
    Ok(EventDecl {
        controllable,
        names,
        loops,
        span,
    })
}

fn for_head(cx: &Ctx, p: Pair<Rule>) -> R<Vec<Binding>> {
    let mut bindings = Vec::new();
    let mut except = None;
    for b in p.into_inner() {
        let span = cx.span(&b);
        if b.as_rule() == Rule::except_clause {
            let mut values = Vec::new();
            for v in b.into_inner().filter(|v| v.as_rule() == Rule::except_value) {
                let vspan = cx.span(&v);
                let inner = next(&mut v.into_inner(), &vspan, "left-out value")?;
                let exprs = if inner.as_rule() == Rule::tuple {
                    inner.into_inner().map(|e| expr(cx, e)).collect::<R<_>>()?
                } else {
                    vec![expr(cx, inner)?]
                };
                values.push(ExceptValue {
                    values: exprs,
                    span: vspan,
                });
            }
            except = Some(Except {
                arity: bindings.len(),
                values,
                span,
            });
            continue;
        }
        let mut it = b.into_inner();
        let var = cx.ident(next(&mut it, &span, "loop variable")?);
        let range = range(cx, next(&mut it, &span, "range")?)?;
        bindings.push(Binding {
            var,
            range,
            except: None,
        });
    }
    if let Some(last) = bindings.last_mut() {
        last.except = except;
    }
    Ok(bindings)
}

fn range(cx: &Ctx, p: Pair<Rule>) -> R<Range> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let lo = expr(cx, next(&mut it, &span, "lower bound")?)?;
    let hi = expr(cx, next(&mut it, &span, "upper bound")?)?;
    Ok(Range { lo, hi, span })
}

fn aut_stmt(cx: &Ctx, p: Pair<Rule>) -> R<AutStmt> {
    let span = cx.span(&p);
    let rule = p.as_rule();
    let mut it = p.clone().into_inner();
    Ok(match rule {
        Rule::states_stmt => AutStmt::States(name_list(cx, next(&mut it, &span, "states")?)?, span),
        Rule::initial_stmt => {
            AutStmt::Initial(name_list(cx, next(&mut it, &span, "states")?)?, span)
        }
        Rule::marked_stmt => {
            let m = next(&mut it, &span, "states")?;
            let set = match m.as_rule() {
                Rule::all_states => MarkedSet::All(cx.span(&m)),
                _ => MarkedSet::Names(name_list(cx, m)?),
            };
            AutStmt::Marked(set, span)
        }
        Rule::alphabet_stmt => {
            let a = next(&mut it, &span, "events")?;
            let src = match a.as_rule() {
                Rule::alphabet_of => {
                    let aspan = cx.span(&a);
                    AlphabetSource::Of(cx.ident(next(&mut a.into_inner(), &aspan, "automaton")?))
                }
                _ => AlphabetSource::Names(name_list(cx, a)?),
            };
            AutStmt::Alphabet(src, span)
        }
        Rule::aut_for => cx.nested(1, &p, || {
            let head = for_head(cx, next(&mut it, &span, "loop header")?)?;
            let body = it.map(|s| aut_stmt(cx, s)).collect::<R<_>>()?;
            Ok(AutStmt::For(head, body, span.clone()))
        })?,
        Rule::transition => {
            let source = name_(cx, next(&mut it, &span, "source state")?)?;
            let label = next(&mut it, &span, "event")?;
            let lspan = cx.span(&label);
            let inner = next(&mut label.into_inner(), &lspan, "event")?;
            let events = match inner.as_rule() {
                Rule::event_set => {
                    let ispan = cx.span(&inner);
                    name_list(cx, next(&mut inner.into_inner(), &ispan, "events")?)?
                }
                _ => vec![name_(cx, inner)?],
            };
            let target = name_(cx, next(&mut it, &span, "target state")?)?;
            AutStmt::Transition(Transition {
                source,
                events,
                target,
                span,
            })
        }
        _ => return Err(cx.bug(&p, "an automaton statement")),
    })
}

/// The engine an `engine_arg` names (`engine = symbolic`).
fn engine_name(cx: &Ctx, p: Pair<Rule>) -> Ident {
    let name = p
        .into_inner()
        .nth(1)
        .expect("the grammar gives an engine name");
    Ident {
        name: name.as_str().to_string(),
        span: cx.span(&name),
    }
}

fn aut_expr(cx: &Ctx, p: Pair<Rule>) -> R<AutExpr> {
    let q = p.clone();
    cx.nested(1, &q, move || aut_expr_inner(cx, p))
}

fn aut_expr_inner(cx: &Ctx, p: Pair<Rule>) -> R<AutExpr> {
    let span = cx.span(&p);
    let terms = p
        .into_inner()
        .map(|t| aut_term(cx, t))
        .collect::<R<Vec<_>>>()?;
    if terms.len() == 1 {
        return Ok(terms.into_iter().next().expect("one term"));
    }
    Ok(AutExpr {
        kind: AutExprKind::Parallel(terms),
        span,
    })
}

fn aut_term(cx: &Ctx, p: Pair<Rule>) -> R<AutExpr> {
    let span = cx.span(&p);
    let rule = p.as_rule();
    let mut it = p.clone().into_inner();
    let kind = match rule {
        Rule::aut_expr => return aut_expr(cx, p),
        Rule::ident | Rule::aut_ref => AutExprKind::Ref(cx.ident(p)),
        Rule::derive => {
            let partition = cx.ident(next(&mut it, &span, "partition")?);
            let leader = it.next().map(|l| cx.ident(l));
            AutExprKind::Derive { partition, leader }
        }
        Rule::quotient => {
            let of = cx.ident(next(&mut it, &span, "automaton")?);
            let mut classes = Vec::new();
            for c in it {
                let cspan = cx.span(&c);
                let mut ci = c.into_inner();
                let name = cx.ident(next(&mut ci, &cspan, "class name")?);
                let patterns = ci.map(|q| pattern(cx, q)).collect::<R<_>>()?;
                classes.push(ClassDef {
                    name,
                    patterns,
                    span: cspan,
                });
            }
            AutExprKind::Quotient { of, classes }
        }
        Rule::supcon => {
            let plant = Box::new(aut_expr(cx, next(&mut it, &span, "plant")?)?);
            let mut spec = None;
            let mut engine = None;
            for p in it {
                if p.as_rule() == Rule::engine_arg {
                    engine = Some(engine_name(cx, p));
                } else {
                    spec = Some(Box::new(aut_expr(cx, p)?));
                }
            }
            AutExprKind::Supcon {
                plant,
                spec,
                engine,
            }
        }
        Rule::safe_spec => AutExprKind::FormationSafe(cx.ident(next(&mut it, &span, "formation")?)),
        Rule::modular => AutExprKind::Modular {
            formation: cx.ident(next(&mut it, &span, "formation")?),
            engine: it.next().map(|p| engine_name(cx, p)),
        },
        Rule::trim => {
            AutExprKind::Trim(Box::new(aut_expr(cx, next(&mut it, &span, "automaton")?)?))
        }
        Rule::minimize => {
            AutExprKind::Minimize(Box::new(aut_expr(cx, next(&mut it, &span, "automaton")?)?))
        }
        Rule::forbid => {
            // The first pair is the `forbid` word.
            next(&mut it, &span, "forbid")?;
            let of = aut_expr(cx, next(&mut it, &span, "automaton")?)?;
            let patterns = it.map(|q| pattern(cx, q)).collect::<R<_>>()?;
            AutExprKind::Forbid(Box::new(of), patterns)
        }
        _ => return Err(cx.bug(&p, "an automaton expression")),
    };
    Ok(AutExpr { kind, span })
}

fn name_list(cx: &Ctx, p: Pair<Rule>) -> R<Vec<Name>> {
    p.into_inner().map(|n| name_(cx, n)).collect()
}

fn name_(cx: &Ctx, p: Pair<Rule>) -> R<Name> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let base = cx.ident(next(&mut it, &span, "name")?);
    let indices = match it.next() {
        Some(ix) => ix.into_inner().map(|e| expr(cx, e)).collect::<R<_>>()?,
        None => Vec::new(),
    };
    Ok(Name {
        base,
        indices,
        span,
    })
}

fn pattern(cx: &Ctx, p: Pair<Rule>) -> R<Pattern> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let base = cx.ident(next(&mut it, &span, "name")?);
    let mut indices = Vec::new();
    for ix in it {
        let ispan = cx.span(&ix);
        let inner = next(&mut ix.into_inner(), &ispan, "index")?;
        indices.push(match inner.as_rule() {
            Rule::wildcard => PatternIndex::Any(cx.span(&inner)),
            Rule::range => PatternIndex::Range(range(cx, inner)?),
            _ => PatternIndex::Value(expr(cx, inner)?),
        });
    }
    Ok(Pattern {
        base,
        indices,
        span,
    })
}

fn point(cx: &Ctx, p: Pair<Rule>) -> R<Point> {
    let span = cx.span(&p);
    let inner = if p.as_rule() == Rule::point {
        next(&mut p.into_inner(), &span, "vector")?
    } else {
        p
    };
    let ispan = cx.span(&inner);
    let rule = inner.as_rule();
    let mut it = inner.into_inner();
    let a = expr(cx, next(&mut it, &ispan, "first component")?)?;
    let b = expr(cx, next(&mut it, &ispan, "second component")?)?;
    Ok(match rule {
        Rule::cartesian => Point::Cartesian(a, b, span),
        _ => Point::Polar(a, b, span),
    })
}

fn expr(cx: &Ctx, p: Pair<Rule>) -> R<Expr> {
    if p.as_rule() != Rule::expr {
        return primary(cx, p);
    }
    // Each operator adds one level to the tree the Pratt parser builds, and
    // each parenthesised level one more.
    let cost = 1 + p
        .clone()
        .into_inner()
        .filter(|q| {
            matches!(
                q.as_rule(),
                Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::rem | Rule::neg
            )
        })
        .count();
    let q = p.clone();
    cx.nested(cost, &q, move || expr_inner(cx, p))
}

fn expr_inner(cx: &Ctx, p: Pair<Rule>) -> R<Expr> {
    PRATT
        .map_primary(|q| primary(cx, q))
        .map_prefix(|op, rhs| {
            let rhs = rhs?;
            let s = Span::new(cx.file, op.as_span().start(), rhs.span.end);
            Ok(Expr {
                kind: ExprKind::Neg(Box::new(rhs)),
                span: s,
            })
        })
        .map_infix(|lhs, op, rhs| {
            let (lhs, rhs) = (lhs?, rhs?);
            let bop = match op.as_rule() {
                Rule::add => BinOp::Add,
                Rule::sub => BinOp::Sub,
                Rule::mul => BinOp::Mul,
                Rule::div => BinOp::Div,
                _ => BinOp::Rem,
            };
            let s = Span::new(cx.file, lhs.span.start, rhs.span.end);
            Ok(Expr {
                kind: ExprKind::Binary(bop, Box::new(lhs), Box::new(rhs)),
                span: s,
            })
        })
        .parse(p.into_inner())
}

fn primary(cx: &Ctx, p: Pair<Rule>) -> R<Expr> {
    let span = cx.span(&p);
    let kind = match p.as_rule() {
        Rule::expr => return expr(cx, p),
        Rule::literal => {
            let mut it = p.clone().into_inner();
            let num = next(&mut it, &span, "number")?;
            let text = num.as_str();
            let value: f64 = text.parse().map_err(|_| {
                Diagnostic::error(format!("`{text}` is not a valid number"))
                    .at(span.clone())
                    .with_label("expected a number")
            })?;
            let integer = !text.contains(['.', 'e', 'E']);
            let unit = it.next().map(|u| match u.as_str() {
                "deg" => Unit::Degrees,
                _ => Unit::Radians,
            });
            ExprKind::Number {
                value,
                integer,
                unit,
            }
        }
        Rule::ident => ExprKind::Var(p.as_str().to_string()),
        Rule::call => {
            let mut it = p.clone().into_inner();
            let f = cx.ident(next(&mut it, &span, "function name")?);
            let args = it.map(|a| expr(cx, a)).collect::<R<_>>()?;
            ExprKind::Call(f, args)
        }
        _ => return Err(cx.bug(&p, "an expression")),
    };
    Ok(Expr { kind, span })
}

/// `bound |u| < 1.5;` or `bound polygon [...];` (a statement, or inside a
/// follower's design).
fn bound_decl(cx: &Ctx, p: Pair<Rule>) -> R<BoundDecl> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let b = next(&mut it, &span, "bound")?;
    let bspan = cx.span(&b);
    Ok(match b.as_rule() {
        Rule::disk => {
            let radius = expr(cx, next(&mut b.into_inner(), &bspan, "radius")?)?;
            BoundDecl::Disk { radius, span }
        }
        Rule::polygon => {
            let vertices = b.into_inner().map(|q| point(cx, q)).collect::<R<_>>()?;
            BoundDecl::Polygon { vertices, span }
        }
        _ => return Err(cx.bug(&b, "a bound")),
    })
}

/// `controller C0, ... = { v0 = ...; ... }` or `= auto(speed = 1, margin = 0.05);`
/// (top level, or inside a follower's design).
fn controller_decl(cx: &Ctx, p: Pair<Rule>) -> R<ControllerDecl> {
    let span = cx.span(&p);
    let mut it = p.into_inner();
    let labels = name_list(cx, next(&mut it, &span, "labels")?)?;
    let b = next(&mut it, &span, "controller body")?;
    let bspan = cx.span(&b);
    let body = match b.as_rule() {
        Rule::vertex_block => {
            let mut vertices = Vec::new();
            for v in b.into_inner() {
                let vspan = cx.span(&v);
                let mut vi = v.into_inner();
                let vertex = cx.ident(next(&mut vi, &vspan, "vertex")?);
                let value = point(cx, next(&mut vi, &vspan, "vertex value")?)?;
                vertices.push(VertexValue {
                    vertex,
                    value,
                    span: vspan,
                });
            }
            ControllerBody::Explicit {
                vertices,
                span: bspan,
            }
        }
        Rule::auto_design => {
            let args = b.into_inner().map(|a| named_arg(cx, a)).collect::<R<_>>()?;
            ControllerBody::Auto { args, span: bspan }
        }
        _ => return Err(cx.bug(&b, "a controller")),
    };
    Ok(ControllerDecl { labels, body, span })
}

/// A follower's own design `{ partition = P2; bound |u| < 1; }`.
fn follower_design(cx: &Ctx, p: Pair<Rule>) -> R<FollowerDesign> {
    let span = cx.span(&p);
    let mut partition = None;
    let mut bounds = Vec::new();
    let mut controllers = Vec::new();
    for item in p.into_inner() {
        let ispan = cx.span(&item);
        match item.as_rule() {
            Rule::follower_partition => {
                let name = next(&mut item.into_inner(), &ispan, "partition name")?;
                partition = Some(cx.ident(name));
            }
            Rule::bound_decl => bounds.push(bound_decl(cx, item)?),
            Rule::controller_decl => controllers.push(controller_decl(cx, item)?),
            _ => return Err(cx.bug(&item, "a follower's design")),
        }
    }
    Ok(FollowerDesign {
        partition,
        bounds,
        controllers,
        span,
    })
}
