//! The hybrid design statements: the polar partition, the velocity bound,
//! the vertex controllers, leaders and simulation scenarios. Each is checked
//! here against its source (so a diagnostic can point at the offending list
//! element) and collected into [`hybrid_bridge::DesignSpec`].

use super::expr::{self, compile_real};
use super::hybrid_bridge::{self, BoundSpec, ControllerSpec, DesignSpec, REGION_VARS, VertexExpr};
use super::{Elaborator, LeaderSpec, Res};
use crate::des::Automaton;
use crate::diagnostics::{Diagnostic, Span};
use crate::hybrid::Label;
use crate::syntax::ast::{self, FieldValue, Point};
use std::collections::{BTreeMap, HashMap};
use std::f64::consts::TAU;
use std::sync::Arc;

/// The name under which a failed velocity bound is poisoned (a keyword, so
/// no user name can clash with it).
pub(super) const BOUND: &str = "bound";
/// The same for a missing or failed partition (`partition` is a keyword).
const PARTITION: &str = "partition";

/// The largest horizon (m). Far beyond any formation, and small enough that
/// squared distances and areas stay finite and precise.
pub const MAX_HORIZON: f64 = 1e9;

/// The largest partition sctc accepts, in regions (see `docs/language.md`).
pub const MAX_PARTITION_REGIONS: usize = 20_000;

impl Elaborator {
    /// A scenario's `supervisor = NAME;`: the name of a declared automaton
    /// (what kind it is, and whether it may drive a run, is checked once all
    /// checks are known). Shared by single-follower and team scenarios.
    pub(super) fn scenario_supervisor(&mut self, e: &ast::Expr) -> Res<ast::Ident> {
        let ast::ExprKind::Var(name) = &e.kind else {
            let d = Diagnostic::error("expected the name of a supervisor")
                .at(e.span.clone())
                .with_label("not an automaton name");
            return self.error(d);
        };
        let id = ast::Ident {
            name: name.clone(),
            span: e.span.clone(),
        };
        // Only the error path of the lookup is wanted here: a supervisor
        // that exists need not be copied to be checked.
        let skipped = self
            .light
            .as_ref()
            .is_some_and(|l| l.skipped.contains(&id.name));
        if !skipped && !self.automata.iter().any(|a| a.name == id.name) {
            self.lookup_automaton(&id)?;
        }
        self.scenario_supervisors.push(id.clone());
        Ok(id)
    }

    /// A scenario's `duration = T;`: positive and at most
    /// [`super::MAX_DURATION_S`]. Shared by single-follower and team scenarios.
    pub(super) fn scenario_duration(&mut self, e: &ast::Expr) -> Res<f64> {
        let v = self.length(e, "the duration", "a time in seconds")?;
        if !(v > 0.0 && v <= super::MAX_DURATION_S) {
            let d = Diagnostic::error("`duration` must be positive (and at most 1e5 s)")
                .at(e.span.clone())
                .with_label("expected a positive time in seconds");
            return self.error(d);
        }
        Ok(v)
    }

