//! Formations in `.sct` (docs/formation.md, docs/language.md): the
//! `formation V { ... }` statement, the automata `derive(V)`, `safe(V)` and
//! `modular(V)`, the checks `safe(S, V)` and `nonconflicting(A, ...)`, and
//! scenarios with one start per follower. The work is done by
//! [`crate::formation`], called as a library; this file resolves names,
//! evaluates values and turns its errors into diagnostics with spans.
//!
//! A follower reuses the file's certified design (partition, bound,
//! controllers) unless it names its own: `follower C = (-30, 0) {
//! partition = P2; bound |u| < 1.0; controller C0 = auto(speed = 0.8); }`,
//! where `P2` is any declared partition (the first `partition` of a file is
//! the file's; later ones are followers'). The follower's own controller
//! declarations replace the file's of those labels; the result is
//! certified once per distinct (partition, bound, own controllers);
//! followers with the same design share the certificate table, and an
//! infeasible one is reported once.
//!
//! A formation that fails (a bad setting, a ring-1 conflict, an
//! uncertified design) still declares its name, poisoned, so its uses stay
//! silent: one mistake, one error.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use super::{Elaborator, Reported, Res, SymbolKind};
use crate::des::multi::{Joint, parallel_n_with};
use crate::des::{self, Automaton};
use crate::diagnostics::{Diagnostic, Span};
use crate::formation::policy::{self, RuleCheck, RuleFailureKind};
use crate::formation::{
    ExplicitLoop, Follower, Formation, FormationError, FormationModel, JointLoop, ModularLoop,
    Moves, Occupancy, TeamPolicy, synth,
};
use crate::hybrid::certificate::CertificateTable;
use crate::model::hybrid_bridge::{self, Certified, ControllerSpec, DesignSpec};
use crate::syntax::ast;

/// A checked formation of the model.
pub struct FormationSpec {
    pub name: String,
    pub model: Arc<FormationModel>,
    /// One certificate table per follower (in follower order).
    pub certs: Vec<CertificateTable>,
    pub line: usize,
    /// The formation's name where it is declared.
    pub span: Span,
    /// The modular supervisor's components, synthesised on first use: by
    /// `modular(V)`, by build's team controller and by every team run.
    modules: std::sync::OnceLock<Result<Arc<synth::Modules>, crate::des::DesError>>,
    /// The move rule on the modular supervisor's closed loop (the generated
    /// team controller's), computed once.
    modular_policy: std::sync::OnceLock<Result<Arc<TeamPolicy>, String>>,
    /// The move rule on the closed loop of each other supervisor a run or a
    /// check names, computed once each.
    policies: std::sync::Mutex<BTreeMap<String, Result<Arc<TeamPolicy>, String>>>,
    /// The limits of the elaboration, for the closed loops built later.
    budget: des::Budget,
}

impl FormationSpec {
    /// Whether `names` are this formation's followers (each once, any order).
    pub fn has_followers(&self, names: &[&str]) -> bool {
        let fs = &self.model.formation.followers;
        fs.len() == names.len() && fs.iter().all(|f| names.contains(&f.name.as_str()))
    }

    /// `items`, one a follower (as [`FormationSpec::has_followers`] has
    /// checked, named by `name`), in follower order.
    pub fn in_follower_order<'t, T>(
        &self,
        items: &'t [T],
        name: impl Fn(&T) -> &str,
    ) -> Vec<&'t T> {
        self.model
            .formation
            .followers
            .iter()
            .map(|f| {
                items
                    .iter()
                    .find(|t| name(t) == f.name)
                    .expect("the formation was chosen by its followers' names")
            })
            .collect()
    }

    /// The formation for a message: `` `V` (A, B, C) ``.
    pub fn describe(&self) -> String {
        let fs: Vec<&str> = self
            .model
            .formation
            .followers
            .iter()
            .map(|f| f.name.as_str())
            .collect();
        format!("`{}` ({})", self.name, fs.join(", "))
    }

    /// The formation's modules (`synth::modules`), synthesised once however
    /// many stages ask for them.
    pub fn modules(&self) -> Result<&synth::Modules, crate::des::DesError> {
        self.modules
            .get_or_init(|| synth::modules(&self.model).map(Arc::new))
            .as_deref()
            .map_err(Clone::clone)
    }

    /// The closed loop of the modular supervisor, explored implicitly (no
    /// product).
    pub fn modular_loop(&self) -> Result<ModularLoop<'_>, String> {
        let modules = self.modules().map_err(|e| e.to_string())?;
        ModularLoop::new(&self.model, modules).map_err(|e| e.to_string())
    }

    /// [`FormationSpec::modular_policy`], computed (when it is not yet
    /// known) on `lp`, the loop of [`FormationSpec::modular_loop`].
    pub fn modular_policy_on(&self, lp: &ModularLoop) -> Result<Arc<TeamPolicy>, String> {
        self.modular_policy
            .get_or_init(|| TeamPolicy::of(lp).map(Arc::new).map_err(|e| e.to_string()))
            .clone()
    }

    /// The move rule on the modular supervisor's closed loop, computed once.
    pub fn modular_policy(&self) -> Result<Arc<TeamPolicy>, String> {
        self.modular_policy
            .get_or_init(|| {
                let lp = self.modular_loop()?;
                TeamPolicy::of(&lp).map(Arc::new).map_err(|e| e.to_string())
            })
            .clone()
    }

    /// The move rule under the supervisor `name` on its explicit closed
    /// loop `lp`, computed there unless already known (once per name, as
    /// [`FormationSpec::policy`]).
    pub fn policy_on(&self, name: &str, lp: &ExplicitLoop) -> Result<Arc<TeamPolicy>, String> {
        let mut cache = self.policies.lock().unwrap_or_else(|e| e.into_inner());
        cache
            .entry(name.to_string())
            .or_insert_with(|| TeamPolicy::of(lp).map(Arc::new).map_err(|e| e.to_string()))
            .clone()
    }

    /// The move rule for runs under the supervisor `name` (automaton `sup`):
    /// the modular supervisor's when `modular` (it is this formation's
    /// `modular(V)`), else computed on the explicit closed loop of `sup`,
    /// once per name.
    pub fn policy(
        &self,
        name: &str,
        sup: &Automaton,
        modular: bool,
    ) -> Result<Arc<TeamPolicy>, String> {
        if modular {
            return self.modular_policy();
        }
        let mut cache = self.policies.lock().unwrap_or_else(|e| e.into_inner());
        cache
            .entry(name.to_string())
            .or_insert_with(|| {
                let lp = ExplicitLoop::with_limits(&self.model, sup, &self.budget.limits())
                    .map_err(|e| e.to_string())?;
                TeamPolicy::of(&lp).map(Arc::new).map_err(|e| e.to_string())
            })
            .clone()
    }
}

