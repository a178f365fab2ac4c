//! Evaluation of the language's arithmetic: integer index expressions (in
//! names and ranges), real expressions (partition, bound, scenarios) and
//! compiled real expressions over a region's variables (vertex controllers).
//!
//! Every failure is a diagnostic at the offending sub-expression, so "division
//! by zero" points at the `/`-expression rather than at the whole statement.

use crate::diagnostics::{Diagnostic, Span};
use crate::syntax::ast::{BinOp, Expr, ExprKind, Unit};
use std::collections::HashMap;
use std::f64::consts::PI;

/// A named constant from `const NAME = VALUE;`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstValue {
    pub value: f64,
    /// True when the value is an integer (usable as an index).
    pub integer: bool,
    /// True when the value is an angle (its expression has an angle unit,
    /// see [`angle_in`]): it may not stand for a length.
    pub angle: bool,
}

/// Where `e` takes an angle as its value: the first literal with an angle
/// unit (`360deg`, `0.5rad`) or constant declared as an angle, outside the
/// arguments of `sin`, `cos` and `tan` (which take angles and give plain
/// numbers), with the text to show for it. A length, speed or time written
/// with one is a mistake of kind (`separation = 360deg` was read as
/// 6.283 m).
pub fn angle_in(e: &Expr, consts: &HashMap<String, ConstValue>) -> Option<(Span, String)> {
    match &e.kind {
        ExprKind::Number { unit: Some(u), .. } => Some((
            e.span.clone(),
            format!(
                "the angle unit `{}`",
                match u {
                    Unit::Degrees => "deg",
                    Unit::Radians => "rad",
                }
            ),
        )),
        ExprKind::Number { .. } => None,
        ExprKind::Var(name) => consts
            .get(name)
            .filter(|c| c.angle)
            .map(|_| (e.span.clone(), format!("the angle `{name}`"))),
        ExprKind::Neg(x) => angle_in(x, consts),
        ExprKind::Binary(_, a, b) => angle_in(a, consts).or_else(|| angle_in(b, consts)),
        ExprKind::Call(f, _) if matches!(f.name.as_str(), "sin" | "cos" | "tan") => None,
        ExprKind::Call(_, args) => args.iter().find_map(|a| angle_in(a, consts)),
    }
}

/// The names visible to an expression: constants and loop variables.
pub struct Env<'a> {
    pub consts: &'a HashMap<String, ConstValue>,
    /// Loop variables, innermost last (a later binding shadows an earlier one).
    pub vars: Vec<(String, i64)>,
}

impl<'a> Env<'a> {
    pub fn new(consts: &'a HashMap<String, ConstValue>) -> Self {
        Env {
            consts,
            vars: Vec::new(),
        }
    }

