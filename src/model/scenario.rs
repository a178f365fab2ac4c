//! Scenarios, `simulate NAME { ... }`: one elaboration for a run of the
//! file's single follower (`start = (x, y);`, an optional `leader = L;`) and
//! for a run of a formation (`start A = (x, y);` per follower), checked by
//! the same rules `simulate` applies to an ad-hoc run — the one start rule
//! of the hybrid layer ([`crate::hybrid::simulate::check_start`]) and, for a
//! team, the formation's placement rule
//! ([`crate::formation::FormationModel::check_placement`]) — so that a start
//! `check` passes is one `simulate` flies.

use std::collections::HashMap;
use std::sync::Arc;

use super::formation::FormationSpec;
use super::{Elaborator, Res, ScenarioSpec};
use crate::diagnostics::{Diagnostic, Span};
use crate::formation::FormationError;
use crate::hybrid::geometry::Region;
use crate::syntax::ast;

/// A single follower's leader: its region (ring, sector) and point.
type Leader = ((usize, usize), [f64; 2]);

/// Why a set of follower names picks no formation.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FormationChoiceError {
    #[error("the specification declares no formation")]
    NoFormation,
    #[error("`{0}` is given twice")]
    Twice(String),
    #[error("{} of formation {formation} {} no start", missing.join(", "), if missing.len() == 1 { "has" } else { "have" })]
    Missing {
        formation: String,
        missing: Vec<String>,
    },
    #[error("{} {} not a follower of any formation (formations: {known})", unknown.join(", "), if unknown.len() == 1 { "is" } else { "are" })]
    Unknown { unknown: Vec<String>, known: String },
    #[error("{} are not the followers of one formation (formations: {known})", names.join(", "))]
    Mixed { names: Vec<String>, known: String },
}

/// The formation whose followers `names` are (each once, any order): the
/// one rule for a declared team scenario and an ad-hoc `--start A=…` run.
pub fn formation_for<'a>(
    specs: &'a [Arc<FormationSpec>],
    names: &[&str],
) -> Result<&'a Arc<FormationSpec>, FormationChoiceError> {
    if specs.is_empty() {
        return Err(FormationChoiceError::NoFormation);
    }
    for (k, n) in names.iter().enumerate() {
        if names[..k].contains(n) {
            return Err(FormationChoiceError::Twice(n.to_string()));
        }
    }
    let known = || {
        specs
            .iter()
            .map(|s| s.describe())
            .collect::<Vec<_>>()
            .join("; ")
    };
    if let Some(s) = specs.iter().find(|s| s.has_followers(names)) {
        return Ok(s);
    }
    let followers = |s: &FormationSpec| -> Vec<String> {
        s.model
            .formation
            .followers
            .iter()
            .map(|f| f.name.clone())
            .collect()
    };
    let unknown: Vec<String> = names
        .iter()
        .filter(|n| !specs.iter().any(|s| followers(s).iter().any(|f| f == *n)))
        .map(|n| n.to_string())
        .collect();
    if !unknown.is_empty() {
        return Err(FormationChoiceError::Unknown {
            unknown,
            known: known(),
        });
    }
    // Every name is some formation's follower: a formation holding them all
    // is missing starts; otherwise they are mixed.
    match specs
        .iter()
        .find(|s| names.iter().all(|n| followers(s).iter().any(|f| f == n)))
    {
        Some(s) => Err(FormationChoiceError::Missing {
            formation: s.describe(),
            missing: followers(s)
                .into_iter()
                .filter(|f| !names.contains(&f.as_str()))
                .collect(),
        }),
        None => Err(FormationChoiceError::Mixed {
            names: names.iter().map(|n| n.to_string()).collect(),
            known: known(),
        }),
    }
}

/// The follower a placement error is about, to put the caret there.
pub fn blamed_follower(e: &FormationError) -> Option<&str> {
    match e {
        FormationError::Start { follower, .. }
        | FormationError::StartNearLeader { follower, .. }
        | FormationError::StartAtLeader { follower, .. } => Some(follower),
        FormationError::StartsTooClose { second, .. }
        | FormationError::UnsafeStart { second, .. } => Some(second),
        _ => None,
    }
}