impl FormationSpec {
    /// Gives the move rule for runs under `name` (the modular supervisor's
    /// when `modular`) instead of computing it: a rule that a full
    /// elaboration of the same input computed (the run cache,
    /// `driver::kit`). A rule already there is kept.
    pub fn seed_policy(&self, name: &str, modular: bool, policy: Arc<TeamPolicy>) {
        if modular {
            let _ = self.modular_policy.set(Ok(policy));
        } else {
            self.policies
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .entry(name.to_string())
                .or_insert(Ok(policy));
        }
    }

    /// The move rule for runs under `name` when it has been computed (or
    /// given), without computing it.
    pub fn known_policy(&self, name: &str, modular: bool) -> Option<Arc<TeamPolicy>> {
        if modular {
            return self.modular_policy.get()?.clone().ok();
        }
        let cache = self.policies.lock().unwrap_or_else(|e| e.into_inner());
        cache.get(name)?.clone().ok()
    }
}

impl std::fmt::Debug for FormationSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FormationSpec")
            .field("name", &self.name)
            .field("followers", &self.model.len())
            .finish()
    }
}

/// The elaborator's state for formations.
#[derive(Default)]
pub(crate) struct Formations {
    pub specs: Vec<Arc<FormationSpec>>,
    /// The joint plant G_1 ‖ … ‖ G_N ‖ Seq of each formation, built once.
    joints: HashMap<String, Arc<Joint>>,
    /// Automata declared as a formation's `modular(V)`: name → formation.
    pub modular: BTreeMap<String, String>,
    /// The partitions declared after the file's: followers' partitions,
    /// by name (radii, angles, where the name is written).
    pub partitions: BTreeMap<String, (Vec<f64>, Vec<f64>, Span)>,
    /// Followers' own designs, certified once each, by (partition, where the
    /// bound is written, the follower's own controllers as text); `None`
    /// when certifying failed (reported once).
    certified: HashMap<(String, Option<usize>, String), Option<Arc<Certified>>>,
}