    /// Refuses a scenario field given a second time (`seen` holds the
    /// fields given so far). Shared by single-follower and team scenarios.
    pub(super) fn field_once<'f>(
        &mut self,
        seen: &mut HashMap<&'f str, Span>,
        key: &'f ast::Ident,
    ) -> Res<()> {
        if let Some(first) = seen.get(key.name.as_str()) {
            let d = Diagnostic::error(format!("field `{}` is given twice", key.name))
                .at(key.span.clone())
                .with_label("second value")
                .with_secondary(first.clone(), "first value");
            return self.error(d);
        }
        seen.insert(&key.name, key.span.clone());
        Ok(())
    }

    pub(super) fn real(&mut self, e: &ast::Expr) -> Res<f64> {
        let r = expr::eval_real(e, &self.consts);
        self.lift(r)
    }

    /// A real value that is not an angle — a length, speed or time, `what`
    /// being `expected` — refused with the caret on the angle unit (or
    /// angle constant) it is written with: `separation = 360deg` was read
    /// as 6.283 m, and `(-8, 1e9deg)` as a point.
    pub(super) fn length(&mut self, e: &ast::Expr, what: &str, expected: &str) -> Res<f64> {
        if let Some((span, shown)) = expr::angle_in(e, &self.consts) {
            let d = Diagnostic::error(format!("{what} is written with {shown}"))
                .at(span)
                .with_label(format!("expected {expected}, not an angle"))
                .with_hint(
                    "`deg` and `rad` make a number an angle; drop the unit, or give a point as `distance @ angle`",
                );
            return self.error(d);
        }
        self.real(e)
    }

    fn whole(&mut self, e: &ast::Expr, what: &str, min: i64) -> Res<usize> {
        let env = expr::Env::new(&self.consts);
        let v = expr::eval_int(e, &env);
        let v = self.lift(v)?;
        if v < min {
            let d = Diagnostic::error(format!("{what} must be at least {min}, got {v}"))
                .at(e.span.clone())
                .with_label(format!("expected at least {min}"));
            return self.error(d);
        }
        Ok(v as usize)
    }

    pub(super) fn point(&mut self, p: &Point) -> Res<[f64; 2]> {
        match p {
            Point::Cartesian(x, y, _) => {
                let x = self.length(x, "the x coordinate", "a coordinate (m or m/s)");
                let y = self.length(y, "the y coordinate", "a coordinate (m or m/s)");
                Ok([x?, y?])
            }
            Point::Polar(re, te, _) => {
                if let Some((span, shown)) = expr::angle_in(re, &self.consts) {
                    let d = Diagnostic::error(format!(
                        "the distance of `distance @ angle` is written with {shown}"
                    ))
                    .at(span)
                    .with_label("expected a distance (m or m/s), not an angle")
                    .with_hint(
                        "write the distance first and the angle after `@`, e.g. `17 @ 15deg`",
                    );
                    return self.error(d);
                }
                let (r, t) = (self.real(re)?, self.real(te)?);
                // A plain number as the angle is ambiguous (`14 @ 200` was
                // read as 200 rad): its unit is required, as on the command
                // line. An expression of `pi` or a region's angles is in
                // radians by construction, and 0 is 0 in any unit.
                if t != 0.0 && bare_number(te) {
                    let text = fmt_num(t);
                    let d = Diagnostic::error(format!(
                        "the angle `{text}` needs its unit: `{text}deg` or `{text}rad`"
                    ))
                    .at(te.span.clone())
                    .with_label("an angle without a unit");
                    return self.error(d);
                }
                if r < 0.0 {
                    let d = Diagnostic::error(format!(
                        "the distance of `distance @ angle` must not be negative, got {}",
                        fmt_num(r)
                    ))
                    .at(re.span.clone())
                    .with_label("expected a distance ≥ 0")
                    .with_hint(format!(
                        "for the opposite direction turn the angle by 180deg, e.g. `{} @ {}deg`",
                        fmt_num(-r),
                        fmt_num(((t.to_degrees() + 180.0) % 360.0 * 1e6).round() / 1e6)
                    ));
                    return self.error(d);
                }
                Ok([r * t.cos(), r * t.sin()])
            }
        }
    }

    /// Rejects a radius beyond [`MAX_HORIZON`] at its expression, before the
    /// geometry squares it into an infinity.
    fn not_too_far(&mut self, r: f64, span: &Span, what: &str) -> Res<()> {
        if r <= MAX_HORIZON {
            return Ok(());
        }
        let d = Diagnostic::error(format!(
            "{what} {} is too large; sctc accepts radii up to {} m",
            fmt_num(r),
            fmt_num(MAX_HORIZON)
        ))
        .at(span.clone())
        .with_label(format!("expected at most {}", fmt_num(MAX_HORIZON)))
        .with_hint("the horizon is a distance in metres, e.g. `horizon = 20;`");
        self.error(d)
    }

    /// Refuses a count of rings or sectors (`what`) at `span` before it
    /// sizes anything, when `count` of them with `other` of the other kind
    /// (rings already known; 1 when not yet) make more than
    /// [`MAX_PARTITION_REGIONS`] regions.
    fn room_for_regions(&mut self, count: usize, other: usize, span: &Span, what: &str) -> Res<()> {
        let regions = (count as u128) * (other.max(1) as u128);
        // Every ring has at least two sectors.
        let at_least = if what == "rings" {
            2 * regions
        } else {
            regions
        };
        if at_least <= MAX_PARTITION_REGIONS as u128 {
            return Ok(());
        }
        let d = Diagnostic::error(format!(
            "{count} {what} make a partition of {}{at_least} regions; sctc handles at most {MAX_PARTITION_REGIONS}",
            if what == "rings" { "at least " } else { "" }
        ))
        .at(span.clone())
        .with_label(if what == "rings" {
            format!("{count} rings (each of at least 2 sectors)")
        } else {
            format!("{count} sectors in each of {other} rings")
        })
        .with_hint("use fewer rings or sectors (docs/language.md, Limits)");
        self.error(d)
    }

    /// Checks that a list starts at 0 and strictly increases, pointing at the
    /// first element that does not.
    fn increasing(
        &mut self,
        what: &str,
        vals: &[f64],
        exprs: &[&ast::Expr],
        span: &Span,
    ) -> Res<()> {
        if vals.len() < 2 {
            let d = Diagnostic::error(format!(
                "{what} need at least two values, got {}",
                vals.len()
            ))
            .at(span.clone())
            .with_label("too few values");
            return self.error(d);
        }
        if vals[0].abs() > 1e-12 {
            let d = Diagnostic::error(format!(
                "{what} must start at 0, but the first is {}",
                vals[0]
            ))
            .at(exprs[0].span.clone())
            .with_label("expected 0");
            return self.error(d);
        }
        for k in 1..vals.len() {
            if vals[k] <= vals[k - 1] {
                let d = Diagnostic::error(format!(
                    "{what} must be strictly increasing, but {} is not greater than {}",
                    fmt_num(vals[k]),
                    fmt_num(vals[k - 1])
                ))
                .at(exprs[k].span.clone())
                .with_label(format!(
                    "expected a value greater than {}",
                    fmt_num(vals[k - 1])
                ))
                .with_secondary(exprs[k - 1].span.clone(), "the previous value")
                .with_hint(
                    "list the values from the inside out (radii) or anticlockwise from 0 (angles)",
                );
                return self.error(d);
            }
        }
        Ok(())
    }

    /// `partition P { ... }`. The first partition is the file's design
    /// (`derive`, regions `R[i,j]`, leaders, scenarios); later ones are
    /// followers' partitions, named by `follower A = (x, y) { partition = P2; }`.
    pub(super) fn partition(&mut self, p: &ast::PartitionDecl) -> Res<()> {
        let extra = self.design.partition.is_some();
        let mut fields: HashMap<&str, &ast::PartitionField> = HashMap::new();
        for f in &p.fields {
            const FIELDS: [&str; 5] = ["horizon", "rings", "sectors", "radii", "angles"];
            if !FIELDS.contains(&f.key.name.as_str()) {
                let given = |k: &str| p.fields.iter().any(|g| g.key.name == k);
                // The likely intent: a close spelling, or else the field a
                // uniform partition still lacks.
                let is_list = matches!(f.value, FieldValue::List(..));
                let meant = super::closest(&f.key.name, &FIELDS)
                    .filter(|m| !given(m) && matches!(*m, "radii" | "angles") == is_list)
                    .or_else(|| {
                        (!is_list && given("rings") && !given("horizon")).then_some("horizon")
                    });
                let hint = match meant {
                    Some(m) => format!("did you mean `{m}`? Fields: horizon, rings, sectors (uniform) or radii, angles (explicit lists)"),
                    None => "fields: horizon, rings, sectors (uniform) or radii, angles (explicit lists)".to_string(),
                };
                let d = Diagnostic::error(format!("unknown partition field `{}`", f.key.name))
                    .at(f.key.span.clone())
                    .with_label("not a partition field")
                    .with_hint(hint);
                return self.error(d);
            }
            if let Some(first) = fields.get(f.key.name.as_str()) {
                let d = Diagnostic::error(format!("field `{}` is given twice", f.key.name))
                    .at(f.key.span.clone())
                    .with_label("second value")
                    .with_secondary(first.key.span.clone(), "first value");
                return self.error(d);
            }
            fields.insert(&f.key.name, f);
        }
        let scalar = |el: &mut Elaborator, f: &ast::PartitionField| -> Res<ast::Expr> {
            match &f.value {
                FieldValue::Scalar(e) => Ok(e.clone()),
                FieldValue::List(_, s) => {
                    let d = Diagnostic::error(format!("`{}` takes a single number", f.key.name))
                        .at(s.clone())
                        .with_label("expected a number, not a list");
                    el.error(d)
                }
            }
        };
        let list = |el: &mut Elaborator, f: &ast::PartitionField| -> Res<Vec<ast::Expr>> {
            match &f.value {
                FieldValue::List(v, _) => Ok(v.clone()),
                FieldValue::Scalar(e) => {
                    let d =
                        Diagnostic::error(format!("`{}` takes a list `[a, b, ...]`", f.key.name))
                            .at(e.span.clone())
                            .with_label("expected a list");
                    el.error(d)
                }
            }
        };
        let horizon = match fields.get("horizon") {
            Some(f) => {
                let e = scalar(self, f)?;
                let h = self.length(&e, "the horizon", "a radius in metres")?;
                if h <= 0.0 {
                    let d = Diagnostic::error(format!(
                        "the horizon must be positive, got {}",
                        fmt_num(h)
                    ))
                    .at(e.span.clone())
                    .with_label("expected a positive radius");
                    return self.error(d);
                }
                self.not_too_far(h, &e.span, "the horizon")?;
                Some((h, e.span.clone()))
            }
            None => None,
        };
        let radii = match (fields.get("radii"), fields.get("rings")) {
            (Some(r), Some(n)) => {
                let d = Diagnostic::error("give either `radii` or `rings`, not both")
                    .at(n.key.span.clone())
                    .with_label("`rings` conflicts with the explicit radii")
                    .with_secondary(r.key.span.clone(), "explicit radii here");
                return self.error(d);
            }
            (Some(r), None) => {
                let es = list(self, r)?;
                let mut vals = Vec::new();
                for e in &es {
                    vals.push(self.length(e, "a radius", "a radius in metres")?);
                }
                let refs: Vec<&ast::Expr> = es.iter().collect();
                let span = match &r.value {
                    FieldValue::List(_, s) => s.clone(),
                    FieldValue::Scalar(e) => e.span.clone(),
                };
                self.increasing("radii", &vals, &refs, &span)?;
                let last = *vals.last().unwrap_or(&0.0);
                self.not_too_far(last, &refs[refs.len() - 1].span, "the last radius")?;
                if let Some((h, hs)) = &horizon {
                    let last = *vals.last().unwrap_or(&0.0);
                    if (last - h).abs() > 1e-9 {
                        let d = Diagnostic::error(format!(
                            "the last radius {} differs from the horizon {}",
                            fmt_num(last),
                            fmt_num(*h)
                        ))
                        .at(refs[refs.len() - 1].span.clone())
                        .with_label("expected the horizon")
                        .with_secondary(hs.clone(), "horizon given here");
                        return self.error(d);
                    }
                }
                vals
            }
            (None, Some(n)) => {
                let e = scalar(self, n)?;
                let rings = self.whole(&e, "the number of rings", 1)?;
                let Some((h, _)) = horizon else {
                    let d = Diagnostic::error("a uniform partition needs its horizon")
                        .at(p.name.span.clone())
                        .with_label("no `horizon` given")
                        .with_hint("add `horizon = 20;` (the control horizon R_m in metres)");
                    return self.error(d);
                };
                // The count is checked before it sizes anything: a file of
                // 60 bytes asked for 2^31 rings (17 GB of radii).
                self.room_for_regions(rings, 1, &e.span, "rings")?;
                // h · (k / n), not h · k / n: the product must not overflow.
                (0..=rings).map(|k| h * (k as f64 / rings as f64)).collect()
            }
            (None, None) => {
                let d = Diagnostic::error(format!("partition `{}` has no rings", p.name.name))
                    .at(p.name.span.clone())
                    .with_label("neither `rings` nor `radii` is given")
                    .with_hint("add `horizon = 20; rings = 4;` or `radii = [0, 5, 10, 20];`");
                return self.error(d);
            }
        };
        let angles = match (fields.get("angles"), fields.get("sectors")) {
            (Some(a), Some(n)) => {
                let d = Diagnostic::error("give either `angles` or `sectors`, not both")
                    .at(n.key.span.clone())
                    .with_label("`sectors` conflicts with the explicit angles")
                    .with_secondary(a.key.span.clone(), "explicit angles here");
                return self.error(d);
            }
            (Some(a), None) => {
                let es = list(self, a)?;
                let mut vals = Vec::new();
                for e in &es {
                    vals.push(self.real(e)?);
                }
                let refs: Vec<&ast::Expr> = es.iter().collect();
                let span = match &a.value {
                    FieldValue::List(_, s) => s.clone(),
                    FieldValue::Scalar(e) => e.span.clone(),
                };
                self.increasing("angles", &vals, &refs, &span)?;
                let last = *vals.last().unwrap_or(&0.0);
                if (last - TAU).abs() > 1e-9 {
                    let d = Diagnostic::error(format!(
                        "the angles must end at 360deg (2*pi), but the last is {}",
                        fmt_num(last)
                    ))
                    .at(refs[refs.len() - 1].span.clone())
                    .with_label("expected 360deg")
                    .with_hint(
                        "the sectors must close the circle; end the list with `360deg` or `2*pi`",
                    );
                    return self.error(d);
                }
                if vals.len() < 3 {
                    let d = Diagnostic::error("a partition needs at least two sectors")
                        .at(span)
                        .with_label("one sector is the whole disk");
                    return self.error(d);
                }
                vals
            }
            (None, Some(n)) => {
                let e = scalar(self, n)?;
                let sectors = self.whole(&e, "the number of sectors", 2)?;
                self.room_for_regions(sectors, radii.len() - 1, &e.span, "sectors")?;
                (0..=sectors)
                    .map(|k| TAU * k as f64 / sectors as f64)
                    .collect()
            }
            (None, None) => {
                let d = Diagnostic::error(format!("partition `{}` has no sectors", p.name.name))
                    .at(p.name.span.clone())
                    .with_label("neither `sectors` nor `angles` is given")
                    .with_hint(
                        "add `sectors = 12;` or `angles = [0deg, 90deg, 180deg, 270deg, 360deg];`",
                    );
                return self.error(d);
            }
        };
        // Every region is certified for every label (a dense sampled check
        // each) and `collision_free` checks every leader region; at this
        // size formation.sct with every check takes about 6 s on the
        // 2-core machine of docs/benchmarks.md (`cargo bench --bench elaborate`).
        const MAX_REGIONS: usize = MAX_PARTITION_REGIONS;
        let regions = (radii.len() - 1) * (angles.len() - 1);
        if regions > MAX_REGIONS {
            let d = Diagnostic::error(format!(
                "the partition has {regions} regions; sctc handles at most {MAX_REGIONS}"
            ))
            .at(p.name.span.clone())
            .with_label("too many regions")
            .with_hint("use fewer rings or sectors");
            return self.error(d);
        }
        if extra {
            self.formations
                .partitions
                .insert(p.name.name.clone(), (radii, angles, p.name.span.clone()));
            return Ok(());
        }
        self.design.partition = Some((p.name.name.clone(), radii, angles, p.name.span.clone()));
        self.design.changed();
        Ok(())
    }

    pub(super) fn bound(&mut self, b: &ast::BoundDecl) -> Res<()> {
        let span = b.span().clone();
        if let Some((_, first)) = &self.design.bound {
            let d = Diagnostic::error("the velocity bound is given twice")
                .at(span)
                .with_label("second bound")
                .with_secondary(first.clone(), "first bound");
            return self.error(d);
        }
        let spec = self.bound_spec(b)?;
        self.design.bound = Some((spec, span));
        self.design.changed();
        Ok(())
    }

    /// The value of a bound declaration (the file's, or a follower's own).
    pub(super) fn bound_spec(&mut self, b: &ast::BoundDecl) -> Res<BoundSpec> {
        let span = b.span().clone();
        Ok(match b {
            ast::BoundDecl::Disk { radius, .. } => {
                let r = self.length(radius, "the speed bound", "a speed in m/s")?;
                if r <= 0.0 {
                    let d = Diagnostic::error(format!(
                        "the speed bound must be positive, got {}",
                        fmt_num(r)
                    ))
                    .at(radius.span.clone())
                    .with_label("expected a positive speed");
                    return self.error(d);
                }
                BoundSpec::Disk { radius: r }
            }
            ast::BoundDecl::Polygon { vertices, .. } => {
                let mut vs = Vec::new();
                for v in vertices {
                    vs.push(self.point(v)?);
                }
                if vs.len() < 3 {
                    let d = Diagnostic::error(format!(
                        "a polygon needs at least 3 vertices, got {}",
                        vs.len()
                    ))
                    .at(span.clone())
                    .with_label("too few vertices");
                    return self.error(d);
                }
                if let Err(msg) = convex_around_origin(&vs) {
                    let d = Diagnostic::error(format!("the velocity polygon {msg}"))
                        .at(span.clone())
                        .with_label("expected a convex polygon with the origin inside")
                        .with_hint("list the vertices in order around the origin");
                    return self.error(d);
                }
                BoundSpec::Polygon { vertices: vs }
            }
        })
    }

    /// The vertex values of controller declaration `c` (top level or a
    /// follower's), with where each explicit value is written.
    /// `bound` is the velocity bound the controller is certified under,
    /// when known here: an `auto` speed no direction of it allows is one
    /// error at the speed, not one per label and region.
    pub(super) fn controller_spec(
        &mut self,
        bound: Option<&BoundSpec>,
        c: &ast::ControllerDecl,
    ) -> Res<(ControllerSpec, Option<[Span; 4]>)> {
        let mut vertex_spans: Option<[Span; 4]> = None;
        let spec = match &c.body {
            ast::ControllerBody::Auto { args, span } => {
                let mut speed = None;
                let mut margin = None;
                for (k, v) in args {
                    let slot = match k.name.as_str() {
                        "speed" => &mut speed,
                        "margin" => &mut margin,
                        _ => {
                            let d = Diagnostic::error(format!(
                                "unknown argument `{}` of `auto`",
                                k.name
                            ))
                            .at(k.span.clone())
                            .with_label("expected `speed` or `margin`");
                            return self.error(d);
                        }
                    };
                    if slot.is_some() {
                        let d = Diagnostic::error(format!("argument `{}` is given twice", k.name))
                            .at(k.span.clone())
                            .with_label("second value");
                        return self.error(d);
                    }
                    *slot = Some(v.clone());
                }
                let Some(speed) = speed else {
                    let d = Diagnostic::error("`auto` needs a speed")
                        .at(span.clone())
                        .with_label("no `speed = ...` given")
                        .with_hint("write `auto(speed = 1, margin = 0.05)`");
                    return self.error(d);
                };
                let s = self.length(&speed, "the speed of `auto`", "a speed in m/s")?;
                let m = match margin {
                    Some(m) => self.length(&m, "the margin of `auto`", "a speed in m/s")?,
                    None => 0.05,
                };
                if s <= 0.0 || m < 0.0 {
                    let d = Diagnostic::error(
                        "`auto` needs a positive speed and a non-negative margin",
                    )
                    .at(span.clone())
                    .with_label(format!(
                        "speed {}, margin {}",
                        fmt_num(s),
                        fmt_num(m)
                    ));
                    return self.error(d);
                }
                if let Some(b) = bound
                    && s >= b.largest_speed()
                {
                    let d = Diagnostic::error(format!(
                        "`auto(speed = {})` asks for a speed that no direction of the velocity bound allows",
                        fmt_num(s)
                    ))
                    .at(speed.span.clone())
                    .with_label(format!(
                        "not below the bound's largest speed, {}",
                        fmt_num(b.largest_speed())
                    ))
                    .with_hint(format!(
                        "the bound is {}; choose a speed below it (vertex values must lie strictly inside)",
                        b.describe()
                    ));
                    return self.error(d);
                }
                ControllerSpec::Auto {
                    speed: s,
                    margin: m,
                }
            }
            ast::ControllerBody::Explicit { vertices, span } => {
                let mut slots: [Option<(VertexExpr, Span)>; 4] = [None, None, None, None];
                for v in vertices {
                    let k = match v.vertex.name.as_str() {
                        "v0" => 0,
                        "v1" => 1,
                        "v2" => 2,
                        "v3" => 3,
                        other => {
                            let d = Diagnostic::error(format!("`{other}` is not a vertex"))
                                .at(v.vertex.span.clone())
                                .with_label("expected v0, v1, v2 or v3")
                                .with_hint("v0 = (r_i, θ_j), v1 = (r_i+1, θ_j), v2 = (r_i, θ_j+1), v3 = (r_i+1, θ_j+1)");
                            return self.error(d);
                        }
                    };
                    if let Some((_, first)) = &slots[k] {
                        let d =
                            Diagnostic::error(format!("vertex `{}` is given twice", v.vertex.name))
                                .at(v.vertex.span.clone())
                                .with_label("second value")
                                .with_secondary(first.clone(), "first value");
                        return self.error(d);
                    }
                    let (polar, a, b) = match &v.value {
                        Point::Polar(a, b, _) => (true, a, b),
                        Point::Cartesian(a, b, _) => (false, a, b),
                    };
                    // A velocity's components, or its magnitude, are no angles.
                    let speeds = if polar { vec![a] } else { vec![a, b] };
                    if let Some((span, shown)) =
                        speeds.iter().find_map(|e| expr::angle_in(e, &self.consts))
                    {
                        let d = Diagnostic::error(format!(
                            "a vertex value's speed is written with {shown}"
                        ))
                        .at(span)
                        .with_label("expected a speed in m/s, not an angle")
                        .with_hint(
                            "write `speed @ angle` (`1 @ theta_j + 45deg`) or `(vx, vy)` in m/s",
                        );
                        return self.error(d);
                    }
                    let ca = compile_real(a, &self.consts, &REGION_VARS);
                    let ca = self.lift(ca)?;
                    let cb = compile_real(b, &self.consts, &REGION_VARS);
                    let cb = self.lift(cb)?;
                    slots[k] = Some((
                        VertexExpr {
                            polar,
                            a: ca,
                            b: cb,
                        },
                        v.value.span().clone(),
                    ));
                }
                let given = slots.iter().filter(|s| s.is_some()).count();
                if given != 4 {
                    let missing: Vec<String> = (0..4)
                        .filter(|k| slots[*k].is_none())
                        .map(|k| format!("v{k}"))
                        .collect();
                    let d = Diagnostic::error(format!(
                        "a vertex controller needs 4 vertex values, but {given} {} given",
                        if given == 1 { "was" } else { "were" }
                    ))
                    .at(c.labels.first().map_or(span.clone(), |l| l.span.clone()))
                    .with_label(format!("missing {}", missing.join(", ")))
                    .with_hint(
                        "give u(v0), u(v1), u(v2) and u(v3), e.g. `v0 = 1 @ theta_j + pi/4;`",
                    );
                    return self.error(d);
                }
                let [a, b, cc, d] = slots.map(|s| s.expect("all four given"));
                vertex_spans = Some([a.1, b.1, cc.1, d.1]);
                let [a, b, cc, d] = [a.0, b.0, cc.0, d.0];
                ControllerSpec::Explicit(Arc::new([a, b, cc, d]))
            }
        };
        for l in &c.labels {
            self.controller_label(l)?;
        }
        Ok((spec, vertex_spans))
    }

    /// Checks that `l` names one of the five controller labels.
    fn controller_label(&mut self, l: &ast::Name) -> Res<()> {
        if !l.indices.is_empty() || Label::from_event_name(&l.base.name).is_none() {
            let d = Diagnostic::error(format!(
                "`{}` is not a controller label",
                self.file.text[l.span.start..l.span.end].trim()
            ))
            .at(l.span.clone())
            .with_label("expected a controller label")
            .with_hint(format!(
                "labels: {}",
                Label::ALL.map(Label::event_name).join(", ")
            ));
            return self.error(d);
        }
        Ok(())
    }

    pub(super) fn controller(&mut self, c: &ast::ControllerDecl) -> Res<()> {
        let bound = self.design.bound.as_ref().map(|(b, _)| b.clone());
        let (spec, vertex_spans) = self.controller_spec(bound.as_ref(), c)?;
        for l in &c.labels {
            if let Some((_, first)) = self.design.controllers.get(&l.base.name) {
                let d =
                    Diagnostic::error(format!("controller `{}` is declared twice", l.base.name))
                        .at(l.span.clone())
                        .with_label("second declaration")
                        .with_secondary(first.clone(), "first declared here");
                return self.error(d);
            }
            self.design
                .controllers
                .insert(l.base.name.clone(), (spec.clone(), l.span.clone()));
            if let Some(spans) = &vertex_spans {
                self.design
                    .vertex_spans
                    .insert(l.base.name.clone(), spans.clone());
            }
            self.design.changed();
        }
        Ok(())
    }

    /// True when no partition is in effect because its declaration failed.
    pub(super) fn partition_poisoned(&self) -> bool {
        self.design.partition.is_none()
            && (self.poisoned.contains(PARTITION)
                || self.symbols.iter().any(|(n, (k, _))| {
                    *k == super::SymbolKind::Partition && self.poisoned.contains(n)
                }))
    }

    /// The design as far as it is declared, or an error at `span` saying
    /// what is missing.
    pub(super) fn design_for(&mut self, span: &Span) -> Res<Option<DesignSpec>> {
        if self.partition_poisoned()
            || (self.design.bound.is_none() && self.poisoned.contains(BOUND))
        {
            return Err(super::Reported);
        }
        let Some(spec) = self.design.spec() else {
            let d = Diagnostic::error("this needs a partition, but none is declared before it")
                .at(span.clone())
                .with_label("no partition yet")
                .with_hint(
                    "declare `partition P { horizon = 20; rings = 4; sectors = 12; }` first",
                );
            // Said once: later statements that need it stay silent.
            self.poisoned.insert(PARTITION.to_string());
            return self.error(d);
        };
        if spec.bound.is_none() {
            self.poisoned.insert(BOUND.to_string());
            let d =
                Diagnostic::error("this needs a velocity bound, but none is declared before it")
                    .at(span.clone())
                    .with_label("no velocity bound yet")
                    .with_hint("declare `bound |u| < 1.5;` first");
            return self.error(d);
        }
        Ok(Some(spec))
    }

    pub(super) fn derive(
        &mut self,
        partition: &ast::Ident,
        leader: Option<&ast::Ident>,
        span: &Span,
    ) -> Res<Automaton> {
        if self.partition_poisoned() {
            // Its events are unknown too: uses of them stay silent.
            self.derive_events_unknown = true;
            return Err(super::Reported);
        }
        match &self.design.partition {
            Some((name, ..)) if *name == partition.name => {}
            Some((name, _, _, first))
                if self.formations.partitions.contains_key(&partition.name) =>
            {
                let d = Diagnostic::error(format!(
                    "`derive` takes the file's partition `{name}`, not a follower's partition"
                ))
                .at(partition.span.clone())
                .with_label("a partition for followers of a formation")
                .with_secondary(first.clone(), format!("the file's partition is `{name}`"))
                .with_hint("a formation's joint plant, with every follower's own partition, is `derive(V)`");
                return self.error(d);
            }
            Some((name, _, _, first)) => {
                let d = Diagnostic::error(format!("undeclared partition `{}`", partition.name))
                    .at(partition.span.clone())
                    .with_label("not the declared partition")
                    .with_secondary(first.clone(), format!("the partition is called `{name}`"));
                return self.error(d);
            }
            None => {
                let d = Diagnostic::error(format!("undeclared partition `{}`", partition.name))
                    .at(partition.span.clone())
                    .with_label("no partition is declared before this point")
                    .with_hint(
                        "declare `partition P { horizon = 20; rings = 4; sectors = 12; }` first",
                    );
                self.poisoned.insert(PARTITION.to_string());
                return self.error(d);
            }
        }
        self.design_for(span)?;
        let region = self.leader_region(leader)?;
        let certified = self.certified(span)?;
        Ok(hybrid_bridge::derive_plant(&certified, region).automaton)
    }

    /// The region of the leader named by `leader`, if one is named.
    pub(super) fn leader_region(
        &mut self,
        leader: Option<&ast::Ident>,
    ) -> Res<Option<(usize, usize)>> {
        let Some(l) = leader else {
            return Ok(None);
        };
        match self.leaders.get(&l.name) {
            Some(s) => Ok(Some(s.region)),
            None if self.is_poisoned(&l.name) => Err(super::Reported),
            None => {
                let d = Diagnostic::error(format!("undeclared leader `{}`", l.name))
                    .at(l.span.clone())
                    .with_label("no leader of this name is declared before this point")
                    .with_hint("declare it with `leader L = R[i,j];`");
                self.error(d)
            }
        }
    }

    /// The certified design (computed on first use); infeasible controllers
    /// are reported at the failing vertex value (or the controller's
    /// declaration), once: a failed certification is remembered until the
    /// design changes.
    pub(super) fn certified(&mut self, span: &Span) -> Res<Arc<hybrid_bridge::Certified>> {
        if let Some(c) = &self.design.certified {
            return Ok(c.clone());
        }
        if self.design.certify_failed {
            return Err(super::Reported);
        }
        let Some(spec) = self.design_for(span)? else {
            return Err(super::Reported);
        };
        match hybrid_bridge::certify(&spec) {
            Ok(c) => {
                let c = Arc::new(c);
                self.design.certified = Some(c.clone());
                Ok(c)
            }
            Err(errors) => {
                self.design.certify_failed = true;
                self.report_certify_errors(errors, span, None, &BTreeMap::new());
                Err(super::Reported)
            }
        }
    }

    /// Reports failed certificates at the failing vertex value (or the
    /// controller's declaration, or `span`), one diagnostic each; `design`
    /// adds a note at the design they were certified in (a follower's);
    /// `own` are the follower's own controllers (label, where it is written,
    /// where its vertex values are), which are placed there, not at the file's.
    pub(super) fn report_certify_errors(
        &mut self,
        errors: Vec<hybrid_bridge::CertifyError>,
        span: &Span,
        design: Option<(Span, String)>,
        own: &BTreeMap<String, (Span, Option<[Span; 4]>)>,
    ) {
        for e in errors {
            let label = e.label.as_deref();
            let (vertex_span, controller_span) = match label.and_then(|l| own.get(l)) {
                Some((at, vertices)) => (
                    e.vertex
                        .and_then(|k| vertices.as_ref().map(|v| v[k].clone())),
                    Some(at.clone()),
                ),
                None => (
                    label
                        .zip(e.vertex)
                        .and_then(|(l, k)| self.design.vertex_spans.get(l).map(|s| s[k].clone())),
                    label.and_then(|l| self.design.controllers.get(l).map(|(_, s)| s.clone())),
                ),
            };
            let d = e.diagnostic;
            let d = if d.span.is_some() {
                d
            } else if let Some(v) = vertex_span {
                let d = d.at(v);
                match controller_span {
                    Some(c) => d.with_secondary(c, "in this controller"),
                    None => d,
                }
            } else {
                d.at(controller_span.unwrap_or_else(|| span.clone()))
            };
            let d = if d.label.is_none() {
                d.with_label("this controller")
            } else {
                d
            };
            let d = match &design {
                Some((at, what)) => d.with_secondary(at.clone(), what.clone()),
                None => d,
            };
            self.diags.push(d);
        }
    }

    /// Checks that (i, j) is a region of the declared partition.
    fn region(&mut self, i: i64, j: i64, span: &Span) -> Res<(usize, usize)> {
        if self.partition_poisoned() {
            return Err(super::Reported);
        }
        let Some((_, radii, angles, _)) = &self.design.partition else {
            let d = Diagnostic::error("a region needs a partition, but none is declared before it")
                .at(span.clone())
                .with_label("no partition yet");
            return self.error(d);
        };
        let (rings, sectors) = (radii.len() as i64 - 1, angles.len() as i64 - 1);
        if !(1..=rings).contains(&i) || !(1..=sectors).contains(&j) {
            let d = Diagnostic::error(format!("region R[{i},{j}] is outside the partition"))
                .at(span.clone())
                .with_label(format!("rings run 1..{rings} and sectors 1..{sectors}"));
            return self.error(d);
        }
        Ok((i as usize, j as usize))
    }

    pub(super) fn leader(&mut self, l: &ast::LeaderDecl) -> Res<()> {
        let (region, point) = match &l.position {
            ast::LeaderPos::Region(n) => {
                if n.base.name != "R" || n.indices.len() != 2 {
                    let d = Diagnostic::error("a leader sits in a region `R[i,j]` or at a point")
                        .at(n.span.clone())
                        .with_label("expected `R[i,j]`, `(x, y)` or `distance @ angle`");
                    return self.error(d);
                }
                let env = expr::Env::new(&self.consts);
                let i = expr::eval_int(&n.indices[0], &env);
                let j = expr::eval_int(&n.indices[1], &env);
                let (i, j) = (self.lift(i)?, self.lift(j)?);
                let region = self.region(i, j, &n.span)?;
                (region, self.region_centre(region))
            }
            ast::LeaderPos::Point(p) => {
                let xy = self.point(p)?;
                (self.locate(xy, p.span())?, xy)
            }
        };
        self.leaders.insert(
            l.name.name.clone(),
            LeaderSpec {
                name: l.name.name.clone(),
                region,
                point,
            },
        );
        Ok(())
    }

    /// The centre of region (i, j) in polar coordinates, as a Cartesian point.
    fn region_centre(&self, (i, j): (usize, usize)) -> [f64; 2] {
        let Some((_, radii, angles, _)) = &self.design.partition else {
            return [0.0, 0.0];
        };
        let r = (radii[i - 1] + radii[i]) / 2.0;
        let t = (angles[j - 1] + angles[j]) / 2.0;
        [r * t.cos(), r * t.sin()]
    }

    fn locate(&mut self, xy: [f64; 2], span: &Span) -> Res<(usize, usize)> {
        if self.partition_poisoned() {
            return Err(super::Reported);
        }
        let Some(spec) = self.design.spec() else {
            let d = Diagnostic::error("a point needs a partition, but none is declared before it")
                .at(span.clone())
                .with_label("no partition yet");
            return self.error(d);
        };
        match spec.locate(xy) {
            Some(r) => Ok(r),
            None => {
                let d = Diagnostic::error(format!(
                    "the point ({}, {}) is outside the control horizon",
                    fmt_num(xy[0]),
                    fmt_num(xy[1])
                ))
                .at(span.clone())
                .with_label(format!(
                    "expected a distance below {} from the origin",
                    fmt_num(*spec.radii.last().unwrap_or(&0.0))
                ));
                self.error(d)
            }
        }
    }
}