/// A point given on the command line (`--start 14,6`, `--start 17@15deg`),
/// read with the file's own point syntax and evaluated by the file's own
/// rules (units, a distance ≥ 0), so that the two never disagree. The
/// parentheses of `(x, y)` may be left out.
pub fn point_arg(text: &str) -> Result<[f64; 2], Diagnostic> {
    let t = text.trim();
    let source = if t.contains('@') || t.starts_with('(') {
        t.to_string()
    } else {
        format!("({t})")
    };
    let file = crate::diagnostics::SourceFile::new("<command line>", source);
    let p = crate::syntax::parse_point(&file).map_err(|_| {
        Diagnostic::error(format!(
            "expected a point `X,Y` (m) or `D@A` (distance @ angle with its unit, `17@15deg`), got `{t}`"
        ))
    })?;
    let mut el = Elaborator::new(&file);
    match el.point(&p) {
        Ok(xy) => Ok(xy),
        Err(super::Reported) => Err(el
            .diags
            .into_iter()
            .next()
            .unwrap_or_else(|| Diagnostic::error("not a point"))),
    }
}

impl Elaborator {
    /// A single follower's start, checked where it is written by the one
    /// start rule against the file's partition.
    fn flyable_start(&mut self, xy: [f64; 2], span: &Span) -> Res<()> {
        if self.partition_poisoned() {
            return Err(super::Reported);
        }
        let Some(p) = self.design.spec().and_then(|s| s.partition()) else {
            let d = Diagnostic::error("a start needs a partition, but none is declared before it")
                .at(span.clone())
                .with_label("no partition yet");
            return self.error(d);
        };
        match crate::hybrid::simulate::check_start(&p, xy) {
            Ok(_) => Ok(()),
            Err(e) => {
                let d = Diagnostic::error(e.to_string())
                    .at(span.clone())
                    .with_label("this start cannot be flown");
                self.error(d)
            }
        }
    }