impl Elaborator {
    /// `formation V { separation = 1; moves = one_at_a_time; follower A = (x, y); ... }`.
    pub(super) fn formation_decl(&mut self, f: &ast::FormationDecl) -> Res<()> {
        let mut d_min = None;
        let mut moves = Moves::OneAtATime;
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for (key, value) in &f.fields {
            if let Some(first) = seen.get(key.name.as_str()) {
                let d = Diagnostic::error(format!("setting `{}` is given twice", key.name))
                    .at(key.span.clone())
                    .with_label("second value")
                    .with_secondary(first.clone(), "first value");
                return self.error(d);
            }
            seen.insert(&key.name, key.span.clone());
            match key.name.as_str() {
                "separation" => {
                    let v = self.length(value, "the separation", "a distance in metres")?;
                    if !(v.is_finite() && v >= 0.0) {
                        let d = Diagnostic::error(format!(
                            "the separation must be a distance of at least 0 m, got {v}"
                        ))
                        .at(value.span.clone())
                        .with_label("expected d_min ≥ 0 (0 is the paper's rule)");
                        return self.error(d);
                    }
                    d_min = Some(v);
                }
                "moves" => {
                    moves = match &value.kind {
                        ast::ExprKind::Var(v) if v == "one_at_a_time" => Moves::OneAtATime,
                        ast::ExprKind::Var(v) if v == "concurrent" => Moves::Concurrent,
                        _ => {
                            let d = Diagnostic::error("unknown kind of moves")
                                .at(value.span.clone())
                                .with_label("expected `one_at_a_time` or `concurrent`");
                            return self.error(d);
                        }
                    }
                }
                other => {
                    let d = Diagnostic::error(format!("unknown formation setting `{other}`"))
                        .at(key.span.clone())
                        .with_label("not a setting of a formation")
                        .with_hint("settings: `separation = D;` (m), `moves = one_at_a_time;` or `moves = concurrent;`; followers: `follower A = (x, y);`");
                    return self.error(d);
                }
            }
        }
        let Some(d_min) = d_min else {
            let d = Diagnostic::error(format!(
                "formation `{}` declares no separation",
                f.name.name
            ))
            .at(f.name.span.clone())
            .with_label("needs `separation = D;`")
            .with_hint(
                "give the distance two followers (and a follower and the leader) must keep, e.g. `separation = 1;` (0 is the paper's rule)",
            );
            return self.error(d);
        };
        if f.followers.is_empty() {
            let d = Diagnostic::error(format!("formation `{}` has no follower", f.name.name))
                .at(f.name.span.clone())
                .with_label("needs at least one `follower NAME = (x, y);`");
            return self.error(d);
        }
        let mut offsets = Vec::new();
        let mut names: HashMap<&str, Span> = HashMap::new();
        for fl in &f.followers {
            if let Some(first) = names.get(fl.name.name.as_str()) {
                let d =
                    Diagnostic::error(format!("two followers are both called `{}`", fl.name.name))
                        .at(fl.name.span.clone())
                        .with_label("second follower of this name")
                        .with_secondary(first.clone(), "first declared here");
                return self.error(d);
            }
            // Event names are `A.C0`, `A.O[1,2]`: a follower's name is their prefix.
            names.insert(&fl.name.name, fl.name.span.clone());
            offsets.push(self.point(&fl.offset)?);
        }
        // Each follower's certified design; all are tried, so that two
        // followers with different bad designs each get their error.
        let mut designs = Vec::new();
        let mut failed = false;
        for fl in &f.followers {
            match self.follower_design(fl) {
                Ok(c) => designs.push(c),
                Err(Reported) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        let followers: Vec<Follower> = f
            .followers
            .iter()
            .zip(&offsets)
            .zip(&designs)
            .map(|((fl, &offset), c)| Follower {
                name: fl.name.name.clone(),
                offset,
                design: c.design.clone(),
            })
            .collect();
        let certs: Vec<CertificateTable> = designs.iter().map(|c| c.certs.clone()).collect();
        let formation = Formation {
            followers,
            d_min,
            moves,
            occupancy: Occupancy::SourceAndTarget,
        };
        let model = match FormationModel::new(formation, &certs) {
            Ok(m) => m,
            Err(e) => {
                let d = self.formation_error(f, &e);
                return self.error(d);
            }
        };
        self.formations.specs.push(Arc::new(FormationSpec {
            name: f.name.name.clone(),
            model: Arc::new(model),
            certs,
            line: self.file.line_col(f.span.start).0,
            span: f.name.span.clone(),
            modules: std::sync::OnceLock::new(),
            modular_policy: std::sync::OnceLock::new(),
            policies: std::sync::Mutex::new(BTreeMap::new()),
            budget: self.budget,
        }));
        Ok(())
    }

    /// The certified design of follower `fl`: the file's, or its own
    /// partition, bound and controllers (each label not redeclared is the
    /// file's), certified once per distinct (partition, bound, controllers).
    fn follower_design(&mut self, fl: &ast::FollowerDecl) -> Res<Arc<Certified>> {
        let Some(own) = &fl.design else {
            return self.certified(&fl.name.span);
        };
        if let [first, second, ..] = own.bounds.as_slice() {
            let span = |b: &ast::BoundDecl| b.span().clone();
            let d = Diagnostic::error(format!(
                "follower `{}` is given two velocity bounds",
                fl.name.name
            ))
            .at(span(second))
            .with_label("second bound")
            .with_secondary(span(first), "first bound");
            return self.error(d);
        }
        let file_partition = self.design.partition.as_ref().map(|(n, ..)| n.clone());
        let partition = match &own.partition {
            Some(p) if Some(&p.name) != file_partition.as_ref() => {
                match self.formations.partitions.get(&p.name) {
                    Some((radii, angles, _)) => {
                        Some((p.name.clone(), radii.clone(), angles.clone()))
                    }
                    None if self.is_poisoned(&p.name) => return Err(Reported),
                    None => {
                        let mut known: Vec<String> = file_partition.iter().cloned().collect();
                        known.extend(self.formations.partitions.keys().cloned());
                        let mut d = Diagnostic::error(format!("undeclared partition `{}`", p.name))
                            .at(p.span.clone())
                            .with_label("no partition of this name is declared before this point");
                        d = match self.symbols.get(&p.name) {
                            Some((k, first)) => Diagnostic::error(format!(
                                "`{}` is {}, not a partition",
                                p.name,
                                k.describe()
                            ))
                            .at(p.span.clone())
                            .with_label("expected a partition")
                            .with_secondary(first.clone(), "declared here"),
                            None if known.is_empty() => d.with_hint(
                                "declare it first: `partition P2 { horizon = 7.5; rings = 3; sectors = 8; }`",
                            ),
                            None => d.with_hint(format!(
                                "partitions: {}",
                                known
                                    .iter()
                                    .map(|k| format!("`{k}`"))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            )),
                        };
                        return self.error(d);
                    }
                }
            }
            // The file's partition (named, or not named).
            _ => None,
        };
        let bound = match own.bounds.first() {
            Some(b) => Some((self.bound_spec(b)?, b)),
            None => None,
        };
        // The follower's own controllers, by label: the vertex values, where
        // the label is written and where each explicit value is written.
        let mut controllers: BTreeMap<String, (ControllerSpec, Span, Option<[Span; 4]>)> =
            BTreeMap::new();
        for c in &own.controllers {
            let applies = bound
                .as_ref()
                .map(|(b, _)| b.clone())
                .or_else(|| self.design.bound.as_ref().map(|(b, _)| b.clone()));
            let (spec, vertices) = self.controller_spec(applies.as_ref(), c)?;
            for l in &c.labels {
                if let Some((_, first, _)) = controllers.get(&l.base.name) {
                    let d = Diagnostic::error(format!(
                        "controller `{}` is declared twice in follower `{}`'s design",
                        l.base.name, fl.name.name
                    ))
                    .at(l.span.clone())
                    .with_label("second declaration")
                    .with_secondary(first.clone(), "first declared here");
                    return self.error(d);
                }
                controllers.insert(
                    l.base.name.clone(),
                    (spec.clone(), l.span.clone(), vertices.clone()),
                );
            }
        }
        if partition.is_none() && bound.is_none() && controllers.is_empty() {
            return self.certified(&fl.name.span);
        }
        // The rest of the design is the file's: its controllers, and its
        // partition or bound where the follower gives none.
        let Some(file) = self.design_for(&own.span)? else {
            return Err(Reported);
        };
        let key = (
            partition
                .as_ref()
                .map_or(file.partition_name.clone(), |p| p.0.clone()),
            bound.as_ref().map(|(_, b)| b.span().start),
            // By value: two followers writing the same controllers share.
            format!(
                "{:?}",
                controllers
                    .iter()
                    .map(|(k, (c, ..))| (k, c))
                    .collect::<Vec<_>>()
            ),
        );
        if let Some(c) = self.formations.certified.get(&key) {
            return c.clone().ok_or(Reported);
        }
        let (partition_name, radii, angles) = partition.unwrap_or((
            file.partition_name.clone(),
            file.radii.clone(),
            file.angles.clone(),
        ));
        let spec = DesignSpec {
            partition_name: partition_name.clone(),
            radii,
            angles,
            bound: bound.as_ref().map(|(b, _)| b.clone()).or(file.bound),
            controllers: {
                let mut all = file.controllers;
                for (k, (c, ..)) in &controllers {
                    all.insert(k.clone(), c.clone());
                }
                all
            },
        };
        match hybrid_bridge::certify(&spec) {
            Ok(c) => {
                let c = Arc::new(c);
                self.formations.certified.insert(key, Some(c.clone()));
                Ok(c)
            }
            Err(errors) => {
                self.formations.certified.insert(key, None);
                let what = format!(
                    "in follower `{}`'s design (partition `{partition_name}`{}{})",
                    fl.name.name,
                    if bound.is_some() {
                        ", its own bound"
                    } else {
                        ", the file's bound"
                    },
                    if controllers.is_empty() {
                        ""
                    } else {
                        ", its own controllers"
                    }
                );
                let spans = controllers
                    .into_iter()
                    .map(|(k, (_, at, vertices))| (k, (at, vertices)))
                    .collect();
                self.report_certify_errors(
                    errors,
                    &own.span,
                    Some((own.span.clone(), what)),
                    &spans,
                );
                Err(Reported)
            }
        }
    }

    /// A library error, placed at the follower(s) it names.
    fn formation_error(&self, f: &ast::FormationDecl, e: &FormationError) -> Diagnostic {
        let at = |name: &str| {
            f.followers
                .iter()
                .find(|fl| fl.name.name == name)
                .map(|fl| fl.span.clone())
                .unwrap_or_else(|| f.name.span.clone())
        };
        match e {
            FormationError::RingOneConflict { first, second, .. } => {
                Diagnostic::error(e.to_string())
                    .at(at(second))
                    .with_label("its ring 1 conflicts with another follower's")
                    .with_secondary(at(first), "the other follower")
            }
            FormationError::RingOneAtLeader { follower } => Diagnostic::error(e.to_string())
                .at(at(follower))
                .with_label("its place is too close to the leader"),
            FormationError::NoHold { follower, .. } => Diagnostic::error(e.to_string())
                .at(at(follower))
                .with_label("this follower cannot hold everywhere")
                .with_hint("C0 must be certified in every region of the partition"),
            _ => Diagnostic::error(e.to_string()).at(f.name.span.clone()),
        }
    }

    /// The formation `id` names, or an error (silent when it is poisoned).
    pub(super) fn formation_spec(&mut self, id: &ast::Ident) -> Res<Arc<FormationSpec>> {
        if let Some(s) = self.formations.specs.iter().find(|s| s.name == id.name) {
            return Ok(s.clone());
        }
        if self.is_poisoned(&id.name) {
            return Err(Reported);
        }
        let mut d = Diagnostic::error(format!("undeclared formation `{}`", id.name))
            .at(id.span.clone())
            .with_label("no formation of this name is declared before this point");
        if let Some((k, first)) = self.symbols.get(&id.name) {
            d = Diagnostic::error(format!(
                "`{}` is {}, not a formation",
                id.name,
                k.describe()
            ))
            .at(id.span.clone())
            .with_label("expected a formation")
            .with_secondary(first.clone(), "declared here");
        }
        self.error(d)
    }

    /// True when `name` names a declared (or poisoned) formation: `derive(V)`
    /// is then a formation's joint plant, not a partition's plant.
    pub(super) fn is_formation(&self, name: &str) -> bool {
        matches!(self.symbols.get(name), Some((SymbolKind::Formation, _)))
    }

    /// The closed loop of the supervisor `sn` (automaton `s`) with the joint
    /// plant of `spec` ([`crate::formation::closed_loop::closed_loop`]),
    /// composed once for the checks that use it (`super::memo`).
    fn closed_loop(
        &mut self,
        spec: &FormationSpec,
        sn: &str,
        s: &Automaton,
    ) -> Result<Arc<Joint>, des::DesError> {
        let key = (spec.name.clone(), sn.to_string());
        if let Some(cl) = self.memo.closed_loops.take(&key) {
            return Ok(cl);
        }
        let cl = Arc::new(crate::formation::closed_loop::closed_loop(
            &spec.model,
            s,
            &self.limits(),
        )?);
        self.memo.closed_loops.put(key, &cl);
        Ok(cl)
    }

    fn joint(&mut self, spec: &FormationSpec, span: &Span) -> Res<Arc<Joint>> {
        if let Some(j) = self.formations.joints.get(&spec.name) {
            return Ok(j.clone());
        }
        let all: Vec<usize> = (0..spec.model.len()).collect();
        let j = match spec.model.joint_plant_with(&all, &self.limits()) {
            Ok(j) => Arc::new(j),
            Err(e) => return self.des_failed(e, span, "this formation's joint plant"),
        };
        self.formations.joints.insert(spec.name.clone(), j.clone());
        Ok(j)
    }

    /// `derive(V)`: the joint plant G_1 ‖ … ‖ G_N ‖ Seq.
    pub(super) fn formation_derive(
        &mut self,
        id: &ast::Ident,
        leader: Option<&ast::Ident>,
        span: &Span,
    ) -> Res<Automaton> {
        if let Some(l) = leader {
            let d = Diagnostic::error("a formation's plant takes no leader")
                .at(l.span.clone())
                .with_label("the leader of a formation is at the origin of the leader's frame")
                .with_hint("write `derive(V)`; every follower avoids the leader by `separation`");
            return self.error(d);
        }
        let spec = self.formation_spec(id)?;
        let joint = self.joint(&spec, span)?;
        self.adopt_events(joint.automaton.alphabet(), span)?;
        Ok(joint.automaton.clone())
    }

    /// `safe(V)`: the joint plant restricted to its safe states.
    pub(super) fn formation_safe(&mut self, id: &ast::Ident, span: &Span) -> Res<Automaton> {
        let spec = self.formation_spec(id)?;
        let joint = self.joint(&spec, span)?;
        self.adopt_events(joint.automaton.alphabet(), span)?;
        let all: Vec<usize> = (0..spec.model.len()).collect();
        Ok(spec.model.spec(&all, &joint))
    }

    /// `modular(V)`: the modules S_k (one per follower) and S_kl (one per
    /// pair with conflicts) acting together, i.e. their synchronous
    /// product. When it names a declaration `S`, each module is declared
    /// too, as `S_A`, `S_AB`, ... (a supervisor each, so build writes them),
    /// and the note calls each module by that name. `engine = symbolic`
    /// (or `auto` past the cut) is a declaration of its own
    /// (`super::symbolic_modular`).
    pub(super) fn formation_modular(
        &mut self,
        id: &ast::Ident,
        engine: Option<&ast::Ident>,
        name: Option<&str>,
        span: &Span,
    ) -> Res<Automaton> {
        if engine.is_some() {
            let spec = self.formation_spec(id)?;
            if self.formation_engine(&spec, engine, span)? == crate::engine::Engine::Symbolic {
                let d = Diagnostic::error(
                    "a formation's modular supervisor on the symbolic engine is declared by itself",
                )
                .at(span.clone())
                .with_label("checked on the symbolic engine here")
                .with_hint(format!(
                    "declare it, `supervisor S_mod = modular({}, engine = symbolic);`, and use `S_mod` in checks; or write `engine = explicit`",
                    id.name
                ));
                return self.error(d);
            }
        }
        let parts = self.formation_modules(id, name, span)?;
        let refs: Vec<&Automaton> = parts.iter().collect();
        let product = match parallel_n_with(&refs, "modular", &self.limits()) {
            Ok(j) => j.automaton,
            Err(e) => return self.des_failed(e, span, "the product of the modules"),
        };
        self.adopt_events(product.alphabet(), span)?;
        if let Some(name) = name {
            let spec = self.formation_spec(id)?;
            self.formations
                .modular
                .insert(name.to_string(), spec.name.clone());
        }
        Ok(product)
    }

    /// The modules of `modular(V)`, synthesised (refused before any is
    /// built when one's plant would pass the state limit), noted, and,
    /// when the result is named `S`, declared as `S_A`, `S_AB`, ...
    pub(super) fn formation_modules(
        &mut self,
        id: &ast::Ident,
        name: Option<&str>,
        span: &Span,
    ) -> Res<Vec<Automaton>> {
        let spec = self.formation_spec(id)?;
        // Each module is synthesised on its own joint plant (a follower
        // alone, or a pair with conflicts): refused before any is built
        // when one would pass the state limit.
        let limits = self.limits();
        let model = &spec.model;
        let mut members: Vec<Vec<usize>> = (0..model.len()).map(|k| vec![k]).collect();
        members.extend(
            model
                .conflicts
                .iter()
                .filter(|c| !c.pairs.is_empty())
                .map(|c| vec![c.first, c.second]),
        );
        for m in &members {
            let comps = model.joint_components(m);
            let refs: Vec<&Automaton> = comps.iter().collect();
            if let Err(e) = des::multi::check_bound(&refs, "the joint plant of a module", &limits) {
                return self.des_failed(e, span, "in this synthesis");
            }
        }
        let modules = match spec.modules() {
            Ok(m) => m,
            Err(e) => {
                let d = Diagnostic::error(e.to_string())
                    .at(span.clone())
                    .with_label("in this synthesis");
                return self.error(d);
            }
        };
        let fs = &spec.model.formation.followers;
        let mut parts = Vec::new();
        let mut lines = Vec::new();
        for m in &modules.modules {
            let members: String = m.members.iter().map(|&k| fs[k].name.as_str()).collect();
            // The module's declared name where there is one (`S_mod_A` for
            // `supervisor S_mod = modular(V);`), so a user can `show` it.
            let shown = match name {
                Some(n) => format!("{n}_{members}"),
                None => format!("the module of {members}"),
            };
            lines.push(format!(
                "{shown} ({} states; {}controllable, {}nonblocking)",
                m.supervisor.num_states(),
                if m.controllable.controllable {
                    ""
                } else {
                    "NOT "
                },
                if m.nonblocking.nonblocking {
                    ""
                } else {
                    "NOT "
                }
            ));
            // One follower's module is drawn on that follower's partition.
            let partition = match m.members[..] {
                [k] => Some(fs[k].design.partition.clone()),
                _ => None,
            };
            parts.push((members, m.supervisor.clone(), partition));
        }
        self.notes.push(format!(
            "modular({}): {} modules against their own plants: {}",
            id.name,
            parts.len(),
            lines.join(", ")
        ));
        for (_, a, _) in &parts {
            self.adopt_events(a.alphabet(), span)?;
        }
        let automata = parts.iter().map(|(_, a, _)| a.clone()).collect();
        if let Some(name) = name {
            for (members, a, partition) in parts {
                let mname = format!("{name}_{members}");
                let ident = ast::Ident {
                    name: mname.clone(),
                    span: span.clone(),
                };
                self.declare(&ident, SymbolKind::Automaton)?;
                self.automata.push(super::ModelAutomaton {
                    name: mname.clone(),
                    kind: ast::AutomatonKind::Supervisor,
                    automaton: a.named(mname),
                    origin: format!("module of modular({})", id.name),
                    span: span.clone(),
                    partition,
                });
            }
        }
        Ok(automata)
    }

    /// `check safe(S, V)` and `check nonconflicting(A, B, ...)`.
    pub(super) fn formation_check(
        &mut self,
        name: &ast::Ident,
        args: &[ast::AutExpr],
    ) -> Res<(bool, Option<des::Counterexample>, String)> {
        if name.name == "nonconflicting" {
            if args.len() < 2 {
                let d = Diagnostic::error("`nonconflicting` takes at least two automata")
                    .at(name.span.clone())
                    .with_label("expected `nonconflicting(A, B, ...)`");
                return self.error(d);
            }
            let mut parts = Vec::new();
            for a in args {
                parts.push(self.aut_expr(a, None)?);
            }
            let texts: Vec<String> = args.iter().map(|a| self.expr_text(a)).collect();
            let refs: Vec<&Automaton> = parts.iter().collect();
            let product = match parallel_n_with(&refs, "product", &self.limits()) {
                Ok(j) => j.automaton,
                Err(e) => return self.des_failed(e, &name.span, "in this check"),
            };
            let r = des::is_nonblocking(&product);
            let both = texts.join(" ‖ ");
            return Ok(if r.nonblocking {
                (
                    true,
                    None,
                    format!(
                        "{} are nonconflicting: every reachable state of {both} ({} states) can reach a state where all are marked",
                        texts.join(", "),
                        product.num_states()
                    ),
                )
            } else {
                (
                    false,
                    r.counterexample.clone(),
                    format!(
                        "{} conflict: state `{}` of {both} is reachable but cannot reach a state where all are marked ({} blocking state{})",
                        texts.join(", "),
                        r.counterexample.and_then(|c| c.state).unwrap_or_default(),
                        r.blocking_states,
                        if r.blocking_states == 1 { "" } else { "s" }
                    ),
                )
            });
        }
        if name.name == "reaches" {
            return self.reaches_check(name, args);
        }
        // safe(S, V)
        let Some(fid) = formation_arg(args) else {
            let d = Diagnostic::error("`safe` takes a supervisor and a formation")
                .at(name.span.clone())
                .with_label("expected `safe(SUPERVISOR, FORMATION)`");
            return self.error(d);
        };
        let s = self.aut_expr(&args[0], None);
        let spec = self.formation_spec(fid);
        let (s, spec) = (s?, spec?);
        let sn = self.expr_text(&args[0]);
        let all: Vec<usize> = (0..spec.model.len()).collect();
        // Safe placements the supervisor does not admit, with the reason
        // (no safe route, or every route can be forced into a conflict).
        let refused = if s.initial().is_empty() {
            Vec::new()
        } else {
            let joint = self.joint(&spec, &fid.span)?;
            synth::refused(&spec.model, &joint, &s)
        };
        let fs = &spec.model.formation.followers;
        let refused_text = match refused.first() {
            None => String::new(),
            Some(r) => format!(
                "; it refuses {} safe placement{}, e.g. {}: {}",
                refused.len(),
                if refused.len() == 1 { "" } else { "s" },
                fs.iter()
                    .zip(&r.placement)
                    .map(|(f, reg)| format!("{} in {reg}", f.name))
                    .collect::<Vec<_>>()
                    .join(", "),
                r.reason
            ),
        };
        let cl = match self.closed_loop(&spec, &sn, &s) {
            Ok(cl) => cl,
            Err(e) => return self.des_failed(e, &name.span, "in this check"),
        };
        let safety = synth::safety(&spec.model, &all, &cl);
        let admitted = synth::admitted(&spec.model, &cl.automaton, all.len()).len();
        let (safe_count, total) = spec.model.count_safe_placements();
        Ok(if safety.safe {
            (
                true,
                None,
                format!(
                    "no reachable state of `{sn}` with `{}`'s plant ({} states) has two followers in conflicting regions, a follower within d_min = {} m of the leader or one leaving ring 1; it admits {admitted} of the {safe_count} safe placements (of {total}){refused_text}",
                    fid.name,
                    cl.automaton.num_states(),
                    spec.model.formation.d_min
                ),
            )
        } else {
            (
                false,
                safety.counterexample,
                format!(
                    "`{sn}` lets the team reach the unsafe state {}",
                    safety.state.unwrap_or_default()
                ),
            )
        })
    }
}

/// The formation named by the second of two arguments (`safe(S, V)`,
/// `reaches(S, V)`).
fn formation_arg(args: &[ast::AutExpr]) -> Option<&ast::Ident> {
    match args {
        [
            _,
            ast::AutExpr {
                kind: ast::AutExprKind::Ref(fid),
                ..
            },
        ] => Some(fid),
        _ => None,
    }
}

impl Elaborator {
    /// `check reaches(S, V)`: from every placement S admits, the team under
    /// sctc's move rule ([`crate::formation::policy`]) reaches its
    /// formation — explored on the closed loop itself
    /// ([`policy::verify`]); for the formation's `modular(V)` supervisor on
    /// the implicit modular closed loop, without its product.
    fn reaches_check(
        &mut self,
        name: &ast::Ident,
        args: &[ast::AutExpr],
    ) -> Res<(bool, Option<des::Counterexample>, String)> {
        let Some(fid) = formation_arg(args) else {
            let d = Diagnostic::error("`reaches` takes a supervisor and a formation")
                .at(name.span.clone())
                .with_label("expected `reaches(SUPERVISOR, FORMATION)`");
            return self.error(d);
        };
        let s = self.aut_expr(&args[0], None);
        let spec = self.formation_spec(fid);
        let (s, spec) = (s?, spec?);
        let sn = self.expr_text(&args[0]);
        let modular = self.formations.modular.get(&sn) == Some(&spec.name);
        let fail = |el: &mut Self, e: String| {
            let d = Diagnostic::error(format!("`reaches({sn}, {})`: {e}", fid.name))
                .at(args[0].span.clone())
                .with_label("this supervisor");
            el.error(d)
        };
        let (check, events) = if modular {
            // One implicit loop for the rule and its check.
            let lp = match spec.modular_loop() {
                Ok(lp) => lp,
                Err(e) => return fail(self, e),
            };
            let policy = match spec.modular_policy_on(&lp) {
                Ok(p) => p,
                Err(e) => return fail(self, e),
            };
            let c = policy::verify(&lp, &*policy);
            let ev = c.failure.as_ref().map(|f| failure_events(&lp, f));
            (c, ev)
        } else {
            // One closed loop for the rule and its check (and for a
            // `safe(S, V)` of the same supervisor).
            let cl = match self.closed_loop(&spec, &sn, &s) {
                Ok(cl) => cl,
                Err(e) => return fail(self, e.to_string()),
            };
            let lp = match ExplicitLoop::of_closed_loop(&spec.model, &s.name, cl) {
                Ok(lp) => lp,
                Err(e) => return fail(self, e.to_string()),
            };
            let policy = match spec.policy_on(&sn, &lp) {
                Ok(p) => p,
                Err(e) => return fail(self, e),
            };
            let c = policy::verify(&lp, &*policy);
            let ev = c.failure.as_ref().map(|f| failure_events(&lp, f));
            (c, ev)
        };
        Ok(reaches_outcome(&spec, &sn, &s, &check, events))
    }
}

/// The events of a failing run under the rule: the placement, then each
/// step's event (a command, or the crossing the mover's transit ends in).
fn failure_events(
    lp: &dyn JointLoop,
    f: &policy::RuleFailure,
) -> Vec<(usize, crate::hybrid::PlantEvent)> {
    use crate::formation::Step;
    use crate::hybrid::{PlantEvent, PlantState};
    let mut out: Vec<(usize, PlantEvent)> = f
        .placement
        .iter()
        .enumerate()
        .map(|(k, &r)| (k, PlantEvent::Place(r)))
        .collect();
    let start = lp
        .admitted()
        .into_iter()
        .find(|(p, _)| *p == f.placement)
        .map(|(_, x)| x);
    let Some(mut x) = start else {
        return out;
    };
    let (mut loc, mut succ) = (Vec::new(), Vec::new());
    for &step in &f.path {
        lp.locals(x, &mut loc);
        let event = match step {
            Step::Command { follower, label } => (follower, PlantEvent::Command(label)),
            Step::Observe { follower } => match lp.meaning(follower, loc[follower]) {
                PlantState::Transit { to, .. } => (follower, PlantEvent::Observe(to)),
                _ => break,
            },
        };
        out.push(event);
        lp.successors(x, &mut succ);
        match succ.iter().find(|(s, _)| *s == step) {
            Some(&(_, y)) => x = y,
            None => break,
        }
    }
    out
}

/// The check's verdict, sentence and counterexample.
fn reaches_outcome(
    spec: &FormationSpec,
    sn: &str,
    sup: &Automaton,
    check: &RuleCheck,
    events: Option<Vec<(usize, crate::hybrid::PlantEvent)>>,
) -> (bool, Option<des::Counterexample>, String) {
    let fs = &spec.model.formation.followers;
    let Some(f) = &check.failure else {
        return (
            true,
            None,
            format!(
                "from each of the {} placements `{sn}` admits, the team under sctc's move rule reaches its formation in at most {} events ({} joint states explored, the plant choosing the order of crossings)",
                check.placements, check.longest, check.explored
            ),
        );
    };
    let placement = fs
        .iter()
        .zip(&f.placement)
        .map(|(g, r)| format!("{} in {r}", g.name))
        .collect::<Vec<_>>()
        .join(", ");
    let why = match &f.kind {
        RuleFailureKind::Stall => "nobody is commanded and nobody is moving".to_string(),
        RuleFailureKind::Refused { follower, label } => format!(
            "the rule commands {}.{}, which the closed loop does not allow",
            fs[*follower].name,
            label.event_name()
        ),
        RuleFailureKind::CannotHold => "a follower at rest is refused C0 (it cannot hold)".into(),
        RuleFailureKind::CrossingRefused => "a pending crossing is refused".into(),
        RuleFailureKind::Cycle { steps } => {
            format!("the rule can cycle for ever ({} events round)", steps.len())
        }
    };
    // The events as the supervisor's, by name (names are made here, from
    // the events' meaning, only to point into its alphabet).
    let ids: Option<Vec<des::EventId>> = events.map(|ev| {
        ev.iter()
            .filter_map(|&(k, e)| sup.alphabet().get(&format!("{}.{e}", fs[k].name)))
            .collect()
    });
    let counterexample = ids.map(|s| des::Counterexample {
        state: Some(f.state_text.clone()),
        ..des::Counterexample::of(sup, s)
    });
    (
        false,
        counterexample,
        format!(
            "the move rule fails from {} of the {} placements `{sn}` admits ({} dead-end joint states); first from {placement}: in `{}` {why}",
            check.failing, check.placements, check.dead_ends, f.state_text
        ),
    )
}