/// True when `e` is made of unit-less number literals only (no name, no
/// unit): a plain number, whose meaning as an angle would be a guess.
fn bare_number(e: &ast::Expr) -> bool {
    use ast::ExprKind::*;
    match &e.kind {
        Number { unit, .. } => unit.is_none(),
        Var(_) | Call(..) => false,
        Neg(x) => bare_number(x),
        Binary(_, a, b) => bare_number(a) && bare_number(b),
    }
}

/// Formats a number compactly: whole values without `.0`, up to 6
/// decimals, and very large or very small magnitudes in exponent form
/// (`1e308`, not 309 digits).
pub(crate) fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() {
        format!("{v}")
    } else if a >= 1e15 || (a != 0.0 && a < 1e-6) {
        format!("{v:e}")
    } else if v.fract() == 0.0 {
        format!("{}", v as i64)
    } else {
        format!("{v:.6}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

/// Ok when the vertices, in order, form a convex polygon with the origin
/// strictly inside; otherwise what is wrong.
fn convex_around_origin(vs: &[[f64; 2]]) -> Result<(), String> {
    let n = vs.len();
    let mut sign = 0.0f64;
    for k in 0..n {
        let (a, b, c) = (vs[k], vs[(k + 1) % n], vs[(k + 2) % n]);
        let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        // The origin must be strictly on the inner side of every edge.
        let side = (b[0] - a[0]) * (0.0 - a[1]) - (b[1] - a[1]) * (0.0 - a[0]);
        if turn.abs() < 1e-12 {
            return Err("has three vertices on a line".into());
        }
        if sign == 0.0 {
            sign = turn.signum();
        }
        if turn.signum() != sign {
            return Err("is not convex".into());
        }
        if side * sign <= 0.0 {
            return Err("does not contain the origin strictly inside".into());
        }
    }
    Ok(())
}