    /// `simulate NAME { ... }` (module header).
    pub(super) fn scenario(&mut self, s: &ast::ScenarioDecl) -> Res<()> {
        let mut start: Option<([f64; 2], Span)> = None;
        let mut team: Vec<(ast::Ident, [f64; 2], Span)> = Vec::new();
        // The leader (its region and point) and where it is named.
        let mut leader: Option<(Leader, Span)> = None;
        let mut duration = None;
        let mut supervisor = None;
        // Fields other than a follower's start may be given once (a
        // follower's second start has its own message below).
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for f in &s.fields {
            if f.follower.is_none() {
                self.field_once(&mut seen, &f.key)?;
            }
            match (f.key.name.as_str(), &f.follower, &f.value) {
                ("start", None, ast::ScenarioValue::Point(p)) => {
                    let xy = self.point(p)?;
                    self.flyable_start(xy, p.span())?;
                    start = Some((xy, p.span().clone()));
                }
                ("start", Some(who), ast::ScenarioValue::Point(p)) => {
                    if let Some((_, _, first)) = team.iter().find(|(n, _, _)| n.name == who.name) {
                        let d = Diagnostic::error(format!(
                            "follower `{}` is given two starts",
                            who.name
                        ))
                        .at(f.span.clone())
                        .with_label("second start")
                        .with_secondary(first.clone(), "first start");
                        return self.error(d);
                    }
                    let xy = self.point(p)?;
                    team.push((who.clone(), xy, f.span.clone()));
                }
                ("leader", None, ast::ScenarioValue::NoLeader(_)) => leader = None,
                ("leader", None, ast::ScenarioValue::Expr(e)) => {
                    let ast::ExprKind::Var(name) = &e.kind else {
                        let d = Diagnostic::error("expected a leader name or `none`")
                            .at(e.span.clone())
                            .with_label("not a leader");
                        return self.error(d);
                    };
                    match self.leaders.get(name) {
                        Some(l) => leader = Some(((l.region, l.point), e.span.clone())),
                        None if self.is_poisoned(name) => return Err(super::Reported),
                        None => {
                            let d = Diagnostic::error(format!("undeclared leader `{name}`"))
                                .at(e.span.clone())
                                .with_label("no leader of this name is declared before this point")
                                .with_hint("declare it with `leader L = R[i,j];`");
                            return self.error(d);
                        }
                    }
                }
                ("supervisor", None, ast::ScenarioValue::Expr(e)) => {
                    supervisor = Some(self.scenario_supervisor(e)?.name);
                }
                ("duration", None, ast::ScenarioValue::Expr(e)) => {
                    duration = Some(self.scenario_duration(e)?);
                }
                (key @ ("start" | "leader" | "duration" | "supervisor"), None, _) => {
                    let expected = match key {
                        "start" => "a point `(x, y)` or `distance @ angle`",
                        "leader" => "a leader name or `none`",
                        "supervisor" => "the name of a supervisor",
                        _ => "a time in seconds",
                    };
                    let d = Diagnostic::error(format!("wrong kind of value for `{key}`"))
                        .at(f.span.clone())
                        .with_label(format!("expected {expected}"));
                    return self.error(d);
                }
                (key, Some(who), _) => {
                    let d = Diagnostic::error(format!(
                        "`{key} {}` is not a field of a scenario",
                        who.name
                    ))
                    .at(f.span.clone())
                    .with_label("only a start is given per follower")
                    .with_hint("a formation's scenario has `start A = (x, y);` per follower (in A's own frame), `supervisor = S;` and `duration = T;`");
                    return self.error(d);
                }
                (other, None, _) => {
                    let d = Diagnostic::error(format!("unknown scenario field `{other}`"))
                        .at(f.key.span.clone())
                        .with_label("not a scenario field")
                        .with_hint("fields: supervisor, start (or `start A = ...` per follower of a formation), leader, duration");
                    return self.error(d);
                }
            }
        }
        if let (Some((_, single)), Some((_, _, first))) = (&start, team.first()) {
            let d = Diagnostic::error(format!(
                "scenario `{}` gives both a single follower's start and a formation's starts",
                s.name.name
            ))
            .at(single.clone())
            .with_label("the file's single follower")
            .with_secondary(first.clone(), "a formation's follower")
            .with_hint("a scenario flies either the file's follower (`start = ...`) or one formation's followers (`start A = ...`)");
            return self.error(d);
        }
        let missing = |what: &str| {
            Diagnostic::error(format!("scenario `{}` has no {what}", s.name.name))
                .at(s.name.span.clone())
                .with_label(format!("no `{what} = ...;` given"))
        };
        let Some(duration) = duration else {
            return self.error(missing("duration"));
        };
        let Some(supervisor) = supervisor else {
            return self.error(missing("supervisor"));
        };
        let line = self.file.line_col(s.span.start).0;
        if team.is_empty() {
            let Some((start, start_span)) = start else {
                return self.error(missing("start"));
            };
            // Simulation needs the certified controllers; certify now so
            // that an infeasible design is reported by `check` too.
            let certified = self.certified(&s.name.span)?;
            let p = &certified.design.partition;
            let region = crate::hybrid::simulate::check_start(p, start)
                .expect("the start was checked against this partition");
            if let Some((((i, j), _), at)) = &leader
                && region == (Region { i: *i, j: *j })
            {
                let d = Diagnostic::error(format!(
                    "the follower starts in the leader's region {region}"
                ))
                .at(start_span)
                .with_label("this start")
                .with_secondary(at.clone(), "the leader");
                return self.error(d);
            }
            self.scenarios.push(ScenarioSpec {
                name: s.name.name.clone(),
                supervisor,
                duration,
                formation: None,
                starts: vec![start],
                leader: leader.map(|(l, _)| l),
                line,
                span: Some(s.name.span.clone()),
            });
            return Ok(());
        }
        if let Some((_, at)) = &leader {
            let d = Diagnostic::error("a formation's scenario takes no leader")
                .at(at.clone())
                .with_label("the leader of a formation is the origin of the leader's frame")
                .with_hint(
                    "drop `leader = ...;`: every follower keeps `separation` from the leader",
                );
            return self.error(d);
        }
        let names: Vec<&str> = team.iter().map(|(n, _, _)| n.name.as_str()).collect();
        let spec = match formation_for(&self.formations.specs, &names) {
            Ok(spec) => spec.clone(),
            Err(_)
                if self.formations.specs.is_empty()
                    && self.poisoned.iter().any(|p| self.is_formation(p)) =>
            {
                return Err(super::Reported);
            }
            Err(e) => {
                let d = Diagnostic::error(format!("scenario `{}`: {e}", s.name.name))
                    .at(s.name.span.clone())
                    .with_label("give one start per follower of one formation")
                    .with_hint(
                        "declare the formation first, then give each of its followers a start: `start A = (x, y);`",
                    );
                return self.error(d);
            }
        };
        let ordered: Vec<[f64; 2]> = spec
            .in_follower_order(&team, |(n, _, _)| n.name.as_str())
            .into_iter()
            .map(|(_, xy, _)| *xy)
            .collect();
        if let Err(e) = spec.model.check_placement(&ordered) {
            let at = blamed_follower(&e)
                .and_then(|w| team.iter().find(|(n, _, _)| n.name == w))
                .map(|(_, _, sp)| sp.clone())
                .unwrap_or_else(|| s.name.span.clone());
            let d = Diagnostic::error(format!("scenario `{}`: {e}", s.name.name))
                .at(at)
                .with_label("this start");
            return self.error(d);
        }
        self.scenarios.push(ScenarioSpec {
            name: s.name.name.clone(),
            supervisor,
            duration,
            formation: Some(spec.name.clone()),
            starts: ordered,
            leader: None,
            line,
            span: Some(s.name.span.clone()),
        });
        Ok(())
    }
}