    fn var(&self, name: &str) -> Option<i64> {
        self.vars
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    fn names_in_scope(&self) -> Vec<String> {
        let mut v: Vec<String> = self.vars.iter().map(|(n, _)| n.clone()).collect();
        v.extend(self.consts.keys().cloned());
        v.sort();
        v.dedup();
        v
    }
}

fn unknown_name(name: &str, span: &Span, in_scope: &[String], what: &str) -> Diagnostic {
    let d = Diagnostic::error(format!("unknown name `{name}` in {what}"))
        .at(span.clone())
        .with_label("not a loop variable or constant");
    if in_scope.is_empty() {
        d.with_hint("declare it with `const NAME = VALUE;` or bind it with `for NAME in lo..hi`")
    } else {
        d.with_hint(format!("names in scope here: {}", in_scope.join(", ")))
    }
}

/// Evaluates an integer expression (an index or a range bound).
pub fn eval_int(e: &Expr, env: &Env) -> Result<i64, Diagnostic> {
    match &e.kind {
        ExprKind::Number {
            value,
            integer,
            unit,
        } => {
            if unit.is_some() {
                return Err(Diagnostic::error("an index cannot have an angle unit")
                    .at(e.span.clone())
                    .with_label("expected a whole number"));
            }
            if !integer || value.abs() > 1e15 {
                return Err(
                    Diagnostic::error("indices and ranges must be whole numbers")
                        .at(e.span.clone())
                        .with_label("expected a whole number"),
                );
            }
            Ok(*value as i64)
        }
        ExprKind::Var(name) => {
            if let Some(v) = env.var(name) {
                return Ok(v);
            }
            match env.consts.get(name) {
                Some(c) if c.integer => Ok(c.value as i64),
                Some(_) => Err(Diagnostic::error(format!(
                    "constant `{name}` is not a whole number, so it cannot be an index"
                ))
                .at(e.span.clone())
                .with_label("expected a whole number")),
                None => Err(unknown_name(
                    name,
                    &e.span,
                    &env.names_in_scope(),
                    "an index expression",
                )),
            }
        }
        ExprKind::Neg(x) => Ok(eval_int(x, env)?.wrapping_neg()),
        ExprKind::Binary(op, a, b) => {
            let (x, y) = (eval_int(a, env)?, eval_int(b, env)?);
            let overflow = || {
                Diagnostic::error("integer overflow")
                    .at(e.span.clone())
                    .with_label("this value is too large")
            };
            match op {
                BinOp::Add => x.checked_add(y).ok_or_else(overflow),
                BinOp::Sub => x.checked_sub(y).ok_or_else(overflow),
                BinOp::Mul => x.checked_mul(y).ok_or_else(overflow),
                BinOp::Div | BinOp::Rem if y == 0 => Err(Diagnostic::error("division by zero")
                    .at(e.span.clone())
                    .with_label("the right-hand side is 0")),
                BinOp::Div => x.checked_div_euclid(y).ok_or_else(overflow),
                BinOp::Rem => x.checked_rem_euclid(y).ok_or_else(overflow),
            }
        }
        ExprKind::Call(f, args) => {
            let vals = args
                .iter()
                .map(|a| eval_int(a, env))
                .collect::<Result<Vec<_>, _>>()?;
            match (f.name.as_str(), vals.as_slice()) {
                // wrap(k, n) maps any k onto 1..n cyclically: wrap(13, 12) = 1, wrap(0, 12) = 12.
                ("wrap", [k, n]) => {
                    if *n <= 0 {
                        return Err(Diagnostic::error("wrap(k, n) needs a positive n")
                            .at(args[1].span.clone())
                            .with_label("expected a positive count"));
                    }
                    Ok((k - 1).rem_euclid(*n) + 1)
                }
                ("min", [a, b]) => Ok(*a.min(b)),
                ("max", [a, b]) => Ok(*a.max(b)),
                ("abs", [a]) => Ok(a.wrapping_abs()),
                _ => Err(bad_call(&f.name, &f.span, args.len(), INT_FUNCTIONS)),
            }
        }
    }
}

const INT_FUNCTIONS: &[(&str, usize)] = &[("wrap", 2), ("min", 2), ("max", 2), ("abs", 1)];
const REAL_FUNCTIONS: &[(&str, usize)] = &[
    ("sin", 1),
    ("cos", 1),
    ("tan", 1),
    ("sqrt", 1),
    ("abs", 1),
    ("min", 2),
    ("max", 2),
    ("atan2", 2),
];

fn bad_call(name: &str, span: &Span, got: usize, known: &[(&str, usize)]) -> Diagnostic {
    match known.iter().find(|(n, _)| *n == name) {
        Some((_, arity)) => Diagnostic::error(format!(
            "`{name}` takes {arity} argument{}, but {got} were given",
            if *arity == 1 { "" } else { "s" }
        ))
        .at(span.clone())
        .with_label(format!("expected {arity}")),
        None => Diagnostic::error(format!("unknown function `{name}`"))
            .at(span.clone())
            .with_label("not a function")
            .with_hint(format!(
                "functions here: {}",
                known
                    .iter()
                    .map(|(n, a)| format!("{n}/{a}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )),
    }
}

/// A real expression compiled against a fixed list of variables, so it can be
/// evaluated cheaply per region (and moved into the hybrid layer's closures)
/// after every name was checked.
#[derive(Clone, Debug)]
pub enum RealExpr {
    Const(f64),
    Var(usize),
    Neg(Box<RealExpr>),
    Binary(BinOp, Box<RealExpr>, Box<RealExpr>),
    Call(&'static str, Vec<RealExpr>),
}

impl RealExpr {
    pub fn eval(&self, vars: &[f64]) -> f64 {
        match self {
            RealExpr::Const(c) => *c,
            RealExpr::Var(i) => vars[*i],
            RealExpr::Neg(x) => -x.eval(vars),
            RealExpr::Binary(op, a, b) => {
                let (x, y) = (a.eval(vars), b.eval(vars));
                match op {
                    BinOp::Add => x + y,
                    BinOp::Sub => x - y,
                    BinOp::Mul => x * y,
                    BinOp::Div => x / y,
                    BinOp::Rem => x.rem_euclid(y),
                }
            }
            RealExpr::Call(f, args) => {
                let a: Vec<f64> = args.iter().map(|x| x.eval(vars)).collect();
                match (*f, a.as_slice()) {
                    ("sin", [x]) => x.sin(),
                    ("cos", [x]) => x.cos(),
                    ("tan", [x]) => x.tan(),
                    ("sqrt", [x]) => x.sqrt(),
                    ("abs", [x]) => x.abs(),
                    ("min", [x, y]) => x.min(*y),
                    ("max", [x, y]) => x.max(*y),
                    ("atan2", [y, x]) => y.atan2(*x),
                    _ => f64::NAN,
                }
            }
        }
    }
}

/// Compiles `e` for evaluation with `vars` (by position); constants are folded in.
pub fn compile_real(
    e: &Expr,
    consts: &HashMap<String, ConstValue>,
    vars: &[&str],
) -> Result<RealExpr, Diagnostic> {
    Ok(match &e.kind {
        ExprKind::Number { value, unit, .. } => RealExpr::Const(match unit {
            Some(Unit::Degrees) => value * PI / 180.0,
            _ => *value,
        }),
        ExprKind::Var(name) => {
            if let Some(i) = vars.iter().position(|v| v == name) {
                RealExpr::Var(i)
            } else if name == "pi" {
                RealExpr::Const(PI)
            } else if let Some(c) = consts.get(name) {
                RealExpr::Const(c.value)
            } else {
                let mut in_scope: Vec<String> = vars.iter().map(|s| s.to_string()).collect();
                in_scope.push("pi".into());
                in_scope.extend(consts.keys().cloned());
                in_scope.sort();
                return Err(Diagnostic::error(format!(
                    "unknown name `{name}` in a real expression"
                ))
                .at(e.span.clone())
                .with_label("not a variable or constant")
                .with_hint(format!("names in scope here: {}", in_scope.join(", "))));
            }
        }
        ExprKind::Neg(x) => RealExpr::Neg(Box::new(compile_real(x, consts, vars)?)),
        ExprKind::Binary(op, a, b) => RealExpr::Binary(
            *op,
            Box::new(compile_real(a, consts, vars)?),
            Box::new(compile_real(b, consts, vars)?),
        ),
        ExprKind::Call(f, args) => {
            let Some((name, arity)) = REAL_FUNCTIONS.iter().find(|(n, _)| *n == f.name) else {
                return Err(bad_call(&f.name, &f.span, args.len(), REAL_FUNCTIONS));
            };
            if *arity != args.len() {
                return Err(bad_call(&f.name, &f.span, args.len(), REAL_FUNCTIONS));
            }
            RealExpr::Call(
                name,
                args.iter()
                    .map(|a| compile_real(a, consts, vars))
                    .collect::<Result<_, _>>()?,
            )
        }
    })
}

/// Evaluates a real expression over constants only; the result must be finite.
pub fn eval_real(e: &Expr, consts: &HashMap<String, ConstValue>) -> Result<f64, Diagnostic> {
    let v = compile_real(e, consts, &[])?.eval(&[]);
    if !v.is_finite() {
        return Err(
            Diagnostic::error(format!("this expression has no finite value ({v})"))
                .at(e.span.clone())
                .with_label("expected a finite number"),
        );
    }
    Ok(v)
}
